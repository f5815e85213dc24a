"""Element matrices: the two-node 3D Euler-Bernoulli beam and the pin-ended bar.

Beam DOFs per node, in this order: 3 displacements, 3 rotations (global axes after
rotation). Local axes: x along the element, y = z_global x x (horizontal), z = x x y.
All functions are vectorised over elements: inputs of shape (E,), outputs (E, 12, 12).

K_L is the linear stiffness, K_G the consistent geometric stiffness per unit axial
force (Przemieniecki: both bending planes and torsion), M the consistent mass.
A tensioned element has K = K_L + F K_G (F > 0 in tension).

Example
-------
>>> import numpy as np
>>> KL, KG, M = beam_local(np.array([2.0]), np.array([1e6]), np.array([10.0]),
...                        np.array([1.0]), np.array([1.0]), np.array([1e-5]), np.array([1e-5]))
>>> KL.shape, bool(np.allclose(KL, KL.transpose(0, 2, 1)))
((1, 12, 12), True)
"""
from __future__ import annotations

import numpy as np

# bending blocks: (v, theta_z) and (w, theta_y) local DOF indices
_V = [1, 5, 7, 11]
_W = [2, 4, 8, 10]
_SIGN_W = np.array([1.0, -1.0, 1.0, -1.0])  # theta_y = -dw/dx flips the L terms


def _bending_blocks(L: np.ndarray):
    """Per-unit stiffness, geometric and mass 4x4 blocks for the (v, theta_z) plane."""
    o = np.ones_like(L)
    k = np.array([[12 * o, 6 * L, -12 * o, 6 * L],
                  [6 * L, 4 * L**2, -6 * L, 2 * L**2],
                  [-12 * o, -6 * L, 12 * o, -6 * L],
                  [6 * L, 2 * L**2, -6 * L, 4 * L**2]]).transpose(2, 0, 1) / (L**3)[:, None, None]
    g = np.array([[36 * o, 3 * L, -36 * o, 3 * L],
                  [3 * L, 4 * L**2, -3 * L, -L**2],
                  [-36 * o, -3 * L, 36 * o, -3 * L],
                  [3 * L, -L**2, -3 * L, 4 * L**2]]).transpose(2, 0, 1) / (30 * L)[:, None, None]
    m = np.array([[156 * o, 22 * L, 54 * o, -13 * L],
                  [22 * L, 4 * L**2, 13 * L, -3 * L**2],
                  [54 * o, 13 * L, 156 * o, -22 * L],
                  [-13 * L, -3 * L**2, -22 * L, 4 * L**2]]).transpose(2, 0, 1) * (L / 420)[:, None, None]
    return k, g, m


def beam_local(L, EA, EI, GJ, rho_A, rho_Ip, r2):
    """Local K_L, K_G (per unit tension) and M of beams.

    L [m], EA [N], EI [N m^2] (both bending planes), GJ [N m^2], rho_A [kg/m],
    rho_Ip polar mass moment per length [kg m], r2 = I_p / A [m^2] for the torsional
    part of K_G. Returns three (E, 12, 12) arrays.
    """
    L = np.asarray(L, float)
    E = L.size
    KL, KG, M = (np.zeros((E, 12, 12)) for _ in range(3))
    ax = np.array([[1.0, -1.0], [-1.0, 1.0]])
    mx = np.array([[2.0, 1.0], [1.0, 2.0]]) / 6
    for idx, stiff, mass, geo in (([0, 6], EA / L, rho_A * L, 0 * L), ([3, 9], GJ / L, rho_Ip * L, r2 / L)):
        ii = np.ix_(range(E), idx, idx)
        KL[ii] += stiff[:, None, None] * ax
        M[ii] += mass[:, None, None] * mx
        KG[ii] += geo[:, None, None] * ax
    k, g, m = _bending_blocks(L)
    sw = np.outer(_SIGN_W, _SIGN_W)
    for idx, sign in ((_V, 1.0), (_W, sw)):
        ii = np.ix_(range(E), idx, idx)
        KL[ii] += EI[:, None, None] * k * sign
        KG[ii] += g * sign
        M[ii] += rho_A[:, None, None] * m * sign
    return KL, KG, M


def local_axes(p1: np.ndarray, p2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation matrices R (E, 3, 3) whose rows are the local axes, and lengths (E,)."""
    d = p2 - p1
    L = np.linalg.norm(d, axis=1)
    x = d / L[:, None]
    y = np.cross(np.array([0.0, 0.0, 1.0]), x)
    ny = np.linalg.norm(y, axis=1)
    vertical = ny < 1e-8  # a vertical element: take the global y as reference instead
    y[vertical] = np.cross(x[vertical], np.array([1.0, 0.0, 0.0]))
    y /= np.linalg.norm(y, axis=1)[:, None]
    z = np.cross(x, y)
    return np.stack([x, y, z], axis=1), L


def rotate(K_local: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Global matrices T^T K T with T = diag(R, R, R, R) for (E, 12, 12) element matrices."""
    T = np.zeros(K_local.shape)
    for b in range(4):
        T[:, 3 * b:3 * b + 3, 3 * b:3 * b + 3] = R
    return np.einsum("eji,ejk,ekl->eil", T, K_local, T)


def bar_matrices(e: np.ndarray, L: np.ndarray, EA: np.ndarray, F: np.ndarray, mass: np.ndarray):
    """Pin-ended bar between two nodes (translations only, 6 DOFs per element).

    e: unit axis (E, 3); L [m]; EA [N]; F axial pre-tension [N]; mass [kg].
    K = (EA/L) e e^T + (F/L)(I - e e^T) per node pair; consistent mass (m/6)[2 1; 1 2] I.
    A beam hinged at both ends condenses exactly to this bar (its bending rows vanish).
    """
    ee = np.einsum("ei,ej->eij", e, e)
    k3 = (EA / L)[:, None, None] * ee + (F / L)[:, None, None] * (np.eye(3) - ee)
    K = np.kron(np.array([[1.0, -1.0], [-1.0, 1.0]]), np.ones((3, 3)))[None] * np.tile(k3, (1, 2, 2))
    M = np.kron(np.array([[2.0, 1.0], [1.0, 2.0]]) / 6, np.eye(3))[None] * mass[:, None, None]
    return K, M
