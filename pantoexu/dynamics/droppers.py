"""Dropper slackening in the Exudyn system (method.md 4).

The droppers are taut in the catenary's K. A slack dropper (total force N <= 0) gets the
compensating load f^d = N0 + k (e + beta_R e') on its two vertical coordinates (e its
elongation, beta_R the Rayleigh stiffness factor), which cancels its stiffness and its
beta K damping. The slack set is fixed during a Newton solve and updated from the
converged step (`after_newton`): a change repeats the step, as the published scheme
iterates f^d. The loads sit in a pool of `slots` load pairs re-targeted to the droppers
that are slack: Exudyn evaluates every load in every residual, and one pair per dropper
cost ~20 % of it. A dropper with an end the model does not have (outside a moving
window) stays as it is in K: taut.

Units: N, m; droppers are vertical, so their load is along the global z of both ends.
"""
from __future__ import annotations

import numpy as np
from exudyn.utilities import LoadCoordinate
from numba import njit

from ..catenary.statics import StaticState
from ..constants import NEWMARK_BETA, NEWMARK_GAMMA
from ..errors import SimulationError
from ..laws.dropper import is_slack_after, total_force
from ..options import DropperOptions
from ..step_compliance import DropperLoads
from .catenary import CatenaryPart
from .part import Part


class DropperSlotsFull(SimulationError):
    """More droppers slack at once than the model has load slots for (options.DropperOptions.slots)."""


class DropperPart(Part):
    """The droppers' slack set, their compensating loads and the pool of load slots.

    `slack` (D,): which droppers are slack; `applied`: dropper -> the load [N] set on it;
    `slot_loads`: the pool's Exudyn load pairs."""

    def __init__(self, state: StaticState, catenary: CatenaryPart, options: DropperOptions, dt_s: float,
                 slack: np.ndarray, applied: dict | None):
        """dt_s: the step [s]; slack (D,): the start's slack droppers; applied: a handed-over
        state's loads."""
        self.state, self.catenary, self.options, self.dt_s = state, catenary, options, dt_s
        self._start_slack, self._start_applied = slack, applied or {}
        self.full = False  # set when a dropper found no free slot (Exudyn re-raises the error as its own)

    def add_to(self, mbs) -> None:
        st, catenary = self.state, self.catenary
        self.mbs = mbs
        B = st.droppers.B
        e = np.asarray(B[:, 6 * st.mesh.dropper_nodes[:, 1] + 2].diagonal()).ravel()
        if not np.allclose(np.abs(e), 1.0, atol=1e-12):
            raise NotImplementedError("the Exudyn dropper path assumes vertical droppers")
        self.dofs = 6 * st.mesh.dropper_nodes + 2  # (D, 2) [CW z, MW z]
        self.live = (catenary.local[self.dofs] >= 0).all(axis=1)
        self.markers = [[int(catenary.marker(int(d))) for d in pair] if live else None
                        for pair, live in zip(self.dofs, self.live)]
        n_slots = min(int(self.live.sum()), self.options.slots)  # a window: only its own droppers can slacken
        first = self.markers[int(np.argmax(self.live))]
        self.slot_loads = [[mbs.AddLoad(LoadCoordinate(markerNumber=mk, load=0.0)) for mk in first]
                           for _ in range(n_slots)]
        self.free_slots = list(range(n_slots))[::-1]
        self.slot_of: dict[int, int] = {}

    def index(self, mbs) -> None:
        """Each dropper's coordinates, stiffness and pre-tension, after Assemble."""
        st = self.state
        gidx = self.catenary.gidx
        self.cw, self.mw = gidx[self.dofs].T.copy()  # each dropper's CW z and MW z coordinate
        self.k = st.droppers.k(st.l0_m)
        self.N0 = st.droppers.N0(st.l0_m)
        self._all = np.arange(len(self.N0))
        drop_s = st.mesh.node_s_m[st.mesh.dropper_nodes[:, 0]]  # track position of each dropper
        self._order = np.argsort(drop_s, kind="stable")
        self._s_sorted = drop_s[self._order]
        self.beta = st.case.catenary.rayleigh_beta_s
        # a dropper's stiffness within one step, elastic plus Rayleigh viscous (step_compliance)
        self.k_step = self.k * (1.0 + self.beta * NEWMARK_GAMMA / (NEWMARK_BETA * self.dt_s))
        self.slack = self._start_slack & self.live
        self.applied = {d: c for d, c in self._start_applied.items() if self.slack[d]}

    # --------------------------------------------------------------- loads
    def loads(self, q, v) -> tuple[np.ndarray, np.ndarray]:
        """The droppers in the slack set and their compensating loads [N] from the iterate."""
        idx = np.flatnonzero(self.slack)
        return idx, self.forces(q, v, idx)

    def forces(self, q, v, idx: np.ndarray | None = None) -> np.ndarray:
        """Droppers' total (elastic + beta K viscous) forces N0 + k (e + beta_R e') [N] from
        coordinates q, v (droppers idx; default all)."""
        return _total_forces(self.N0, self.k, self.cw, self.mw, self.beta, q, v, self._all if idx is None else idx)

    def candidates(self, q, v, s_m) -> tuple[np.ndarray, np.ndarray]:
        """Taut droppers that may slacken in the step with the pantograph at s_m [m] (or
        the pantographs at each of a sequence of positions): from behind_m behind it to
        ahead_m ahead, their force below candidate_N in the iterate; and those forces [N]."""
        o = self.options
        found = [_candidates(self._s_sorted, self._order, self.slack, self.live, s - o.behind_m, s + o.ahead_m,
                             self.N0, self.k, self.cw, self.mw, self.beta, q, v, o.candidate_N)
                 for s in np.atleast_1d(s_m).tolist()]
        if len(found) == 1:
            return found[0]
        idx, at = np.unique(np.concatenate([f[0] for f in found]), return_index=True)
        return idx, np.concatenate([f[1] for f in found])[at]

    def apply(self, idx: np.ndarray, comp: np.ndarray) -> None:
        """Set the slack droppers' loads `comp` on their pool slots; free the slots of
        droppers that are taut again."""
        sl, mbs = self.slack, self.mbs
        for d in [d for d in self.slot_of if not sl[d]]:
            j = self.slot_of.pop(d)
            for ld in self.slot_loads[j]:
                mbs.SetLoadParameter(ld, 'load', 0.0)
            self.free_slots.append(j)
            self.applied.pop(d, None)
        for d, c in zip(idx.tolist(), comp.tolist()):
            self.applied[d] = c
            j = self.slot_of.get(d)
            if j is None:
                if not self.free_slots:
                    self.full = True
                    raise DropperSlotsFull(f"more than {len(self.slot_loads)} droppers slack at once "
                                           f"(options.DropperOptions.slots)")
                j = self.free_slots.pop()
                self.slot_of[d] = j
                for ld, mk in zip(self.slot_loads[j], self.markers[d]):
                    mbs.SetLoadParameter(ld, 'markerNumber', mk)
            mbs.SetLoadParameter(self.slot_loads[j][0], 'load', -c)
            mbs.SetLoadParameter(self.slot_loads[j][1], 'load', c)

    def after_newton(self, N: np.ndarray) -> int:
        """Update the slack set from the converged step's total forces N; returns how many
        droppers changed. Total (elastic + beta K viscous) forces: with damping, the
        elastic part alone is not monotone in the state and the set could chatter."""
        self.slack, changed = _slack_update(N, self.slack, self.live, self.options.slack_tol_N)
        return changed

    def step_loads(self, idx, comp, cand, cand_forces):
        """The arrays of the step solve (step_compliance.DropperLoads) for the slack
        droppers idx with loads comp and the candidates cand with forces cand_forces."""
        both = np.concatenate([idx, cand])
        return both, DropperLoads(np.concatenate([comp, cand_forces]),
                                  np.array([self.applied.get(d, 0.0) for d in both.tolist()]),
                                  self.k_step[both], both, self.dofs[both], np.arange(len(both)) < len(idx))


# ------------------------------------------------------------------ compiled kernels

@njit(inline="always")
def _force(d, N0, k, cw, mw, beta, q, v):
    """Dropper d's total force (laws.dropper.total_force) [N], e = q[mw] - q[cw] its
    elongation (inlined where it is used: a call passing the arrays would cost more than it)."""
    return total_force(N0[d], k[d], q[mw[d]] - q[cw[d]], v[mw[d]] - v[cw[d]], beta)


@njit(cache=True)
def _total_forces(N0, k, cw, mw, beta, q, v, idx):
    """Droppers idx's total forces [N] (_force)."""
    out = np.empty(len(idx))
    for j in range(len(idx)):
        out[j] = _force(idx[j], N0, k, cw, mw, beta, q, v)
    return out


@njit(cache=True)
def _slack_update(N, slack, live, tol):
    """The slack set after a converged step (laws.dropper.is_slack_after: |N| <= tol keeps
    a dropper's state) and how many droppers changed."""
    new = slack.copy()
    changed = 0
    for d in range(len(N)):
        new[d] = is_slack_after(N[d], slack[d], tol) and live[d]
        changed += new[d] != slack[d]
    return new, changed


@njit(cache=True)
def _candidates(s_sorted, order, slack, live, lo, hi, N0, k, cw, mw, beta, q, v, below):
    """DropperPart.candidates: the taut, live droppers with track position in [lo, hi]
    (s_sorted: the droppers' positions sorted, order: their indices) whose total force
    is below `below` [N], and those forces."""
    out = np.empty(len(order), np.int64)
    forces = np.empty(len(order))
    n = 0
    for j in range(np.searchsorted(s_sorted, lo), np.searchsorted(s_sorted, hi)):
        d = order[j]
        if slack[d] or not live[d]:
            continue
        f = _force(d, N0, k, cw, mw, beta, q, v)
        if f < below:
            out[n], forces[n] = d, f
            n += 1
    return out[:n], forces[:n]
