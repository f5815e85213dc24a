"""Anchoring spans (catenary.anchoring): the wires rise from the last support to their
anchors, the design shape holds, the running line's supports keep their elasticity, a
balance weight pulls along the rising wire, the run stays on the running line, the case's
fields, both solvers."""
import dataclasses

import numpy as np
import pytest

from conftest import ROOT

SHORT = ROOT / "tests" / "data" / "short_straight.toml"


def anchored(anchoring=None, **catenary):
    from pantoexu.case import Anchoring, check_case, load_case

    case = load_case(SHORT)
    a = anchoring if anchoring is not None else Anchoring(0.5)
    run = dataclasses.replace(case.run, window_m=(60.0, 160.0))  # within the running line, 57..163 m
    return check_case(dataclasses.replace(case, run=run,
                                          catenary=dataclasses.replace(case.catenary, anchoring=a, **catenary)))


@pytest.fixture(scope="module")
def states():
    from pantoexu import initialise, load_case

    return initialise(anchored()), initialise(load_case(SHORT))


def test_the_wires_rise_from_the_last_support_to_their_anchors(states):
    """The end poles' contact-wire supports 0.5 m above the running height, the messenger's
    the system height above them; the anchoring spans' design contact wire on the parabola
    0.5 tau^2 from the last support (level there), the running spans' pre-sag unchanged;
    the statics hold the design shape within 1 mm with every dropper taut."""
    state, plain = states
    lay, cat = state.layout, state.case.catenary
    sec = lay.sections[0]
    assert sec.raise_m.tolist() == [0.5, 0.0, 0.0, 0.0, 0.5]
    np.testing.assert_allclose(sec.r_cw[[0, -1], 2], cat.contact_wire_height_m + 0.5)
    np.testing.assert_allclose(sec.r_mw[:, 2] - sec.r_cw[:, 2], cat.encumbrance_m)
    for k, (i, j) in ((0, (0, 1)), (3, (4, 3))):
        d = lay.span_droppers(k)
        tau = 1.0 - np.abs(lay.dropper_t[d] - (k == 3))  # 0 at the last support, 1 at the anchor
        plan = sec.r_cw[j] + tau[:, None] * (sec.r_cw[i] - sec.r_cw[j])
        np.testing.assert_allclose(lay.d_cw[d, :2], plan[:, :2], atol=1e-12)
        np.testing.assert_allclose(lay.d_cw[d, 2], sec.r_cw[j, 2] + 0.5 * tau ** 2, atol=1e-12)
    inner = lay.span_droppers(1)
    np.testing.assert_array_equal(lay.presag_m[inner], plain.layout.presag_m[inner])
    assert state.cw_deviation_m < 1e-3 and state.taut.all()


def test_the_running_line_keeps_its_elasticity_to_its_last_support(states):
    """Without anchoring spans the line's end poles are its anchors: elasticity 0 there and
    the end spans' non-uniformity 1. With them the last supports carry steady arms and
    the wires continue: with a 0.1 m rise 0.199 against 0.194 mm/N at the inner support;
    the higher the rise, the more of the anchoring span's contact wire its tension lifts,
    the less its droppers carry and the sooner they slacken under the 169 N test force:
    0.227 mm/N with 0.5 m. The running end spans' non-uniformity stays within 0.01 of the
    inner ones'."""
    from pantoexu import initialise
    from pantoexu.case import Anchoring
    from pantoexu.catenary.elasticity import ElasticityOptions, elasticity

    state, plain = states
    o = ElasticityOptions(step_m=5.5)
    e, e0 = elasticity(state, o), elasticity(plain, o)
    low = elasticity(initialise(anchored(Anchoring(0.1))), o)
    assert e0[0].e_m_per_N[0] == pytest.approx(0.0, abs=1e-9) and e0[0].non_uniformity == pytest.approx(1.0)
    assert [sp.anchoring for sp in e] == [True, False, False, True] and not any(sp.anchoring for sp in e0)
    inner_support = e[1].e_m_per_N[-1]
    for spans in (low, e):
        assert spans[0].e_m_per_N[0] == pytest.approx(0.0, abs=1e-9)  # the anchor
        assert spans[1].e_m_per_N[0] == pytest.approx(spans[2].e_m_per_N[-1], rel=1e-6)  # both ends alike
        assert abs(spans[1].non_uniformity - e0[1].non_uniformity) < 0.01
    assert low[1].e_m_per_N[0] == pytest.approx(inner_support, rel=0.05)
    assert inner_support < low[1].e_m_per_N[0] < e[1].e_m_per_N[0] < 1.25 * inner_support


def test_a_balance_weight_pulls_along_the_rising_wire():
    """Balance weights at the raised anchors: each wire's end element, now inclined, carries
    its tension within 2e-5 (the weight's pull r m g along the wire's end direction)."""
    from pantoexu import initialise
    from pantoexu.case import Tensioning
    from test_tensioning import end_forces

    state = initialise(anchored(tensioning=Tensioning("weight")))
    T = np.array([22000.0, 22000.0, 16000.0, 16000.0])
    assert np.abs(end_forces(state) / T - 1).max() < 2e-5
    dz, dx = np.diff(state.mesh.xyz[state.mesh.chains[0].nodes[:2]][:, [2, 0]], axis=0)[0]
    a = 4.5 / 55.0  # the first dropper's place: the wire falls from the anchor to it on its chord
    assert dz / dx == pytest.approx(-0.5 * (1 - (1 - a) ** 2) / 4.5, rel=1e-3)


def test_the_run_stays_on_the_running_line(states):
    """The default passage starts 2 m past the last support before the anchoring span and
    ends 2 m before the other one; a start inside an anchoring span is refused."""
    from pantoexu import initialise
    from pantoexu.case import CaseError
    from pantoexu.passage import plan_passage

    state, _ = states
    poles = state.layout.pole_s_m
    p = plan_passage(state)
    assert p.start_m == pytest.approx(poles[1] + 2.0)
    assert p.end_m == pytest.approx(poles[3] - 2.0, abs=p.speed_mps * p.dt_s)
    case = state.case
    late = dataclasses.replace(case, run=dataclasses.replace(case.run, start_m=20.0))
    with pytest.raises(CaseError, match="first pole in running at 55 m") as e:
        initialise(late)
    assert e.value.field == "run.start_m"


def test_an_anchored_case_file_round_trips():
    from pantoexu.case import Anchoring, case_data, parse_case

    for a in (Anchoring(0.5), Anchoring(0.3, -800.0, "last")):
        case = anchored(a)
        assert parse_case(case_data(case), "x").catenary.anchoring == a


@pytest.mark.parametrize("edit, field, says", [
    ("contact_wire_rise_m = 3.0", "catenary.anchoring.contact_wire_rise_m", "0.2-1 m"),
    ("ends = \"middle\"", "catenary.anchoring.ends", "first"),
    ("lateral_mm = 2500.0", "catenary.anchoring.lateral_mm", "within 2 m"),
    ("lateral_mm = 1000.0", "catenary.anchoring.lateral_mm", "640 mm in span 3"),
    ("contact_wire_rise_m = 0.92", "catenary.anchoring.contact_wire_rise_m", "below 0.91 m"),
])
def test_bad_anchoring_is_one_line_exit_2(tmp_path, capsys, edit, field, says):
    from conftest import assert_check_refuses, table_text

    fields = {"contact_wire_rise_m": "0.5", "ends": '"last"'}  # the run from the first pole: no start warning
    assert_check_refuses(tmp_path, capsys, table_text("catenary.anchoring", fields, edit), field, says, SHORT)


def test_anchoring_spans_need_a_running_span_and_their_own_end_pole():
    from pantoexu.case import Anchoring, CaseError, Section, SupportOverride, check_case, load_case
    from pantoexu.model import geometry

    case = load_case(SHORT)
    two = dataclasses.replace(case.catenary, n_spans=None) if hasattr(case.catenary, "n_spans") else case.catenary
    two = dataclasses.replace(two, span_lengths_m=(55.0, 55.0), anchoring=Anchoring(0.5))
    run = dataclasses.replace(case.run, window_m=(55.0, 60.0))
    with pytest.raises(CaseError, match="at least one running span") as e:
        geometry(check_case(dataclasses.replace(case, catenary=two, run=run)))
    assert e.value.field == "catenary.anchoring.ends"
    own = anchored(sections=(Section(0, 4, (SupportOverride(4, 100.0, 0.3),)),))
    with pytest.raises(CaseError, match="pole 4 has its own support") as e:
        geometry(own)
    assert e.value.field == "catenary.anchoring.ends"


@pytest.mark.slow
def test_both_solvers_agree_on_a_stitched_line_with_anchoring_spans_and_a_point_mass():
    """The short line with anchoring spans at both ends, balance weights at its anchors,
    cantilevers free along the track and a midpoint anchor, stitched at its three
    supports (droppers of their own at 2.5 and 6 m either side), a 25 kg insulator on the
    contact wire: the monolithic model and the co-simulation reference within the usual
    tolerances (mean 0.5 %, sigma 2 %, max 3 %; measured +0.10 %, -0.04 %, -0.07 %)."""
    from conftest import assert_solvers_agree
    from pantoexu import initialise, simulate, load_case
    from pantoexu.case import MidpointAnchor, PointMass, Stitch, Tensioning, Wire
    from test_stitch import STITCH

    free = dataclasses.replace(load_case(SHORT).catenary.messenger_support, along_track_N_per_m=0.0)
    state = initialise(anchored(point_masses=(PointMass(96.0, "contact", 25.0, 2.0, 3e4),),
                                tensioning=Tensioning("weight"), stitch=Stitch(Wire(**STITCH), 18.0, None, (2.5, 6.0)),
                                messenger_support=free, midpoint_anchor=MidpointAnchor((2,))))
    assert state.layout.anchored_ends == (True, True) and len(state.mesh.links)
    assert_solvers_agree(simulate(state, "exudyn", dynamic_spans=None), simulate(state, "cosim"))


def test_the_rise_bound_is_the_droppers_last_pull():
    """Just below the closed-form bound m g l^2 / (2 T_cw) = 0.911 m (0.9 m) the droppers
    still hold the anchoring span's contact wire on its design: all taut, within 1 mm."""
    from pantoexu import initialise
    from pantoexu.case import Anchoring

    state = initialise(anchored(Anchoring(0.9)))
    assert state.taut.all() and state.cw_deviation_m < 1e-3
