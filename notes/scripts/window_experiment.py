"""Would a moving window of the catenary give the whole line's statistics? (issue 6)

A scipy replica of the monolithic model's equations on the 22-span straight case
(cases/curve_insertion/straight.toml, dt 1 ms, whole line): the catenary's M, K (droppers
taut), C and f0 of the static state, trapezoidal Newmark; slack droppers as the
compensating loads (N + beta k v) on their vertical coordinates, the slack set and
the loads iterated to convergence within each step; the three-mass pantograph along
zeta; the penalty contact solved exactly within the step (one extra back-substitution
for the contact element's influence). Everything in one process, no Exudyn.

    python notes/scripts/window_experiment.py full
    python notes/scripts/window_experiment.py window BACK AHEAD SPONGE     (in spans)

`window`: only the catenary DOFs within [pole_k - (BACK + SPONGE) spans,
pole_k + (1 + AHEAD + SPONGE) spans] are dynamic while the pantograph is in span k
(pole_k to pole_k+1); the rest is held at the static displacement (its load on the
window enters f0). At each pole the window moves: DOFs kept keep their state, new ones
start static. The outer SPONGE spans on both sides carry extra mass-proportional damping
sigma(d) M_ii, sigma = 30 (d/SPONGE)^2 1/s, d the depth into the layer, so that waves
leaving the window are absorbed instead of reflected at the held DOFs.

Prints the filtered statistics (method.md 10) on 330-880 m and 660-770 m, the largest
steady-arm uplift there, the window's DOFs and the wall time. Results: notes/performance.md.
"""
import sys
import time
from pathlib import Path

import numpy as np
import scipy.sparse as sp
from scipy.signal import butter, sosfiltfilt
from scipy.sparse.linalg import splu

from pantoexu import initialise, load_case
from pantoexu.contact import contact, global_dofs, nodal_load
from pantoexu.passage import base_pose, quasi_static_contact, solver_inputs, strip_ends

CASE = Path(__file__).resolve().parents[2] / "cases" / "curve_insertion" / "straight.toml"
SIGMA_1PS = 30.0
SPAN_M = 55.0

st = initialise(load_case(CASE))
pant, pas = solver_inputs(st)
h = pas.dt_s
poles = st.layout.pole_s_m
start = quasi_static_contact(st, pant, pas, pas.start_m)
n = st.mesh.n_dofs
dof_s = st.mesh.node_s_m[np.arange(n) // 6]
M_all, K_all, C_all = st.M.tocsr(), st.K.tocsr(), st.C.tocsr()
u_static = st.u
wire = pas.wires[0]
dn = st.mesh.dropper_nodes
N0d, kd = st.droppers.N0(st.l0_m), st.droppers.k(st.l0_m)
beta_r = st.case.catenary.rayleigh_beta_s
arm_dof = 6 * np.array([a.cw_node for a in st.mesh.arms]) + 2
arm_s = poles[[a.pole for a in st.mesh.arms]]


def chain(x):
    return np.array([[x[0] + x[1], -x[1], 0], [-x[1], x[1] + x[2], -x[2]], [0, -x[2], x[2]]])


Pm, Pk, Pc = np.diag(pant.m), chain(pant.k), chain(pant.c)
P_inv = np.linalg.inv(Pk + 2 / h * Pc + 4 / h**2 * Pm)
px = P_inv[:, 2]  # the masses' response to a unit force on the head


class Window:
    """The dynamic DOFs in [lo, hi] m, their matrices, LU of the step matrix and state."""

    def __init__(self, lo, hi, sponge_m, U, V, A):
        inside = (dof_s >= lo) & (dof_s <= hi) & ~st.fixed
        W, O = np.flatnonzero(inside), np.flatnonzero(~inside)
        M, K, C = (X[W][:, W] for X in (M_all, K_all, C_all))
        if sponge_m > 0:
            d = np.maximum(np.maximum(lo + sponge_m - dof_s[W], dof_s[W] - (hi - sponge_m)), 0.0) / sponge_m
            C = C + sp.diags(SIGMA_1PS * d**2 * M.diagonal())
        self.W, self.M, self.C = W, M, C
        self.f = st.f0[W] - K_all[W][:, O] @ u_static[O]
        self.lu = splu((K + 2 / h * C + 4 / h**2 * M).tocsc())
        self.pos = np.full(n, -1)
        self.pos[W] = np.arange(len(W))
        self.u, self.v, self.a = U[W].copy(), V[W].copy(), A[W].copy()


def run(windowed: bool, back=0.0, ahead=0.0, sponge=0.0):
    def make(k, U, V, A):
        if not windowed:
            return Window(-np.inf, np.inf, 0.0, U, V, A)
        return Window(poles[k] - (back + sponge) * SPAN_M, poles[k + 1] + (ahead + sponge) * SPAN_M,
                      sponge * SPAN_M, U, V, A)

    U = start.u.copy()
    k_now = int(np.searchsorted(poles, pas.start_m)) - 1
    w = make(k_now, U, np.zeros(n), np.zeros(n))
    dofs = [len(w.W)]
    x, xd, xdd = np.zeros(3), np.zeros(3), np.zeros(3)
    slack, comp = ~start.taut, np.zeros(len(dn))
    e = 0
    F_hist, s_hist = np.zeros(pas.n_steps + 1), np.zeros(pas.n_steps + 1)
    F_hist[0], s_hist[0] = start.force_N, pas.start_m
    arm_max = np.zeros(len(arm_dof))
    t0 = time.perf_counter()
    for i in range(pas.n_steps):
        s = float(pas.s_at((i + 1) * h))
        k = int(np.searchsorted(poles, s)) - 1
        if windowed and k != k_now:
            k_now = k
            V, A = np.zeros(n), np.zeros(n)
            U = u_static.copy()
            U[w.W], V[w.W], A[w.W] = w.u, w.v, w.a
            w = make(k, U, V, A)
            dofs.append(len(w.W))
        rhs = w.f + w.M @ (4 / h**2 * w.u + 4 / h * w.v + w.a) + w.C @ (2 / h * w.u + w.v)
        u_free = w.lu.solve(rhs)
        x_free = P_inv @ (Pm @ (4 / h**2 * x + 4 / h * xd + xdd) + Pc @ (2 / h * x + xd)
                          + np.array([0, 0, start.force_N]))
        r0, frame = base_pose(st, pant, s)
        zeta = frame[:, 2]
        ra, rb = strip_ends(r0 + (start.z3_m + x_free[2]) * zeta, frame, pant.strip_length_m)
        cw, mw = w.pos[6 * dn[:, 0] + 2], w.pos[6 * dn[:, 1] + 2]
        inw = (cw >= 0) & (mw >= 0)
        slack &= inw
        comp = np.where(slack, comp, 0.0)
        for _ in range(40):
            uz = u_free
            if slack.any():
                Lz = np.zeros(len(w.W))
                np.add.at(Lz, cw[slack], -comp[slack])
                np.add.at(Lz, mw[slack], comp[slack])
                uz = u_free + w.lu.solve(Lz)
            U[w.W] = uz
            cp = contact(wire, global_dofs(wire), U, ra, rb, zeta, pas.contact_stiffness, pas.wire_radius_m, e)
            e = cp.element
            b = nodal_load(wire, e, cp.xi, zeta)
            d = w.pos[(6 * wire.nodes[e:e + 2, None] + np.arange(6)).ravel()]
            bw = np.zeros(len(w.W))
            bw[d[d >= 0]] = b[d >= 0]
            y = w.lu.solve(bw)
            F = max(0.0, -pas.contact_stiffness * cp.gap_m / (1 + pas.contact_stiffness * (bw @ y + px[2])))
            u_new = uz + y * F
            v_new = 2 / h * (u_new - w.u) - w.v
            N = np.full(len(dn), np.inf)
            N[inw] = N0d[inw] + kd[inw] * (u_new[mw[inw]] - u_new[cw[inw]] + beta_r * (v_new[mw[inw]] - v_new[cw[inw]]))
            new = slack.copy()
            new[N < -1e-3] = True
            new[N > 1e-3] = False
            c_new = np.where(new, N, 0.0)
            if np.array_equal(new, slack) and np.abs(c_new - comp).max() < 1e-4:
                break
            slack, comp = new, c_new
        a_new = 4 / h**2 * (u_new - w.u) - 4 / h * w.v - w.a
        w.v, w.u, w.a = w.v + h / 2 * (w.a + a_new), u_new, a_new
        x_new = x_free - px * F
        xa = 4 / h**2 * (x_new - x) - 4 / h * xd - xdd
        xd, x, xdd = xd + h / 2 * (xdd + xa), x_new, xa
        U[w.W] = u_new
        arm_max = np.maximum(arm_max, U[arm_dof] - u_static[arm_dof])
        F_hist[i + 1], s_hist[i + 1] = F, s
    return s_hist, F_hist, arm_max, dofs, time.perf_counter() - t0


if __name__ == "__main__":
    windowed = sys.argv[1] == "window"
    spans = [float(a) for a in sys.argv[2:5]] if windowed else []
    s, F, arm_max, dofs, wall = run(windowed, *spans)
    tag = "window " + " ".join(f"{a:g}" for a in spans) if windowed else "full"
    ff = sosfiltfilt(butter(4, st.case.run.filter_hz, fs=1 / h, output="sos"), F)
    for a, b in ((330.0, 880.0), (660.0, 770.0)):
        m = (s >= a) & (s <= b)
        arms = (arm_s >= a) & (arm_s <= b)
        print(f"{tag:16s} {a:g}-{b:g} m: mean {ff[m].mean():.3f} std {ff[m].std():.3f} max {ff[m].max():.2f} "
              f"min {ff[m].min():.2f} loss {100 * (F[m] == 0).mean():.2f} % "
              f"uplift {1e3 * arm_max[arms].max():.2f} mm")
    print(f"{tag:16s} DOFs {max(dofs)} (whole line {len(st.free)}), wall {wall:.0f} s")
