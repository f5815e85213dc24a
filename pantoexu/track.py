"""Track geometry: centreline and moving frame at any arc length (method.md 1-2).

Frames: global x along the initial tangent, z up, y left. At arc length s [m] the track
frame A_t(s) = [xi, eta, zeta] has xi the tangent, eta lateral in the running surface
(left positive), zeta = xi x eta normal to it. Cant rotates the frame about xi by
phi = -sgn(kappa) asin(c / e), so that zeta leans towards the centre of the curve.

Heading psi, vertical slope theta and cant angle phi are tabulated at stations no more
than `station_m` apart (segment ends always included) and splined (C2); positions are
integrated from the splined tangent with 5-point Gauss-Legendre, so the frame and the
position stay consistent and have continuous first and second derivatives.

Example
-------
>>> import math
>>> from pantoexu.case import Segment, TrackSpec
>>> tr = Track.from_spec(TrackSpec(segments=(Segment("circular", 100.0, 1000.0, 0.0),)))
>>> x, y, z = tr.position(100.0)
>>> round(float(y), 6) == round(1000 * (1 - math.cos(0.1)), 6)
True
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from .case import Segment, TrackSpec

_GL_X, _GL_W = np.polynomial.legendre.leggauss(5)


def _stations(bounds: np.ndarray, station_m: float) -> np.ndarray:
    """Stations covering [bounds[0], bounds[-1]], including every bound."""
    parts = [np.linspace(a, b, max(2, int(np.ceil((b - a) / station_m)) + 1))[:-1]
             for a, b in zip(bounds[:-1], bounds[1:])]
    return np.concatenate(parts + [bounds[-1:]])


def _segment_stations(segments: tuple[Segment, ...], station_m: float):
    """Stations with curvature [1/m], cant [mm] and the sign of the curve each belongs to.

    Curvature and cant are piecewise linear in s (straight, clothoid, circular), so the
    trapezoidal integral of curvature on these stations is the exact heading.
    """
    bounds = np.concatenate([[0.0], np.cumsum([seg.length_m for seg in segments])])
    ends_k = np.array([0.0 if seg.kind == "straight" else 1.0 / seg.radius_m for seg in segments])
    ends_c = np.array([0.0 if seg.kind == "straight" else seg.cant_mm for seg in segments])
    s = _stations(bounds, station_m)
    k_start = np.concatenate([[0.0], ends_k[:-1]])
    c_start = np.concatenate([[0.0], ends_c[:-1]])
    idx = np.clip(np.searchsorted(bounds, s, side="right") - 1, 0, len(segments) - 1)
    frac = (s - bounds[idx]) / (bounds[idx + 1] - bounds[idx])
    kinds = np.array([seg.kind for seg in segments])[idx]
    lin = np.where(kinds == "clothoid", frac, 1.0)
    kappa = np.where(kinds == "straight", 0.0, k_start[idx] + lin * (ends_k[idx] - k_start[idx]))
    cant = np.where(kinds == "straight", 0.0, c_start[idx] + lin * (ends_c[idx] - c_start[idx]))
    # the sign of the curve a segment belongs to: a transition takes the curve it leads into
    seg_sign = np.sign(np.where(ends_k != 0, ends_k, k_start))
    return s, kappa, cant, seg_sign[idx]


def _fill_zero_signs(sign: np.ndarray) -> np.ndarray:
    """Replace zero signs by the sign of the nearest non-zero entry (ahead on ties)."""
    nz = np.flatnonzero(sign)
    if nz.size == 0:
        return np.ones_like(sign)
    i = np.arange(sign.size)
    ahead = nz[np.clip(np.searchsorted(nz, i), 0, nz.size - 1)]
    behind = nz[np.clip(np.searchsorted(nz, i, side="right") - 1, 0, nz.size - 1)]
    nearest = np.where(np.abs(ahead - i) <= np.abs(i - behind), ahead, behind)
    return np.where(sign != 0, sign, sign[nearest])


@dataclass(frozen=True)
class Track:
    """Reconstructed track. Build with :meth:`from_spec`; evaluate at any s in [0, length_m]."""

    s_m: np.ndarray  # stations [m]
    kappa_1pm: np.ndarray  # curvature at stations [1/m]
    cant_mm: np.ndarray
    curve_sign: np.ndarray  # sign of the curve each station belongs to (+1 left, -1 right)
    psi: CubicSpline  # heading [rad]
    theta: CubicSpline  # vertical slope [rad]
    phi: CubicSpline  # cant angle about xi [rad]
    r_stations: np.ndarray  # (n, 3) centreline positions at stations [m]

    @property
    def length_m(self) -> float:
        return float(self.s_m[-1])

    @classmethod
    def from_spec(cls, spec: TrackSpec, station_m: float = 0.5) -> "Track":
        if spec.table is not None:
            t = spec.table
            s0 = np.asarray(t.s_m) - t.s_m[0]
            s = _stations(s0, station_m)
            kappa = np.interp(s, s0, t.curvature_1pm)
            cant = np.interp(s, s0, t.cant_mm)
            z = CubicSpline(s0, t.z_m, bc_type="natural")(s)
            sign = np.sign(kappa)
        else:
            s, kappa, cant, sign = _segment_stations(spec.segments, station_m)
            z = None
        if spec.profile_s_m:
            z = CubicSpline(spec.profile_s_m, spec.profile_z_m, bc_type="natural")(s)
        sign = _fill_zero_signs(sign)
        psi = np.concatenate([[0.0], np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * np.diff(s))])
        if z is None:
            theta = np.zeros_like(s)
        else:
            theta = np.arcsin(np.clip(CubicSpline(s, z)(s, 1), -1, 1))
        phi = -sign * np.arcsin(np.clip(cant / 1000.0 / spec.rail_distance_m, -1, 1))
        psi_s, theta_s, phi_s = CubicSpline(s, psi), CubicSpline(s, theta), CubicSpline(s, phi)
        # positions at stations: Gauss-Legendre on each interval of the splined tangent
        a, b = s[:-1], s[1:]
        pts = 0.5 * (a + b)[:, None] + 0.5 * (b - a)[:, None] * _GL_X[None, :]
        tan = _tangent(psi_s(pts), theta_s(pts))
        incr = 0.5 * (b - a)[:, None] * np.einsum("ijk,j->ik", tan, _GL_W)
        r = np.vstack([np.zeros(3), np.cumsum(incr, axis=0)])
        if z is not None:
            r[:, 2] += z[0]
        return cls(s, kappa, cant, sign, psi_s, theta_s, phi_s, r)

    # -- evaluation -------------------------------------------------------------------
    def _check(self, s):
        s = np.asarray(s, dtype=float)
        if np.any(s < -1e-9) or np.any(s > self.length_m + 1e-9):
            raise ValueError(f"arc length outside the track [0, {self.length_m:g}] m: "
                             f"{s.min():g} .. {s.max():g}")
        return s

    def position(self, s) -> np.ndarray:
        """Centreline position [m] at arc length s (scalar or array) -> (..., 3)."""
        s = self._check(s)
        flat = np.atleast_1d(s).ravel()
        k = np.clip(np.searchsorted(self.s_m, flat, side="right") - 1, 0, len(self.s_m) - 2)
        a = self.s_m[k]
        pts = 0.5 * (a + flat)[:, None] + 0.5 * (flat - a)[:, None] * _GL_X[None, :]
        tan = _tangent(self.psi(pts), self.theta(pts))
        r = self.r_stations[k] + 0.5 * (flat - a)[:, None] * np.einsum("ijk,j->ik", tan, _GL_W)
        return r.reshape(s.shape + (3,))

    def frame(self, s) -> np.ndarray:
        """Track frame A_t(s) -> (..., 3, 3), columns xi, eta, zeta (global components)."""
        s = self._check(s)
        return _frame(self.psi(s), self.theta(s), self.phi(s))

    def curvature(self, s) -> np.ndarray:
        """Horizontal curvature [1/m], left positive (from the station table, piecewise linear)."""
        return np.interp(self._check(s), self.s_m, self.kappa_1pm)

    def cant(self, s) -> np.ndarray:
        """Cant [mm]."""
        return np.interp(self._check(s), self.s_m, self.cant_mm)

    def outside_sign(self, s) -> np.ndarray:
        """+1 where 'outside of the curve' is the right-hand side (-eta), -1 where it is left.

        On straight track the side is that of the nearest curve; on a line with no curve at
        all, right (as on the approach to a left curve)."""
        idx = np.clip(np.searchsorted(self.s_m, self._check(s)), 0, len(self.s_m) - 1)
        return self.curve_sign[idx]

    def pose(self, s, offset) -> tuple[np.ndarray, np.ndarray]:
        """Position r_t(s) + A_t(s) offset and the frame A_t(s) (method.md 7 base motion)."""
        A = self.frame(s)
        return self.position(s) + A @ np.asarray(offset, float), A

    def pose_rates(self, s, offset, h: float = 1e-3):
        """d/ds and d2/ds2 of r_t + A_t offset, and dA_t/ds, by central differences of the
        C2 splines (accurate to ~1e-9 for h = 1 mm)."""
        s = float(s)
        lo, hi = max(s - h, 0.0), min(s + h, self.length_m)
        mid = 0.5 * (lo + hi)
        hh = 0.5 * (hi - lo)
        (rm, Am), (r0, A0), (rp, Ap) = (self.pose(x, offset) for x in (lo, mid, hi))
        return (rp - rm) / (2 * hh), (rp - 2 * r0 + rm) / hh**2, (Ap - Am) / (2 * hh)


def _tangent(psi, theta) -> np.ndarray:
    ct = np.cos(theta)
    return np.stack([np.cos(psi) * ct, np.sin(psi) * ct, np.sin(theta)], axis=-1)


def _frame(psi, theta, phi) -> np.ndarray:
    xi = _tangent(psi, theta)
    h = np.stack([-np.sin(psi), np.cos(psi), np.zeros_like(psi)], axis=-1)  # z x xi, normalised
    xh = np.cross(xi, h)
    eta = np.cos(phi)[..., None] * h + np.sin(phi)[..., None] * xh
    zeta = np.cross(xi, eta)
    return np.stack([xi, eta, zeta], axis=-1)
