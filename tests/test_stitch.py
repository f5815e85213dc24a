"""Stitch wires (catenary.stitch): the stitch wire as a string against its closed form, the
design shape held, the elasticity at the support, the case's fields, both solvers."""
import dataclasses

import numpy as np
import pytest

from conftest import CASES, ROOT, assert_solvers_agree

SHORT = ROOT / "tests" / "data" / "short_straight.toml"
STITCH = dict(tension_N=3500.0, mass_kg_per_m=0.31, EA_N=3.5e6, EI_Nm2=1.0, GJ_Nm2=1.0, radius_m=0.0038)


def stitched(length_m: float = 18.0, poles=None, dropper_positions_m=None, **catenary):
    from pantoexu.case import Stitch, Wire, check_case, load_case

    case = load_case(SHORT)
    stitch = Stitch(Wire(**STITCH), length_m, poles, dropper_positions_m)
    cat = dataclasses.replace(case.catenary, stitch=stitch, **catenary)
    return check_case(dataclasses.replace(case, catenary=cat))


@pytest.fixture(scope="module")
def states():
    from pantoexu import initialise, load_case

    return initialise(stitched()), initialise(load_case(SHORT))


def assert_strings(state, carried: int) -> float:
    """Each stitch wire's nodes' sag below the chord between its (displaced) clamps against
    the string's, sum_i P_i G(x, a_i) + w x (L - x) / (2 T), with the carried droppers'
    forces P_i (their axial force, half their weight and their clamps) and its own weight
    w: the largest within 0.5 %, every node within 1 % of it. Returns the largest sag [m]."""
    from pantoexu.catenary.stitch import stitch_chains
    from pantoexu.constants import G

    mesh, cat = state.mesh, state.case.catenary
    T, w = cat.stitch.wire.tension_N, cat.stitch.wire.mass_kg_per_m * G
    N = state.droppers.axial_force(state.u, state.l0_m)
    pos = mesh.xyz + state.u.reshape(-1, 6)[:, :3]
    chains = stitch_chains(mesh)
    assert [c.first_pole for c in chains] == [1, 2, 3]  # every steady arm's support
    largest = 0.0
    for chain in chains:
        ends = chain.nodes[[0, -1]]
        x0, L = mesh.node_s_m[ends[0]], float(np.diff(mesh.node_s_m[ends])[0])
        assert L == pytest.approx(18.0, abs=1.0)
        loads = []
        for d in np.flatnonzero(np.isin(mesh.dropper_nodes[:, 1], chain.nodes)):
            cw, sw = mesh.dropper_nodes[d]
            e = (pos[sw] - pos[cw]) / np.linalg.norm(pos[sw] - pos[cw])
            length = np.linalg.norm(mesh.xyz[sw] - mesh.xyz[cw])
            loads.append((mesh.node_s_m[sw] - x0, N[d] * e[2] + (cat.droppers.mass_kg_per_m * length / 2
                                                                   + cat.droppers.mw_clamp_kg) * G))
        assert len(loads) == carried
        x = mesh.node_s_m[chain.nodes[1:-1]] - x0
        closed = sum(P * np.where(x <= a, x * (L - a), a * (L - x)) / (L * T) for a, P in loads) + w * x * (L - x) / (2 * T)
        chord = pos[ends[0], 2] + (pos[ends[1], 2] - pos[ends[0], 2]) * x / L
        sag = chord - pos[chain.nodes[1:-1], 2]
        assert sag.max() == pytest.approx(closed.max(), rel=5e-3)
        assert np.abs(sag - closed).max() < 0.01 * closed.max()
        largest = max(largest, float(sag.max()))
    return largest


def test_the_stitch_wire_is_a_string_between_its_clamps(states):
    """The stitch wire carrying the span's droppers within it (4.5 m either side of the
    support) as the string it is (assert_strings): 263.1 against 262.7 mm at the largest,
    every node within 2.3 mm (the beams' C1 slope smooths the kink under a dropper)."""
    state, _ = states
    assert assert_strings(state, carried=2) == pytest.approx(0.2631, abs=1e-4)


def test_a_stitch_wire_carries_droppers_of_its_own():
    """dropper_positions_m = [2.5, 6.0]: at each stitched support the span's droppers within
    the stitch wire (4.5 m either side) give way to four at 2.5 and 6 m either side, the
    other spans' droppers and the line's end spans as they were; the stitch wire is the
    string carrying them, the design shape held within 1 mm."""
    from pantoexu import initialise

    state = initialise(stitched(dropper_positions_m=(2.5, 6.0)))
    lay = state.layout
    for k in range(4):
        x = lay.dropper_t[lay.span_droppers(k)] * 55.0
        table = [4.5, 10.25, 16.0, 21.75, 27.5, 33.25, 39.0, 44.75, 50.5]
        start = [2.5, 6.0] if k > 0 else table[:1]
        end = [49.0, 52.5] if k < 3 else table[-1:]
        np.testing.assert_allclose(x, start + table[1:-1] + end, atol=1e-9)
    assert assert_strings(state, carried=4) == pytest.approx(0.2749, abs=1e-4)
    assert state.cw_deviation_m < 1e-3 and state.taut.all()


def test_a_stitch_dropper_at_or_beyond_a_clamp_is_refused():
    from pantoexu import initialise
    from pantoexu.case import CaseError, case_data, parse_case

    own = stitched(dropper_positions_m=(2.5, 6.0))
    assert parse_case(case_data(own), own.file) == own
    with pytest.raises(CaseError, match="each less than 8.90 m from the support") as e:
        initialise(stitched(dropper_positions_m=(2.5, 8.9)))
    assert e.value.field == "catenary.stitch.dropper_positions_m"


def test_the_design_shape_is_held_with_the_stitch_wire(states):
    """The dropper lengths found with the stitch wire's droppers put the contact wire on its
    design points: within 1 mm at every dropper and support (measured 0.016 mm, as without)."""
    state, plain = states
    assert state.cw_deviation_m < 1e-3 and plain.cw_deviation_m < 1e-3
    assert state.taut.all()


def test_the_stitch_wire_softens_the_support(states):
    """At the steady arms the stitch wire's droppers hang from a wire of 3.5 kN, not from the
    messenger at its support: the elasticity there rises (0.193 -> 0.353 mm/N), mid-span's
    by far less (0.380 -> 0.417 mm/N: the messenger between the clamps is at 12.5 kN), and
    the non-uniformity of the inner spans falls (0.405 -> 0.094)."""
    from pantoexu.catenary.elasticity import elasticity

    (s1, s0) = (elasticity(st)[1] for st in states)
    support = s1.e_m_per_N[0] / s0.e_m_per_N[0]
    mid = len(s1.s_m) // 2
    assert support > 1.3 and s1.e_m_per_N[mid] / s0.e_m_per_N[mid] - 1 < 0.2 * (support - 1)
    assert s1.non_uniformity < 0.8 * s0.non_uniformity


def test_a_stitched_case_file_round_trips():
    from pantoexu.case import case_data, load_case, parse_case

    case = load_case(CASES / "stitched" / "line.toml")
    assert case.catenary.stitch.length_m == 18.0 and case.catenary.stitch.poles is None
    assert parse_case(case_data(case), case.file) == case
    only = stitched(poles=(1, 3))
    assert parse_case(case_data(only), only.file) == only


@pytest.mark.parametrize("edit, field, says", [
    ("length_m = 60.0", "catenary.stitch.length_m", "must be <= 40"),
    ("length_m = 8.0", "catenary.stitch.length_m", "carries no dropper"),
    ("tension_N = 20000.0", "catenary.stitch.tension_N", "must be <= 10000"),
    ("poles = [4]", "catenary.stitch.poles", "4 has none"),
    ("poles = [1.5]", "catenary.stitch.poles", "whole numbers"),
    ("dropper_positions_m = [2.5, 9.5]", "catenary.stitch.dropper_positions_m", "< length_m / 2 = 9 m"),
])
def test_bad_stitch_wires_are_one_line_exit_2(tmp_path, capsys, edit, field, says):
    from conftest import assert_check_refuses, table_text

    fields = {"length_m": "18.0", **{k: repr(v) for k, v in STITCH.items()}}
    assert_check_refuses(tmp_path, capsys, table_text("catenary.stitch", fields, edit), field, says, SHORT)


def test_a_stitch_wire_longer_than_a_span_is_refused():
    from pantoexu.case import CaseError
    from pantoexu.case.line_parts import check_stitch

    case = stitched(35.0)
    with pytest.raises(CaseError, match="shorter than the shortest span, 30 m") as e:
        check_stitch(case, np.array([0.0, 30.0, 60.0, 90.0]), {1, 2}, np.array([4.5]))
    assert e.value.field == "catenary.stitch.length_m"


@pytest.mark.slow
def test_both_solvers_agree_on_a_stitched_line_with_a_point_mass_and_weights():
    """The short line stitched at its three supports, a 25 kg insulator on the contact wire,
    balance weights at both ends: the monolithic model and the co-simulation reference
    within the usual tolerances."""
    from pantoexu import initialise, simulate
    from pantoexu.case import PointMass, Tensioning

    state = initialise(stitched(point_masses=(PointMass(96.0, "contact", 25.0, 2.0, 3e4),),
                                tensioning=Tensioning("weight")))
    assert_solvers_agree(simulate(state, "exudyn", dynamic_spans=None), simulate(state, "cosim"))


def test_the_messenger_between_the_clamps_carries_the_rest_of_its_tension(states):
    """Installed, the stitch wire's pull and the messenger's on both sides balance at each
    clamp: the messenger between the clamps is pre-stressed to T_mw - T_sw = 12 500 N, and
    the pre-stress loads on a clamp and the stitch wire's end pinned to it sum to less than
    1 % of T_sw along the stitch wire (1.1 N; without the drop they would be T_sw = 3 500 N;
    across it is the messenger's own kink, which carries weight as at any node)."""
    from pantoexu.catenary.assemble import assemble_wires, beam_properties
    from pantoexu.catenary.mesh import MW
    from pantoexu.catenary.stitch import clamp_nodes, messenger_tension, stitch_chains

    state, _ = states
    mesh, cat = state.mesh, state.case.catenary
    T = messenger_tension(state.case, mesh, beam_properties(state.case, mesh)[6])
    f = assemble_wires(state.case, mesh).f_tension.reshape(-1, 6)[:, :3]
    for chain, clamps in zip(stitch_chains(mesh), clamp_nodes(mesh)):
        left, right = sorted(clamps)
        inner = (mesh.beam_kind == MW) & (mesh.beam_nodes[:, 0] >= left) & (mesh.beam_nodes[:, 1] <= right)
        assert np.all(T[inner] == cat.messenger_wire.tension_N - cat.stitch.wire.tension_N)
        assert inner.sum() == right - left
        axis = mesh.xyz[chain.nodes[-1]] - mesh.xyz[chain.nodes[0]]
        for end, clamp in zip(chain.nodes[[0, -1]], clamps):
            along = (f[end] + f[clamp]) @ axis / np.linalg.norm(axis)
            assert abs(along) < 0.01 * cat.stitch.wire.tension_N
