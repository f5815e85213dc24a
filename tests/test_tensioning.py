"""Tensioning devices at the sections' ends (catenary.tensioning): the weight sets the
tension, its inertia, the spring tensioner, the case's fields, both solvers."""
import dataclasses

import numpy as np
import pytest

from conftest import ROOT, assert_solvers_agree

SHORT = ROOT / "tests" / "data" / "short_straight.toml"


def tensioned(tensioning):
    from pantoexu.case import check_case, load_case

    case = load_case(SHORT)
    return check_case(dataclasses.replace(case, catenary=dataclasses.replace(case.catenary, tensioning=tensioning)))


def end_forces(state) -> np.ndarray:
    """The axial force [N] of each wire's first and last element (T + EA elongation / L)."""
    mesh, out = state.mesh, []
    for chain in mesh.chains:
        wire = state.case.catenary.contact_wire if chain.kind == 0 else state.case.catenary.messenger_wire
        for a, b in ((chain.nodes[0], chain.nodes[1]), (chain.nodes[-1], chain.nodes[-2])):
            e = mesh.xyz[b] - mesh.xyz[a]
            L = np.linalg.norm(e)
            stretch = (state.u[6 * b:6 * b + 3] - state.u[6 * a:6 * a + 3]) @ (e / L)
            out.append(wire.tension_N + wire.EA_N * stretch / L)
    return np.array(out)


@pytest.fixture(scope="module")
def plain():
    from pantoexu import initialise, load_case

    return initialise(load_case(SHORT))


def test_the_weight_sets_the_tension(plain):
    """With balance weights at both ends each wire's end element carries its tension (the
    weight's pull r m g): 22 000 N and 15 999.85 N (the anchor node's own weight along the
    messenger's slope), against 16 015 N with fixed anchors; the design shape holds."""
    from pantoexu import initialise
    from pantoexu.case import Tensioning

    state = initialise(tensioned(Tensioning("weight", pulley_ratio=3.0)))
    T = np.array([22000.0, 22000.0, 16000.0, 16000.0])
    assert np.abs(end_forces(state) / T - 1).max() < 2e-5
    assert np.abs(end_forces(plain) / T - 1).max() > 5e-4
    assert state.cw_deviation_m < 1e-3
    first = initialise(tensioned(Tensioning("weight", ends="first")))
    f = end_forces(first)
    assert abs(f[0] / 22000.0 - 1) < 2e-5 and f[1] == pytest.approx(end_forces(plain)[1], rel=1e-9)


def test_the_weight_s_inertia_is_r_squared_m(plain):
    """Along the wire at a weighted anchor the mass grows by r^2 m = r T / g (m = T / (r g)):
    6 727 kg for the contact wire's 22 kN on a 1:3 pulley; nothing across it."""
    from pantoexu import initialise
    from pantoexu.case import Tensioning
    from pantoexu.catenary.tensioning import tensioned_anchors
    from pantoexu.constants import G

    state = initialise(tensioned(Tensioning("weight", pulley_ratio=3.0)))
    nodes, axes, kinds = tensioned_anchors(state.case, state.mesh)
    for node, a, kind in zip(nodes, axes, kinds):
        T = 22000.0 if kind == 0 else 16000.0
        block = (state.M - plain.M)[6 * node:6 * node + 3, 6 * node:6 * node + 3].toarray()
        assert a @ block @ a == pytest.approx(3.0 * T / G, rel=1e-9)
        across = np.cross(a, [0.0, 0.0, 1.0])
        assert abs(across @ block @ across) < 1e-6


def test_a_spring_tensioner_holds_its_preload(plain):
    """Preloaded to the tension, a 50 kN/m spring tensioner keeps the wire at it within
    0.03 % while the anchor moves 0.07 mm."""
    from pantoexu import initialise
    from pantoexu.case import Tensioning
    from pantoexu.catenary.tensioning import tensioned_anchors

    state = initialise(tensioned(Tensioning("spring", contact_wire_N_per_m=5e4, messenger_wire_N_per_m=5e4)))
    assert np.abs(end_forces(state) / np.array([22000.0, 22000.0, 16000.0, 16000.0]) - 1).max() < 3e-4
    nodes, axes, _ = tensioned_anchors(state.case, state.mesh)
    moved = [abs(state.u[6 * n:6 * n + 3] @ a) for n, a in zip(nodes, axes)]
    assert 0 < max(moved) < 1e-4


def test_a_tensioned_case_file_round_trips():
    from pantoexu.case import Tensioning, case_data, parse_case

    for t in (Tensioning("weight", "last", 2.0), Tensioning("spring", contact_wire_N_per_m=2e4, messenger_wire_N_per_m=3e4)):
        case = tensioned(t)
        assert parse_case(case_data(case), case.file) == case


@pytest.mark.parametrize("edit, field, says", [
    ('device = "spring"\ncontact_wire_N_per_m = 2e4', "catenary.tensioning.messenger_wire_N_per_m",
     "a spring tensioner's stiffness"),
    ('device = "weight"\ncontact_wire_N_per_m = 2e4', "catenary.tensioning.contact_wire_N_per_m",
     "no stiffness with balance weights"),
    ('device = "weight"\npulley_ratio = 8.0', "catenary.tensioning.pulley_ratio", "must be <= 5"),
    ('device = "weight"\nends = "middle"', "catenary.tensioning.ends", "allowed: both, first, last"),
    ('device = "counterweight"', "catenary.tensioning.device", "allowed: weight, spring"),
])
def test_bad_tensioning_is_one_line_exit_2(tmp_path, capsys, edit, field, says):
    from conftest import assert_check_refuses

    assert_check_refuses(tmp_path, capsys, "[catenary.tensioning]\n" + edit, field, says, SHORT)


@pytest.mark.slow
def test_both_solvers_agree_with_balance_weights():
    """The short line with balance weights at both ends: the monolithic model and the
    co-simulation reference within the usual tolerances; against fixed anchors the
    contact force moves by little (the pantograph runs in the inner spans)."""
    from pantoexu import initialise, load_case, simulate, statistics
    from pantoexu.case import Tensioning

    state = initialise(tensioned(Tensioning("weight")))
    mono = simulate(state, "exudyn", dynamic_spans=None)
    assert_solvers_agree(mono, simulate(state, "cosim"))
    fixed = statistics(simulate(initialise(load_case(SHORT)), "exudyn", dynamic_spans=None)).contact_force_N
    weighted = statistics(mono).contact_force_N
    assert abs(weighted.mean / fixed.mean - 1) < 0.005 and abs(weighted.std / fixed.std - 1) < 0.05
