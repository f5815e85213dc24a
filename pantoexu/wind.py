"""Crosswind on the wires (method.md 12): quasi-steady drag per unit length.

q = 1/2 rho C_d d |u_n| u_n on every wire element (and dropper, if its drag coefficient
is given), u_n the wind's component normal to the element's axis minus the element's
velocity, d its diameter, C_d its drag coefficient (case.WindSpec); half of q L on each
of the element's two nodes. The wind is horizontal, at direction_rad from the track's
horizontal left normal towards the direction of travel, evaluated in the track frame at
each element's track position.

Three parts, each used where it belongs:

- the mean wind's load (`wind_loads`): catenary.statics blows the wires out with it, the
  static state both dynamic solvers start from and keep as their constant load;
- the aerodynamic damping (`aerodynamic_damping`): q linearised in the element's
  velocity about the mean wind, C_e = 1/2 rho C_d d (|u_n| P + u_n u_n^T / |u_n|) per
  length (P the projection normal to the axis): across the wind 1/2 rho C_d d U, along
  it twice that. Part of the static state's damping matrix C, so in both solvers;
- the turbulent part (`TurbulentDrag`): the along-wind fluctuation u'(s, t) of
  pantoexu.turbulence scales each node's mean load by ((U + u')|U + u'| - U^2) / U^2,
  exact in u' for the quasi-steady drag; a load in time that both solvers add per step.
  The damping is the mean wind's (not re-linearised about U + u'), and the lateral and
  vertical turbulence components are not modelled.

Units: N, m, s.

>>> import numpy as np
>>> from pantoexu.wind import drag_per_length
>>> q = drag_per_length(np.array([[25.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]]), 1.225, 1.0, 0.012)
>>> round(float(q[0, 0]), 3), float(q[0, 1])
(4.594, 0.0)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .case import Case
from .catenary.assemble import node_dofs, scatter
from .catenary.mesh import CW, MW, SW, Mesh, wire_of
from .options import TurbulenceOptions
from .track import Track
from .turbulence import turbulent_field


def normal_component(wind: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """The part (E, 3) of velocities wind (E, 3) normal to unit axes (E, 3)."""
    return wind - np.einsum("ij,ij->i", wind, axis)[:, None] * axis


def drag_per_length(wind: np.ndarray, axis: np.ndarray, rho: float, cd: np.ndarray, d: np.ndarray) -> np.ndarray:
    """q (E, 3) [N/m] of wind velocities (E, 3) [m/s] on elements of unit axes (E, 3)."""
    u_n = normal_component(wind, axis)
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


def _elements(case: Case, mesh: Mesh, track: Track):
    """The elements the wind loads: (nodes a, b (E,), lengths L (E,), axes (E, 3), the
    drag factor 1/2 rho C_d d (E,) [kg/m^2], the mean wind (E, 3) [m/s]): the wire beams
    and, with a dropper drag coefficient, the droppers."""
    w, design = case.wind, case.catenary
    a, b = mesh.beam_nodes[:, 0], mesh.beam_nodes[:, 1]
    cw = mesh.beam_kind == CW
    d = 2 * np.array([wire_of(case, kind).radius_m for kind in (CW, MW, SW)])[mesh.beam_kind]
    cd = np.where(cw, w.cw_drag_coefficient, w.mw_drag_coefficient)  # a stitch wire: as the messenger
    if w.dropper_drag_coefficient > 0.0:
        dn = mesh.dropper_nodes
        a, b = np.concatenate([a, dn[:, 0]]), np.concatenate([b, dn[:, 1]])
        d = np.concatenate([d, np.full(len(dn), design.droppers.diameter_m)])
        cd = np.concatenate([cd, np.full(len(dn), w.dropper_drag_coefficient)])
    e = mesh.xyz[b] - mesh.xyz[a]
    L = np.linalg.norm(e, axis=1)
    s = 0.5 * (mesh.node_s_m[a] + mesh.node_s_m[b])
    return a, b, L, e / L[:, None], 0.5 * w.air_density_kg_per_m3 * cd * d, wind_velocity(case, track, s)


def wind_loads(case: Case, mesh: Mesh, track: Track) -> np.ndarray:
    """The mean wind's nodal loads (n_dofs,) [N] on the contact and messenger wires (and
    the droppers with their drag coefficient)."""
    f = np.zeros(mesh.n_dofs)
    w = case.wind
    if w.mean_speed_m_per_s == 0.0:
        return f
    a, b, L, axis, k, wind = _elements(case, mesh, track)
    u_n = normal_component(wind, axis)
    q = k[:, None] * np.linalg.norm(u_n, axis=1)[:, None] * u_n
    for j in range(3):
        np.add.at(f, 6 * a + j, 0.5 * q[:, j] * L)
        np.add.at(f, 6 * b + j, 0.5 * q[:, j] * L)
    return f


def aerodynamic_damping(case: Case, mesh: Mesh, track: Track) -> sp.csr_matrix:
    """The mean wind's aerodynamic damping (n_dofs, n_dofs) [N s/m] on the node
    translations: each element's C_e L / 2 on both its nodes (module docstring)."""
    n = mesh.n_dofs
    if case.wind.mean_speed_m_per_s == 0.0:
        return sp.csr_matrix((n, n))
    a, b, L, axis, k, wind = _elements(case, mesh, track)
    u_n = normal_component(wind, axis)
    speed = np.linalg.norm(u_n, axis=1)
    P = np.eye(3) - np.einsum("ei,ej->eij", axis, axis)
    with np.errstate(invalid="ignore", divide="ignore"):
        outer = np.where(speed[:, None, None] > 0, np.einsum("ei,ej->eij", u_n, u_n) / speed[:, None, None], 0.0)
    Ce = (0.5 * L * k)[:, None, None] * (speed[:, None, None] * P + outer)
    return scatter(np.concatenate([Ce, Ce]), node_dofs(np.concatenate([a, b])[:, None], range(3)), n)


@dataclass(frozen=True)
class TurbulentDrag:
    """The turbulent part of the drag as a load in time (module docstring).

    f_mean (n_dofs,) [N]: the mean wind's nodal loads (global axes); point (n_nodes,) and
    weight (n_nodes,): each node's field interval along the line, u' at the node being
    (1 - weight) u'[point] + weight u'[point + 1]; field (points, steps) [m/s] at steps
    of dt_s, periodic; mean_m_per_s U. Times are the train's (passage.base_pose's
    convention: 0 when the leading pantograph is at its case start)."""

    f_mean: np.ndarray
    point: np.ndarray
    weight: np.ndarray
    field: np.ndarray
    dt_s: float
    mean_m_per_s: float

    def factor(self, t_s: float, nodes: np.ndarray | None = None) -> np.ndarray:
        """((U + u')|U + u'| - U^2) / U^2 at each node (or at `nodes`) at time t_s: the
        turbulent load is f_mean times it, node by node."""
        n_t = self.field.shape[1]
        x = t_s / self.dt_s
        k = int(np.floor(x))
        r = x - k
        u_t = (1.0 - r) * self.field[:, k % n_t] + r * self.field[:, (k + 1) % n_t]
        p, w = (self.point, self.weight) if nodes is None else (self.point[nodes], self.weight[nodes])
        v = 1.0 + ((1.0 - w) * u_t[p] + w * u_t[p + 1]) / self.mean_m_per_s
        return v * np.abs(v) - 1.0

    def load(self, t_s: float) -> np.ndarray:
        """The turbulent load (n_dofs,) [N] at train time t_s, global axes."""
        return self.f_mean * np.repeat(self.factor(t_s), 6)


def turbulent_drag(case: Case, mesh: Mesh, f_mean: np.ndarray, duration_s: float,
                   options: TurbulenceOptions = TurbulenceOptions()) -> TurbulentDrag | None:
    """The case's turbulent drag over duration_s of train time (None without turbulence)
    on the mean wind's nodal loads f_mean (wind_loads): one field along the track
    positions of the mesh's nodes, the two wires at one track position sharing it."""
    w = case.wind
    if w.mean_speed_m_per_s == 0.0 or w.turbulence_intensity == 0.0:
        return None
    s0, s1 = float(mesh.node_s_m.min()), float(mesh.node_s_m.max())
    n_points = int(np.ceil((s1 - s0) / options.dx_m)) + 2
    field = turbulent_field(n_points, options.dx_m, max(duration_s, options.min_duration_s), options.dt_s,
                            w.mean_speed_m_per_s, w.turbulence_intensity, w.length_scale_m, w.coherence_decay,
                            w.spectrum, w.seed)
    x = (mesh.node_s_m - s0) / options.dx_m
    point = np.minimum(np.floor(x).astype(int), n_points - 2)
    return TurbulentDrag(f_mean, point, x - point, field.u, options.dt_s, w.mean_speed_m_per_s)
