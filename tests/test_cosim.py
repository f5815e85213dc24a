"""The co-simulation reference against the monolithic Exudyn model (issue 4).

Two short cases that run in CI time, a straight one and a canted curve, both with
droppers that slacken during the passage. Tolerances are the issue's: mean 0.5 %,
standard deviation 2 %, maximum 3 %, correlation of the filtered forces > 0.99.
"""
import numpy as np
import pytest

from pantoexu import initialise, load_case, simulate, statistics
from pantoexu.results import filtered_force, window_mask
from conftest import ROOT

CASES = {"straight": ROOT / "tests" / "data" / "short_straight.toml",
         "curve": ROOT / "tests" / "data" / "short_curve.toml"}


@pytest.fixture(scope="module", params=sorted(CASES))
def pair(request):
    st = initialise(load_case(CASES[request.param]))
    return simulate(st, "exudyn"), simulate(st, "cosim")


def test_solvers_agree(pair):
    mono, ref = pair
    a, b = statistics(mono)["contact_force_N"], statistics(ref)["contact_force_N"]
    assert abs(a["mean"] / b["mean"] - 1) < 0.005
    assert abs(a["std"] / b["std"] - 1) < 0.02
    assert abs(a["max"] / b["max"] - 1) < 0.03
    w = window_mask(mono)
    assert np.array_equal(w, window_mask(ref))
    assert np.corrcoef(filtered_force(mono)[w], filtered_force(ref)[w])[0, 1] > 0.99


def test_droppers_slacken_in_both(pair):
    mono, ref = pair
    assert mono.info["max_slack_droppers"] >= 1 and ref.info["max_slack_droppers"] >= 1


def test_steady_arm_uplift_agrees(pair):
    mono, ref = pair
    ua = [x["uplift_m"] for x in statistics(mono)["steady_arm_uplift_m"]]
    ub = [x["uplift_m"] for x in statistics(ref)["steady_arm_uplift_m"]]
    assert np.allclose(ua, ub, rtol=0.02)
