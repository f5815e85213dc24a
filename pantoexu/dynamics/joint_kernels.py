"""Compiled kernels of the pantograph's per-step arithmetic (dynamics.pantograph).

Called once or twice per step; in numpy their few small array operations cost more in
call overhead than in arithmetic. Plain loops over numpy arrays, no numba types in any
interface.
"""
from math import sqrt

import numpy as np
from numba import njit

from ..constants import G


@njit(cache=True)
def head_step(q, v, a, g, ref, parents, k, c, length0, axial, m, zj, turn, r_b, rows, offsets, strips, zeta, inverse,
              base_k):
    """PantographPart.head_step's arithmetic for a tree of n masses: g (n + 1, 3) the
    ODE2 indices and ref (n + 1, 3) the reference positions of the base and the masses;
    parents (n,) each mass's stage's lower end (-1 the base); k, c, length0 (n,) the
    stages, axial (n,) the forces along zeta on the masses (preloads, uplift); zj the
    joints' free direction, turn (n, 3) the turn loads, r_b the base's step end, rows (2, 3)
    the held joints' rows, offsets (S, 2) the strips' held joints' offsets, strips (S,)
    the strips' masses, inverse (S, n) the strips' rows of the pantograph's step matrix
    inverse, base_k the base stage's step stiffness. Returns each strip's step (S,)."""
    n = len(k)
    P = np.empty((n + 1, 3))
    V = np.empty((n + 1, 3))
    for i in range(n + 1):
        for j in range(3):
            P[i, j] = ref[i, j] + q[g[i, j]]
            V[i, j] = v[g[i, j]]
    along = zeta[0] * zj[0] + zeta[1] * zj[1] + zeta[2] * zj[2]
    tension = np.zeros(n)  # the stages' forces along zj (tension positive)
    above = np.zeros(n)  # the stages above each mass: their tensions pull it up
    for s in range(n):
        lower = parents[s] + 1
        stretch, rate = -length0[s] * along, 0.0
        for j in range(3):
            stretch += (P[s + 1, j] - P[lower, j]) * zj[j]
            rate += (V[s + 1, j] - V[lower, j]) * zj[j]
        tension[s] = k[s] * stretch + c[s] * rate
        if parents[s] >= 0:
            above[parents[s]] += tension[s]
    R = np.empty(n)
    for i in range(n):
        acc = a[g[i + 1, 0]] * zj[0] + a[g[i + 1, 1]] * zj[1] + a[g[i + 1, 2]] * zj[2]
        R[i] = above[i] - tension[i] + axial[i] * along - m[i] * (G * zj[2] + acc) \
            + turn[i, 0] * zj[0] + turn[i, 1] * zj[1] + turn[i, 2] * zj[2]
        if i == 0:
            R[i] += base_k * ((r_b[0] - P[0, 0]) * zeta[0] + (r_b[1] - P[0, 1]) * zeta[1]
                              + (r_b[2] - P[0, 2]) * zeta[2])
    out = np.zeros(len(strips))
    for d in range(len(strips)):
        step = 0.0
        for i in range(n):
            step += inverse[d, i] * R[i]
        p = strips[d] + 1
        for r in range(rows.shape[0]):  # the strip's move onto its joint's line, across the held rows
            off = rows[r, 0] * (r_b[0] - P[p, 0]) + rows[r, 1] * (r_b[1] - P[p, 1]) + rows[r, 2] * (r_b[2] - P[p, 2]) \
                - offsets[d, r]
            step += off * (rows[r, 0] * zeta[0] + rows[r, 1] * zeta[1] + rows[r, 2] * zeta[2])
        out[d] = step
    return out


@njit(cache=True)
def rows_normal_to(rows, zeta):
    """PantographPart's held rows: `rows` (2, 3) made orthonormal and normal to zeta
    (Gram-Schmidt, in order)."""
    out = np.empty_like(rows)
    for i in range(rows.shape[0]):
        along = rows[i, 0] * zeta[0] + rows[i, 1] * zeta[1] + rows[i, 2] * zeta[2]
        r = np.empty(3)
        for k in range(3):
            r[k] = rows[i, k] - along * zeta[k]
        for j in range(i):
            c = rows[i, 0] * out[j, 0] + rows[i, 1] * out[j, 1] + rows[i, 2] * out[j, 2]
            for k in range(3):
                r[k] -= c * out[j, k]
        n = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
        for k in range(3):
            out[i, k] = r[k] / n
    return out


@njit(cache=True)
def joint_holds(q, v, a, ae, g, ref, ae_xy, r_b, zeta, h, rows, axial, lengths):
    """PantographPart.hold_joints' offsets (n, 2), turn loads (n, 3), the masses' loads
    (n, 3) and the stage springs' offsets (n, 3) for the n masses (ODE2 indices g (n, 3),
    reference positions ref (n, 3), multipliers at ae[ae_xy] (n, 2)): the held rows'
    offsets put each mass's line through r_b + z* zeta, z* its predicted height
    q + h v + h^2/2 a along zeta; the turn loads (R(t) - R_J)^T lambda, R(t) the rows
    normal to zeta; the loads are the turn loads plus axial (n,) along zeta, the springs'
    offsets lengths (n,) along zeta."""
    n = g.shape[0]
    rows_now = rows_normal_to(rows, zeta)
    offsets = np.empty((n, 2))
    turn = np.zeros((n, 3))
    for i in range(n):
        z = 0.0
        for j in range(3):
            k = g[i, j]
            z += (ref[i, j] + q[k] + h * (v[k] + 0.5 * h * a[k]) - r_b[j]) * zeta[j]
        for r in range(2):
            offsets[i, r] = -z * (rows[r, 0] * zeta[0] + rows[r, 1] * zeta[1] + rows[r, 2] * zeta[2])
            lam = ae[ae_xy[i, r]]
            for j in range(3):
                turn[i, j] += lam * (rows_now[r, j] - rows[r, j])
    loads = np.empty((n, 3))
    springs = np.empty((n, 3))
    for i in range(n):
        for j in range(3):
            loads[i, j] = turn[i, j] + axial[i] * zeta[j]
            springs[i, j] = lengths[i] * zeta[j]
    return offsets, turn, loads, springs


@njit(cache=True)
def moved(A, B, tol):
    """Whether some entry of A differs from B's by more than tol."""
    for i in range(A.shape[0]):
        for j in range(A.shape[1]):
            if abs(A[i, j] - B[i, j]) > tol:
                return True
    return False


@njit(cache=True)
def turn_off(rows, zeta):
    """|rows zeta|: how far the held rows (2, 3) are from normal to zeta [rad, small]."""
    s = 0.0
    for r in range(rows.shape[0]):
        d = rows[r, 0] * zeta[0] + rows[r, 1] * zeta[1] + rows[r, 2] * zeta[2]
        s += d * d
    return sqrt(s)


@njit(cache=True)
def smoothed_across(a, g, rows, last):
    """PantographPart._align_with_track's smoothing: the masses' accelerations a[g] (n, 3)
    with their components across the held rows replaced by the mean with the last
    step's (`last`, None at the first step); written into a, and returned."""
    n = g.shape[0]
    cur = np.empty((n, 3))
    for i in range(n):
        for j in range(3):
            cur[i, j] = a[g[i, j]]
    if last is not None:
        for i in range(n):
            c = np.zeros(rows.shape[0])
            for r in range(rows.shape[0]):
                for j in range(3):
                    c[r] += (last[i, j] - cur[i, j]) * rows[r, j]
            for r in range(rows.shape[0]):
                for j in range(3):
                    cur[i, j] += 0.5 * c[r] * rows[r, j]
        for i in range(n):
            for j in range(3):
                a[g[i, j]] = cur[i, j]
    return cur
