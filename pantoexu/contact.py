"""Strip-wire penalty contact geometry (method.md 8), shared maths of both solvers.

Per contact wire: find the element whose xy projection crosses the strip's; evaluate
the displaced wire point with the beam shape functions (linear axially, Hermite
transversely); signed gap along the strip normal; the force from it is the penalty
law's (pantoexu.laws.penalty).

The search and the wire point are compiled with numba (`_wire_point`): they run in
every residual of the monolithic model, where the same code in Python took ~40 us a call.
"""
from __future__ import annotations

from dataclasses import dataclass
from math import sqrt

import numpy as np
from numba import njit

from .catenary.assemble import node_dofs
from .errors import SimulationError
from .laws import penalty


class Dewirement(SimulationError):
    """The contact wire left the strip."""


@dataclass(frozen=True)
class WireGeometry:
    """One contact wire's reference polyline and element frames.

    nodes: FE node indices in order; x0 (n, 3) reference positions; R (n-1, 3, 3)
    element rotation matrices (rows: local axes); L (n-1,) element lengths.
    """

    nodes: np.ndarray
    x0: np.ndarray
    R: np.ndarray
    L: np.ndarray


def wire_geometry(nodes: np.ndarray, xyz: np.ndarray) -> WireGeometry:
    from .catenary.beam import local_axes

    x0 = xyz[nodes]
    R, L = local_axes(x0[:-1], x0[1:])
    return WireGeometry(np.asarray(nodes), x0, R, L)


@dataclass
class ContactPoint:
    element: int  # element index along the wire
    xi: float  # position in the element, 0..1
    lateral_m: float  # position of d on the strip from its centre (along the strip axis)
    gap_m: float
    force_N: float  # normal force, >= 0 (0 off the strip)
    r_d: np.ndarray  # strip point (3,), on the strip's line (beyond its ends if off the strip)
    node_forces: np.ndarray | None  # (12,) generalized forces on the element's two nodes (global); None: not asked for
    on_strip: bool = True  # False: the wire crosses the strip's line beyond the strip ends

    def loaded(self, force_N: float, node_forces: np.ndarray) -> "ContactPoint":
        """The same point carrying another force (a solved one instead of the gap's penalty)."""
        return ContactPoint(self.element, self.xi, self.lateral_m, self.gap_m, force_N, self.r_d, node_forces,
                            self.on_strip)


@njit(cache=True)
def hermite(xi: float):
    """The beam's cubic shape functions at xi: N1, N2 (per unit length), N3, N4."""
    x2, x3 = xi * xi, xi * xi * xi
    return 1 - 3 * x2 + 2 * x3, xi - 2 * x2 + x3, 3 * x2 - 2 * x3, -x2 + x3


@dataclass(frozen=True)
class WireDofs:
    """Where one wire's nodal values are read from a coordinate vector q.

    Node k's six values (three displacements, three rotations) are q[index[k]], or
    held[k] where index is -1 (a DOF the model does not have), in the node's axes R[k]
    (rows: the axes, global components; catenary.frames). index (n, 6) int, held (n, 6),
    R (n, 3, 3).
    """

    index: np.ndarray
    held: np.ndarray
    R: np.ndarray


def global_dofs(wire: WireGeometry) -> WireDofs:
    """The wire's nodes in a mesh-numbered vector in global axes (a displacement u)."""
    n = len(wire.nodes)
    return WireDofs(node_dofs(np.asarray(wire.nodes, np.int64)), np.zeros((n, 6)),
                    np.tile(np.eye(3), (n, 1, 1)))


@njit(cache=True)
def _nodal(dofs_index, held, R, q, k, out):
    """Node k's six values in global axes into out (6,)."""
    loc = np.empty(6)
    for d in range(6):
        g = dofs_index[k, d]
        loc[d] = q[g] if g >= 0 else held[k, d]
    for b in range(2):
        for i in range(3):
            out[3 * b + i] = R[k, 0, i] * loc[3 * b] + R[k, 1, i] * loc[3 * b + 1] + R[k, 2, i] * loc[3 * b + 2]


@njit(cache=True)
def _crossing(x0, dofs_index, held, R, q, ra, rb, start, ui, uj):
    """Element e and (xi, mu) where the strip a-b crosses the wire in the xy plane,
    searched outwards from `start`; ui, uj (6,) receive the element's nodal values.
    mu: distance from a along the strip's xy projection, lw that projection's length.
    Returns (e, xi, mu, lw), e = -1 off the wire's ends."""
    ax, ay = ra[0], ra[1]
    wx, wy = rb[0] - ax, rb[1] - ay
    lw = sqrt(wx * wx + wy * wy)
    wx, wy = wx / lw, wy / lw
    n_el = x0.shape[0] - 1
    e = min(max(start, 0), n_el - 1)
    for _ in range(n_el):
        _nodal(dofs_index, held, R, q, e, ui)
        _nodal(dofs_index, held, R, q, e + 1, uj)
        pix, piy = x0[e, 0] + ui[0], x0[e, 1] + ui[1]
        ux, uy = x0[e + 1, 0] + uj[0] - pix, x0[e + 1, 1] + uj[1] - piy
        lu = sqrt(ux * ux + uy * uy)
        ux, uy = ux / lu, uy / lu
        # pi + u lam = ra + w mu  (xy)
        det = -ux * wy + uy * wx
        bx, by = ax - pix, ay - piy
        lam = (-bx * wy + by * wx) / det
        mu = (ux * by - uy * bx) / det
        xi = lam / lu
        if xi < 0.0:
            if e == 0:
                return -1, 0.0, 0.0, lw
            e -= 1
        elif xi > 1.0:
            if e == n_el - 1:
                return -1, 0.0, 0.0, lw
            e += 1
        else:
            return e, xi, mu, lw
    return -1, 0.0, 0.0, lw


@njit(cache=True)
def _wire_point(x0, Rw, L, dofs_index, held, R, q, ra, rb, zeta, r_wire, start):
    """The crossing (e, xi, mu, lw) and, there, the gap along zeta [m], the lateral
    position on the strip from its centre [m] and the strip point d below the wire
    point (3,). e = -1: the strip does not cross the wire."""
    ui, uj = np.empty(6), np.empty(6)
    d = np.zeros(3)
    e, xi, mu, lw = _crossing(x0, dofs_index, held, R, q, ra, rb, start, ui, uj)
    if e < 0:
        return e, xi, mu, lw, 0.0, 0.0, d
    # local displacements and rotations of both nodes
    loc = np.empty(12)
    for b in range(4):
        src = ui if b < 2 else uj
        o = 3 * (b % 2)
        for i in range(3):
            loc[3 * b + i] = Rw[e, i, 0] * src[o] + Rw[e, i, 1] * src[o + 1] + Rw[e, i, 2] * src[o + 2]
    h1, h2, h3, h4 = hermite(xi)
    Le = L[e]
    lx = (1 - xi) * loc[0] + xi * loc[6]
    ly = h1 * loc[1] + h2 * Le * loc[5] + h3 * loc[7] + h4 * Le * loc[11]
    lz = h1 * loc[2] - h2 * Le * loc[4] + h3 * loc[8] - h4 * Le * loc[10]
    c = np.empty(3)
    for i in range(3):
        c[i] = x0[e, i] + xi * (x0[e + 1, i] - x0[e, i]) + lx * Rw[e, 0, i] + ly * Rw[e, 1, i] + lz * Rw[e, 2, i]
    u = rb - ra
    norm = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
    u = u / norm
    along = u[0] * (c[0] - ra[0]) + u[1] * (c[1] - ra[1]) + u[2] * (c[2] - ra[2])
    d = ra + along * u
    gap = (c[0] - d[0]) * zeta[0] + (c[1] - d[1]) * zeta[1] + (c[2] - d[2]) * zeta[2] - r_wire
    return e, xi, mu, lw, gap, along - 0.5 * norm, d


def contact(wire: WireGeometry, dofs: WireDofs, q: np.ndarray, ra: np.ndarray, rb: np.ndarray,
            zeta: np.ndarray, K: float, r_wire: float, start: int, loads: bool = True) -> ContactPoint | None:
    """Contact of the strip a-b (normal zeta) with one wire, its nodal values read from q
    through `dofs`.

    Returns None if the strip's projection does not cross this wire (off its ends),
    searching from element `start`. A wire crossing the strip's line beyond the strip
    ends carries no force (on_strip False); whether that is a dewirement is for
    :func:`check_strip` to judge. loads=False leaves node_forces None (for a caller
    that sets the force itself).
    """
    e, xi, mu, lw, gap, lateral, d = _wire_point(wire.x0, wire.R, wire.L, dofs.index, dofs.held, dofs.R, q,
                                                 ra, rb, zeta, r_wire, start)
    if e < 0:
        return None
    on_strip = 0.0 <= mu <= lw
    f = penalty.force(gap, K) if on_strip else 0.0
    return ContactPoint(e, xi, lateral, gap, f, d, nodal_load(wire, e, xi, f * zeta) if loads else None, on_strip)


def check_strip(points: list, half_length_m: float) -> list:
    """The dewirement rule for one or several contact wires (overlaps); returns the
    wires' points on the strip.

    A run dewires when a wire crosses the strip's line beyond the strip ends at or below
    the strip's top (it would strike the horn), or when no wire crosses the strip at all.
    A wire beyond the strip ends but above it (the out-of-running wire of an overlap)
    is not a dewirement.
    """
    on = [p for p in points if p is not None and p.on_strip]
    for p in points:
        if p is not None and not p.on_strip and p.gap_m <= 0.0:
            raise Dewirement(f"a contact wire crosses the strip's line {p.lateral_m:+.3f} m from its centre, "
                             f"beyond the strip end (half length {half_length_m:.3f} m)")
    if not on:
        off = [p for p in points if p is not None]
        where = f" (nearest {min(abs(p.lateral_m) for p in off):.3f} m from its centre)" if off else ""
        raise Dewirement(f"no contact wire crosses the strip{where}; half length {half_length_m:.3f} m")
    return on


def nodal_load(wire: WireGeometry, e: int, xi: float, force: np.ndarray) -> np.ndarray:
    """Generalized forces N(xi)^T f (12,) on the two nodes of element e (global axes) of a
    point force `force` at xi: forces and moments of the beam shape functions."""
    R, L = wire.R[e], float(wire.L[e])
    h1, h2, h3, h4 = hermite(xi)
    fx, fy, fz = (R @ force).tolist()
    local = np.array([[(1 - xi) * fx, h1 * fy, h1 * fz],  # node 1 force, moment; node 2 force, moment
                      [0.0, -h2 * L * fz, h2 * L * fy],
                      [xi * fx, h3 * fy, h3 * fz],
                      [0.0, -h4 * L * fz, h4 * L * fy]])
    return (local @ R).ravel()


def nodal_load_basis(wire: WireGeometry, e: int, force: np.ndarray):
    """W (12, 6) with nodal_load(wire, e, xi, force) = W @ shape_basis(xi): the nodal
    load of a point force as a combination of the element's six shape functions."""
    R, L = wire.R[e], wire.L[e]
    fl = R @ force
    axial = R.T @ np.array([fl[0], 0.0, 0.0])
    trans = R.T @ np.array([0.0, fl[1], fl[2]])
    rot = R.T @ np.array([0.0, -L * fl[2], L * fl[1]])
    W = np.zeros((12, 6))
    W[0:3, 0], W[6:9, 1] = axial, axial  # (1 - xi), xi
    W[0:3, 2], W[3:6, 3] = trans, rot  # h1, h2
    W[6:9, 4], W[9:12, 5] = trans, rot  # h3, h4
    return W


def shape_basis(xi: float) -> np.ndarray:
    """[1 - xi, xi, h1, h2, h3, h4] at xi (the functions of nodal_load_basis)."""
    return np.array([1.0 - xi, xi, *hermite(xi)])
