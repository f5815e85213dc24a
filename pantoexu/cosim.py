"""Co-simulation reference solver (method.md 9): no Exudyn, written independently.

It keeps its own implementation of the dropper law, the slack rule, the penalty contact
and the pantograph on purpose, not pantoexu.laws or pantoexu.pantographs: the agreement
tests compare two code paths, and a fault in a shared law would pass them unseen.

Catenary: M u'' + C u' + K u = f0 + f_c + f_d on the free DOFs, integrated by Newmark
average acceleration (beta 1/4, gamma 1/2) with a fixed step and one sparse LU of the
effective matrix K + gamma/(beta h) C + 1/(beta h^2) M for the whole run. Inside each step
the dropper-slack compensating forces f_d = (N + beta_R k v) B and the contact are
iterated until the slack set is stable and the elongations change by < 1e-7 m; for a
given slack set the penalty contact is solved exactly from the dynamic compliance of
the wire point (one extra back-substitution per step).

Pantograph: its own formulation — point masses (a chain of stages, and a two-strip
head's strips each on its spring on the head) sliding on the moving line
r = r_0(t) + z zeta_0(t) of the prescribed base; projecting Newton's law on zeta_0 gives
m z'' = F . zeta_0 - m r_0'' . zeta_0 + m z |zeta_0'|^2 (the constraint forces of the
prismatic joints are normal to zeta_0 and drop out). Integrated by scipy's variable-step,
variable-order BDF with max_step = the catenary step. Each strip is a contact of its own
(its centre offset along the track by the model's strip_offsets_m), with its own contact
search and force history.

Coupling (explicit, staggered): strip ends interpolated from the pantograph's dense
output at t_{n+1}; catenary step with contact; the force returned; the pantograph
integrates to t_{n+2} with the force extrapolated linearly from the last two catenary
steps and clipped at zero. A train's pantographs are each their own BDF system, coupled
to the catenary in the same way; the catenary step solves all their contacts together. The transport moment of the contact force loads only the
joints, so it does not enter the reduced pantograph equations.
"""
from __future__ import annotations

import sys
import time
from dataclasses import replace
from math import sqrt

import numpy as np
from scipy.integrate import BDF
from scipy.interpolate import CubicSpline
from scipy.sparse.linalg import splu

from .catenary.assemble import node_dofs
from .catenary.beam import local_axes
from .catenary.statics import StaticState
from .constants import G, NEWMARK_BETA, NEWMARK_GAMMA
from . import interrupt
from .excitation import max_frequency_hz
from .passage import (Recorder, Run, SimulationError, SnapshotRecorder, base_pose, entering_contact,
                      quasi_static_contact, solver_inputs, train_run, train_time_s)

BETA, GAMMA = NEWMARK_BETA, NEWMARK_GAMMA


def strip_ends(r3: np.ndarray, A: np.ndarray, strip_length: float):
    """The strip's ends [m] with its centre at r3 along the base frame A's eta (its own)."""
    half = 0.5 * strip_length * A[:, 1]
    return r3 - half, r3 + half

TOL_M = 1e-7  # dropper elongation change that ends the slack iteration
SLACK_TOL_N = 1e-3  # a dropper changes state only when |N| exceeds this
RUNAWAY_M = 1.5


class _Wire:
    """A contact wire for the reference's own contact search and shape functions."""

    def __init__(self, nodes, xyz):
        self.nodes = np.asarray(nodes)
        self.x0 = xyz[self.nodes]
        self.R, self.L = local_axes(self.x0[:-1], self.x0[1:])
        self.e = 0

    def dofs(self, e):
        return node_dofs(self.nodes[e:e + 2]).ravel()

    def shape(self, e, xi):
        """N (3, 12): global displacement of the point xi of element e from its 12 global DOFs."""
        L = self.L[e]
        h1, h2 = 1 - 3 * xi**2 + 2 * xi**3, L * (xi - 2 * xi**2 + xi**3)
        h3, h4 = 3 * xi**2 - 2 * xi**3, L * (-xi**2 + xi**3)
        N = np.zeros((3, 12))
        N[0, [0, 6]] = 1 - xi, xi
        N[1, [1, 5, 7, 11]] = h1, h2, h3, h4
        N[2, [2, 4, 8, 10]] = h1, -h2, h3, -h4
        T = np.kron(np.eye(4), self.R[e])
        return self.R[e].T @ N @ T

    def cross(self, u, ra, rb):
        """(element, xi, mu, |ab|_xy): where the strip's xy projection crosses the wire."""
        d = (rb - ra)[:2]
        lab = float(np.hypot(*d))
        d = d / lab
        for _ in range(len(self.L)):
            e = self.e
            p = self.x0[e:e + 2, :2] + u[self.dofs(e)].reshape(2, 6)[:, :2]
            t = p[1] - p[0]
            A = np.column_stack([t, -d])
            lam, mu = np.linalg.solve(A, ra[:2] - p[0])
            if lam < 0 and e > 0:
                self.e -= 1
            elif lam > 1 and e < len(self.L) - 1:
                self.e += 1
            elif 0 <= lam <= 1:
                return e, float(lam), float(mu), lab
            else:
                return None
        return None


def penalty_forces(gap_lin, Cm, Kp):
    """Forces f >= 0 with f_i = Kp max(0, -(gap_lin + Cm f)_i) for contact points whose
    linear-step gaps are gap_lin [m] and mutual compliances Cm [m/N] (an active set on a
    few points)."""
    n = len(gap_lin)
    active = gap_lin < 0
    for _ in range(2 * n + 2):
        f = np.zeros(n)
        if active.any():
            idx = np.flatnonzero(active)
            A = np.eye(len(idx)) + Kp * Cm[np.ix_(idx, idx)]
            f[idx] = np.linalg.solve(A, -Kp * gap_lin[idx])
        gap = gap_lin + Cm @ f
        new = (gap < 0) & ~((f < 0) & active)
        if np.array_equal(new, active) and np.all(f >= 0):
            return f
        active = new
    return np.maximum(f, 0.0)


class CoSimulation:
    """The reference: same inputs and Run as the monolithic model."""

    def __init__(self, state: StaticState, dt_s: float | None = None, uplift_N: float | None = None,
                 start_m: float | None = None, end_m: float | None = None, progress: bool = False,
                 snapshot_every_s: float = 0.0):
        self.state = state
        self.pantograph_models, self.passage = solver_inputs(state, dt_s, uplift_N, start_m, end_m)
        self.leading_model = self.pantograph_models[0]
        self.passages = [self.passage.for_pantograph(k) for k in range(len(self.pantograph_models))]
        self.progress = progress
        self.snapshot_every_s = snapshot_every_s
        first = self.passage.entered(0)  # a long train's others enter later (pantoexu.entering)
        self.start = quasi_static_contact(state, self.pantograph_models[:first], self.passage, self.passage.start_m)
        self._setup_catenary()
        self.pantographs = [PantographBDF(state, p, passage, float(self.start.z3s_m[k]), float(self.start.forces_N[k]))
                            for k, (p, passage) in enumerate(zip(self.pantograph_models[:first], self.passages))]
        self.entered_at_s = [0.0] * first  # each pantograph's time of entry: its BDF's time runs from it
        self.pantograph = self.pantographs[0]

    # ------------------------------------------------------------------ catenary
    def _setup_catenary(self):
        st, h = self.state, self.passage.dt_s
        free = st.free
        self.free = free
        self.M = st.M[free][:, free].tocsr()
        self.C = st.C[free][:, free].tocsr()
        self.K = st.K[free][:, free].tocsr()
        self.f0 = st.f0[free]
        self.turbulence = st.turbulence
        self.lu = splu((self.K + GAMMA / (BETA * h) * self.C + 1 / (BETA * h * h) * self.M).tocsc())
        n_all = st.mesh.n_dofs
        self.pos = np.full(n_all, -1)
        self.pos[free] = np.arange(len(free))
        B = st.droppers.B[:, free].tocsr()
        self.B = B
        self.BT = B.T.tocsr()
        self.k = st.droppers.k(st.l0_m)
        self.N0 = st.droppers.N0(st.l0_m)
        self.beta_r = st.case.catenary.rayleigh_beta_s
        # each strip's own copy of the wires (their contact searches start where its last ended),
        # the strips of all pantographs in order: slots (pantograph, strip)
        self.slots = [(j, strip) for j, p in enumerate(self.pantograph_models) for strip in range(p.strips)]
        self.wires_of = [[_Wire(c.nodes, st.mesh.xyz) for c in st.mesh.cw_chains()] for _ in self.slots]
        self.wires = self.wires_of[0]
        arm_nodes = np.array([a.cw_node for a in st.mesh.arms], int)
        self.arm_pos = self.pos[6 * arm_nodes + 2]
        self.arm_static = st.u[6 * arm_nodes + 2]
        self.u = self.start.u[free].copy()
        self.v = np.zeros(len(free))
        self.slack = ~self.start.taut.copy()

    def _full(self, u):
        """Free-DOF vector -> all DOFs (fixed ones zero), as the shape functions index them."""
        out = np.zeros(len(self.pos))
        out[self.free] = u
        return out

    def _contact_geometry(self, u_free, ra, rb, zeta, r_w, wires):
        """Per wire of `wires` (a pantograph's) crossing the strip: (wire, element, xi, N).
        A wire crossing the strip's line beyond its ends is left out if it is above the
        strip (an overlap's out-of-running wire) and is a dewirement if not."""
        u = self._full(u_free)
        hits = []
        for w in wires:
            c = w.cross(u, ra, rb)
            if c is None:
                continue
            e, xi, mu, lab = c
            N = w.shape(e, xi)
            if not 0.0 <= mu <= lab:
                x0 = w.x0[e] + xi * (w.x0[e + 1] - w.x0[e])
                if self._gap(x0, (w, e, xi, N), u_free, ra, zeta, r_w) <= 0.0:
                    raise SimulationError(f"dewirement: a contact wire crosses the strip line "
                                          f"{mu - lab / 2:+.3f} m from its centre, at or below the strip")
                continue
            hits.append((w, e, xi, N))
        return hits

    def _load(self, t: float) -> np.ndarray:
        """The catenary's load at time t besides contact and droppers: f0 and the turbulent
        wind's drag (pantoexu.wind)."""
        if self.turbulence is None:
            return self.f0
        return self.f0 + self.turbulence.load(float(train_time_s(self.state, self.passage, t)))[self.free]

    def _catenary_step(self, t1, strips, r_w, Kp):
        """Advance u, v, a to t_{n+1} with contact against each strip (ra, rb, zeta) of
        `strips` (by slot). Returns per strip the contact force of each wire, the lateral
        position of the contact point on the strip and the number of wires crossing it."""
        h = self.passage.dt_s
        M, C = self.M, self.C
        u, v, a = self.u, self.v, self.a
        rhs = self._load(t1) + M @ (u / (BETA * h * h) + v / (BETA * h) + (0.5 / BETA - 1) * a) \
            + C @ (GAMMA / (BETA * h) * u + (GAMMA / BETA - 1) * v + h * (0.5 * GAMMA / BETA - 1) * a)
        of = [self._contact_geometry(u, ra, rb, zeta, r_w, wires) for (ra, rb, zeta), wires in
              zip(strips, self.wires_of)]
        hits = [hit for pant_hits in of for hit in pant_hits]
        strip_of = [strips[k] for k, pant_hits in enumerate(of) for _ in pant_hits]
        # dynamic compliance of each contact point (load along its strip's normal)
        loads, cols = [], []
        for (w, e, xi, N), (_, _, zeta) in zip(hits, strip_of):
            b = np.zeros(len(self.pos))
            b[w.dofs(e)] = N.T @ zeta
            b = b[self.free]
            loads.append(b)
            cols.append(self.lu.solve(b))
        x0 = [w.x0[e] + xi * (w.x0[e + 1] - w.x0[e]) for w, e, xi, N in hits]
        Cm = np.array([[loads[i] @ cols[j] for j in range(len(hits))] for i in range(len(hits))])

        def solve(f_d):
            u_lin = self.lu.solve(rhs + f_d)
            # penalty contact, exact for the linear step: gap_i = gap_lin_i + sum_j c_ij f_j
            gap_lin = np.array([self._gap(x0[i], hits[i], u_lin, strip_of[i][0], strip_of[i][2], r_w)
                                for i in range(len(hits))])
            f = penalty_forces(gap_lin, Cm, Kp)
            return (u_lin + sum(fj * cj for fj, cj in zip(f, cols))) if len(hits) else u_lin, f

        u_new, f = self._settle_droppers(solve, u, v, a)
        self.a, self.v = newmark(u_new, u, v, a, self.passage.dt_s)
        self.u = u_new
        return self._per_pantograph(of, f, u_new, strips)

    def _settle_droppers(self, solve, u, v, a):
        """The step's displacement and contact forces, solve(f_d) -> (u_new, f) iterated
        with the slack droppers' compensating forces f_d until the slack set is stable."""
        u_new, f = solve(self._slack_load(u, u, v, a))
        for outer in range(30):
            # compensating forces of this slack set, iterated to convergence
            for inner in range(500):
                u_next, f = solve(self._slack_load(u_new, u, v, a))
                change = np.abs(self.B @ (u_next - u_new)).max()
                u_new = u_next
                if change < TOL_M:
                    break
            else:
                raise SimulationError("dropper compensation did not converge in 500 iterations")
            N = self._total_dropper_force(u_new, u, v, a)
            new_slack = self.slack.copy()
            new_slack[N < -SLACK_TOL_N] = True
            new_slack[N > SLACK_TOL_N] = False
            if np.array_equal(new_slack, self.slack):
                break
            self.slack = new_slack
        else:
            raise SimulationError("the set of slack droppers did not settle in 30 iterations")
        return u_new, f

    def _per_pantograph(self, of, f, u_new, strips):
        """Each strip's (force per wire, lateral contact position, wires crossing) from the
        hits `of` per strip and their forces f in that order."""
        out, i = [], 0
        for pant_hits, wires, (ra, rb, _) in zip(of, self.wires_of, strips):
            fk = f[i:i + len(pant_hits)]
            i += len(pant_hits)
            wire_force = np.zeros(len(wires))
            for (w, *_), fi in zip(pant_hits, fk):
                wire_force[wires.index(w)] += fi
            lateral = lateral_position(pant_hits, fk, self._full(u_new), ra, rb) if len(pant_hits) else 0.0
            out.append((wire_force, lateral, len(pant_hits)))
        return out

    def _gap(self, x0, hit, u, ra, zeta, r_w):
        w, e, xi, N = hit
        r_c = x0 + N @ self._full(u)[w.dofs(e)]
        return float((r_c - ra) @ zeta) - r_w

    def _total_dropper_force(self, u_new, u, v, a):
        """Elastic plus viscous (beta K) axial force of every dropper if it were taut [N]."""
        _, v_new = newmark(u_new, u, v, a, self.passage.dt_s)
        return self.N0 + self.k * (self.B @ u_new + self.beta_r * (self.B @ v_new))

    def _slack_load(self, u_new, u, v, a):
        """Compensation for the slack droppers at the iterate u_new (velocity by Newmark)."""
        if not self.slack.any():
            return np.zeros(len(u))
        _, v_new = newmark(u_new, u, v, a, self.passage.dt_s)
        s = self.slack
        Bs = self.B[s]
        c = self.N0[s] + self.k[s] * (Bs @ u_new + self.beta_r * (Bs @ v_new))
        return Bs.T @ c

    # -------------------------------------------------------------------- the run
    def simulate(self) -> Run:
        st, passage = self.state, self.passage
        h, n = passage.dt_s, passage.n_steps
        Kp, r_w = passage.contact_stiffness, passage.wire_radius_m
        n_wires, models = len(self.wires), self.pantograph_models
        rec = Recorder(n + 1, len(self.arm_pos), n_wires, len(models), max(p.strips for p in models))
        start = per_head(self.slots, len(self.pantographs), self._start_loads(r_w))
        start += [(np.full(n_wires, np.nan), np.nan, [np.nan] * p.strips) for p in models[len(start):]]
        rec.add(0.0, [c[0] for c in start], [0.0 if j < len(self.pantographs) else np.nan for j in range(len(models))],
                self.u[self.arm_pos] - self.arm_static, [c[2] for c in start])
        snaps = SnapshotRecorder(self.snapshot_every_s, h)
        self._snapshot(snaps, 0, 0.0, self.pantograph.z_ref[self.pantograph.strips[0]])
        self.max_slack = int(self.slack.sum())
        wall0 = last = time.perf_counter()
        for bdf in self.pantographs:
            bdf.advance(h)
        for k in range(n):
            t1 = (k + 1) * h
            interrupt.check(k * h, float(passage.s_at(k * h)))
            for j in range(len(self.pantographs), passage.entered(k)):
                self._enter(j, k)
            t_own = [t1 - t0 for t0 in self.entered_at_s]  # each pantograph's own time
            z3 = [bdf.head_at(t) for bdf, t in zip(self.pantographs, t_own)]  # per pantograph, its strips' heights
            slots = [(j, strip) for j, strip in self.slots if j < len(self.pantographs)]
            strips = [self._strip(j, t1, z3[j][strip], strip) for j, strip in slots]
            contacts = self._catenary_step(t1, strips, r_w, Kp)
            arm = self.u[self.arm_pos] - self.arm_static
            for (j, strip), (wire_force, _, n_hits) in zip(slots, contacts):
                bdf = self.pantographs[j]
                check_step(float(self.passages[j].s_at(t1)), j, t1, float(wire_force.sum()), n_hits, arm,
                           z3[j][strip] - bdf.z_ref[bdf.strips[strip]])
            heads = per_head(slots, len(self.pantographs), contacts)
            absent = [(np.full(n_wires, np.nan), np.nan, [np.nan] * p.strips) for p in models[len(heads):]]
            rec.add(t1, [c[0] for c in heads + absent], [c[1] for c in heads + absent], arm,
                    [c[2] for c in heads + absent])
            self._snapshot(snaps, k + 1, t1, z3[0][0])
            self.max_slack = max(self.max_slack, int(self.slack.sum()))
            for bdf, t, (_, _, strip_force) in zip(self.pantographs, t_own, heads):
                bdf.f_hist = [(t, np.array(strip_force)), bdf.f_hist[0]]
                if k + 1 < n:
                    bdf.advance(t + h)
            now = time.perf_counter()
            if self.progress and now - last > 2.0:
                last = now
                print(f"  t = {t1:6.3f} / {passage.duration_s:.3f} s, s = {float(passage.s_at(t1)):7.1f} m, "
                      f"{(k + 1) / (now - wall0):6.0f} steps/s", file=sys.stderr)
        wall = time.perf_counter() - wall0
        t, force, lateral, arm, wire_force, strip_force = rec.trimmed()
        case = st.case
        return train_run(passage, [p.F0 for p in models], t, force, lateral, wire_force, strip_force,
                         [p.strips for p in models], case=case.name,
                         solver="cosim", speed_kmh=case.run.speed_kmh, dt_s=h, dofs=len(self.u) + sum(len(p.m) for p in self.pantograph_models),
                         window_m=case.run.window_m, filter_hz=case.run.filter_hz,
                         arm_s_m=st.layout.pole_s_m[[a.pole for a in st.mesh.arms]], arm_dz=arm, wall_time_s=wall,
                         info={"integrator": "Newmark beta=1/4 gamma=1/2 (catenary) + scipy BDF (pantograph)",
                               "max_slack_droppers": self.max_slack, "start_force_N": self.start.force_N},
                         snapshots=snaps.result())

    def _enter(self, j: int, k: int) -> None:
        """Pantograph j enters the line at step k (pantoexu.entering): its quasi-static
        contact on the static line added to the wire's state, its BDF started there."""
        h, st = self.passage.dt_s, self.state
        model = self.pantograph_models[j]
        force, z3, du, taut = entering_contact(st, model, self.passage, float(self.passage.s_at(k * h)), self._full(self.u))
        self.u = self.u + du[self.free]
        self.slack = self.slack | ~taut
        own = replace(self.passages[j], start_m=float(self.passages[j].s_at(k * h)), n_steps=self.passage.n_steps - k)
        bdf = PantographBDF(st, model, own, z3, force)
        bdf.advance(h)
        self.pantographs.append(bdf)
        self.entered_at_s.append(k * h)

    def _start_loads(self, r_w) -> list[tuple]:
        """The catenary's initial accelerations from its equations with the static start's
        contact forces (a static start: ~0), each pantograph's shared equally by its
        strips; returns per strip (force per wire, 0, wires crossing)."""
        b = np.zeros(len(self.u))
        out = []
        for (j, strip), wires in zip([sl for sl in self.slots if sl[0] < len(self.pantographs)], self.wires_of):
            bdf = self.pantographs[j]
            ra, rb, zeta = self._strip(j, 0.0, bdf.z_ref[bdf.strips[strip]], strip)
            hits = self._contact_geometry(self.u, ra, rb, zeta, r_w, wires)
            wire_force0 = np.zeros(len(wires))
            F = float(self.start.forces_N[j]) / len(bdf.strips)
            for w, e, xi, N in hits:
                bb = np.zeros(len(self.pos))
                bb[w.dofs(e)] = N.T @ zeta
                b += bb[self.free] * F / len(hits)
                wire_force0[wires.index(w)] += F / len(hits)
            out.append((wire_force0, 0.0, len(hits)))
        r = self._load(0.0) + b + self._slack_load_static() - self.K @ self.u - self.C @ self.v
        self.a = splu(self.M.tocsc()).solve(r)
        return out

    def _snapshot(self, snaps, step, t, z3):
        if snaps.due(step):
            s = float(self.passage.s_at(t))
            r0, A = base_pose(self.state, self.leading_model, s)
            snaps.add(t, s, self._full(self.u).reshape(-1, 6)[:, :3], r0 + z3 * A[:, 2])

    def _slack_load_static(self):
        s = self.slack
        if not s.any():
            return np.zeros(len(self.u))
        Bs = self.B[s]
        return Bs.T @ (self.N0[s] + self.k[s] * (Bs @ self.u))

    def _strip(self, j, t, z3, strip: int = 0):
        """Pantograph j's strip `strip`'s ends and normal at t with it z3 [m] above its base."""
        model = self.pantograph_models[j]
        r0, A = base_pose(self.state, model, float(self.passages[j].s_at(t)))
        centre = r0 + z3 * A[:, 2]
        offset = model.strip_offsets_m[strip]
        ra, rb = strip_ends(centre + offset * A[:, 0] if offset else centre, A, model.strip_length_m)
        return ra, rb, A[:, 2]


def newmark(u_new, u, v, a, h: float):
    """Acceleration and velocity at t_{n+1} of the displacement u_new (Newmark, step h [s])."""
    a_new = (u_new - u) / (BETA * h * h) - v / (BETA * h) - (0.5 / BETA - 1) * a
    return a_new, v + h * ((1 - GAMMA) * a + GAMMA * a_new)


def lateral_position(hits, f, u_full, ra, rb) -> float:
    """The contact point's position along the strip from its centre [m] (left +), the
    hits' positions weighted by their forces f; u_full the wire's displacement (all DOFs)."""
    ab = rb - ra
    uab = ab / sqrt(ab @ ab)
    mid = 0.5 * (ra + rb)
    pos = []
    for (w, e, xi, N) in hits:
        r_c = w.x0[e] + xi * (w.x0[e + 1] - w.x0[e]) + N @ u_full[w.dofs(e)]
        pos.append(float(uab @ (r_c - mid)))
    pos = np.array(pos)
    return float(pos @ f / f.sum()) if f.sum() > 0 else float(pos[0])


def check_step(s_m: float, j: int, t1: float, force: float, n_hits: int, arm: np.ndarray, head_dz: float) -> None:
    """Stop the run if pantograph j (at s_m [m]) lost every wire or the solution ran away."""
    who = f" (pantograph {j})" if j else ""
    if n_hits == 0:
        raise SimulationError(f"no contact wire crosses the strip at t = {t1:.4f} s (s = {s_m:.2f} m){who}")
    if not np.isfinite(force) or np.abs(arm).max() > RUNAWAY_M or abs(head_dz) > RUNAWAY_M:
        raise SimulationError(f"runaway or non-finite solution at t = {t1:.4f} s (s = {s_m:.2f} m){who}")


def per_head(slots: list[tuple[int, int]], n_pantographs: int, per_strip: list[tuple]) -> list[tuple]:
    """Per pantograph (force per wire, lateral contact position, force per strip) from
    per strip slot (pantograph, strip) (force per wire, lateral, wires crossing): the
    strips' sums, the lateral weighted by the strips' forces."""
    out = []
    for j in range(n_pantographs):
        mine = [c for (k, _), c in zip(slots, per_strip) if k == j]
        forces = [float(c[0].sum()) for c in mine]
        total = sum(forces)
        lateral = mine[0][1] if len(mine) == 1 else \
            (sum(f * c[1] for f, c in zip(forces, mine)) / total if total > 0 else float(np.mean([c[1] for c in mine])))
        out.append((mine[0][0] if len(mine) == 1 else sum(c[0] for c in mine), lateral, forces))
    return out


class PantographBDF:
    """The reference's pantograph: its n masses' heights z (n,) above the base along zeta_0
    [m] in their own equations (module docstring), integrated by scipy's BDF with steps no
    longer than the catenary's. Each stage joins a mass to its parent (the model's parents:
    a chain, a two-strip head's strips on the head); `strips` the masses the wire touches.
    The contact force each strip feels is extrapolated linearly from the last two catenary
    steps (f_hist: (t, forces per strip) newest first), clipped at zero."""

    def __init__(self, state: StaticState, model, passage, z3_m: float, force_N: float):
        """passage: the pantograph's own passage; z3_m [m], force_N [N]: its static start."""
        self.model = model
        st = state
        if state.case.base_excitation.active:
            self._excited_base(state, model, passage)
        else:
            self._track_base(state, model, passage)
        _, A0 = base_pose(st, model, passage.start_m)
        n, gap = len(model.m), 0.15
        self.parents, self.strips = np.asarray(model.parents), np.asarray(model.contact_dofs)
        self.z_ref = z3_m - gap * model.stages_below_strips  # start geometry only; the preloads carry the forces
        F = force_N
        self.pre = model.stage_preloads(F, G * A0[2, 2])
        self.lengths = self.z_ref - self._below(self.z_ref)
        share = np.full(len(self.strips), F / len(self.strips))
        self.f_hist = [(0.0, share), (-passage.dt_s, share)]  # (t, force per strip), newest first
        y0 = np.concatenate([self.z_ref, np.zeros(n)])
        self.ode = BDF(self._rhs, 0.0, y0, t_bound=passage.duration_s + 2 * passage.dt_s, max_step=passage.dt_s, rtol=1e-8,
                       atol=1e-10)
        self.dense = None

    def _track_base(self, st, model, passage):
        """r_0'' . zeta + g zeta_z and |zeta'|^2 of a base on the track, in time (splines)."""
        s = np.linspace(passage.start_m, passage.end_m, max(8, int((passage.end_m - passage.start_m) / 0.25) + 1))
        v = passage.speed_mps
        acc, w2, gz = [], [], []
        h = [0.0, 0.0, model.roof_height_m]
        for x in s:
            _, d2r, dA = st.track.pose_rates(x, h)
            A = st.track.frame(x)
            zeta, dzeta = A[:, 2], dA[:, 2]
            acc.append(v * v * d2r @ zeta)
            w2.append(v * v * dzeta @ dzeta)
            gz.append(G * zeta[2])
        t = (s - passage.start_m) / v
        self.base_acc = CubicSpline(t, np.array(acc) + np.array(gz))  # r_0'' . zeta + g zeta_z
        self.omega2 = CubicSpline(t, np.array(w2))

    def _excited_base(self, st, model, passage):
        """The same for an excited base, from its pose in time: splines through it on a grid
        fine for the track (0.25 m) and for the fastest sine (40 samples per period)."""
        f_max = max_frequency_hz(st.case.base_excitation, passage.speed_mps)
        h = min(0.25 / passage.speed_mps, 1.0 / (40.0 * f_max))
        t = np.arange(0.0, passage.duration_s + 2 * passage.dt_s + 2 * h, h)
        s = np.clip(passage.s_at(t), 0.0, st.track.length_m)
        r0, A = base_pose(st, model, s)
        zeta = A[:, :, 2]
        acc = np.einsum("ij,ij->i", CubicSpline(t, r0)(t, 2), zeta) + G * zeta[:, 2]
        dzeta = CubicSpline(t, zeta)(t, 1)
        self.base_acc = CubicSpline(t, acc)
        self.omega2 = CubicSpline(t, np.einsum("ij,ij->i", dzeta, dzeta))

    def _below(self, z):
        """Each stage's lower end (n,): its parent's value of z (0 for the base)."""
        return np.concatenate([[0.0], z])[self.parents + 1]

    def _force_at(self, t):
        (t1, f1), (t0, f0) = self.f_hist
        return np.maximum(0.0, f1 + (f1 - f0) * (t - t1) / (t1 - t0))

    def _rhs(self, t, y):
        p = self.model
        n = len(p.m)
        z, zd = y[:n], y[n:]
        L = z - self._below(z)
        Ld = zd - self._below(zd)
        P = self.pre + p.k * (self.lengths - L) - p.c * Ld  # stage compressions, pushing apart
        F = P.copy()  # each mass: its stage below pushes up, those above push down
        for i, parent in enumerate(self.parents):
            if parent >= 0:
                F[parent] -= P[i]
        F[self.strips] -= self._force_at(t)
        F[0] += p.uplift_N
        if p.aero_N:
            F[self.strips] += p.aero_N / len(self.strips)  # the aerodynamic uplift on the strips
        acc = F / p.m - self.base_acc(t) + z * self.omega2(t)
        return np.concatenate([zd, acc])

    def advance(self, t_target: float) -> None:
        """Integrate up to t_target [s]."""
        ode = self.ode
        while ode.t < t_target - 1e-14:
            msg = ode.step()
            if ode.status == "failed":
                raise SimulationError(f"pantograph BDF failed at t = {ode.t:.4f} s: {msg}")
        self.dense = ode.dense_output()

    def head_at(self, t: float) -> np.ndarray:
        """The strips' heights above the base along zeta_0 at t (S,) [m] (dense output)."""
        dense, ode = self.dense, self.ode
        if dense.t_max < t - 1e-14 or dense.t_min > t + 1e-14:
            dense = self.dense = ode.dense_output()
        y = dense(t) if dense.t_min <= t <= dense.t_max + 1e-14 else ode.y
        return np.array([float(y[d]) for d in self.strips])
