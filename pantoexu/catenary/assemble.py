"""Vectorised sparse assembly of the catenary's M, K and constant loads (method.md 4).

Each element kind gives a stack of element matrices and the global DOFs they act on;
one COO scatter per kind builds the scipy.sparse matrix. Global DOF of node k,
component j: 6 k + j.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..case import Case
from ..constants import G
from ..laws import dropper as dropper_law
from .beam import bar_matrices, beam_local, local_axes, rotate
from .line_parts import point_mass_nodes, with_line_parts
from .mesh import CW, MW, SW, Mesh, horizontal_tangent, wire_of
from .stitch import messenger_tension
from .tensioning import device_blocks, midpoint_anchor_blocks



def scatter(mats: np.ndarray, dofs: np.ndarray, n: int) -> sp.csr_matrix:
    """Sum element matrices (E, m, m) acting on DOFs (E, m) into an n x n CSR matrix."""
    m = dofs.shape[1]
    rows = np.repeat(dofs, m, axis=1).ravel()
    cols = np.tile(dofs, (1, m)).ravel()
    return sp.coo_matrix((mats.ravel(), (rows, cols)), shape=(n, n)).tocsr()


def node_dofs(nodes: np.ndarray, comps=range(6)) -> np.ndarray:
    """(E, k) node indices -> (E, k * len(comps)) DOF indices."""
    comps = np.asarray(list(comps))
    nodes = np.asarray(nodes, int)
    per_row = int(np.prod(nodes.shape[1:], dtype=int)) * len(comps)  # explicit: no -1 for an empty list
    return (6 * nodes[..., None] + comps).reshape(len(nodes), per_row)


@dataclass(frozen=True)
class WireMatrices:
    M: sp.csr_matrix  # wires, clamps and dropper masses
    K: sp.csr_matrix  # wires: K_L + T K_G
    f_gravity: np.ndarray
    f_tension: np.ndarray  # the tension pre-stress loads F u_e at node i, -F u_e at node j


def beam_properties(case: Case, mesh: Mesh):
    """Per-beam section data (E,): EA, EI, GJ, rho_A, rho_Ip, r2, tension."""
    cols = []
    for kind in (CW, MW, SW):
        w = wire_of(case, kind)
        r2 = w.radius_m**2 / 2  # I_p / A of a solid round wire
        cols.append((w.EA_N, w.EI_Nm2, w.GJ_Nm2, w.mass_kg_per_m, w.mass_kg_per_m * r2, r2, w.tension_N))
    table = np.array(cols)[mesh.beam_kind]
    return table.T


def assemble_wires(case: Case, mesh: Mesh) -> WireMatrices:
    """Wire beams (stress-stiffened; worn stretches, insulators: catenary.line_parts), clamp
    masses, dropper masses and the point masses the wires carry, the stitch wires' ties to
    the messenger, the tensioning devices (catenary.tensioning); gravity and pre-stress."""
    n = mesh.n_dofs
    p1, p2 = mesh.xyz[mesh.beam_nodes[:, 0]], mesh.xyz[mesh.beam_nodes[:, 1]]
    R, L = local_axes(p1, p2)
    EA, EI, GJ, rhoA, rhoIp, r2, T = with_line_parts(case, mesh, beam_properties(case, mesh))
    T = messenger_tension(case, mesh, T)
    KL, KG, Ml = beam_local(L, EA, EI, GJ, rhoA, rhoIp, r2)
    dofs = node_dofs(mesh.beam_nodes)
    K = scatter(rotate(KL + T[:, None, None] * KG, R), dofs, n)
    M = scatter(rotate(Ml, R), dofs, n)
    # dropper masses: consistent bar mass on the translations of both ends
    dn = mesh.dropper_nodes
    e = mesh.xyz[dn[:, 1]] - mesh.xyz[dn[:, 0]]
    Ld = np.linalg.norm(e, axis=1)
    _, Md = bar_matrices(e / Ld[:, None], Ld, np.ones_like(Ld), np.zeros_like(Ld),
                         case.catenary.droppers.mass_kg_per_m * Ld)
    M = M + scatter(Md, node_dofs(dn, range(3)), n)
    lump = np.zeros(n)
    carried, carried_kg = point_mass_nodes(case, mesh)  # isotropic, as the clamps: any nodal frame
    for j in range(3):
        np.add.at(lump, 6 * mesh.lumped_nodes + j, mesh.lumped_kg)
        np.add.at(lump, 6 * carried + j, carried_kg)
    M = (M + sp.diags(lump)).tocsr()
    if len(mesh.links):  # ties between coincident nodes: k (u_a - u_b)^2 / 2
        K = K + scatter(mesh.link_stiffness[:, None, None] * np.array([[1.0, -1.0], [-1.0, 1.0]]), mesh.links, n)
    g = np.zeros(n)
    g[2::6] = -G
    f_gravity = M @ g
    # balance weights, spring tensioners (catenary.tensioning): a weight's gravity is its
    # pull, the tension, not a load through its inertia
    anchors, K_dev, M_dev = device_blocks(case, mesh)
    if len(anchors):
        dofs = node_dofs(anchors, range(3))
        K, M = (K + scatter(K_dev, dofs, n)).tocsr(), (M + scatter(M_dev, dofs, n)).tocsr()
    held, K_mid = midpoint_anchor_blocks(case, mesh)
    if len(held):
        K = (K + scatter(K_mid, node_dofs(held, range(3)), n)).tocsr()
    f_tension = np.zeros(n)
    u = R[:, 0, :]  # unit axes
    for j in range(3):
        np.add.at(f_tension, 6 * mesh.beam_nodes[:, 0] + j, T * u[:, j])
        np.add.at(f_tension, 6 * mesh.beam_nodes[:, 1] + j, -T * u[:, j])
    f_tension[node_dofs(anchors, range(3)).ravel()] = 0.0  # a device's pull balances the tension's load
    return WireMatrices(M, K, f_gravity, f_tension)


@dataclass(frozen=True)
class Droppers:
    """Tension-only droppers, linearised about the mesh: axial force N = N0 + k B u
    (the law: pantoexu.laws.dropper).

    B (D, n) sparse: row d holds -e at the CW node and +e at the MW node (e the unit
    axis from CW to MW), so B u is the elongation. N0 = EA (l - l0) / l0 with l the mesh
    length and l0 the unstressed length; k = EA / l0. The dropper's contribution to
    K u = f is k B^T B u on the left and -N0 B^T on the right.
    """

    B: sp.csr_matrix
    length_m: np.ndarray  # mesh length l
    EA_N: float

    def k(self, l0: np.ndarray) -> np.ndarray:
        return dropper_law.stiffness_N_per_m(self.EA_N, l0)

    def N0(self, l0: np.ndarray) -> np.ndarray:
        return dropper_law.pretension_N(self.EA_N, self.length_m, l0)

    def stiffness(self, l0: np.ndarray, active: np.ndarray) -> sp.csr_matrix:
        w = np.where(active, self.k(l0), 0.0)
        return (self.B.T @ sp.diags(w) @ self.B).tocsr()

    def load(self, l0: np.ndarray, active: np.ndarray) -> np.ndarray:
        return -self.B.T @ np.where(active, self.N0(l0), 0.0)

    def axial_force(self, u: np.ndarray, l0: np.ndarray) -> np.ndarray:
        """N if the dropper were taut (positive: tension)."""
        return dropper_law.axial_force(self.N0(l0), self.k(l0), self.B @ u)


def droppers(case: Case, mesh: Mesh) -> Droppers:
    dn = mesh.dropper_nodes
    e = mesh.xyz[dn[:, 1]] - mesh.xyz[dn[:, 0]]
    L = np.linalg.norm(e, axis=1)
    e /= L[:, None]
    D = len(dn)
    rows = np.repeat(np.arange(D), 6)
    cols = node_dofs(dn, range(3)).ravel()
    vals = np.hstack([-e, e]).ravel()
    B = sp.csr_matrix((vals, (rows, cols)), shape=(D, mesh.n_dofs))
    return Droppers(B, L, case.catenary.droppers.EA_N)


@dataclass(frozen=True)
class HingeSupports:
    """What holds the steady arms' hinges, in global axes: stiffness K (A, 3, 3) [N/m],
    damping C (A, 3, 3) [N s/m] and the mass moving with each hinge besides the arm,
    mass_kg (A,) [kg]."""

    K: np.ndarray
    C: np.ndarray
    mass_kg: np.ndarray


def ground_bars(nodes: np.ndarray, e: np.ndarray, L: np.ndarray, EA: float, F: np.ndarray,
                mass: float, n: int, support: HingeSupports | None = None
                ) -> tuple[sp.csr_matrix, sp.csr_matrix, sp.csr_matrix]:
    """Bars from wire nodes to their hinges (steady arms): K, M and C on the node
    translations. support: each hinge held by a spring-damper with a mass, in series with
    its bar; None: the hinges fixed (C is then zero).

    The hinge has no DOFs of its own: it is condensed out statically (Guyan). Its
    displacement follows the node's, u_h = T u with T = (K_a + K_s)^-1 K_a, K_a the bar's
    3 x 3 stiffness. That is exact for the stiffness (K_a (K_a + K_s)^-1 K_s, the two in
    series) and adds T^T C_s T and the hinge's inertia (the bar's consistent mass between
    node and hinge, and the support's mass) to the node. The mass and damping are right
    below the hinge's own frequencies, sqrt(eig(K_a + K_s) / m): along a stiff arm far
    above 20 Hz; across it the hinge's mode is lower but the node drives it only by
    T ~ (F/L) / K_s, a few per cent.
    """
    K, M = bar_matrices(e, L, np.full(len(L), EA), F, np.full(len(L), mass))
    Ka, Mn = K[:, :3, :3], M[:, :3, :3]
    dofs = node_dofs(nodes[:, None], range(3))
    if support is None:
        return scatter(Ka, dofs, n), scatter(Mn, dofs, n), sp.csr_matrix((n, n))
    T = np.linalg.solve(Ka + support.K, Ka)
    Tt = np.swapaxes(T, 1, 2)
    m_nh = M[:, :3, 3:]  # the bar's mass coupling node and hinge (m/6) I
    m_hh = M[:, 3:, 3:] + support.mass_kg[:, None, None] * np.eye(3)
    M_node = Mn + m_nh @ T + Tt @ np.swapaxes(m_nh, 1, 2) + Tt @ m_hh @ T
    return (scatter(series_stiffness(Ka, support.K), dofs, n), scatter(M_node, dofs, n),
            scatter(Tt @ support.C @ T, dofs, n))


def series_stiffness(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Two springs in series (..., 3, 3) [N/m]: a (a + b)^-1 b, the stiffness of a then b
    with the point between them free and massless (symmetric for symmetric a, b).

    >>> k = series_stiffness(np.eye(3)[None] * 2.0, np.eye(3)[None] * 2.0)
    >>> float(k[0, 0, 0]), float(k[0, 0, 1])
    (1.0, 0.0)
    """
    return a @ np.linalg.solve(a + b, b)


def ground_springs(nodes: np.ndarray, k: float, n: int) -> sp.csr_matrix:
    """Isotropic 3D springs k [N/m] from node translations to ground."""
    d = np.zeros(n)
    for j in range(3):
        d[6 * nodes + j] = k
    return sp.diags(d).tocsr()


def messenger_supports(case: Case, mesh: Mesh, nodes: np.ndarray, n: int) -> sp.csr_matrix:
    """The cantilevers' springs on the messenger at `nodes` (case.MessengerSupport): k in
    every direction, but k_along along the wire's horizontal direction where the case gives it."""
    ms = case.catenary.messenger_support
    K = ground_springs(nodes, ms.stiffness_N_per_m, n)
    if ms.along_track_N_per_m is None or not len(nodes):
        return K
    a = horizontal_tangent(mesh, nodes)
    blocks = (ms.along_track_N_per_m - ms.stiffness_N_per_m) * np.einsum("ki,kj->kij", a, a)
    return (K + scatter(blocks, node_dofs(nodes, range(3)), n)).tocsr()


def prune(A, rtol: float = 1e-12):
    """A without the entries that are round-off: |A_ij| <= rtol sqrt(|A_ii A_jj|).

    Rotating element matrices to global axes leaves ~14 % of the entries at 1e-16 of
    their row's scale; they cost time in every product of the dynamic solvers
    (notes/performance.md) and carry nothing.
    """
    A = sp.csr_matrix(A)
    A.sum_duplicates()
    d = np.sqrt(np.abs(A.diagonal()))
    rows = np.repeat(np.arange(A.shape[0]), np.diff(A.indptr))
    keep = np.abs(A.data) > rtol * d[rows] * d[A.indices]
    indptr = np.concatenate([[0], np.cumsum(np.bincount(rows[keep], minlength=A.shape[0]))])
    return sp.csr_matrix((A.data[keep], A.indices[keep], indptr), shape=A.shape)
