"""Contract tests of the physical laws (pantoexu.laws): every law module passes them.

Each checks a number known in closed form, so a law written another way must still
give it; a new law module is added to the parametrisations here."""
import numpy as np
import pytest

from pantoexu.laws import dropper, penalty

DROPPER_LAWS = [dropper]
CONTACT_LAWS = [penalty]


@pytest.mark.parametrize("law", DROPPER_LAWS)
def test_dropper_force_is_hookes_law_about_its_unstressed_length(law):
    """A dropper of EA 2e5 N cut to l0 = 1.2 m and hung over 1.203 m carries EA * 3 mm /
    l0 = 500 N; stretched 1 mm more, EA / l0 * 1 mm more; the viscous part is beta k e'."""
    EA, l0, length = 2e5, 1.2, 1.203
    N0, k = law.pretension_N(EA, length, l0), law.stiffness_N_per_m(EA, l0)
    assert N0 == pytest.approx(500.0, rel=1e-12)
    assert k == pytest.approx(EA / l0, rel=1e-15)
    assert law.total_force(N0, k, 1e-3, 0.0, 0.0) == pytest.approx(500.0 + EA / l0 * 1e-3, rel=1e-12)
    assert law.total_force(N0, k, 0.0, 0.1, 1e-4) == pytest.approx(500.0 + k * 1e-5, rel=1e-12)
    e = np.array([-0.01, 0.0, 0.01])
    assert np.allclose(law.axial_force(N0, k, e), N0 + k * e, rtol=1e-15)


@pytest.mark.parametrize("law", DROPPER_LAWS)
def test_dropper_slack_rule(law):
    """Statically taut only in tension; in time a state changes only beyond the +-tol band."""
    assert law.is_taut(np.array([-1.0, 0.0, 1e-9])).tolist() == [False, False, True]
    tol = 1e-3
    for N, was, now in [(-2e-3, False, True), (-5e-4, False, False), (5e-4, False, False), (2e-3, False, False),
                        (-2e-3, True, True), (-5e-4, True, True), (5e-4, True, True), (2e-3, True, False)]:
        assert bool(law.is_slack_after(N, was, tol)) is now, (N, was)


def test_the_models_dropper_kernels_are_the_law():
    """The monolithic model's compiled dropper kernels give the law's force and slack set."""
    from pantoexu.dynamics.droppers import _slack_update, _total_forces

    rng = np.random.default_rng(1)
    N0, k = rng.uniform(50, 150, 5), rng.uniform(1e5, 3e5, 5)
    cw, mw = np.arange(5), np.arange(5, 10)
    q, v = rng.normal(0, 1e-3, 10), rng.normal(0, 1e-2, 10)
    got = _total_forces(N0, k, cw, mw, 1e-4, q, v, np.arange(5))
    want = [dropper.total_force(N0[d], k[d], q[mw[d]] - q[cw[d]], v[mw[d]] - v[cw[d]], 1e-4) for d in range(5)]
    assert np.array_equal(got, want)
    N = np.array([-1.0, -1e-4, 1e-4, 1.0, -1.0])
    slack = np.array([False, True, False, True, True])
    new, changed = _slack_update(N, slack, np.array([True] * 4 + [False]), 1e-3)
    assert new.tolist() == [True, True, False, False, False] and changed == 3


@pytest.mark.parametrize("law", CONTACT_LAWS)
def test_penalty_force_and_its_derivative(law):
    """F = K max(0, -g): 200 N at 1 mm penetration with K = 200 kN/m, none when open; the
    derivative matches a central difference on both sides; penetration inverts the force."""
    K = 2e5
    assert law.force(-1e-3, K) == pytest.approx(200.0, rel=1e-12)
    assert law.force(1e-3, K) == 0.0 and law.force(0.0, K) == 0.0
    for g in (-2e-3, 2e-3):
        h = 1e-7
        fd = (law.force(g + h, K) - law.force(g - h, K)) / (2 * h)
        assert law.derivative(g, K) == pytest.approx(fd, rel=1e-6, abs=1e-6)
    assert bool(law.is_active(-1e-9)) and not bool(law.is_active(1e-9))
    assert law.force(-law.penetration_m(157.3, K), K) == pytest.approx(157.3, rel=1e-12)


def test_contact_uses_the_penalty_law():
    """pantoexu.contact's force on a straight wire pressed 2 mm into the strip is the law's."""
    from pantoexu.contact import contact, global_dofs, wire_geometry

    xyz = np.stack([np.linspace(0, 10, 11), np.zeros(11), np.full(11, 5.0)], axis=1)
    wire = wire_geometry(np.arange(11), xyz)
    r_w, depth = 0.006, 0.002
    z = 5.0 - r_w + depth
    cp = contact(wire, global_dofs(wire), np.zeros(66), np.array([5.2, -0.6, z]), np.array([5.2, 0.6, z]),
                 np.array([0.0, 0.0, 1.0]), 2e5, r_w, 0)
    assert cp.force_N == pytest.approx(penalty.force(-depth, 2e5), rel=1e-9)
