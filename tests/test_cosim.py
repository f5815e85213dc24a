"""The co-simulation reference against the monolithic Exudyn model.

Three short cases that run in CI time, a straight one, a canted curve, and the curve at
R = 4000 m with 160 mm cant, where the stagger (+200, -200) puts the arms at 55 and 165 m
at 63.8 deg (the hard spot, held by the default registration tube: its stiffness, mass
and damping condensed onto the wire, in both solvers), all with droppers that slacken
during the passage. Tolerances are the issue's: mean 0.5 %,
standard deviation 2 %, maximum 3 %, correlation of the filtered forces > 0.99.
"""
import numpy as np
import pytest

from pantoexu import initialise, load_case, simulate, statistics
from pantoexu.case import vary
from conftest import ROOT, assert_solvers_agree

pytestmark = pytest.mark.slow  # whole passages and scripts: the full suite, not the quick tier

DATA = ROOT / "tests" / "data"
CASES = {"straight": lambda: load_case(DATA / "short_straight.toml"),
         "curve": lambda: load_case(DATA / "short_curve.toml"),
         "steep_arms": lambda: vary(load_case(DATA / "short_curve.toml"),
                                    {"track.segments.0.radius_m": 4000.0, "track.segments.0.cant_mm": 160.0})}


@pytest.fixture(scope="module", params=sorted(CASES))
def pair(request):
    st = initialise(CASES[request.param]())
    if request.param == "steep_arms":
        assert max(p.angle_deg for p in st.arms) > 60 and st.case.catenary.steady_arm.support_stiffness_N_per_m == "tube"
    return simulate(st, "exudyn"), simulate(st, "cosim")


def test_solvers_agree(pair):
    assert_solvers_agree(*pair)


def test_droppers_slacken_in_both(pair):
    mono, ref = pair
    assert mono.info["max_slack_droppers"] >= 1 and ref.info["max_slack_droppers"] >= 1


def test_steady_arm_uplift_agrees(pair):
    mono, ref = pair
    ua = [x.uplift_m for x in statistics(mono).steady_arm_uplift_m]
    ub = [x.uplift_m for x in statistics(ref).steady_arm_uplift_m]
    assert np.allclose(ua, ub, rtol=0.02)
