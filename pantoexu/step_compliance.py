"""The loads set from the Newton iterate, solved with the step's linear model.

The monolithic model sets two kinds of loads from the current Newton iterate: the
strip-wire contact forces and the compensating loads of the slack droppers. Exudyn's
Jacobian does not contain them, so applied plainly they would be a fixed-point
iteration that contracts only by ~0.1 per iteration (penalty and dropper stiffness
against the nodes' inertia at dt = 1 ms). Instead, given the loads z_a the iterate
responded to, every load is the solution of the step's linear model

    gap_j(z) = gap_j(q) + sum_k C_jk (z_k - z_a,k)              contact j: F_j = K max(0, -gap_j)
    f_i(z)   = f_i(q)   + k_e,i sum_k C_ik (z_k - z_a,k)        slack dropper i

with C the compliances [m/N] between the loads within one Newmark step: C = B^T S^-1 B
(S the catenary's iteration matrix K + gamma/(beta h) C + M/(beta h^2), droppers taut;
B the loads' unit vectors) plus the head's compliance between contacts (they push the
same head). k_e = k (1 + beta_R gamma / (beta h)) is the dropper's stiffness within a
step, elastic plus Rayleigh viscous. Solving the contacts and the droppers together
matters: a slack dropper next to the contact changes its gap, and solved one at a time
each correction spoils the other's (notes/performance.md).

The slack set is part of the solve, like the contacts' active set: besides the slack
droppers the caller passes taut ones that may slacken in this step (its candidates, no
load while taut); a dropper turns slack when f_i(z) < -tol, a slack one taut when
f_i(z) > tol (the post-Newton rule, which still checks the converged state). So a step
that changes the slack set is not taken twice.

In the first iteration of a step the iterate (Exudyn's predictor) has not yet responded
to any load: there the catenary's share of the Newton step it will take, S^-1 r with r
its residual at the predictor, enters the gaps and dropper elongations (y_j^T r with
y_j = S^-1 b_j), and the caller adds the pantograph's share. With this prediction the
loads are right from the first iteration and most steps converge after one solve
(two residuals).

Within one step S is dominated by the mass term M/(beta h^2): the response y = S^-1 b
to a point load decays to 1e-12 of its peak within ~25 m of the load at dt = 1 ms. So
every influence is solved on a patch of the catenary around its load (grown until the
response at the patch edge is below a tolerance of its peak: options.StepSolveOptions),
and y^T r needs r only on the patch. The loads' values are then right to about that
tolerance; Exudyn's residual check
decides convergence on the whole system, so this changes iteration counts, not the
converged state beyond Newton's tolerance. A tolerance of 1e-6 (reach ~15 m for a contact
element at 1.25 ms) takes the same residuals per step as 1e-9 (~30 m) on the four
curve-insertion cases, every statistic the same to four decimals, the force within
3.1e-4 N, at two-thirds of the influences' cost (notes/performance.md).

Units: N, m; vectors in the catenary's free-DOF numbering and nodal frames (catenary.frames:
the monolithic model's coordinates).
"""
from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numba import njit
from scipy.sparse.linalg import splu

from .banded import BandCholesky, NotBanded
from .catenary.assemble import node_dofs
from .catenary.frames import ModelCatenary, element_to_nodal
from .contact import WireGeometry, nodal_load_basis, shape_basis
from .laws.dropper import is_slack_after
from .laws.penalty import is_active
from .options import StepSolveOptions
from .pantographs import Pantograph

_ONE = np.ones(1)  # the unit load of a dropper's influence


class Recent(OrderedDict):
    """The last `size` items made on demand, by key (least recently used dropped first)."""

    def __init__(self, size: int):
        super().__init__()
        self.size = size

    def get_or_make(self, key, make):
        item = self.get(key)
        if item is None:
            item = self[key] = make()
            if len(self) > self.size:
                self.popitem(last=False)
        else:
            self.move_to_end(key)
        return item


class Patch:
    """The catenary's DOFs within `radius` [m] of `centre` and the factorisation of their
    block of S (the rest held fixed): a band Cholesky (banded.BandCholesky), or SuperLU's LU
    where the block is not narrow-banded; both have solve(B)."""

    def __init__(self, sc: "StepCompliance", centre: np.ndarray, radius: float):
        dist = np.sqrt(((sc.dof_xyz - centre) ** 2).sum(axis=1))
        self.centre = centre
        self.rows = np.flatnonzero(dist <= radius)
        self.whole = len(self.rows) == sc.n
        self.edge = dist[self.rows] > radius - sc.options.edge_m
        # S is symmetric positive definite and, with the rows taken along the line, narrow
        # banded: a band Cholesky takes a tenth of SuperLU's time at this size
        try:
            self.factor = BandCholesky.of_block(sc.S, self.rows, _along_line(sc.dof_xyz[self.rows], centre))
        except NotBanded:  # diagonal pivots are stable for S, with a third less fill than partial pivoting
            self.factor = splu(sc.S[self.rows][:, self.rows].tocsc(), diag_pivot_thresh=0.0)


def _along_line(xyz: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """The order of points xyz (n, 3) [m] along the patch's main axis in plan (the
    principal axis of their spread about centre): along the catenary, which keeps the
    step matrix's band narrow. Points at one place (a node's DOFs) keep their order."""
    d = xyz[:, :2] - centre[:2]
    axis = np.linalg.eigh(d.T @ d)[1][:, -1]
    return np.argsort(d @ axis, kind="stable")


@dataclass
class Influence:
    """S^-1 of a few unit loads, kept on the rows where it is not negligible (zero beyond).

    rows (r,): sorted free-DOF positions; X (r, k): the responses there; own (k, k):
    their values at the loads' own DOFs (the loads' compliances); KCM: those rows of
    [K C M] (r, 3n) as CSR arrays (indptr, indices, data), f0 (r,): of the constant
    load, for residuals. A condensed influence holds G (k, c) = X^T KCM in its non-zero
    columns `cols` (c,) of [q, v, a] and g0 = X^T f0 instead (see condensed)."""

    rows: np.ndarray
    X: np.ndarray
    own: np.ndarray
    KCM: tuple[np.ndarray, np.ndarray, np.ndarray] | None
    f0: np.ndarray | None
    cols: np.ndarray | None = None
    G: np.ndarray | None = None
    g0: np.ndarray | None = None

    def values(self, x: np.ndarray, at: np.ndarray) -> np.ndarray:
        """Response combination X @ x at free-DOF positions `at` (-1 or not kept: 0)."""
        return _values_at(self.rows, self.X, x, at)

    def project(self, x: np.ndarray, qva: tuple[np.ndarray, np.ndarray, np.ndarray]) -> float:
        """(X x)^T (f0 - [K C M] [q; v; a]): the residual [N] of the catenary's state
        qva = (q, v, a) (free DOFs) seen by the response X x."""
        q, v, a = qva
        if self.G is not None:
            return _condensed_seen(self.G, self.g0, self.cols, x, q, v, a)
        return _residual_seen(self.X, x, self.f0, *self.KCM, q, v, a)

    def condensed(self, n_cols: int) -> "Influence":
        """The same influence with X^T [K C M] formed once: for a single load that stays
        in the solve for many steps (a slack dropper; a contact element is crossed in
        ~10 steps, fewer than forming it costs), project() then touches k rows, not r.
        n_cols: the columns of [K C M] (3 n)."""
        indptr, indices, data = self.KCM
        G = sp.csr_matrix((data, indices, indptr), shape=(len(self.rows), n_cols)).T @ self.X
        cols = np.flatnonzero(np.bincount(indices, minlength=n_cols))
        return Influence(self.rows, self.X, self.own, None, None, cols, np.ascontiguousarray(G[cols].T),
                         self.X.T @ self.f0)


@dataclass
class ElementLoad:
    """The six shape-function loads W (12, 6) of one contact element (contact.nodal_load_basis),
    its DOFs' free positions `dofs` (12,) (-1: fixed), and their influence."""

    dofs: np.ndarray
    W: np.ndarray
    influence: Influence


@dataclass
class ContactLoad:
    """One contact in the step solve: gap of the iterate [m], applied force [N], element, position."""

    gap_m: float
    applied_N: float
    element: ElementLoad
    xi: float
    pantograph: int = 0  # whose head it pushes (contacts of one head are coupled through it)
    strip: int = 0  # which of that head's strips


@dataclass
class DropperLoads:
    """The droppers in the step solve: their forces in the iterate f(q) [N], the loads the
    iterate responded to [N], step stiffnesses k_e [N/m], indices and their (CW z, MW z)
    DOFs (mesh numbering), and whether each is slack now (its compensating load an
    unknown) or taut (a candidate that may slacken in this step: no load)."""

    f_q: np.ndarray
    applied: np.ndarray
    k_e: np.ndarray
    index: np.ndarray
    dofs: np.ndarray
    slack: np.ndarray


class StepCompliance:
    """The catenary's step matrix, local influences of the loads, and their coupled solve."""

    def __init__(self, model_catenary: ModelCatenary, pantographs, h: float, beta: float, gamma: float,
                 reach: dict | None = None, options: StepSolveOptions | None = None):
        """model_catenary: the catenary in the monolithic model's coordinates (nodal frames); pantographs:
        the pantograph (pantographs.Pantograph), or a train's (a sequence, as ContactLoad.pantograph
        numbers them); reach:
        the patches' reach [m] per kind of load found by an earlier model of the same
        catenary (a window's predecessor), instead of growing them from options.reach_m again;
        options: the patches' policy (pantoexu.options.StepSolveOptions)."""
        self.options = o = options if options is not None else StepSolveOptions()
        free = model_catenary.free
        self.frames = model_catenary.frames
        K, C, M = model_catenary.K, model_catenary.C, model_catenary.M
        self.S = (K + gamma / (beta * h) * C + M / (beta * h * h)).tocsr()
        self._KCM = [A.tocsr() for A in (K, C, M)]  # the rows of [K C M] are taken per influence
        self.f0 = model_catenary.f0
        self.n = len(free)
        self.pos = np.full(model_catenary.n_dofs, -1)
        self.pos[free] = np.arange(len(free))
        self.dof_xyz = model_catenary.xyz[free // 6]
        pantographs = (pantographs,) if isinstance(pantographs, Pantograph) else tuple(pantographs)
        # each head's strips' compliances within a step (S, S) [m/N]
        self.heads = [p.strip_step_compliance(h, beta, gamma) for p in pantographs]
        self._elements = Recent(o.elements_kept)
        self._droppers = Recent(o.droppers_kept)
        # per kind of load ("element", "dropper"): a dropper's response reaches about twice
        # as far as a contact element's, and a patch grown for it would slow every element's
        self._patches: dict[str, list[Patch]] = {"element": [], "dropper": []}
        self.reach = dict(reach) if reach is not None else {"element": o.reach_m, "dropper": o.reach_m}

    # ------------------------------------------------------------ influences
    def _influence(self, load_rows: np.ndarray, loads: np.ndarray, centre: np.ndarray, kind: str) -> Influence:
        """S^-1 of the loads (columns of `loads` on free rows `load_rows`) on a patch
        around `centre` [m]; the patches of this kind of load grow until the response at
        their edge is below options.tol of the peak (or a patch is the whole catenary)."""
        o = self.options
        patches = self._patches[kind]
        while True:
            patch = next((pt for pt in patches if math.dist(pt.centre, centre) <= o.margin_m), None)
            if patch is None:
                patch = Patch(self, centre, self.reach[kind] + o.margin_m)
                patches.insert(0, patch)
                del patches[o.patches_kept:]
            at = np.searchsorted(patch.rows, load_rows)
            B = np.zeros((len(patch.rows), loads.shape[1]))
            B[at] = loads
            X = patch.factor.solve(B)
            keep, at_edge = _kept_rows(X, patch.edge, o.tol)
            if patch.whole or not at_edge:
                rows = patch.rows[keep]
                own = loads.T @ X[at]
                K, C, M = self._KCM
                KCM = _kcm_rows(K.indptr, K.indices, K.data, C.indptr, C.indices, C.data, M.indptr, M.indices,
                                M.data, rows)
                return Influence(rows, X[keep], own, KCM, self.f0[rows])
            self.reach[kind] *= 1.5
            patches.clear()

    def element(self, w_i: int, wire: WireGeometry, e: int, zeta: np.ndarray) -> ElementLoad:
        """Loads and influence of element e of contact wire w_i (solved the first time;
        the last options.elements_kept are kept). zeta: the strip normal, which turns only slowly
        along the track."""
        def make() -> ElementLoad:
            dofs = self.pos[node_dofs(wire.nodes[e:e + 2]).ravel()]
            keep = dofs >= 0
            W = element_to_nodal(self.frames.blocks(wire.nodes[e:e + 2]), nodal_load_basis(wire, e, zeta))
            return ElementLoad(dofs, W, self._influence(dofs[keep], W[keep], 0.5 * (wire.x0[e] + wire.x0[e + 1]),
                                                        "element"))
        return self._elements.get_or_make((w_i, e), make)

    def dropper(self, d: int, dofs: np.ndarray) -> Influence:
        """Influence of dropper d's load direction e_d = e_MW,z - e_CW,z, `dofs` = (CW z,
        MW z) (solved the first time; the last options.droppers_kept are kept)."""
        def make() -> Influence:
            rows = self.pos[dofs]
            keep = rows >= 0
            signs = np.array([[-1.0], [1.0]])[keep]
            return self._influence(rows[keep], signs, self.dof_xyz[rows[keep]].mean(axis=0),
                                   "dropper").condensed(3 * self.n)
        return self._droppers.get_or_make(d, make)

    # ------------------------------------------------------------------ solve
    def solve(self, contacts: list[ContactLoad], droppers: DropperLoads, stiffness: float, slack_tol: float,
              predictor: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Contact forces (m,), the droppers' loads (p,) [N] and which of them are slack at
        the end of the step (p,), from the step's linear model.

        Contacts follow the penalty law F = K max(0, -gap); a dropper is slack while its
        force stays below slack_tol and turns slack below -slack_tol (the post-Newton
        rule), a slack one carrying its force as its compensating load; both sets are
        iterated until consistent. See the module docstring for the equations.
        predictor: the catenary's (q, v, a) (free DOFs) at a predictor that has not
        responded to its loads, with the contacts' applied_N 0 and their gap_m including
        the head's share of the step; None for an iterate that has responded."""
        m, p = len(contacts), len(droppers.index)
        phi = [shape_basis(c.xi) for c in contacts]
        x = [self.dropper(d, dofs) for d, dofs in zip(droppers.index.tolist(), droppers.dofs)]
        ends = self.pos[droppers.dofs].ravel()  # free positions of each dropper's CW z, MW z

        def at_droppers(infl: Influence, comb: np.ndarray) -> np.ndarray:
            """The response X comb along each slack dropper, MW z - CW z (p,)."""
            u = infl.values(comb, ends)
            return u[1::2] - u[0::2]

        C = np.empty((m + p, m + p))
        for k, ck in enumerate(contacts):
            infl = ck.element.influence
            for j, cj in enumerate(contacts):
                head = self.heads[ck.pantograph][cj.strip, ck.strip] if cj.pantograph == ck.pantograph else 0.0
                if j == k:  # phi^T (W^T S^-1 W) phi
                    C[k, k] = phi[k] @ infl.own @ phi[k] + head
                else:
                    C[j, k] = (cj.element.W @ phi[j]) @ infl.values(phi[k], cj.element.dofs) + head
            if p:
                C[m:, k] = C[k, m:] = at_droppers(infl, phi[k])
        for i in range(p):
            C[m:, m + i] = at_droppers(x[i], _ONE)
        z_a = np.concatenate([[c.applied_N for c in contacts], droppers.applied])
        gap_q = np.array([c.gap_m for c in contacts])
        f_q = droppers.f_q
        if predictor is not None:
            # the catenary's own Newton step y^T r, r with the droppers' applied loads
            seen = np.array([c.element.influence.project(ph, predictor) for c, ph in zip(contacts, phi)]
                            + [xi.project(_ONE, predictor) for xi in x])
            seen += C[:, m:] @ droppers.applied
            gap_q = gap_q + seen[:m]
            f_q = f_q + droppers.k_e * seen[m:]
        z, slack = _coupled_loads(C, z_a, gap_q, f_q, droppers.applied, droppers.k_e, m, stiffness,
                                  droppers.slack, slack_tol)
        return np.maximum(z[:m], 0.0), z[m:], slack


# ------------------------------------------------------------------ compiled kernels
# The step solve runs once or twice per step on a handful of loads: in numpy each of
# these small products cost 5-30 us of call overhead, more than their arithmetic.

@njit(cache=True)
def _values_at(rows, X, x, at):
    """(X @ x)[i] where rows[i] == at[j], for each j (0 where at[j] is -1 or not a row)."""
    out = np.zeros(len(at))
    for j in range(len(at)):
        i = np.searchsorted(rows, at[j])
        if at[j] >= 0 and i < len(rows) and rows[i] == at[j]:
            s = 0.0
            for c in range(X.shape[1]):
                s += X[i, c] * x[c]
            out[j] = s
    return out


@njit(cache=True)
def _residual_seen(X, x, f0, indptr, indices, data, q, v, a):
    """(X x)^T (f0 - KCM [q; v; a]), KCM given by its CSR arrays (rows of X)."""
    n = q.shape[0]
    s = 0.0
    for i in range(X.shape[0]):
        y = 0.0
        for c in range(X.shape[1]):
            y += X[i, c] * x[c]
        r = f0[i]
        for k in range(indptr[i], indptr[i + 1]):
            col = indices[k]  # written out: a helper taking the arrays costs 20x here
            r -= data[k] * (q[col] if col < n else (v[col - n] if col < 2 * n else a[col - 2 * n]))
        s += y * r
    return s


@njit(cache=True)
def _condensed_seen(G, g0, cols, x, q, v, a):
    """x^T (g0 - G [q; v; a][cols])."""
    n = q.shape[0]
    s = 0.0
    for j in range(G.shape[0]):
        r = g0[j]
        for k in range(len(cols)):
            col = cols[k]
            r -= G[j, k] * (q[col] if col < n else (v[col - n] if col < 2 * n else a[col - 2 * n]))
        s += x[j] * r
    return s


@njit(cache=True)
def _small_solve(A, b):
    """x with A x = b, Gaussian elimination with partial pivoting (A is a few by a few:
    LAPACK's call costs more here)."""
    n = len(b)
    M = A.copy()
    x = b.copy()
    for c in range(n):
        p = c
        for r in range(c + 1, n):
            if abs(M[r, c]) > abs(M[p, c]):
                p = r
        if p != c:
            for k in range(n):
                M[c, k], M[p, k] = M[p, k], M[c, k]
            x[c], x[p] = x[p], x[c]
        for r in range(c + 1, n):
            f = M[r, c] / M[c, c]
            for k in range(c, n):
                M[r, k] -= f * M[c, k]
            x[r] -= f * x[c]
    for c in range(n - 1, -1, -1):
        s = x[c]
        for k in range(c + 1, n):
            s -= M[c, k] * x[k]
        x[c] = s / M[c, c]
    return x


@njit(cache=True)
def _coupled_loads(C, z_a, gap_q, f_q, applied, k_e, m, stiffness, slack, slack_tol):
    """The loads z (m contacts, then the droppers) of the step's linear model, given the
    compliances C, the applied loads z_a, the iterate's gaps gap_q and dropper forces f_q,
    and the droppers' slack set at the start (slack, (p,)); returns z and the slack set.

    Slack dropper: (I - k_e C_dd) dz - k_e C_dc dF = f(q) - f_a (its load is its force);
    taut: no load. Contacts: active dF/K + C_c. dz = -gap(q) - F_a/K, inactive dF = -F_a.
    Both sets are iterated until consistent: a contact is active while it presses
    (F > 0) or penetrates (laws.penalty: its compliance 1/K while active); a dropper's
    state follows laws.dropper.is_slack_after."""
    n = C.shape[0]
    slack = slack.copy()
    if n == 0:
        return z_a.copy(), slack
    A = np.zeros((n, n))
    rhs = np.zeros(n)
    active = np.empty(m, np.bool_)
    for j in range(m):
        g = gap_q[j]
        for k in range(m):
            g -= C[j, k] * z_a[k]
        active[j] = is_active(g)
    z = z_a.copy()
    for _ in range(2 * n + 1):
        for j in range(m):
            for k in range(n):
                A[j, k] = C[j, k] if active[j] else 0.0
            A[j, j] += 1.0 / stiffness if active[j] else 1.0
            rhs[j] = -gap_q[j] - z_a[j] / stiffness if active[j] else -z_a[j]
        for i in range(m, n):
            for k in range(n):
                A[i, k] = -k_e[i - m] * C[i, k] if slack[i - m] else 0.0
            A[i, i] += 1.0
            rhs[i] = f_q[i - m] - applied[i - m] if slack[i - m] else -z_a[i]
        dz = _small_solve(A, rhs)
        z = z_a + dz
        same = True
        for j in range(m):
            g = gap_q[j]
            for k in range(n):
                g += C[j, k] * dz[k]
            now = z[j] > 0.0 if active[j] else is_active(g)
            same = same and now == active[j]
            active[j] = now
        for i in range(m, n):
            force = f_q[i - m]
            for k in range(n):
                force += k_e[i - m] * C[i, k] * dz[k]
            now = is_slack_after(force, slack[i - m], slack_tol)
            same = same and now == slack[i - m]
            slack[i - m] = now
        if same:
            break
    return z, slack


@njit(cache=True)
def _kept_rows(X, edge, tol):
    """The rows where some response of X exceeds tol times the largest, and whether one
    of the rows flagged `edge` does (the patch is then too small)."""
    peak = 0.0
    mag = np.zeros(X.shape[0])
    for i in range(X.shape[0]):
        for c in range(X.shape[1]):
            mag[i] = max(mag[i], abs(X[i, c]))
        peak = max(peak, mag[i])
    keep = mag > tol * peak
    at_edge = False
    for i in range(X.shape[0]):
        at_edge = at_edge or (edge[i] and keep[i])
    return keep, at_edge


@njit(cache=True)
def _kcm_rows(k_ptr, k_ix, k_x, c_ptr, c_ix, c_x, m_ptr, m_ix, m_x, rows):
    """The CSR arrays (indptr, indices, data) of the rows `rows` of [K C M] (n, 3n), from
    the CSR arrays of K, C and M (n, n): each row K's entries, then C's (columns + n), then
    M's (columns + 2n), as scipy's hstack orders them (without forming [K C M] whole)."""
    n = len(k_ptr) - 1
    ip = np.zeros(len(rows) + 1, np.int64)
    for i in range(len(rows)):
        r = rows[i]
        ip[i + 1] = ip[i] + (k_ptr[r + 1] - k_ptr[r]) + (c_ptr[r + 1] - c_ptr[r]) + (m_ptr[r + 1] - m_ptr[r])
    ix = np.empty(ip[-1], np.int64)
    dx = np.empty(ip[-1])
    for i in range(len(rows)):
        at = _copy_row(k_ptr, k_ix, k_x, rows[i], 0, ix, dx, ip[i])
        at = _copy_row(c_ptr, c_ix, c_x, rows[i], n, ix, dx, at)
        _copy_row(m_ptr, m_ix, m_x, rows[i], 2 * n, ix, dx, at)
    return ip, ix, dx


@njit(cache=True)
def _copy_row(ptr, idx, x, r, shift, ix, dx, at):
    """Row r of a CSR matrix into ix, dx from position `at`, its columns shifted by `shift`;
    returns the position after it."""
    for k in range(ptr[r], ptr[r + 1]):
        ix[at] = idx[k] + shift
        dx[at] = x[k]
        at += 1
    return at
