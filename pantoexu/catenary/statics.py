"""Static analysis with slack droppers, the initialisation and the release (method.md 5).

1. Pinned stage: CW and MW pinned at every support (translations), anchors pinned with
   torsion held. The unstressed dropper lengths l0 are found by scipy least squares so
   that the static CW passes through its design points (the mesh reference positions).
2. Release: each pin reaction becomes the pre-stress of the real support — a steady arm
   (a bar to a hinge at r_cw + L_sa R_hat, R_hat the reaction direction, tension |R|)
   or the messenger support spring (preload R). The pinned solution satisfies the
   released equations exactly; the released static state is solved again as a check.

The result, :class:`StaticState`, is all the dynamic solvers need: the linear system
M u'' + C u' + K u = f0 (all droppers taut) and the droppers' data for slackening.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp
from scipy.optimize import least_squares
from scipy.sparse.linalg import splu

from ..case import Case
from ..constants import G
from ..errors import SimulationError
from ..laws import dropper as dropper_law
from ..layout import Layout
from ..options import TurbulenceOptions
from ..wind import TurbulentDrag, aerodynamic_damping, turbulent_drag, wind_loads
from ..track import Track
from .assemble import (Droppers, HingeSupports, assemble_wires, droppers, ground_bars, ground_springs, messenger_supports,
                       node_dofs, prune)
from .line_parts import as_built, dropper_EA
from .tensioning import tensioned_anchors
from .mesh import Mesh
from .registration import support_of



@dataclass(frozen=True)
class PoleResult:
    """Steady-arm support of one pole, from the pinned static state.

    f_lat_N: horizontal lateral force of the wire on the arm [N] (magnitude);
    f_z_N: vertical force the arm carries [N] (positive: holding the wire up);
    angle_deg: arm angle to the horizontal; config: pull-off if the wire pulls the arm
    away from the pole, push-off if towards it.
    """

    pole: int
    s_m: float
    stagger_m: float
    f_lat_N: float
    f_z_N: float
    angle_deg: float
    config: str


@dataclass(frozen=True)
class StaticState:
    case: Case
    track: Track
    layout: Layout
    mesh: Mesh
    M: sp.csr_matrix  # full n x n (fixed DOFs included)
    K: sp.csr_matrix  # released, all droppers taut
    C: sp.csr_matrix  # Rayleigh alpha M + beta K plus support dampers
    f0: np.ndarray  # constant load of the all-taut linear system
    fixed: np.ndarray  # (n,) bool: DOFs held at u (zero at supports; pantoexu.window holds more)
    droppers: Droppers
    l0_m: np.ndarray  # unstressed dropper lengths
    u: np.ndarray  # static displacement from the mesh reference
    taut: np.ndarray  # (D,) bool
    arms: tuple[PoleResult, ...]  # one per steady arm, in mesh.arms' order (by section, then pole)
    arm_hinge: np.ndarray  # (A, 3)
    arm_force_N: np.ndarray  # (A,) arm pre-stress
    cw_deviation_m: float  # max distance of the released CW from design at droppers and supports
    # the steady wind's blow-out: (span, s_m, lateral_m) at each span's middle, along the
    # track's left normal, relative to the wind-free state (empty: no wind)
    wind_blowout_m: tuple[tuple[int, float, float], ...] = ()
    # with wind: the running contact wire's largest distance from the track's centreline [m]
    max_lateral_m: float | None = None
    # the turbulent wind's load in time (None: no turbulence; pantoexu.wind)
    turbulence: TurbulentDrag | None = None

    @property
    def free(self) -> np.ndarray:
        return np.flatnonzero(~self.fixed)

    @property
    def poles(self) -> tuple[tuple[PoleResult, ...], ...]:
        """Per pole, numbered as layout.pole_s_m: the results of its steady arms (none at a
        line's end poles, which anchor the wires; two at a pole an overlap's sections share)."""
        out = [[] for _ in range(self.layout.n_poles)]
        for arm in self.arms:
            out[arm.pole].append(arm)
        return tuple(tuple(a) for a in out)


def fixed_dofs(mesh: Mesh, pinned_supports: bool, tensioned: np.ndarray = np.zeros(0, int)) -> np.ndarray:
    """The DOFs held: the anchors' translations (but those of the `tensioned` anchors,
    catenary.tensioning) and their twist; with pinned_supports the supports' translations."""
    fixed = np.zeros(mesh.n_dofs, bool)
    fixed[node_dofs(np.setdiff1d(mesh.anchors, tensioned), range(3)).ravel()] = True
    fixed[6 * mesh.anchors + 3 + mesh.anchor_torsion_dof] = True
    if pinned_supports:
        sites = np.array([[a.cw_node, a.mw_node] for a in mesh.arms], int).reshape(-1)
        fixed[node_dofs(sites, range(3)).ravel()] = True
    return fixed


@dataclass
class _Solution:
    u: np.ndarray
    taut: np.ndarray
    lu: object  # factorisation of the free block for the final active set
    iterations: int


def solve_static(K: sp.csr_matrix, f: np.ndarray, fixed: np.ndarray, drop: Droppers,
                 l0: np.ndarray, taut: np.ndarray | None = None, max_iter: int = 100,
                 factors: dict | None = None) -> _Solution:
    """Static solution with tension-only droppers (active-set iteration).

    K, f: everything but the droppers. A dropper is slack when its axial force N <= 0;
    the iteration stops when the set of taut droppers no longer changes. factors: LU
    factors by taut set, kept between calls with the same K, fixed, drop and l0 (a caller
    that solves for several loads f).
    """
    free = np.flatnonzero(~fixed)
    taut = np.ones(len(l0), bool) if taut is None else taut.copy()
    for it in range(1, max_iter + 1):
        lu = factors.get(taut.tobytes()) if factors is not None else None
        if lu is None:
            lu = splu((K + drop.stiffness(l0, taut))[free][:, free].tocsc())
            if factors is not None:
                factors[taut.tobytes()] = lu
        u = np.zeros(len(f))
        u[free] = lu.solve((f + drop.load(l0, taut))[free])
        new = dropper_law.is_taut(drop.axial_force(u, l0))
        if np.array_equal(new, taut):
            return _Solution(u, taut, lu, it)
        taut = new
    raise SimulationError(f"static solve: the set of slack droppers did not settle in {max_iter} iterations "
                          f"({int((~taut).sum())} slack of {len(taut)})")


def _cw_dropper_dofs(mesh: Mesh) -> np.ndarray:
    return node_dofs(mesh.dropper_nodes[:, 0], range(3)).ravel()


def find_dropper_lengths(K, f, fixed, drop: Droppers, mesh: Mesh, rise_m: np.ndarray | None = None
                         ) -> tuple[np.ndarray, _Solution]:
    """Unstressed dropper lengths that put the static CW on its design points (raised by
    rise_m [m] (D,) at each dropper, if given: a height irregularity).

    Least squares over the 3D deviations at the CW dropper points (scipy, trust region
    with the exact Jacobian of the taut set). The start is the linear solution for the
    dropper pre-tensions that zero the vertical deviations.
    """
    free = np.flatnonzero(~fixed)
    sel = _cw_dropper_dofs(mesh)
    all_taut = np.ones(len(drop.length_m), bool)
    lu = splu((K + drop.stiffness(drop.length_m, all_taut))[free][:, free].tocsc())
    sel_free = np.searchsorted(free, sel)

    def influence(lu, l0, taut):
        """d u[sel] / d N0 for each taut dropper (columns), via one multi-RHS solve."""
        Bt = drop.B[taut].T.tocsc()[free].toarray()
        return -lu.solve(Bt)[sel_free]

    z_rows = np.arange(2, len(sel), 3)
    target = np.zeros(len(sel))
    if rise_m is not None:
        target[z_rows] = rise_m
    u_f = np.zeros(len(f))
    u_f[free] = lu.solve(f[free])
    A = influence(lu, drop.length_m, all_taut)[z_rows]
    n0 = np.linalg.solve(A, target[z_rows] - u_f[sel][z_rows])
    x0 = drop.EA_N * drop.length_m / (drop.EA_N + n0)

    cache = {}

    def fun(l0):
        sol = solve_static(K, f, fixed, drop, l0, cache.get("taut"))
        cache.update(taut=sol.taut, sol=sol, l0=l0.copy())
        return sol.u[sel] - target

    def jac(l0):
        if "l0" not in cache or not np.array_equal(cache["l0"], l0):
            fun(l0)
        sol = cache["sol"]
        J = np.zeros((len(sel), len(l0)))
        taut = sol.taut
        if taut.any():
            delta = drop.B @ sol.u
            scale = drop.EA_N * (drop.length_m + delta) / l0**2
            J[:, taut] = -influence(sol.lu, l0, taut) * scale[taut]
        return J

    res = least_squares(fun, x0, jac=jac, method="trf", x_scale=1e-3, xtol=1e-15, ftol=1e-15,
                        gtol=1e-15, max_nfev=50)
    l0 = res.x
    return l0, solve_static(K, f, fixed, drop, l0)


def _pole_results(layout: Layout, mesh: Mesh, reactions: np.ndarray) -> tuple[PoleResult, ...]:
    out = []
    z = np.array([0.0, 0.0, 1.0])
    for site, R in zip(mesh.arms, reactions):
        on_arm = -R  # the wire's force on the arm
        horiz = on_arm - on_arm[2] * z
        tangent = np.cross(z, layout.pole_dir[site.pole])  # horizontal, along the line
        lateral = horiz - (horiz @ tangent) * tangent
        f_lat = float(np.linalg.norm(lateral))
        f_z = float(R[2])
        config = "pull-off" if lateral @ layout.pole_dir[site.pole] < 0 else "push-off"
        angle = float(np.degrees(np.arctan2(abs(f_z), np.linalg.norm(horiz))))
        sec = layout.sections[site.section]
        out.append(PoleResult(site.pole, float(layout.pole_s_m[site.pole]),
                              float(sec.stagger_m[sec.at(site.pole)]), f_lat, f_z, angle, config))
    return tuple(out)


def initialise(case: Case, track: Track, layout: Layout, mesh: Mesh,
               turbulence: TurbulenceOptions = TurbulenceOptions()) -> StaticState:
    """Find dropper lengths, release the supports, return the static state (with the
    turbulent wind's field sampled as `turbulence` says)."""
    design = case.catenary
    wm = assemble_wires(case, mesh)
    drop = droppers(case, mesh)
    n = mesh.n_dofs
    arm_nodes = np.array([a.cw_node for a in mesh.arms], int)
    mw_nodes = np.array([a.mw_node for a in mesh.arms], int)
    # steady-arm self weight: half on the wire node (the other half on the hinge)
    f = wm.f_gravity + wm.f_tension
    np.add.at(f, 6 * arm_nodes + 2, -0.5 * design.steady_arm.mass_kg * G)

    inst, rise = as_built(case, layout, mesh)
    tensioned = tensioned_anchors(case, mesh)[0]
    l0, sol, R_cw, R_mw = _designed(wm, f, drop, mesh, inst, arm_nodes, mw_nodes, rise, tensioned)
    # installed as designed, then the missing droppers broke: no force, no stiffness
    drop = replace(drop, EA_N=dropper_EA(case, len(l0)))

    # release: steady arms along the reaction, messenger springs preloaded with it
    F_arm = np.linalg.norm(R_cw, axis=1)
    e_arm = R_cw / F_arm[:, None]
    hinge = mesh.xyz[arm_nodes] + design.steady_arm.length_m * e_arm
    K_arm, M_arm, C_arm = ground_bars(arm_nodes, e_arm, np.full(len(arm_nodes), design.steady_arm.length_m),
                                      design.steady_arm.EA_N, F_arm, design.steady_arm.mass_kg, n,
                                      hinge_supports(design.steady_arm, track, layout, mesh))
    K_ms = messenger_supports(case, mesh, mw_nodes, n)
    f_rel = f.copy()
    f_rel[node_dofs(arm_nodes, range(3)).ravel()] += R_cw.ravel()
    f_rel[node_dofs(mw_nodes, range(3)).ravel()] += R_mw.ravel()
    f_rel += _support_offsets(inst, track, layout, mesh, K_arm, K_ms)
    K_rel = (wm.K + K_arm + K_ms).tocsr()
    M = (wm.M + M_arm).tocsr()
    fixed = fixed_dofs(mesh, pinned_supports=False, tensioned=tensioned)
    rel = solve_static(K_rel, f_rel, fixed, drop, l0, sol.taut)
    still, R_poles = rel, R_cw
    f_wind = wind_loads(case, mesh, track)
    windy = bool(f_wind.any())
    if windy:  # installed without wind, then blown out: the arms' forces and angles change
        f_rel = f_rel + f_wind
        rel = solve_static(K_rel, f_rel, fixed, drop, l0, rel.taut)
        R_poles = R_cw - (K_arm @ rel.u)[node_dofs(arm_nodes, range(3))]

    design_nodes = np.concatenate([mesh.dropper_nodes[:, 0], arm_nodes])
    dev = still.u[node_dofs(design_nodes, range(3))]  # the line as installed, without wind
    all_taut = np.ones(len(l0), bool)
    K_full = (K_rel + drop.stiffness(l0, all_taut)).tocsr()
    C = _damping(case, track, mesh, M, K_full, ground_springs(mw_nodes, design.messenger_support.damping_Ns_per_m, n)
                 + C_arm)
    M, K_full, C = prune(M), prune(K_full), prune(C)
    return StaticState(case, track, layout, mesh, M, K_full, C, f_rel + drop.load(l0, all_taut), fixed, drop,
                       l0, rel.u, rel.taut, _pole_results(layout, mesh, R_poles), hinge, F_arm,
                       float(np.max(np.linalg.norm(dev, axis=1))),
                       _blowout(case, track, layout, mesh, rel.u - still.u) if windy else (),
                       _max_lateral(case, track, mesh, rel.u) if windy else None,
                       turbulent_drag(case, mesh, f_wind, _line_time_s(case, mesh), turbulence))


def _designed(wm, f, drop, mesh, inst, arm_nodes, mw_nodes, rise_m, tensioned):
    """The dropper lengths for the design shape (pinned supports) raised by rise_m [m] at
    each dropper (the height irregularity), cut as built (the installation's errors), and
    the supports' reactions on the wires there (tensioned: the anchors a device holds):
    l0, the solution, the reactions at the steady arms' and messenger supports' nodes (A, 3)."""
    pinned = fixed_dofs(mesh, pinned_supports=True, tensioned=tensioned)
    l0, sol = find_dropper_lengths(wm.K, f, pinned, drop, mesh, rise_m if rise_m.any() else None)
    if inst.dropper_length_errors_mm:  # cut as built: the design's lengths plus the errors
        l0 = l0 + 1e-3 * np.asarray(inst.dropper_length_errors_mm)
    reaction = (wm.K + drop.stiffness(l0, sol.taut)) @ sol.u - (f + drop.load(l0, sol.taut))  # on the structure
    return l0, sol, reaction[node_dofs(arm_nodes, range(3))], reaction[node_dofs(mw_nodes, range(3))]


def _damping(case, track, mesh, M, K, C_supports) -> sp.csr_matrix:
    """Rayleigh alpha M + beta K, the supports' dampers and the mean wind's aerodynamic
    damping [N s/m]."""
    design = case.catenary
    return (design.rayleigh_alpha_1ps * M + design.rayleigh_beta_s * K + C_supports
            + aerodynamic_damping(case, mesh, track)).tocsr()


def _line_time_s(case, mesh) -> float:
    """The time the train takes over the whole line [s]: no run is longer."""
    return float(np.ptp(mesh.node_s_m)) / (case.run.speed_kmh / 3.6) + 1.0


def _pole_axes(track, layout, mesh) -> np.ndarray:
    """Each steady arm's pole axes (A, 3, 3), columns global: along the track and across it
    (left), both horizontal, and vertical."""
    A = track.frame(layout.pole_s_m[[a.pole for a in mesh.arms]])
    z = np.array([0.0, 0.0, 1.0])
    along = A[:, :, 0] - (A[:, :, 0] @ z)[:, None] * z
    along /= np.linalg.norm(along, axis=1)[:, None]
    return np.stack([along, np.cross(z, along), np.broadcast_to(z, along.shape)], axis=2)


def hinge_supports(arm, track, layout, mesh) -> HingeSupports | None:
    """Each steady arm's support in global axes: the case's [along the track, across it,
    vertical] stiffness and damping in the pole's axes, and its mass; None for a rigid
    support."""
    support = support_of(arm)
    if support is None:
        return None
    R = _pole_axes(track, layout, mesh)

    def rotate(diag):
        return np.einsum("aij,j,akj->aik", R, np.asarray(diag, float), R)
    return HingeSupports(rotate(support.stiffness_N_per_m), rotate(support.damping_Ns_per_m),
                         np.full(len(R), support.mass_kg))


def _support_offsets(inst, track, layout, mesh, K_arm, K_ms) -> np.ndarray:
    """The loads [N] (n_dofs,) of supports mounted off their design place: each steady arm
    is a linear bar to its hinge and the messenger's support a spring to its point, so
    moving them by d is the load K d on the wires. stagger_errors_mm moves the steady
    arm's hinge across the track (horizontally, left +) at the pole; height_errors_mm
    moves the cantilever up, the messenger's support and the arm's hinge together."""
    if not (inst.stagger_errors_mm or inst.height_errors_mm):
        return np.zeros(mesh.n_dofs)
    arm_nodes = np.array([a.cw_node for a in mesh.arms], int)
    mw_nodes = np.array([a.mw_node for a in mesh.arms], int)
    lateral = np.asarray(inst.stagger_errors_mm or [0.0] * len(arm_nodes)) * 1e-3
    up = np.asarray(inst.height_errors_mm or [0.0] * len(arm_nodes)) * 1e-3
    R = _pole_axes(track, layout, mesh)
    d_arm, d_mw = np.zeros(mesh.n_dofs), np.zeros(mesh.n_dofs)
    d_arm[node_dofs(arm_nodes, range(3))] = lateral[:, None] * R[:, :, 1] + up[:, None] * R[:, :, 2]
    d_mw[node_dofs(mw_nodes, range(3))] = up[:, None] * R[:, :, 2]
    return K_arm @ d_arm + K_ms @ d_mw


def _blowout(case, track, layout, mesh, du) -> tuple[tuple[int, float, float], ...]:
    """Each span's mid-span lateral displacement du of the (first section's running) contact
    wire along the track's horizontal left normal [m]."""
    out = []
    chain = mesh.cw_chains()[0]
    s_nodes = mesh.node_s_m[chain.nodes]
    for k in range(chain.first_pole, chain.last_pole):
        mid = 0.5 * (layout.pole_s_m[k] + layout.pole_s_m[k + 1])
        node = int(chain.nodes[np.argmin(np.abs(s_nodes - mid))])
        eta = track.frame(mid)[:, 1]
        n = eta - eta[2] * np.array([0.0, 0.0, 1.0])
        out.append((k, float(mid), float(du[6 * node:6 * node + 3] @ (n / np.linalg.norm(n)))))
    return tuple(out)


def _max_lateral(case, track, mesh, u) -> float:
    """The running contact wires' largest distance from the track's centreline along eta_t
    [m] (the strip's direction), over the nodes at running height (within the uplift
    allowance: an out-of-running wire is above the strip)."""
    nodes = np.concatenate([c.nodes for c in mesh.cw_chains()])
    s = np.clip(mesh.node_s_m[nodes], 0.0, track.length_m)
    rel = mesh.xyz[nodes] + u.reshape(-1, 6)[nodes, :3] - track.position(s)
    A = track.frame(s)
    height = np.einsum("ij,ij->i", rel, A[:, :, 2]) - case.catenary.contact_wire_height_m
    lateral = np.abs(np.einsum("ij,ij->i", rel, A[:, :, 1]))
    running = height <= case.run.uplift_allowance_m
    return float(lateral[running].max()) if running.any() else 0.0
