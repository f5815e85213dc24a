"""Strip-wire penalty contact geometry (method.md 8), shared maths of both solvers.

Per contact wire: find the element whose xy projection crosses the strip's; evaluate
the displaced wire point with the beam shape functions (linear axially, Hermite
transversely); signed gap along the strip normal; force K max(0, -g).

Written with plain floats and small numpy arrays: this runs inside every residual.
"""
from __future__ import annotations

from dataclasses import dataclass
from math import sqrt

import numpy as np


class Dewirement(RuntimeError):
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


def hermite(xi: float):
    x2, x3 = xi * xi, xi * xi * xi
    return 1 - 3 * x2 + 2 * x3, xi - 2 * x2 + x3, 3 * x2 - 2 * x3, -x2 + x3


def crossing(wire: WireGeometry, nodal, ra: np.ndarray, rb: np.ndarray, start: int):
    """Element e and (xi, mu) where the strip a-b crosses the wire in the xy plane.

    nodal(k) -> (6,): displacement and rotation of wire node k (global). mu is the
    distance from a along the strip's xy projection. Searches outwards from `start`.
    Returns (e, xi, mu, lw, u_e, u_e1), lw the strip's length in xy and u_e, u_e1 the
    nodal values of the element's nodes, or None off the wire's ends.
    """
    ax, ay = float(ra[0]), float(ra[1])
    wx, wy = float(rb[0]) - ax, float(rb[1]) - ay
    lw = sqrt(wx * wx + wy * wy)
    wx, wy = wx / lw, wy / lw
    x0 = wire.x0
    n_el = len(wire.L)
    e = min(max(start, 0), n_el - 1)
    for _ in range(n_el):
        ui, uj = nodal(e), nodal(e + 1)
        pix, piy = x0[e, 0] + ui[0], x0[e, 1] + ui[1]
        ux, uy = x0[e + 1, 0] + uj[0] - pix, x0[e + 1, 1] + uj[1] - piy
        lu = sqrt(ux * ux + uy * uy)
        ux, uy = ux / lu, uy / lu
        # pi + u lam = ra + w mu  (xy)
        det = -ux * wy + uy * wx
        bx, by = ax - pix, ay - piy
        lam = (-bx * wy + by * wx) / det
        mu = (ux * by - uy * bx) / det
        xi = float(lam / lu)
        if xi < 0.0:
            if e == 0:
                return None
            e -= 1
        elif xi > 1.0:
            if e == n_el - 1:
                return None
            e += 1
        else:
            return e, xi, float(mu), lw, ui, uj
    return None


def contact(wire: WireGeometry, nodal, ra: np.ndarray, rb: np.ndarray,
            zeta: np.ndarray, K: float, r_wire: float, start: int, loads: bool = True) -> ContactPoint | None:
    """Contact of the strip a-b (normal zeta) with one wire.

    nodal(k) -> (6,): displacement and rotation of wire node k (global). Returns None
    if the strip's projection does not cross this wire (off its ends). A wire crossing
    the strip's line beyond the strip ends carries no force (on_strip False); whether
    that is a dewirement is for :func:`check_strip` to judge. loads=False leaves
    node_forces None (for a caller that sets the force itself).
    """
    hit = crossing(wire, nodal, ra, rb, start)
    if hit is None:
        return None
    e, xi, mu, lw, q1, q2 = hit
    on_strip = 0.0 <= mu <= lw
    R, L = wire.R[e], float(wire.L[e])
    # local displacements d and rotations t of both nodes: rows d1, t1, d2, t2
    (d1x, d1y, d1z), (_, t1y, t1z), (d2x, d2y, d2z), (_, t2y, t2z) = \
        (R @ np.concatenate([q1, q2]).reshape(4, 3).T).T.tolist()
    h1, h2, h3, h4 = hermite(xi)
    loc = ((1 - xi) * d1x + xi * d2x,
           h1 * d1y + h2 * L * t1z + h3 * d2y + h4 * L * t2z,
           h1 * d1z - h2 * L * t1y + h3 * d2z - h4 * L * t2y)
    # plain floats from here: the wire point c, the strip's line a-b, its point d below c
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R.tolist()
    (pix, piy, piz), (pjx, pjy, pjz) = wire.x0[e:e + 2].tolist()
    cx = pix + xi * (pjx - pix) + loc[0] * r00 + loc[1] * r10 + loc[2] * r20
    cy = piy + xi * (pjy - piy) + loc[0] * r01 + loc[1] * r11 + loc[2] * r21
    cz = piz + xi * (pjz - piz) + loc[0] * r02 + loc[1] * r12 + loc[2] * r22
    (ax, ay, az), (bx, by, bz), (zx, zy, zz) = ra.tolist(), rb.tolist(), zeta.tolist()
    ux, uy, uz = bx - ax, by - ay, bz - az
    norm = sqrt(ux * ux + uy * uy + uz * uz)
    ux, uy, uz = ux / norm, uy / norm, uz / norm
    along = ux * (cx - ax) + uy * (cy - ay) + uz * (cz - az)
    dx, dy, dz = ax + along * ux, ay + along * uy, az + along * uz
    gap = (cx - dx) * zx + (cy - dy) * zy + (cz - dz) * zz - r_wire
    f = K * -gap if gap < 0.0 and on_strip else 0.0
    lateral = along - 0.5 * norm  # from the strip's centre
    return ContactPoint(e, xi, lateral, gap, f, np.array([dx, dy, dz]),
                        nodal_load(wire, e, xi, f * zeta) if loads else None, on_strip)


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
