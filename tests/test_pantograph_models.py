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


@pytest.mark.parametrize("n", [2, 4])
def test_the_exudyn_model_takes_a_chain_of_n_stages(n, monkeypatch):
    """The monolithic model reads only the Pantograph interface: a chain of n stages (the
    case's three-stage pantograph with its head stage split in two springs in series, or
    its frame and middle mass merged) against a rigid wire, on the short straight case at
    0.1 m/s, starts with its static force F0 and follows the three-stage model's force
    as the wire's shape moves it: the same mean over the second half (the static
    stiffness is the same; only the masses between differ, which the start's transient
    feels)."""
    import dataclasses

    from pantoexu import initialise, load_case, passage
    from pantoexu.monolithic import MonolithicModel, RunStart

    case = load_case("tests/data/short_straight.toml")
    state = initialise(dataclasses.replace(case, run=dataclasses.replace(case.run, speed_kmh=0.36)))
    three = model_of(case.pantograph)

    def run():
        model = MonolithicModel(state, dt_s=2e-3, start_m=100.0, end_m=100.4, start=RunStart.rigid_wire())
        return model, model.simulate()
    _, ref = run()
    if n == 4:
        m, k, c = [*three.m[:2], 0.5, three.m[2] - 0.5], [*three.k[:2], 2 * three.k[2], 2 * three.k[2]], \
            [*three.c[:2], 2 * three.c[2], 2 * three.c[2]]
    else:
        m, k, c = [three.m[0] + three.m[1], three.m[2]], [three.k[0], three.k[2]], [three.c[0], three.c[2]]
    chain_n = chain(m, k, c, F0=three.F0)
    monkeypatch.setattr(passage, "model_of", lambda spec: chain_n)
    model, got = run()
    assert len(model.pantograph.bodies) == n and len(model.pantograph.chain_xyz) == n + 1
    assert abs(got.force[0] - three.F0) < 1e-6
    assert np.abs(ref.force - three.F0).max() > 0.1  # the wire's shape moves the force
    half = len(ref.force) // 2
    assert abs(got.force[half:].mean() - ref.force[half:].mean()) < 0.05 * np.abs(ref.force - three.F0).max()
