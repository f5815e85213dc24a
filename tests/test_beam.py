"""Beam element verification against exact results (method.md 4)."""
import math

import numpy as np
import pytest
from scipy.linalg import eigh

from pantoexu.catenary.beam import bar_matrices, beam_local, local_axes, rotate
from conftest import beam_chain

# an arbitrary 3D orientation
P0 = np.array([1.0, -2.0, 0.5])
DIR = np.array([0.6, 0.3, -0.74])
DIR = DIR / np.linalg.norm(DIR)


def _element(L=2.0):
    R, _ = local_axes(P0[None], (P0 + L * DIR)[None])
    KL, KG, M = beam_local(np.array([L]), np.array([1.5e7]), np.array([195.0]), np.array([50.0]),
                           np.array([1.35]), np.array([1.35 * 2e-5]), np.array([2e-5]))
    return rotate(KL, R)[0], rotate(KG, R)[0], rotate(M, R)[0]


def test_element_matrices_symmetric_and_mass_positive():
    KL, KG, M = _element()
    for A in (KL, KG, M):
        assert np.abs(A - A.T).max() <= 1e-12 * np.abs(A).max()
    assert np.linalg.eigvalsh(M).min() > 0


def test_six_rigid_body_modes_of_a_free_element():
    KL, KG, _ = _element()
    w = np.linalg.eigvalsh(KL)
    assert np.sum(np.abs(w) < 1e-8 * w.max()) == 6
    # the rigid motions themselves: 3 translations and 3 infinitesimal rotations
    x = np.stack([P0, P0 + 2.0 * DIR])
    modes = []
    for j in range(3):
        t = np.zeros(12); t[[j, 6 + j]] = 1; modes.append(t)
        w_axis = np.eye(3)[j]
        r = np.zeros(12)
        for a in range(2):
            r[6 * a:6 * a + 3] = np.cross(w_axis, x[a])
            r[6 * a + 3:6 * a + 6] = w_axis
        modes.append(r)
    for m in modes:
        assert np.linalg.norm(KL @ m) < 1e-8 * np.linalg.norm(KL) * np.linalg.norm(m)
    # geometric stiffness: translations carry no energy
    for m in modes[::2]:
        assert np.linalg.norm(KG @ m) < 1e-12


@pytest.mark.parametrize("load_dir", [np.array([0.0, 0.0, 1.0]), np.array([1.0, -1.0, 0.3])])
def test_cantilever_tip_deflection_any_orientation(load_dir):
    """Hermite beams are exact for a tip load: delta = P L^3 / (3 EI) transverse, P L / EA axial."""
    L, EA, EI, P = 3.0, 2e6, 150.0, 10.0
    K, _, _ = beam_chain(P0, P0 + L * DIR, 4, EA, EI, 80.0, 1.0)
    f = np.zeros(K.shape[0])
    fvec = P * load_dir / np.linalg.norm(load_dir)
    f[-6:-3] = fvec
    free = np.arange(6, K.shape[0])  # clamp the first node (all 6 DOFs)
    u = np.linalg.solve(K[np.ix_(free, free)], f[free])
    tip = u[-6:-3]
    f_ax = fvec @ DIR
    f_tr = fvec - f_ax * DIR
    expected = f_tr * L**3 / (3 * EI) + f_ax * DIR * L / EA
    assert np.allclose(tip, expected, rtol=1e-9, atol=1e-12)


def _pinned_string(n_el, T, rho, EI, L=55.0):
    K, M, xyz = beam_chain(P0, P0 + L * DIR, n_el, 1.5e7, EI, 10.0, rho, r2=1.8e-5, tension=T)
    n = K.shape[0]
    fixed = list(range(3)) + list(range(n - 6, n - 3))
    # hold the twist at one end: the rotation DOF along the axis needs a local frame; fix all
    # three rotations' axial component by a penalty on the axis direction
    K = K.copy()
    K[3:6, 3:6] += 1e6 * np.outer(DIR, DIR)
    free = np.setdiff1d(np.arange(n), fixed)
    return K[np.ix_(free, free)], M[np.ix_(free, free)], free


def test_tensioned_beam_string_frequencies_first_10_modes():
    """f_n = n/(2L) sqrt(T/rho) sqrt(1 + (n pi / L)^2 EI / T), pinned ends.

    Tolerance 0.5 % as the issue asks; 60 consistent-mass elements (6 per half wave at
    n = 10) put the discretisation error near 1e-4, so 0.5 % would catch a wrong element.
    """
    T, rho, EI, L = 22000.0, 1.35, 195.0, 55.0
    K, M, free = _pinned_string(60, T, rho, EI, L)
    w2, V = eigh(K, M)
    f = np.sqrt(np.abs(w2)) / (2 * np.pi)
    # transverse modes: most of the eigenvector is translation perpendicular to the wire
    # (axial modes translate along it, twist modes hardly translate at all)
    n_total = len(free) + 6
    full = np.zeros((n_total, V.shape[1]))
    full[free] = V
    trans = full.reshape(-1, 6, V.shape[1])[:, :3, :]
    along = np.einsum("nkm,k->nm", trans, DIR)
    perp2 = (trans**2).sum((0, 1)) - (along**2).sum(0)
    frac = perp2 / (full**2).sum(0)
    f_trans = f[frac > 0.5][:20]
    n = np.arange(1, 11)
    exact = n / (2 * L) * np.sqrt(T / rho) * np.sqrt(1 + (n * np.pi / L) ** 2 * EI / T)
    assert np.allclose(f_trans[0::2], exact, rtol=5e-3)  # each mode twice: two bending planes
    assert np.allclose(f_trans[1::2], exact, rtol=5e-3)
    assert np.abs(f_trans[0::2] / exact - 1).max() < 1e-3  # what we actually reach


def test_static_sag_of_tensioned_wire():
    """Mid-span sag of a tensioned beam-string under its weight: w L^2 / 8T minus the
    bending correction (w EI / T^2)(1 - sech(lambda L / 2)), lambda = sqrt(T / EI)."""
    T, rho, EI, L = 22000.0, 1.35, 195.0, 55.0
    horizontal = np.array([1.0, 0.0, 0.0])
    K, M, xyz = beam_chain(np.zeros(3), L * horizontal, 60, 1.5e7, EI, 10.0, rho, r2=1.8e-5, tension=T)
    n = K.shape[0]
    K[3, 3] += 1e6  # twist
    g = np.zeros(n)
    g[2::6] = -9.81
    f = M @ g  # consistent gravity load
    fixed = [0, 1, 2, n - 6, n - 5, n - 4]
    free = np.setdiff1d(np.arange(n), fixed)
    u = np.zeros(n)
    u[free] = np.linalg.solve(K[np.ix_(free, free)], f[free])
    w = rho * 9.81
    lam = math.sqrt(T / EI)
    exact = w * L**2 / (8 * T) - w * EI / T**2 * (1 - 1 / math.cosh(lam * L / 2))
    mid = u[6 * 30 + 2]
    assert math.isclose(-mid, exact, rel_tol=1e-5)  # Hermite elements: near-exact nodal values


def test_bar_stiffness_axial_and_pendulum():
    e = np.array([[0.0, 0.0, 1.0]])
    K, M = bar_matrices(e, np.array([2.0]), np.array([1e5]), np.array([300.0]), np.array([4.0]))
    k3 = K[0, 3:, 3:]
    assert np.allclose(k3 @ [0, 0, 1], [0, 0, 1e5 / 2.0])
    assert np.allclose(k3 @ [1, 0, 0], [300.0 / 2.0, 0, 0])  # string pendulum stiffness F / L
    assert math.isclose(M[0].sum() / 3, 4.0)
