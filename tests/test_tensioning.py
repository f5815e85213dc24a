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


def midpoint_anchored(k_N_per_m: float = 1e8, along_track_N_per_m: float | None = 0.0):
    """Balance weights at both ends, cantilevers free along the track, a midpoint anchor
    at pole 2 (110 m, the middle of the 4-span line)."""
    from pantoexu.case import MidpointAnchor, Tensioning, check_case, load_case

    case = load_case(SHORT)
    cat = case.catenary
    ms = dataclasses.replace(cat.messenger_support, along_track_N_per_m=along_track_N_per_m)
    cat = dataclasses.replace(cat, tensioning=Tensioning("weight"), messenger_support=ms,
                              midpoint_anchor=MidpointAnchor((2,), k_N_per_m))
    return check_case(dataclasses.replace(case, catenary=cat))


def along_track_modes(state, n: int = 12):
    """The lowest modes whose kinetic energy is mostly (> 80 %) along the track: their
    frequencies [Hz]."""
    from scipy.sparse.linalg import eigsh

    free = np.flatnonzero(~state.fixed)
    w, V = eigsh(state.K[free][:, free].tocsc(), k=n, M=state.M[free][:, free].tocsc(), sigma=0.0)
    x = np.zeros((len(state.u), n))
    x[free] = V
    m = state.M.diagonal().reshape(-1, 6)[:, :3]
    energy = np.einsum("ni,nik->ki", m, x.reshape(-1, 6, n)[:, :3] ** 2)
    along = energy[:, 0] / energy.sum(axis=1) > 0.8
    return np.sort(np.sqrt(w[along]) / (2 * np.pi))


def test_the_midpoint_anchor_holds_the_section_on_its_weights():
    """Weights at both ends, cantilevers free along the track, the midpoint anchor at the
    middle: each weight (r^2 m along its wire: T r / g) swings on its half of the wire,
    f = sqrt(k / (r^2 m + rho A L / 3)) / (2 pi), k the half's axial stiffness. For the
    contact wire, nearly straight between its droppers, k = EA / L: 0.7122 Hz (against the
    modes' 0.7120 and 0.7137); the messenger's sag softens it, 1 / k = L / EA + sum over its
    spans of integral (y' - chord slope)^2 dx / T from its static shape (the elastic
    catenary's compliance): 0.6350 Hz (modes 0.6307 and 0.6431; 0.736 Hz from EA / L alone).
    The anchored messenger node does not move along the track in the statics."""
    from pantoexu import initialise
    from pantoexu.constants import G

    state = initialise(midpoint_anchored())
    cat, mesh, L = state.case.catenary, state.mesh, 110.0
    f = along_track_modes(state)
    assert len(f) >= 4
    expect = []
    for chain, wire in zip(mesh.chains, (cat.contact_wire, cat.messenger_wire)):
        xyz = (mesh.xyz + state.u.reshape(-1, 6)[:, :3])[chain.nodes]
        geo = 0.0
        for a, b in zip(state.layout.pole_s_m[:2], state.layout.pole_s_m[1:3]):
            span = xyz[(xyz[:, 0] >= a - 1e-9) & (xyz[:, 0] <= b + 1e-9)]
            d = np.diff(span, axis=0)
            chord = (span[-1, 2] - span[0, 2]) / (span[-1, 0] - span[0, 0])
            geo += np.sum((d[:, 2] / d[:, 0] - chord) ** 2 * d[:, 0]) / wire.tension_N
        mass = 3.0 ** 2 * wire.tension_N / (3.0 * G) + wire.mass_kg_per_m * L / 3
        expect.append(np.sqrt(1.0 / (L / wire.EA_N + geo) / mass) / (2 * np.pi))
    cw, mw = expect
    assert cw == pytest.approx(0.7122, abs=1e-4) and mw == pytest.approx(0.6350, abs=1e-4)
    assert np.sum(np.abs(f / cw - 1) < 0.005) == 2 and np.sum(np.abs(f / mw - 1) < 0.02) == 2
    node = next(a.mw_node for a in mesh.arms if a.pole == 2)
    assert abs(state.u[6 * node]) < 1e-4


def test_a_section_on_two_weights_needs_a_midpoint_anchor():
    from pantoexu import initialise
    from pantoexu.case import CaseError

    case = midpoint_anchored()
    free = dataclasses.replace(case, catenary=dataclasses.replace(case.catenary, midpoint_anchor=None))
    with pytest.raises(CaseError, match="section 0 has balance weights at both ends") as e:
        initialise(free)
    assert e.value.field == "catenary.midpoint_anchor"
    held = dataclasses.replace(free, catenary=dataclasses.replace(
        free.catenary, messenger_support=dataclasses.replace(free.catenary.messenger_support, along_track_N_per_m=1e4)))
    assert initialise(held).taut.all()  # cantilevers that hold it along the track: no anchor needed


def test_a_midpoint_anchored_case_file_round_trips():
    from pantoexu.case import case_data, parse_case

    case = midpoint_anchored(2e7)
    assert parse_case(case_data(case), case.file) == case


@pytest.mark.parametrize("edit, field, says", [
    ("[catenary.midpoint_anchor]\npoles = [0]", "catenary.midpoint_anchor.poles", "0 has no steady arm"),
    ("[catenary.midpoint_anchor]\npoles = [1, 2]", "catenary.midpoint_anchor.poles", "one midpoint anchor per section"),
    ("[catenary.midpoint_anchor]\npoles = [1.5]", "catenary.midpoint_anchor.poles", "whole numbers"),
    ("[catenary.midpoint_anchor]\npoles = [2]\nstiffness_N_per_m = 10.0", "catenary.midpoint_anchor.stiffness_N_per_m",
     "must be >= 10000"),
])
def test_bad_midpoint_anchors_are_one_line_exit_2(tmp_path, capsys, edit, field, says):
    from conftest import assert_check_refuses

    assert_check_refuses(tmp_path, capsys, edit, field, says, SHORT)


def test_a_midpoint_anchor_at_an_overlap_s_pole_is_refused(tmp_path, capsys):
    from conftest import assert_check_refuses

    assert_check_refuses(tmp_path, capsys, "[catenary.midpoint_anchor]\npoles = [2]", "catenary.midpoint_anchor.poles",
                         "2 has an overlap's pole", ROOT / "tests" / "data" / "short_overlap.toml")
