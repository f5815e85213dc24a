"""The static elasticity of the line (EN 50119 / EN 50318): the contact wire's rise per
unit vertical force pressing up at points along each span, and its non-uniformity.

At each point s the contact wire in running (the lowest one crossing the track's normal
plane at s) is pushed up by options.force_N from the static state, the droppers free to
slacken; e(s) = rise / force [m/N]. Per span: e_max, e_min and the non-uniformity
u = (e_max - e_min) / (e_max + e_min).

How: one factorisation of the static stiffness (the static state's taut droppers) and
one back-substitution per point (all points at once). A dropper that slackens is the
taut system plus a compensating load B_d^T c_d equal to its taut-law force, so each
point's slack set is a small active-set solve on the droppers' mutual compliances
G = B K^-1 B^T (the compensation the co-simulation reference uses in time): exact for
the statics' tension-only droppers, with no refactorisation.

Units: m, N; e in m/N (statics.json: mm/N).

>>> from pantoexu import initialise, load_case
>>> spans = elasticity(initialise(load_case("tests/data/short_straight.toml")), ElasticityOptions(step_m=5.5))
>>> mid = spans[1].e_m_per_N[5]  # at 82.5 m, the mid-span dropper; l / (4 (T_cw + T_mw)) = 0.362 mm/N
>>> len(spans), float(spans[1].s_m[5]), round(float(mid * 1e3), 3), round(spans[1].non_uniformity, 2)
(4, 82.5, 0.379, 0.33)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from ..contact import nodal_load, wire_geometry
from ..errors import SimulationError
from ..laws import dropper as dropper_law
from .assemble import node_dofs
from .statics import StaticState


@dataclass(frozen=True)
class ElasticityOptions:
    """step_m: the points' spacing along each span [m] (the supports included); force_N:
    the upward test force [N] (droppers near it may slacken; None: the leading
    pantograph's static force); columns: points solved per back-substitution (memory:
    8 n columns bytes)."""

    step_m: float = 1.0
    force_N: float | None = None
    columns: int = 128


@dataclass(frozen=True)
class SpanElasticity:
    """One span's elasticity: s_m (P,) [m] along the track, e_m_per_N (P,) [m/N];
    anchoring: an anchoring span (its wires rising to their anchors, out of running)."""

    span: int
    s_m: np.ndarray
    e_m_per_N: np.ndarray
    anchoring: bool = False

    @property
    def non_uniformity(self) -> float:
        """(e_max - e_min) / (e_max + e_min)."""
        hi, lo = float(self.e_m_per_N.max()), float(self.e_m_per_N.min())
        return (hi - lo) / (hi + lo)

    def to_json(self) -> dict:
        e = self.e_m_per_N * 1e3
        return {"span": self.span, "s_m": [round(float(x), 6) for x in self.s_m],
                "e_mm_per_N": [round(float(x), 6) for x in e], "e_max_mm_per_N": float(e.max()),
                "e_min_mm_per_N": float(e.min()), "non_uniformity": self.non_uniformity,
                "anchoring": self.anchoring}


def elasticity(state: StaticState, options: ElasticityOptions | None = None) -> list[SpanElasticity]:
    """Each span's static elasticity (module docstring)."""
    o = options or ElasticityOptions()
    poles = state.layout.pole_s_m
    s, span = _points(poles, o.step_m)
    loads = _unit_loads(state, s)
    force = o.force_N if o.force_N is not None else state.case.pantograph.static_force_N
    e = _rise_per_force(state, loads, force, o.columns)
    first, last = state.layout.running_poles
    return [SpanElasticity(int(j), s[span == j], e[span == j], not first <= j < last) for j in range(len(poles) - 1)]


def _points(poles: np.ndarray, step_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Points every step_m [m] along each span, both supports included, and their span."""
    s, span = [], []
    for j, (a, b) in enumerate(zip(poles[:-1], poles[1:])):
        n = max(int(np.ceil((b - a) / step_m - 1e-9)), 1)
        s.append(np.linspace(a, b, n + 1))
        span.append(np.full(n + 1, j))
    return np.concatenate(s), np.concatenate(span)


END_TOL_M = 0.05  # how far before or past a wire's end node the point may lie [m]


def _unit_loads(state: StaticState, s: np.ndarray) -> sp.csc_matrix:
    """The nodal loads (n, P) of a unit upward force on the contact wire in running at each
    point s: where the lowest contact wire crosses the track's normal plane there."""
    xyz = state.mesh.xyz + state.u.reshape(-1, 6)[:, :3]
    wires = [wire_geometry(c.nodes, state.mesh.xyz) for c in state.mesh.cw_chains()]
    p, A = state.track.position(s), state.track.frame(s)
    rows, cols, vals = [], [], []
    up = np.array([0.0, 0.0, 1.0])
    for k in range(len(s)):
        best = None
        for wire in wires:
            d = (xyz[wire.nodes] - p[k]) @ A[k][:, 0]  # along the track from the point's normal plane
            cross = np.flatnonzero((d[:-1] <= 0.0) & (d[1:] >= 0.0) & (d[:-1] < d[1:]))
            # a wire's end node (at a line's last pole, on a curve) may lie a hair before the plane
            ends = [(0, 0.0)] if 0.0 < d[0] <= END_TOL_M else []
            ends += [(len(d) - 2, 1.0)] if -END_TOL_M <= d[-1] < 0.0 else []
            for e, xi in [(int(e), float(-d[e] / (d[e + 1] - d[e]))) for e in cross] + ends:
                r = (1 - xi) * xyz[wire.nodes[e]] + xi * xyz[wire.nodes[e + 1]]
                if abs((r - p[k]) @ A[k][:, 1]) < 2.0 and (best is None or r[2] < best[0]):
                    best = (r[2], wire, int(e), xi)
        if best is None:
            raise SimulationError(f"elasticity: no contact wire above the track at s = {s[k]:.1f} m")
        _, wire, e, xi = best
        rows.append(node_dofs(wire.nodes[e:e + 2]).ravel())
        vals.append(nodal_load(wire, e, xi, up))
        cols.append(np.full(12, k))
    return sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(len(state.u), len(s)))


def _rise_per_force(state: StaticState, loads: sp.csc_matrix, force: float, columns: int) -> np.ndarray:
    """Rise per force (P,) [m/N] of each load column with the droppers free to slacken."""
    drop, l0, taut = state.droppers, state.l0_m, state.taut
    free = np.flatnonzero(~state.fixed)
    K = state.K - drop.stiffness(l0, np.ones(len(l0), bool)) + drop.stiffness(l0, taut)
    lu = splu(K[free][:, free].tocsc())
    B = drop.B[:, free].tocsr()
    Y = lu.solve(np.ascontiguousarray(B.T.toarray()))  # (n_free, D): each dropper's unit load
    G = B @ Y  # (D, D): the droppers' elongations per unit compensating load
    k = drop.k(l0)
    N_s = drop.axial_force(state.u, l0)
    P = loads[free]
    out = np.empty(loads.shape[1])
    for a in range(0, P.shape[1], columns):
        block = P[:, a:a + columns].toarray()
        y = lu.solve(block)
        z = np.einsum("ij,ij->j", block, y)  # the point's own compliance
        H = B @ y  # (D, m): the droppers' elongations per unit force at each point
        for j in range(block.shape[1]):
            out[a + j] = _with_slack(z[j], H[:, j], G, k, N_s, taut, force)
    return out


def _with_slack(z: float, h: np.ndarray, G: np.ndarray, k: np.ndarray, N_s: np.ndarray, taut: np.ndarray,
                force: float, max_iter: int = 50) -> float:
    """Rise per force [m/N] at a point of own compliance z and dropper elongations h per
    unit force, the droppers slack where their taut-law force N = N_s + k (F h + G_S c)
    drops to zero or below; c_S, their compensating loads, equal N on the slack set S."""
    N = N_s + k * force * h
    slack = taut & ~dropper_law.is_taut(N)
    for _ in range(max_iter):
        S = np.flatnonzero(slack)
        c = np.zeros(0)
        if len(S):
            A = np.eye(len(S)) - k[S, None] * G[np.ix_(S, S)]
            c = np.linalg.solve(A, N_s[S] + force * k[S] * h[S])
            N = N_s + k * (force * h + G[:, S] @ c)
        new = taut & ~dropper_law.is_taut(N)
        if np.array_equal(new, slack):
            return z + float(h[S] @ c) / force
        slack = new
    raise SimulationError(f"elasticity: the slack droppers did not settle in {max_iter} iterations")
