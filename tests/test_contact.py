"""Strip-wire contact maths shared by the monolithic model (method.md 8)."""
import numpy as np
import pytest

from pantoexu.contact import WireDofs, contact, global_dofs, nodal_load, nodal_load_basis, shape_basis, wire_geometry


def test_nodal_load_is_the_shape_basis_combination():
    """StepCompliance relies on nodal_load(xi) = W phi(xi) for any point and direction."""
    rng = np.random.default_rng(1)
    xyz = np.cumsum(np.abs(rng.normal([0.9, 0.02, 0.01], [0.1, 0.02, 0.01], (4, 3))), axis=0)
    wire = wire_geometry(np.arange(4), xyz)
    for e in range(3):
        force = rng.normal(size=3)
        W = nodal_load_basis(wire, e, force)
        for xi in (0.0, 0.21, 0.5, 0.93, 1.0):
            assert np.allclose(nodal_load(wire, e, xi, force), W @ shape_basis(xi), atol=1e-14)
    # the loads carry the force itself: translations sum to it
    f = nodal_load(wire, 1, 0.4, np.array([0.0, 0.0, 1.0]))
    assert np.allclose(f[0:3] + f[6:9], [0.0, 0.0, 1.0])


def _wire_and_field():
    """A level wire along x at z = 5 m (nodes 1 m apart) carrying the cubic uplift
    w(x) = a + b x + c x^2 + d x^3 (the beam's Hermite interpolation holds it exactly),
    its rotations theta_y = -w'(x), and a lateral offset v(x) = e + f x (theta_z = f)."""
    x = np.arange(11.0)
    xyz = np.column_stack([x, np.zeros_like(x), np.full_like(x, 5.0)])
    wire = wire_geometry(np.arange(11), xyz)
    a, b, c, d, e, f = 0.01, -2e-3, 3e-4, -2e-5, 0.05, -4e-3
    w = lambda s: a + b * s + c * s**2 + d * s**3  # noqa: E731
    u = np.zeros((11, 6))
    u[:, 1], u[:, 2] = e + f * x, w(x)
    u[:, 4] = -(b + 2 * c * x + 3 * d * x**2)
    u[:, 5] = f
    return wire, u, w, lambda s: e + f * s


def test_contact_gap_and_position_from_the_shape_functions():
    """The compiled contact search and wire point (contact._wire_point) against the
    closed form: the crossing element, the gap along zeta and the lateral position of a
    strip across a wire carrying a cubic uplift and a linear lateral offset, from any
    starting element; None off the wire's ends; beyond the strip ends no force."""
    wire, u, w, v = _wire_and_field()
    dofs = global_dofs(wire)
    zeta, K, r = np.array([0.0, 0.0, 1.0]), 5e4, 0.006
    for xs in (0.3, 4.5, 7.77, 9.99):
        for z_strip in (4.9, 5.05):
            ra, rb = np.array([xs, -0.6, z_strip]), np.array([xs, 0.6, z_strip])
            for start in (0, 5, 9):
                cp = contact(wire, dofs, u.ravel(), ra, rb, zeta, K, r, start)
                # the wire crosses the strip's plane x = xs where x + 0 = xs (no axial displacement)
                assert cp.element == int(xs) and cp.xi == pytest.approx(xs - int(xs))
                gap = 5.0 + w(xs) - z_strip - r
                assert cp.gap_m == pytest.approx(gap, abs=1e-12)
                assert cp.lateral_m == pytest.approx(v(xs), abs=1e-12)
                assert cp.force_N == pytest.approx(max(0.0, -K * gap), abs=1e-6)
                assert cp.on_strip
    assert contact(wire, dofs, u.ravel(), np.array([10.5, -0.6, 5.0]), np.array([10.5, 0.6, 5.0]), zeta, K, r, 3) is None
    off = contact(wire, dofs, u.ravel(), np.array([3.0, 0.1, 5.1]), np.array([3.0, 0.7, 5.1]), zeta, K, r, 3)
    assert not off.on_strip and off.force_N == 0.0 and off.gap_m < 0


def test_contact_reads_rotated_nodal_frames_and_held_values():
    """The same contact when every node's values are given in its own axes (WireDofs.R)
    and some are held outside q: the search turns them back to global axes."""
    wire, u, _, _ = _wire_and_field()
    rng = np.random.default_rng(2)
    R = np.array([np.linalg.qr(rng.normal(size=(3, 3)))[0] for _ in range(11)])
    nodal = np.einsum("kij,kbj->kbi", R, u.reshape(11, 2, 3)).reshape(11, 6)  # rows of R: the node's axes
    index = np.arange(66).reshape(11, 6)
    held = np.zeros((11, 6))
    index[4, :3], held[4, :3] = -1, nodal[4, :3]  # node 4's displacements held
    q = nodal.ravel().copy()
    q[24:27] = np.nan  # never read
    ra, rb, zeta = np.array([4.4, -0.6, 5.0]), np.array([4.4, 0.6, 5.0]), np.array([0.0, 0.0, 1.0])
    ref = contact(wire, global_dofs(wire), u.ravel(), ra, rb, zeta, 5e4, 0.006, 0)
    cp = contact(wire, WireDofs(index, held, R), q, ra, rb, zeta, 5e4, 0.006, 0)
    assert (cp.element, cp.on_strip) == (ref.element, ref.on_strip)
    assert cp.gap_m == pytest.approx(ref.gap_m, abs=1e-13) and cp.xi == pytest.approx(ref.xi, abs=1e-13)
    assert np.allclose(cp.node_forces, ref.node_forces, atol=1e-9)
