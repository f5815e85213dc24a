"""Steady crosswind on the wires (method.md 12): quasi-steady drag per unit length.

q = 1/2 rho C_d d |u_n| u_n on every wire element, u_n the wind's component normal to the
element's axis, d the wire's diameter (2 radius_m), C_d its drag coefficient
(case.WindSpec); half of q L on each of the element's two nodes. The wind is horizontal,
at direction_rad from the track's horizontal left normal towards the direction of
travel, evaluated in the track frame at each element's track position.

The steady wind is a constant load: catenary.statics blows the wires out with it (the
static state both dynamic solvers start from and keep as their constant load), so the
runs carry the mean wind. The turbulent part (its field: pantoexu.turbulence) and the
aerodynamic damping (drag on the wire's velocity) are not applied to the wires yet.

Units: N, m.

>>> import numpy as np
>>> from pantoexu.wind import drag_per_length
>>> q = drag_per_length(np.array([[25.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]]), 1.225, 1.0, 0.012)
>>> round(float(q[0, 0]), 3), float(q[0, 1])
(4.594, 0.0)
"""
from __future__ import annotations

import numpy as np

from .case import Case
from .catenary.mesh import CW, Mesh
from .track import Track


def drag_per_length(wind: np.ndarray, axis: np.ndarray, rho: float, cd: np.ndarray, d: np.ndarray) -> np.ndarray:
    """q (E, 3) [N/m] of wind velocities (E, 3) [m/s] on elements of unit axes (E, 3)."""
    u_n = wind - np.einsum("ij,ij->i", wind, axis)[:, None] * axis
    return 0.5 * rho * np.asarray(cd)[..., None] * np.asarray(d)[..., None] * np.linalg.norm(u_n, axis=1)[:, None] * u_n


def wind_velocity(case: Case, track: Track, s) -> np.ndarray:
    """The wind's velocity (n, 3) [m/s] at track positions s: horizontal, at direction_rad
    from the track's left normal towards its tangent."""
    w = case.wind
    A = track.frame(np.asarray(s, float))
    z = np.array([0.0, 0.0, 1.0])
    t = A[:, :, 0] - A[:, 2:3, 0] * z  # the tangent, horizontal
    t /= np.linalg.norm(t, axis=1)[:, None]
    n = np.cross(z, t)  # the left normal, horizontal
    return w.mean_speed_m_per_s * (np.cos(w.direction_rad) * n + np.sin(w.direction_rad) * t)


def wind_loads(case: Case, mesh: Mesh, track: Track) -> np.ndarray:
    """The steady wind's nodal loads (n_dofs,) [N] on the contact and messenger wires."""
    f = np.zeros(mesh.n_dofs)
    w = case.wind
    if w.mean_speed_m_per_s == 0.0:
        return f
    a, b = mesh.beam_nodes[:, 0], mesh.beam_nodes[:, 1]
    e = mesh.xyz[b] - mesh.xyz[a]
    L = np.linalg.norm(e, axis=1)
    cw = mesh.beam_kind == CW
    cat = case.catenary
    d = np.where(cw, 2 * cat.contact_wire.radius_m, 2 * cat.messenger_wire.radius_m)
    cd = np.where(cw, w.cw_drag_coefficient, w.mw_drag_coefficient)
    s = 0.5 * (mesh.node_s_m[a] + mesh.node_s_m[b])
    q = drag_per_length(wind_velocity(case, track, s), e / L[:, None], w.air_density_kg_per_m3, cd, d)
    for j in range(3):
        np.add.at(f, 6 * a + j, 0.5 * q[:, j] * L)
        np.add.at(f, 6 * b + j, 0.5 * q[:, j] * L)
    return f
