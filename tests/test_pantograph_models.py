"""The pantograph interface (pantoexu.pantographs) against closed forms, for chains of one,
two and three stages: what the solvers read from any pantograph model."""
import numpy as np
import pytest

from pantoexu.constants import G, NEWMARK_BETA, NEWMARK_GAMMA
from pantoexu.pantographs import LumpedChain, model_of


def chain(m, k, c, F0=150.0):
    m = np.asarray(m, float)
    return LumpedChain(m, np.asarray(k, float), np.asarray(c, float), F0, F0 + G * m.sum(), 1.2, 4.05)


def test_one_mass_frequency_response_and_step_compliance():
    """One stage: X/F = 1 / (k - w^2 m + i w c); the step compliance 1 / (k + g/(b h) c + m/(b h^2))."""
    p = chain([10.0], [5e3], [30.0])
    f = np.array([0.5, 3.0, 11.0])
    w = 2 * np.pi * f
    assert np.allclose(p.frequency_response(f), 1 / (5e3 - w**2 * 10.0 + 1j * w * 30.0), rtol=1e-12)
    h, b, g = 1e-3, NEWMARK_BETA, NEWMARK_GAMMA
    assert p.head_step_compliance(h, b, g) == pytest.approx(1 / (5e3 + g / (b * h) * 30.0 + 10.0 / (b * h * h)),
                                                            rel=1e-12)


@pytest.mark.parametrize("k", [[160.0, 15500.0], [160.0, 15500.0, 7000.0]])
def test_static_head_compliance_is_the_springs_in_series(k):
    """At w = 0 the head's compliance is sum(1/k_i), and against a penalty spring K the
    base transmissibility is K k_s / (K + k_s), k_s the series stiffness."""
    n = len(k)
    p = chain([6.0] * n, k, [10.0] * n)
    series = 1 / sum(1 / x for x in k)
    assert p.frequency_response(np.array([1e-9]))[0].real == pytest.approx(1 / series, rel=1e-9)
    K = 2e5
    assert p.base_transmissibility(np.array([1e-9]), K)[0].real == pytest.approx(K * series / (K + series), rel=1e-9)
    assert p.head == n - 1 and p.n_dofs == n


def test_preloads_balance_the_static_force_on_level_track():
    """With the uplift F0 + g sum(m), the frame spring carries nothing at the static force
    on level track, and each stage above carries F0 plus the weight above it."""
    from pantoexu.case import load_case

    p = model_of(load_case("tests/data/short_straight.toml").pantograph)
    pre = p.stage_preloads(p.F0, G)
    assert pre[0] == pytest.approx(0.0, abs=1e-9)
    assert pre[2] == pytest.approx(p.F0 + G * p.m[2], rel=1e-12)
    assert pre[1] == pytest.approx(p.F0 + G * (p.m[1] + p.m[2]), rel=1e-12)
    assert p.static_stiffness_N_per_m == p.k[0] and p.strips == 1
