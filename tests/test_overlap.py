"""Two sections meeting in an overlap: layout, statics, contact with two wires.

tests/data/short_overlap.toml is mirror-symmetric: section 1 is section 0 reflected
about the line's centre plane and the overlap's middle. Both solvers run it; in the
middle span the strip touches both contact wires at once and hands over from one to
the other.
"""
import numpy as np
import pytest

from pantoexu import initialise, load_case, simulate
from pantoexu.case import CaseError, parse_case
from pantoexu.contact import ContactPoint, Dewirement, check_strip
from conftest import ROOT, assert_solvers_agree

CASE = ROOT / "tests" / "data" / "short_overlap.toml"


@pytest.fixture(scope="module")
def state():
    return initialise(load_case(CASE))


def test_sections_have_their_own_supports(state):
    s0, s1 = state.layout.sections
    assert (s0.first_pole, s0.last_pole, s1.first_pole, s1.last_pole) == (0, 4, 1, 5)
    # section 0: running design at pole 1, 100 mm left at 2 and 3, raised 0.4 m at its end
    assert np.allclose(s0.stagger_m, [-0.2, 0.2, 0.1, 0.1, 0.3])
    assert np.allclose(s0.r_cw[:, 2] - 5.3, [0, 0, 0, 0, 0.4])
    assert np.allclose(s1.r_cw[:, 2] - 5.3, [0.4, 0, 0, 0, 0])
    assert np.allclose(s0.r_mw[:, 2] - s0.r_cw[:, 2], 1.2)
    # each section has its own droppers in each of its spans
    lay = state.layout
    assert len(lay.span_droppers(2)) == 18 and len(lay.span_droppers(2, 0)) == 9
    assert len(lay.span_droppers(0)) == 9 and len(lay.span_droppers(4)) == 9
    assert len(state.mesh.cw_chains()) == 2


def test_overlap_statics_is_mirror_symmetric(state):
    """Section 1 is section 0 mirrored: its steady arms carry the same forces in reverse."""
    arms = [(a.section, p) for a, p in zip(state.mesh.arms, state.arms)]
    f0 = [(p.f_lat_N, p.f_z_N) for s, p in arms if s == 0]
    f1 = [(p.f_lat_N, p.f_z_N) for s, p in arms if s == 1]
    assert np.allclose(f0, f1[::-1], rtol=1e-6)
    assert state.cw_deviation_m < 1e-4 and state.taut.all()
    # the arm before a raised end holds its wire down (negative vertical force)
    assert [round(z) < 0 for _, z in f0] == [False, False, True]
    # per pole as the layout numbers them: none at the line's ends, two where the sections meet
    per_pole = [len(arms) for arms in state.poles]
    assert len(per_pole) == state.layout.n_poles and per_pole[0] == per_pole[-1] == 0 and max(per_pole) == 2
    for k, arms in enumerate(state.poles):
        assert all(a.pole == k and a.s_m == state.layout.pole_s_m[k] for a in arms)


def test_raised_wire_off_the_strip_is_not_a_dewirement():
    def point(lateral, gap, on):
        return ContactPoint(0, 0.5, lateral, gap, 0.0, np.zeros(3), np.zeros(12), on)

    running = point(0.1, -0.001, True)
    assert check_strip([running, point(0.7, 0.3, False)], 0.6) == [running]
    with pytest.raises(Dewirement, match="beyond the strip end"):
        check_strip([running, point(0.7, -0.01, False)], 0.6)
    with pytest.raises(Dewirement, match="no contact wire crosses the strip"):
        check_strip([point(0.7, 0.01, False), None], 0.6)


@pytest.fixture(scope="module")
def runs(state):
    return simulate(state, "exudyn"), simulate(state, "cosim")


@pytest.mark.slow
def test_strip_touches_both_wires_and_hands_over(runs):
    for run in runs:
        w0, w1 = run.wire_force[:, 0] > 0, run.wire_force[:, 1] > 0
        both = w0 & w1
        # both wires at once only where both are near running height: spans 1-3 (55-165 m)
        assert both.sum() > 100
        assert 55.0 < run.s[both].min() and run.s[both].max() < 165.0 + 1.0
        # before the overlap only section 0's wire, after it only section 1's
        assert not w1[run.s < 55.0].any() and not w0[run.s > 166.0].any()
        assert np.allclose(run.wire_force.sum(axis=1), run.force)


def test_solvers_agree_in_the_overlap(runs):
    mono, ref = runs
    assert_solvers_agree(mono, ref)
    # each wire's share agrees too
    for i in range(2):
        assert abs(mono.wire_force[:, i].mean() / ref.wire_force[:, i].mean() - 1) < 0.01


def load_case_doc():
    import tomllib

    return tomllib.loads(CASE.read_text())


def test_shared_poles_need_separate_supports():
    doc = load_case_doc()
    del doc["catenary"]["sections"][1]["supports"]
    with pytest.raises(CaseError, match=r"sections\[1\].supports.*share pole 1"):
        initialise(parse_case(doc, "overlap.toml"))


def test_support_override_faults():
    doc = load_case_doc()
    doc["catenary"]["sections"][1]["supports"][1]["pole"] = 0
    with pytest.raises(CaseError, match=r"sections\.1\.supports\.1\.pole.*= 0.*>= 1"):
        parse_case(doc, "overlap.toml")
    doc = load_case_doc()
    doc["catenary"]["sections"][1]["supports"][1]["raise"] = 0.2
    with pytest.raises(CaseError, match="unknown field"):
        parse_case(doc, "overlap.toml")
