"""The loops the bench measures the monolithic model against (pantoexu.bench).

Both integrate the catenary alone (no pantograph multibody) by Newmark's average
acceleration with one factorisation of the step matrix S = K + gamma/(beta h) C +
M/(beta h^2), in the monolithic model's coordinates (catenary.frames), and evaluate per
step the contact force of a strip at a prescribed height (pantoexu.contact) — what any
implicit solver of this linear catenary must at least do per step:

- the limit (`limit_steps_per_s`): scipy's sparse LU (SuperLU) solve and sparse products
  per step, in Python;
- the floor (`floor_steps_per_s`): the same step with the DOFs ordered along the line,
  where S is a narrow band (half-bandwidth ~16), factorised by LAPACK's band Cholesky
  and the whole step — both products, the two triangular band solves and the updates —
  fused in one compiled (numba) kernel: the machine's floor for this linear algebra.

Units: SI; vectors in the catenary's free-DOF numbering (the floor's permuted along the
line inside).
"""
from __future__ import annotations

import time

import numpy as np
from numba import njit
from scipy.spatial import cKDTree
from scipy.sparse.linalg import splu

from .banded import BandCholesky
from .catenary.assemble import node_dofs
from .catenary.frames import element_to_nodal, model_catenary, nodal_frames
from .constants import NEWMARK_BETA, NEWMARK_GAMMA
from .contact import WireDofs, contact
from .passage import base_pose, plan_passage

BETA, GAMMA = NEWMARK_BETA, NEWMARK_GAMMA


class _StripAtHeight:
    """The limit loop's contact: a strip at a fixed height above the base, 1 cm above the
    design contact-wire height, pressing on the passage's first contact wire."""

    def __init__(self, state, line, start_m: float, end_m: float, n_free: int, position):
        from .pantographs import model_of

        self.state, self.pantograph = state, model_of(state.case.pantograph, state.case.run.speed_kmh)
        self.passage = plan_passage(state, None, start_m, end_m)
        self.wire = self.passage.wires[0]
        self.idx = position[node_dofs(self.wire.nodes)]
        self.to_nodal = line.frames.blocks(self.wire.nodes)
        self.dofs = WireDofs(self.idx, np.zeros(self.idx.shape), line.frames.R[self.wire.nodes])
        self.z3 = state.case.catenary.contact_wire_height_m - self.pantograph.roof_height_m + 0.01
        self.element, self.n = 0, n_free

    def load(self, u: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The contact's loads at time t with the wire at u: (free positions (k,), values (k,))."""
        r0, A = base_pose(self.state, self.pantograph, float(self.passage.s_at(t)))
        ra, rb = self.pantograph.strip_ends(r0 + self.z3 * A[:, 2], A)
        cp = contact(self.wire, self.dofs, u, ra, rb, A[:, 2], self.passage.contact_stiffness,
                     self.passage.wire_radius_m, self.element)
        if cp is None:
            return np.zeros(0, np.int64), np.zeros(0)
        self.element = e = cp.element
        d = self.idx[e:e + 2].ravel()
        ok = d >= 0
        return d[ok], element_to_nodal(self.to_nodal[e:e + 2], cp.node_forces)[ok]


def _setup(state, steps: int):
    h = state.case.run.dt_s
    line = model_catenary(state, nodal_frames(state.mesh))
    pos = np.full(state.mesh.n_dofs, -1)
    pos[line.free] = np.arange(len(line.free))
    v = state.case.run.speed_kmh / 3.6
    mid = float(np.mean(state.layout.pole_s_m[[0, -1]]))
    strip = _StripAtHeight(state, line, mid, mid + steps * v * h, len(line.free), pos)
    return h, line, strip


def limit_steps_per_s(state, steps: int, final: dict | None = None) -> float:
    """Steps/s of the splu Newmark loop (module docstring) over `steps` steps mid-line;
    final["u"]: the catenary's displacement at the end (free DOFs), if given a dict."""
    h, line, strip = _setup(state, steps)
    M, C, K = line.M, line.C, line.K
    lu = splu((K + GAMMA / (BETA * h) * C + 1 / (BETA * h * h) * M).tocsc())
    n = len(line.free)
    u, v, acc = line.u[line.free].copy(), np.zeros(n), np.zeros(n)
    f0 = line.f0
    t0 = time.perf_counter()
    for k in range(steps):
        fc = np.zeros(n)
        at, values = strip.load(u, (k + 1) * h)
        fc[at] = values
        rhs = f0 + fc + M @ (u / (BETA * h * h) + v / (BETA * h) + (0.5 / BETA - 1) * acc) \
            + C @ (GAMMA / (BETA * h) * u + (GAMMA / BETA - 1) * v + h * (0.5 * GAMMA / BETA - 1) * acc)
        u_new = lu.solve(rhs)
        a_new = (u_new - u) / (BETA * h * h) - v / (BETA * h) - (0.5 / BETA - 1) * acc
        v = v + h * ((1 - GAMMA) * acc + GAMMA * a_new)
        u, acc = u_new, a_new
    rate = steps / (time.perf_counter() - t0)
    if final is not None:
        final["u"] = u
    return rate


def along_line_order(state, free: np.ndarray) -> np.ndarray:
    """The free DOFs' order (a permutation of range(len(free))) along the track: by the
    nearest track station of each DOF's node, a node's DOFs together."""
    s = np.arange(0.0, state.track.length_m, 0.25)
    _, nearest = cKDTree(state.track.position(s)[:, :2]).query(state.mesh.xyz[free // 6, :2])
    return np.lexsort((free, nearest))


def floor_steps_per_s(state, steps: int, final: dict | None = None) -> tuple[float, int]:
    """Steps/s of the compiled band Newmark loop (module docstring) over `steps` steps
    mid-line, and the band's half-bandwidth; final["u"] as limit_steps_per_s's."""
    h, line, strip = _setup(state, steps)
    M, C, K = line.M, line.C, line.K
    S = (K + GAMMA / (BETA * h) * C + 1 / (BETA * h * h) * M).tocsr()
    n = S.shape[0]
    order = along_line_order(state, line.free)
    band = BandCholesky.of_block(S, np.arange(n), order)
    inverse = np.empty(n, np.int64)
    inverse[order] = np.arange(n)
    Mp, Cp = (A[order][:, order].tocsr() for A in (M, C))
    f0 = line.f0[order]
    u, v, acc = line.u[line.free][order].copy(), np.zeros(n), np.zeros(n)
    coef = np.array([1 / (BETA * h * h), 1 / (BETA * h), 0.5 / BETA - 1, GAMMA / (BETA * h), GAMMA / BETA - 1,
                     h * (0.5 * GAMMA / BETA - 1), h * (1 - GAMMA), h * GAMMA])
    work = np.empty((4, n))
    u_free = np.empty(n)
    _newmark_band_step(Mp.indptr, Mp.indices, Mp.data, Cp.indptr, Cp.indices, Cp.data, band.factor, f0,
                       np.zeros(0, np.int64), np.zeros(0), u.copy(), v.copy(), acc.copy(), coef, work)  # compile
    t0 = time.perf_counter()
    for k in range(steps):
        u_free[order] = u  # the contact reads the wire in the free-DOF numbering
        at, values = strip.load(u_free, (k + 1) * h)
        _newmark_band_step(Mp.indptr, Mp.indices, Mp.data, Cp.indptr, Cp.indices, Cp.data, band.factor, f0,
                           inverse[at], values, u, v, acc, coef, work)
    rate = steps / (time.perf_counter() - t0)
    if final is not None:
        final["u"] = u[inverse]
    return rate, band.factor.shape[0] - 1


@njit(cache=True)
def _newmark_band_step(m_ptr, m_ix, m_x, c_ptr, c_ix, c_x, L, f0, load_at, load, u, v, a, coef, work):
    """One Newmark step in place: u, v, a at t_n -> t_{n+1}. rhs = f0 + load + M (c0 u +
    c1 v + c2 a) + C (c3 u + c4 v + c5 a); S u_new = rhs by the band Cholesky factor L
    (LAPACK lower band storage, L[i - j, j]); then a_new and v_new."""
    n = len(u)
    kd = L.shape[0] - 1
    wm, wc, y = work[0], work[1], work[2]
    for i in range(n):
        wm[i] = coef[0] * u[i] + coef[1] * v[i] + coef[2] * a[i]
        wc[i] = coef[3] * u[i] + coef[4] * v[i] + coef[5] * a[i]
    rhs = work[3]
    for i in range(n):
        s = f0[i]
        for k in range(m_ptr[i], m_ptr[i + 1]):
            s += m_x[k] * wm[m_ix[k]]
        for k in range(c_ptr[i], c_ptr[i + 1]):
            s += c_x[k] * wc[c_ix[k]]
        rhs[i] = s
    for j in range(len(load_at)):
        rhs[load_at[j]] += load[j]
    for i in range(n):  # L y = rhs
        s = rhs[i]
        for j in range(max(0, i - kd), i):
            s -= L[i - j, j] * y[j]
        y[i] = s / L[0, i]
    for i in range(n - 1, -1, -1):  # L^T x = y, x into rhs
        s = y[i]
        for j in range(i + 1, min(n, i + kd + 1)):
            s -= L[j - i, i] * rhs[j]
        rhs[i] = s / L[0, i]
    for i in range(n):
        a_new = coef[0] * (rhs[i] - u[i]) - coef[1] * v[i] - coef[2] * a[i]
        v[i] = v[i] + coef[6] * a[i] + coef[7] * a_new
        a[i] = a_new
        u[i] = rhs[i]
