"""The co-simulation reference against the monolithic Exudyn model.

Two short cases that run in CI time, a straight one and a canted curve, both with
droppers that slacken during the passage. Tolerances are the issue's: mean 0.5 %,
standard deviation 2 %, maximum 3 %, correlation of the filtered forces > 0.99.
"""
import numpy as np
import pytest

from pantoexu import initialise, load_case, simulate, statistics
from conftest import ROOT, assert_solvers_agree

CASES = {"straight": ROOT / "tests" / "data" / "short_straight.toml",
         "curve": ROOT / "tests" / "data" / "short_curve.toml"}


@pytest.fixture(scope="module", params=sorted(CASES))
def pair(request):
    st = initialise(load_case(CASES[request.param]))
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
