"""The pantograph in the Exudyn system: base, its chain of masses on prismatic joints, stages.

The model is any pantographs.Pantograph: its masses, its stages' springs and dampers
(each joining a DOF to its parent: a chain, and a two-strip head's strips on the head),
its preloads, its head and its strips are read through that interface.

- Base: a point whose motion is prescribed along the track (dynamics.base_motion).
- Masses m1 ... mn (mn the head) as points: each is held on the line base + z zeta(t)
  by two coordinate constraints (the prismatic joint along the base normal zeta). Their
  rows are held between Jacobian refreshes and kept on zeta(t) by offsets and turn
  loads set every step (`before_step`). No rotational coordinates: the masses only
  translate along zeta, so the joints' reaction moments do not enter the contact
  dynamics and the mass matrix stays constant.
- Stages: linear Cartesian spring-dampers k_i, c_i between each point and its parent, their
  rest offset turned with zeta (their Jacobian never goes stale), preloaded for static
  equilibrium at the start's contact force; the uplift on m1 along zeta; gravity.
- Each strip carries a force load (`strip_forces`): the contact's (dynamics.contact_loads)
  or a prescribed one. The strips are points on the base's normal line; their offsets
  along the track (Pantograph.strip_offsets_m) place them for the contact only (no pitch).

Frames: all coordinates are global (x along the initial track tangent, z up).
"""
from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np
from exudyn.utilities import (LoadForceVector, MarkerBodyPosition, MarkerNodeCoordinates,
                              ObjectConnectorCartesianSpringDamper, ObjectConnectorCoordinateVector)

from ..constants import G, NEWMARK_BETA, NEWMARK_GAMMA
from ..options import JacobianPolicy
from ..pantographs import Pantograph
from .base_motion import BaseMotion
from .joint_kernels import head_step, joint_holds, moved, rows_normal_to, smoothed_across, turn_off
from .part import Part


@dataclass
class PantographHandover:
    """The pantograph's state at the end of a model's passage: chain_r, chain_v, chain_a
    (n + 1, 3) positions [m], velocities [m/s] and accelerations [m/s^2] of the base and
    the n masses (global; chain_a None: unknown); z0 (n,) the masses' heights above the
    base at the start, stage_len, stage_pre (n,) the springs' reference lengths [m] and preloads
    [N]; rows (2, 3) the prismatic joints' held constraint rows."""

    chain_r: np.ndarray
    chain_v: np.ndarray
    z0: np.ndarray
    stage_len: np.ndarray
    stage_pre: np.ndarray
    rows: np.ndarray
    chain_a: np.ndarray | None = None


class PantographPart(Part):
    """The pantograph's Exudyn items and its work before every step.

    After add_to: `base` and `bodies` (Exudyn mass-point object numbers: the base, then
    m1 ... mn), `head_marker` (a body marker at the head), `strip_forces` (each strip's
    force load, S); after index: `chain_xyz` (n + 1, 3) ODE2 indices and `chain_ref` (n + 1, 3)
    reference positions of the base and the masses, `head_xyz`, `head_ref` (the head's),
    `strip_xyz`, `strip_ref` (S, 3) (the strips')."""

    def __init__(self, pantograph: Pantograph, motion: BaseMotion, start_z3_m: float, preload_N: tuple[float, float],
                 handover: PantographHandover | None, jacobian: JacobianPolicy, stage_gap_m: float,
                 time_offset_s: float = 0.0):
        """start_z3_m: the head's start height above the base along zeta [m]; preload_N:
        the contact force the stage-1 preload and the stage-2, 3 preloads hold (the second
        differs only for a deliberately disturbed start); handover: go on from it;
        time_offset_s: Exudyn's time at the model's start (the passage's time there)."""
        self.pantograph, self.motion, self.passage = pantograph, motion, motion.passage
        self.preload_N, self.handed_over, self.policy = preload_N, handover, jacobian
        self.time_offset_s = time_offset_s
        self.z0 = handover.z0 if handover is not None else start_z3_m - stage_gap_m * pantograph.stages_below_strips
        self.jacobian_refreshes = 0
        self.refresh_requested = False

    # ---------------------------------------------------------------- build
    def add_to(self, mbs) -> None:
        self.mbs = mbs
        r0, A0 = self.motion.start
        zeta = A0[:, 2]
        self._start_rates = self.motion.rates_at_start()
        self.base = self._point(0, r0, zeta, 1.0, False)  # its mass does not matter: all prescribed
        self.base_end = (self.handed_over.chain_r[0] if self.handed_over is not None else r0).copy()  # where the step ends
        self._aligned_frame = A0
        self.rows = A0[:, :2].T.copy()  # the joints' rows, held between Jacobian refreshes
        if self.handed_over is not None:  # turned as little as possible from the previous model's
            self.rows = rows_normal_to(self.handed_over.rows.copy(), zeta)
        self.held_zeta = zeta.copy()  # the direction the held rows are normal to
        n = self.pantograph.n_dofs
        self.offsets = np.zeros((n, 2))  # the joints' offsets and turn loads [N] on the masses
        self.turn_force = np.zeros((n, 3))
        self._last_joint_acc: np.ndarray | None = None  # the masses' accelerations as last used (n, 3)
        self._jacobian_step = 0
        self.holding = False  # the rows are held off zeta(t): offsets and turn loads are set
        self.motion.prescribe(mbs, mbs.GetObject(self.base)["nodeNumber"])
        self.bodies = [self._point(k + 1, r0, zeta, float(m), True) for k, m in enumerate(self.pantograph.masses_kg)]
        self._add_joints(mbs)
        self._add_stages(mbs, zeta)
        self.head_marker = mbs.AddMarker(MarkerBodyPosition(bodyNumber=self.bodies[self.pantograph.head],
                                                            localPosition=[0, 0, 0]))
        self.strip_forces = [mbs.AddLoad(LoadForceVector(markerNumber=self._strip_marker(mbs, int(d)),
                                                         loadVector=[0, 0, 0]))
                             for d in self.pantograph.contact_dofs]

    def _strip_marker(self, mbs, dof: int) -> int:
        if dof == self.pantograph.head:
            return self.head_marker
        return mbs.AddMarker(MarkerBodyPosition(bodyNumber=self.bodies[dof], localPosition=[0, 0, 0]))

    def _point(self, k, r0, zeta, mass, gravity):
        """Mass point k (0 the base) at the start, or where the handed-over state left it."""
        if self.handed_over is not None:
            r, vel = self.handed_over.chain_r[k], self.handed_over.chain_v[k]
        else:  # moving with the base's frame
            v_base, omega = self._start_rates
            r = r0 + (0.0 if k == 0 else self.z0[k - 1]) * zeta
            vel = v_base + np.cross(omega, r - r0)
        if k == 0:  # the base: its velocity is prescribed
            vel = self.motion.pose_v[0]
        return self.mbs.CreateMassPoint(referencePosition=r.tolist(), initialVelocity=vel.tolist(),
                                        mass=mass, gravity=[0, 0, -G] if gravity else [0, 0, 0])

    def _add_joints(self, mbs) -> None:
        """The prismatic joints. ConnectorCoordinateVector acts on the markers' current
        positions (reference plus displacement; measured on Exudyn 1.13.6): S1 p_base -
        S0 p_mass = offset = 0 with S0 = S1 = two rows normal to zeta keeps the mass on
        the base's normal line. Each mass also gets a force load (turn loads, preloads, uplift)."""
        base_coords = mbs.AddMarker(MarkerNodeCoordinates(nodeNumber=mbs.GetObject(self.base)["nodeNumber"]))
        self.line_constraints, self.mass_loads = [], []
        for b in self.bodies:
            coords = mbs.AddMarker(MarkerNodeCoordinates(nodeNumber=mbs.GetObject(b)["nodeNumber"]))
            self.line_constraints.append(mbs.AddObject(ObjectConnectorCoordinateVector(
                markerNumbers=[coords, base_coords], scalingMarker0=self.rows.tolist(),
                scalingMarker1=self.rows.tolist(), offset=[0.0, 0.0])))
            self.mass_loads.append(mbs.AddLoad(LoadForceVector(
                markerNumber=mbs.AddMarker(MarkerBodyPosition(bodyNumber=b, localPosition=[0, 0, 0])),
                loadVector=[0.0, 0.0, 0.0])))

    def _add_stages(self, mbs, zeta) -> None:
        """The stage springs, preloaded for static equilibrium on level track. Each stage is
        k (d - length zeta(t)) + c d' with d the upper point's position from the lower's:
        along zeta the stage's spring-damper (method.md 7), across zeta the joints hold
        the masses. Exudyn's SpringDamper along the points' line would do the same, but
        its Jacobian turns with the line: kept between refreshes, it went stale in
        transitions and cost a second Newton solve there."""
        pantograph, g_zeta = self.pantograph, G * zeta[2]
        pre = pantograph.stage_preloads(self.preload_N[0], g_zeta)
        # a disturbed start changes only the upper stages: their preloads do not move the
        # static equilibrium (stage 1's would: it is the frame spring k1)
        pre[1:] = pantograph.stage_preloads(self.preload_N[1], g_zeta)[1:]
        below = np.concatenate([[0.0], self.z0])[pantograph.parents + 1]  # each stage's lower end
        lengths = self.z0 - below
        if self.handed_over is not None:
            pre, lengths = self.handed_over.stage_pre, self.handed_over.stage_len
        self.stage_pre, self.stage_len = pre, lengths
        chain = [self.base] + self.bodies
        self.springs = []
        k_stage, c_stage = pantograph.stage_stiffness_N_per_m, pantograph.stage_damping_Ns_per_m
        for k, parent in enumerate(pantograph.parents):
            ends = [mbs.AddMarker(MarkerBodyPosition(bodyNumber=b, localPosition=[0, 0, 0]))
                    for b in (chain[parent + 1], chain[k + 1])]
            self.springs.append(mbs.AddObject(ObjectConnectorCartesianSpringDamper(
                markerNumbers=ends, stiffness=[float(k_stage[k])] * 3, damping=[float(c_stage[k])] * 3,
                offset=(float(lengths[k]) * zeta).tolist())))
        # the stages' preloads, the uplift on m1 and the aerodynamic uplift on the strips:
        # constant forces along zeta(t) on the masses [N], set with the turn loads on the
        # same load per mass
        self.axial_N = pantograph.axial_forces(np.asarray(pre, float))
        for ld, f in zip(self.mass_loads, np.outer(self.axial_N, zeta).tolist()):
            mbs.SetLoadParameter(ld, "loadVector", f)

    def index(self, mbs) -> None:
        """ODE2 indices and reference positions of the chain, the joints' AE indices."""
        chain_nodes = [mbs.GetObject(b)['nodeNumber'] for b in [self.base] + self.bodies]
        self.chain_xyz = np.array([mbs.GetNodeODE2Index(nd) for nd in chain_nodes])[:, None] + np.arange(3)  # (n + 1, 3)
        self.chain_ref = np.array([mbs.GetNodeOutput(nd, exu.OutputVariableType.Position,
                                                     configuration=exu.ConfigurationType.Reference)
                                   for nd in chain_nodes])  # (n + 1, 3)
        head, strips = self.pantograph.head, self.pantograph.contact_dofs
        self.head_xyz, self.head_ref = self.chain_xyz[head + 1], self.chain_ref[head + 1]
        self.strip_xyz, self.strip_ref = self.chain_xyz[strips + 1], self.chain_ref[strips + 1]
        self.line_ae_xy = np.array([mbs.systemData.GetObjectLTGAE(c)[0] for c in self.line_constraints])[:, None] \
            + np.arange(2)
        self.head_step_inverse = np.linalg.inv(self.pantograph.step_matrix(self.passage.dt_s, NEWMARK_BETA,
                                                                           NEWMARK_GAMMA))[strips]
        self.user_loads = self._user_loads(mbs)

    def _user_loads(self, mbs) -> list[tuple[int, np.ndarray, object]]:
        """The force loads of a user's own (on_build) on the chain's masses: (mass index,
        load vector, its Python user function or None). head_step takes them into the
        head's predicted step, as it takes the model's own loads."""
        own = {int(ld) for ld in self.mass_loads} | {int(ld) for ld in self.strip_forces}
        index = {int(b): i for i, b in enumerate(self.bodies)}
        found = []
        for ld in range(mbs.systemData.NumberOfLoads()):
            load = mbs.GetLoad(ld) if ld not in own else {}
            if load.get("loadType") != "ForceVector":
                continue
            marker = mbs.GetMarker(load["markerNumber"])
            i = index.get(int(marker["bodyNumber"])) if marker.get("markerType") == "BodyPosition" else None
            if i is not None:
                fn = load.get("loadVectorUserFunction")
                found.append((i, np.asarray(load["loadVector"], float),
                              fn.get("function") if isinstance(fn, dict) and fn.get("type") == "Python" else None))
        return found

    def _user_forces(self, t: float) -> np.ndarray:
        """The user's loads on the masses (n, 3) [N] at the model's time t."""
        forces = np.zeros_like(self.turn_force)
        for i, vector, fn in self.user_loads:
            forces[i] += np.asarray(fn(self.mbs, t + self.time_offset_s, vector) if fn is not None else vector, float)
        return forces

    # ------------------------------------------------------------ each step
    def before_step(self, views, t: float, step: int) -> None:
        """Move the base's constraints to the track's velocity at t (the step ending at t)
        and keep the joints on the line base + z zeta(t)."""
        vel = self.motion.move(self.mbs, t)
        g = self.chain_xyz[0]
        q, v = views.q, views.v  # at t - h
        self.base_end = self.chain_ref[0] + q[g] + 0.5 * self.passage.dt_s * (v[g] + vel)
        self._align_with_track(views, t, step)

    def _align_with_track(self, views, t, step: int) -> None:
        """Keep the prismatic joints on the line base + z zeta(t), and the uplift along zeta(t).

        The joints' constraint rows R_J are held between Jacobian refreshes, so that the
        kept Jacobian stays exact: rows re-set every step left it stale, which cost a third
        residual per step in transitions. With R(t) the rows normal to zeta(t), two terms
        make the held joint the joint along zeta(t):
        - the offset R_J (p_b - p_m) = -z* R_J zeta(t) puts its line through p_b + z* zeta(t),
          z* the mass's height along zeta(t) predicted as q + h v + h^2/2 a;
        - the load (R(t) - R_J)^T lambda on the mass turns the reaction R_J^T lambda onto R(t),
          lambda the last step's multipliers (smooth: smoothed_across).
        What remains is the turn since the refresh (< turn_rad) times the step's changes in
        z and lambda: 1.2e-4 N in the contact force against the joint re-aligned every step
        on a transition into R = 1500 m; 7e-3 N where a transition meets the circular curve
        (the roll rate's kink), on R = 6000 m, with refreshes every 25 steps."""
        A = self.motion.frame_at(t)
        turning = moved(A, self._aligned_frame, self.policy.frame_tol)
        if not turning and not self.holding:
            return  # straight, level track: nothing turns (and no allocations in Exudyn)
        self._aligned_frame = A
        zeta = A[:, 2]
        # take the period-2 alternation out of the masses' accelerations across their
        # joints (a null mode of the trapezoidal rule with index-3 constraints, excited
        # where the joints' motion is not smooth to the scheme: window starts, refreshes)
        self._last_joint_acc = smoothed_across(views.a, self.chain_xyz[1:], self.rows, self._last_joint_acc)
        since = step - self._jacobian_step
        p = self.policy
        # where the track stops turning, the rows are aligned with it for good
        if not turning or since >= p.max_steps or (since >= p.min_steps and self._refresh_due(zeta, step, since)):
            self._refresh_rows(zeta, step)
        self.holding = turning
        self.hold_joints(views, zeta)

    def _refresh_due(self, zeta: np.ndarray, step: int, since: int) -> bool:
        """Whether the held rows have turned off zeta by more than turn_rad, and would turn
        beyond end_turn_rad by the model's end at their rate since the last alignment."""
        turn = turn_off(self.rows, zeta)
        if turn <= self.policy.turn_rad:
            return False
        return turn * (self.passage.n_steps - step + since) / since > self.policy.end_turn_rad

    def hold_joints(self, views, zeta: np.ndarray) -> None:
        """Set the held joints' offsets, the masses' loads (turn loads, preloads and uplift
        along zeta) and the stage springs' offsets for the step about to be taken."""
        mbs = self.mbs
        self.offsets, self.turn_force, loads, springs = joint_holds(
            views.q, views.v, views.a, views.lam, self.chain_xyz[1:], self.chain_ref[1:], self.line_ae_xy,
            self.base_end, zeta, self.passage.dt_s, self.rows, self.axial_N, self.stage_len)
        for c, ld, spring, offset, force, rest in zip(self.line_constraints, self.mass_loads, self.springs,
                                                      self.offsets.tolist(), loads.tolist(), springs.tolist()):
            mbs.SetObjectParameter(c, "offset", offset)
            mbs.SetLoadParameter(ld, "loadVector", force)
            mbs.SetObjectParameter(spring, "offset", rest)

    def _refresh_rows(self, zeta: np.ndarray, step: int) -> None:
        """Re-align the held rows with zeta and ask Exudyn for a new Jacobian. Any two
        orthonormal rows normal to zeta make the same joint; turned as little as possible
        from the last ones, they stay valid ten times longer on a canted curve than rows
        turned with the track's yaw."""
        rows = self.rows = rows_normal_to(self.rows, zeta)
        self.held_zeta = zeta.copy()
        for c in self.line_constraints:
            self.mbs.SetObjectParameter(c, "scalingMarker0", rows.tolist())
            self.mbs.SetObjectParameter(c, "scalingMarker1", rows.tolist())
        self.mbs.solverSignalJacobianUpdate = True
        self._jacobian_step = step
        self.jacobian_refreshes += 1

    # ------------------------------------------------------------- queries
    def head(self, q) -> np.ndarray:
        """The head's position [m] (global) in coordinates q."""
        return self.head_ref + q[self.head_xyz]

    def strip_points(self, q) -> np.ndarray:
        """The strips' DOFs' positions (S, 3) [m] (global, on the base's normal line) in q."""
        return self.strip_ref + q[self.strip_xyz]

    def head_rise(self, r3: np.ndarray, t: float) -> float:
        """The head's height above the base along zeta at t, less its start height [m]."""
        b, A = self.motion.at(t)
        zeta = A[:, 2]
        return (r3[0] - b[0]) * zeta[0] + (r3[1] - b[1]) * zeta[1] + (r3[2] - b[2]) * zeta[2] \
            - self.z0[self.pantograph.head]

    def head_step(self, views, zeta, t: float) -> np.ndarray:
        """Each strip's displacement along zeta (S,) [m] that Exudyn's Newton step from the
        iterate makes without a contact force: the masses' residuals along their joints'
        free direction (stages, preloads and uplift along zeta, gravity, inertia, turn
        loads) and the base's offset from where the step takes it, through the
        pantograph's step matrix, plus the strip's move across the held rows onto its
        joint's line; and the user's own loads on the masses at the model's time t
        (_user_loads: without them a load on the head spoilt every step's prediction)."""
        pantograph, h = self.pantograph, self.passage.dt_s
        turn = self.turn_force if not self.user_loads else self.turn_force + self._user_forces(t)
        base_k = pantograph.base_stiffness_N_per_m + NEWMARK_GAMMA / (NEWMARK_BETA * h) * pantograph.base_damping_Ns_per_m
        return head_step(views.q, views.v, views.a, self.chain_xyz, self.chain_ref, pantograph.parents,
                         pantograph.stage_stiffness_N_per_m, pantograph.stage_damping_Ns_per_m, self.stage_len,
                         self.axial_N, pantograph.masses_kg, self.held_zeta, turn, self.base_end, self.rows,
                         self.offsets[pantograph.contact_dofs], pantograph.contact_dofs, zeta, self.head_step_inverse,
                         base_k)

    def head_displacement(self) -> np.ndarray:
        """The head's current displacement from its reference position [m] (global)."""
        return self.mbs.systemData.GetODE2Coordinates(copy=False)[self.head_xyz]

    def base_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The base's current position [m] and frame (the track frame at its position)."""
        node = self.mbs.GetObject(self.base)['nodeNumber']
        r = np.array(self.mbs.GetNodeOutput(node, exu.OutputVariableType.Position))
        return r, self.motion.frame_at(self.mbs.systemData.GetTime() - self.time_offset_s)

    def handover(self, q, v, a) -> PantographHandover:
        return PantographHandover(self.chain_ref + q[self.chain_xyz], v[self.chain_xyz], self.z0.copy(),
                                  np.array(self.stage_len, float), np.array(self.stage_pre, float), self.rows.copy(),
                                  a[self.chain_xyz])
