"""Strip-wire contact maths shared by the monolithic model (method.md 8)."""
import numpy as np

from pantoexu.contact import nodal_load, nodal_load_basis, shape_basis, wire_geometry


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
