"""Nodal frames (pantoexu/catenary/frames.py): an exact change of the catenary's coordinates."""
import dataclasses

import numpy as np
import pytest

from pantoexu import initialise, load_case
from pantoexu.catenary.beam import local_axes
from pantoexu.catenary.frames import NodalFrames, model_catenary, nodal_frames
from pantoexu.monolithic import MonolithicModel
from pantoexu.options import ModelOptions, StepSolveOptions
from conftest import ROOT

CURVE = ROOT / "tests" / "data" / "short_curve.toml"


@pytest.fixture(scope="module")
def state():
    return initialise(load_case(CURVE))


def test_inner_nodes_take_their_elements_axes_and_key_nodes_keep_the_vertical(state):
    mesh = state.mesh
    fr = nodal_frames(mesh)
    keys = np.concatenate([c.key_nodes for c in mesh.chains])
    R_el, _ = local_axes(mesh.xyz[mesh.beam_nodes[:, 0]], mesh.xyz[mesh.beam_nodes[:, 1]])
    inner = ~np.isin(mesh.beam_nodes, keys).any(axis=1)  # elements with both nodes inside an interval
    for a in (0, 1):  # both nodes of such an element are in its axes
        assert np.abs(fr.R[mesh.beam_nodes[inner, a]] - R_el[inner]).max() < 1e-12
    hung = np.concatenate([mesh.dropper_nodes.ravel(), [a.cw_node for a in mesh.arms]])
    assert np.isin(hung, keys).all()
    assert np.abs(fr.R[keys, 2] - [0.0, 0.0, 1.0]).max() == 0.0  # the vertical stays a coordinate
    assert np.abs(fr.R[keys, 0, 2]).max() == 0.0  # the first axis is level
    starts = np.isin(mesh.beam_nodes[:, 0], keys) & ~np.isin(mesh.beam_nodes[:, 0], mesh.anchors)
    assert np.abs(fr.R[mesh.beam_nodes[starts, 0], 1] - R_el[starts, 1]).max() < 1e-12  # the element's normal
    assert np.abs(fr.R[mesh.anchors] - np.eye(3)).max() == 0.0
    T = fr.T
    assert abs(T @ T.T - np.eye(T.shape[0])).max() < 1e-12  # orthogonal


def test_the_catenary_in_nodal_frames_is_the_same_system_with_fewer_entries(state):
    """Energies x^T A x and loads f^T x are invariant, and the matrices lose most entries:
    a wire element's matrices are sparse in its own axes (40 of 144 entries)."""
    cat = model_catenary(state, nodal_frames(state.mesh))
    free = state.free
    T = cat.frames.T[free][:, free]
    x = np.random.default_rng(1).standard_normal(len(free))
    for A, A_n in ((state.M, cat.M), (state.K, cat.K), (state.C, cat.C)):
        A_f = A[free][:, free]
        assert abs(x @ (A_f @ x) - (T @ x) @ (A_n @ (T @ x))) < 1e-12 * abs(A_f).sum()
        assert A_n.nnz < 0.6 * A_f.nnz
    assert abs(state.f0[free] @ x - cat.f0 @ (T @ x)) < 1e-12 * np.abs(state.f0).sum() * np.abs(x).max()
    assert np.allclose(cat.frames.to_global(cat.u), state.u, rtol=0, atol=1e-15)


def test_a_partly_fixed_node_in_its_own_axes_is_refused(state):
    fr = nodal_frames(state.mesh)
    fixed = state.fixed.copy()
    inner = np.setdiff1d(fr.rotated(), np.concatenate([c.key_nodes for c in state.mesh.chains]))
    fixed[6 * inner[0]] = True  # one displacement of a rotated node
    with pytest.raises(ValueError, match="all six DOFs free or all fixed"):
        model_catenary(dataclasses.replace(state, fixed=fixed), fr)


@pytest.mark.slow
def test_monolithic_model_in_nodal_frames_matches_it_in_global_axes(state):
    """The same passage on the canted curve, Exudyn's coordinates in nodal frames and in
    the global axes (identity frames): contact force and steady-arm uplift agree to the
    Newton tolerance. A rotation applied wrongly to the wire's positions or to the
    contact loads would move them by far more (the frames turn by up to 0.01 rad, the
    contact's nodal loads have moments). The step solve's influences are kept to 1e-9
    here: at the model's default (StepSolveOptions.tol 1e-6) the two runs' predictions differ
    by that much and their converged states by up to 1.1e-4 N, within Newton's tolerance
    but not this test's. The catenary in global axes is handed to the model as its
    `catenary` (identity frames)."""
    options = ModelOptions(step_solve=StepSolveOptions(tol=1e-9, reach_m=30.0))
    runs = {}
    for label, frames in (("nodal", nodal_frames(state.mesh)),
                          ("global", NodalFrames(np.tile(np.eye(3), (state.mesh.n_nodes, 1, 1))))):
        model = MonolithicModel(state, catenary=model_catenary(state, frames), options=options)
        runs[label] = (model.simulate(), model.model_catenary.K.nnz)
    (a, nnz_a), (b, nnz_b) = runs["nodal"], runs["global"]
    assert nnz_a < 0.6 * nnz_b  # the frames did turn
    assert np.abs(a.force - b.force).max() < 1e-4
    assert np.abs(a.arm_dz - b.arm_dz).max() < 1e-8
    assert a.force.std() > 1.0  # a passage with a dynamic force, not a constant
