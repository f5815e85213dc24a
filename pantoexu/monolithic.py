"""The monolithic model: catenary, pantograph and contact in one Exudyn system (method.md 9).

- Catenary: one ObjectGenericODE2 over NodeGenericODE2s of CAT_NODE_GROUP consecutive
  FE nodes each (their free DOFs), with the sparse M, K (droppers taut, stress stiffening included) and C of the static
  state, and the constant load f0; it starts at the static displacement. Its
  coordinates are in nodal frames (catenary.frames: each wire node's DOFs along its
  wire; the same equations with 2.4x fewer non-zeros); the pantograph's are global.
  (One node for all the catenary's DOFs makes each coordinate load cost O(n) per
  residual: 5.6 ms per window step instead of 1.4; one per FE node costs ~10 us more
  per residual of a window than four per node.)
- Pantograph: a base point whose motion is prescribed along the track (velocity-level
  coordinate constraints, their offsets set before every step); three point masses on prismatic
  joints along the base normal zeta(t) (two coordinate constraints each, their rows
  held between Jacobian refreshes and kept on zeta(t) by offsets and turn loads set
  every step); stage spring-dampers along zeta(t) (linear Cartesian ones, their rest
  offset turned with zeta: their Jacobian never goes stale); the uplift on m1 along zeta; gravity. No
  rotational coordinates: the masses only translate along zeta, so the joints' reaction
  moments do not enter the contact dynamics, and the mass matrix stays constant.
- Droppers are taut in K; a slack dropper (N <= 0) gets the compensating load
  f^d = (N + beta k v) B (method.md 4) on its two vertical coordinates, and the
  strip-wire penalty contact (method.md 8) loads the crossing element's nodes and the
  head. Both are computed from the current Newton iterate in Exudyn's pre-Newton
  residual function, so they are implicit (not lagged by a step), and solved with the
  step's linear model (step_compliance): in the first iteration from the predictor's own
  Newton step, so that most steps take one solve. Exudyn's convergence check after that
  solve keeps those loads; the post-Newton function compares them with the converged
  state's and repeats the step if they differ by more than PREDICTED_LOAD_TOL_N.
- Fixed DOFs are held at the state's displacement (zero at supports): a catenary window
  (pantoexu.window) is a state with the DOFs outside it fixed, and a model can go on
  from the state another one ended in (Handover) when the window moves: its
  displacements, velocities, accelerations and multipliers.
- Time integration: Exudyn's implicit Newmark (beta 1/4, gamma 1/2) with modified
  Newton and a sparse LU factorisation kept for the run.

Example
-------
>>> from pantoexu import load_case, initialise                         # doctest: +SKIP
>>> from pantoexu.monolithic import MonolithicModel                    # doctest: +SKIP
>>> model = MonolithicModel(initialise(load_case("cases/curve_insertion/straight.toml")))  # doctest: +SKIP
>>> model.mbs   # the Exudyn MainSystem, for users who want to add items  # doctest: +SKIP
>>> run = model.simulate()                                             # doctest: +SKIP
"""
from __future__ import annotations

import dataclasses
import math
import sys
import time
from math import sqrt

import exudyn as exu
import numpy as np
from numba import njit
from exudyn.utilities import (LoadCoordinate, LoadForceVector, MarkerBodyPosition, MarkerNodeCoordinate,
                              MarkerNodeCoordinates, NodePointGround,
                              ObjectConnectorCartesianSpringDamper, ObjectConnectorCoordinate,
                              ObjectConnectorCoordinateVector, ObjectGenericODE2)

from .catenary.assemble import node_dofs
from .catenary.frames import ModelCatenary, element_to_nodal, model_catenary, nodal_frames
from .catenary.statics import StaticState
from . import interrupt
from .contact import Dewirement, WireDofs, check_strip, contact, nodal_load
from .pantograph import G
from .passage import (QuasiStaticContact, Recorder, Run, SimulationError, SnapshotRecorder, base_pose,
                      quasi_static_contact, rigid_wire_head_height, solver_inputs, strip_ends)
from .step_compliance import ContactLoad, DropperLoads, StepCompliance

NEWMARK_BETA, NEWMARK_GAMMA = 0.25, 0.5
DROPPER_SLOTS = 96  # droppers that may be slack at the same time
# FE nodes per Exudyn node of the catenary: Exudyn gathers each node's coordinates in every
# residual (1: ~10 us more per residual of a window), and each coordinate load costs in
# proportion to its node's size (one node for all: 5.9 ms per step; notes/performance.md, round 13)
CAT_NODE_GROUP = 4
BASE_VELOCITY_DS_M = 1e-3  # central-difference spacing of the base's velocity along the track
JACOBIAN_TURN_RAD = 1e-3  # the joints' rows and the kept LU are refreshed when zeta has turned this much ...
JACOBIAN_MIN_STEPS = 100  # ... but not more often: a refresh costs ~11 ms, nine window steps, and in
# transitions (where zeta turns 1e-3 rad in fewer steps than this) every 25 steps cost a fifth of the time
# for 3e-5 N less error than every 100 (notes/performance.md, round 10)
JACOBIAN_MAX_STEPS = 1000  # and at least this often
# near a model's end (a window's: the next model starts with its rows aligned) a due refresh
# is skipped if the turn, growing as it has since the rows were aligned, stays below this at
# the end: on a circular curve a window then needs none (~11 ms, 2-3 % of its run; round 14)
JACOBIAN_END_TURN_RAD = 2e-3
FRAME_TOL = 1e-12  # a frame that moved less than this since the joints were aligned has not turned
STAGE_GAP_M = 0.15  # geometric spacing of m1, m2 below the head along zeta (no physical effect)
MARKER_MARGIN_M = 10.0  # contact-wire coordinates get load markers this far beyond the passage's ends ...
MARKER_REACH_M = 3.0  # ... and this far from the track in plan (stagger, strip half-length, cant: ~1 m)
MISSING_MARKER = -2  # wire_markers' entry for a coordinate the model has but no marker was made for
RUNAWAY_M = 1.5  # a head or steady-arm displacement beyond this is a divergence
SLACK_TOL_N = 1e-3  # a dropper changes state only when |N| exceeds this (no chattering at N = 0)
SLACK_BEHIND_M = 25.0  # the step solve predicts the slack set from the slack droppers and the taut ones
SLACK_AHEAD_M = 12.0  # from this far behind to this far ahead of the pantograph ...
SLACK_CANDIDATE_N = 20.0  # ... whose force is below this (10 N already caught every change on the test
# stretches, notes/performance.md round 10; one missed is caught by _post_newton, at the cost of a repeated step)
# the loads predicted in a step's first iteration are kept for its convergence check when
# they match the converged state's to this (else the step is repeated with loads re-solved
# in every iteration); below the force differences the Newton tolerance itself leaves
PREDICTED_LOAD_TOL_N = 1e-3


class DropperSlotsFull(SimulationError):
    """More droppers slack at once than the model has load slots for (dropper_slots)."""


@dataclasses.dataclass
class Handover:
    """The state a model ends its passage in, for a next model to go on from (the moving
    catenary window, pantoexu.window): everything the equations carry from step to step.

    u, v (n_dofs,): catenary displacement [m] and velocity [m/s] in mesh numbering (DOFs
    a model did not have: their static values); chain_r, chain_v (4, 3): positions [m] and
    velocities [m/s] of base, m1, m2, m3 (global); z0, stage_len, stage_pre: the
    pantograph's set-up (the springs' reference lengths and preloads); rows (2, 3): the
    prismatic joints' constraint rows; slack (D,), drop_applied: the slack set and the
    loads it had; applied_force, elements: per contact wire, the last contact force [N]
    and element; patch_reach: how far the step solve's influences were found to reach
    [m] per kind of load (step_compliance.StepCompliance.reach; None: not known);
    a (n_dofs,), chain_a (4, 3) [m/s^2] and ae: the catenary's accelerations (mesh
    numbering, global axes; zero where a model did not have the DOF), the pantograph's,
    and the constraints' multipliers the integration goes on from (None: the next model
    has Exudyn compute its own from the equations)."""

    u: np.ndarray
    v: np.ndarray
    chain_r: np.ndarray
    chain_v: np.ndarray
    z0: np.ndarray
    stage_len: np.ndarray
    stage_pre: np.ndarray
    rows: np.ndarray
    slack: np.ndarray
    drop_applied: dict
    applied_force: list
    elements: list
    start_force_N: float
    patch_reach: dict | None = None
    a: np.ndarray | None = None
    chain_a: np.ndarray | None = None
    ae: np.ndarray | None = None


def _sparse(csr) -> exu.MatrixContainer:
    mc = exu.MatrixContainer()
    mc.SetWithSparseMatrix(csr.tocsr())
    return mc


class MonolithicModel:
    """Build the Exudyn system for a static state; `simulate()` runs the passage.

    Attributes users may touch before simulating: `mbs`, `SC`, `settings`
    (exu.SimulationSettings), `passage`. After it: `residual_calls` (residual
    evaluations of the run) and `jacobian_refreshes`, for benchmarks.
    """

    def __init__(self, state: StaticState, dt_s: float | None = None, uplift_N: float | None = None,
                 start_m: float | None = None, end_m: float | None = None, progress: bool = False,
                 rigid_wire: bool = False, head_load=None, preload_force_N: float | None = None,
                 snapshot_every_s: float = 0.0, contact_solve: bool = True,
                 start: QuasiStaticContact | None = None, handover: Handover | None = None,
                 catenary: ModelCatenary | None = None, dropper_slots: int = DROPPER_SLOTS):
        """snapshot_every_s: keep the deformed shape this often for images (0: never);
        rigid_wire: contact with the static wire held rigid (no load on the catenary);
        head_load(t) -> N: a force on the head along zeta instead of the contact (for
        frequency responses); preload_force_N: preloads of stages 2 and 3 for this contact
        force instead of the equilibrium one (a deliberately disturbed start, for tests);
        contact_solve: solve the contact forces and the slack droppers' loads with the step's
        linear model inside the Newton iteration (step_compliance; False: the plain
        fixed-point iteration, same converged result, more iterations); start: the static
        start to use instead of the state's own (a window of the catenary starts from the
        whole line's); handover: go on from the state another model ended in (then the
        passage must start where that one ended); catenary: the state's catenary in nodal
        frames if the caller has it (model_catenary(state, nodal_frames(state.mesh)); a
        window takes its part of the line's: catenary.frames.restricted_catenary);
        dropper_slots: how many droppers may be slack at once (more stop the run with
        DropperSlotsFull; each slot is two loads Exudyn evaluates in every residual).

        The state's fixed DOFs are held at state.u (zero at supports; a catenary window
        holds the DOFs outside it at their static displacement)."""
        self.state = state
        if int(dropper_slots) != dropper_slots or dropper_slots < 1:
            raise ValueError(f"dropper_slots = {dropper_slots!r}; allowed: a whole number >= 1")
        self.dropper_slots = int(dropper_slots)
        self.pant, self.passage = solver_inputs(state, dt_s, uplift_N, start_m, end_m)
        self.progress = progress
        self.snapshot_every_s = snapshot_every_s
        self.rigid_wire, self.head_load = rigid_wire, head_load
        # base pose at every step time, evaluated along the track at once
        steps = np.arange(self.passage.n_steps + 1) * self.passage.dt_s
        self._pose_r, self._pose_A = base_pose(state, self.pant, self.passage.s_at(steps))
        self._pose_v = self._base_velocity(self.passage.s_at(steps))
        # start in static equilibrium of pantograph and elastic (or rigid) catenary
        self.handover = handover
        if handover is not None:
            self.start = QuasiStaticContact(handover.start_force_N, 0.0, handover.u, float(handover.z0[2]),
                                            ~handover.slack)
        elif start is not None:
            self.start = start
        elif rigid_wire or head_load is not None:
            z3, _, _, _ = rigid_wire_head_height(state, self.pant, self.passage, self.passage.start_m)
            self.start = QuasiStaticContact(self.pant.F0, 0.0, state.u, z3, state.taut)
        else:
            self.start = quasi_static_contact(state, self.pant, self.passage, self.passage.start_m)
        if preload_force_N is None:  # equilibrium: with the contact force, or none under head_load
            preload_force_N = 0.0 if head_load is not None else self.start.force_N
        self.preload_force_N = preload_force_N
        # the catenary's coordinates in Exudyn: each node's DOFs in its nodal frame
        # (catenary.frames: the same equations, 2.4x fewer non-zeros)
        self.cat = catenary if catenary is not None else model_catenary(state, nodal_frames(state.mesh))
        self.SC = exu.SystemContainer()
        self.mbs = self.SC.AddSystem()
        self._build_catenary()
        self._build_pantograph()
        self._build_contact_loads()
        self.mbs.Assemble()
        self._index_coordinates()
        self._continue_integration()
        self.settings = self._settings()
        # the loads' step solve in the Newton iteration (not with a rigid wire or a head load)
        self.compliance = (StepCompliance(self.cat, self.pant, self.passage.dt_s, NEWMARK_BETA, NEWMARK_GAMMA,
                                          handover.patch_reach if handover is not None else None)
                           if contact_solve and not rigid_wire and head_load is None else None)

    # ------------------------------------------------------------------ catenary
    def _build_catenary(self):
        cat, mbs = self.cat, self.mbs
        free = cat.free
        node_of_dof = free // 6
        counts = np.bincount(node_of_dof, minlength=self.state.mesh.n_nodes)
        u0 = cat.frames.to_nodal(self.start.u)[free]
        v0 = cat.frames.to_nodal(self.handover.v)[free] if self.handover is not None else np.zeros(len(free))
        # one Exudyn node per CAT_NODE_GROUP consecutive FE nodes with free DOFs
        nodes = np.flatnonzero(counts)
        group = np.arange(len(nodes)) // CAT_NODE_GROUP
        sizes = np.bincount(group, weights=counts[nodes]).astype(int)  # coordinates per Exudyn node
        self.cat_node_of = np.full(self.state.mesh.n_nodes, -1)  # each FE node's position in cat_nodes (-1: none)
        self.cat_node_of[nodes] = group
        self.cat_nodes = []
        start = 0
        # Exudyn items as plain dicts (what NodeGenericODE2(...) turns into): the item classes
        # cost as much again in Python per item
        for c in sizes.tolist():
            self.cat_nodes.append(mbs.AddNode({
                "nodeType": "GenericODE2", "numberOfODE2Coordinates": c, "referenceCoordinates": [0.0] * c,
                "initialCoordinates": u0[start:start + c].tolist(), "initialCoordinates_t": v0[start:start + c].tolist()}))
            start += c
        # position of every FE DOF inside its Exudyn node (-1: fixed)
        self.local = np.full(cat.n_dofs, -1)
        self.local[free] = np.arange(len(free)) - np.repeat(np.cumsum(sizes) - sizes, sizes)
        n = len(free)

        def jacobian(mbs, t, itemNumber, q, q_t, fODE2, fODE2_t):
            jac = exu.MatrixContainer()
            jac.Initialize(n, n, False)  # empty: Exudyn adds K and C itself (no dense numerics)
            return jac

        self.cat_object = mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=self.cat_nodes, massMatrix=_sparse(cat.M), stiffnessMatrix=_sparse(cat.K),
            dampingMatrix=_sparse(cat.C), forceVector=cat.f0.tolist(), jacobianUserFunction=jacobian))

    def _marker(self, dof: int):
        node = self.cat_nodes[self.cat_node_of[dof // 6]]
        return self.mbs.AddMarker({"markerType": "NodeCoordinate", "nodeNumber": node, "coordinate": int(self.local[dof])})

    # ---------------------------------------------------------------- pantograph
    def _build_pantograph(self):
        """Base and three masses as points: the base's motion is prescribed along the
        track (_prescribe_base), each mass is held on the line base + z zeta(t) by two coordinate
        constraints (the prismatic joint; _align_with_track keeps it on zeta(t)).
        No rotations: the mass matrix stays constant (notes/performance.md)."""
        mbs, pant, st, pas = self.mbs, self.pant, self.state, self.passage
        r0, A0 = base_pose(st, pant, pas.start_m)
        dr, _, dA = st.track.pose_rates(pas.start_m, [0, 0, pant.roof_height_m])
        v = pas.speed_mps
        omega_skew = v * dA @ A0.T
        omega = np.array([omega_skew[2, 1], omega_skew[0, 2], omega_skew[1, 0]])
        z3 = self.start.z3_m
        ho = self.handover
        self.z0 = ho.z0 if ho is not None else np.array([z3 - 2 * STAGE_GAP_M, z3 - STAGE_GAP_M, z3])
        zeta = A0[:, 2]

        def point(k, offset, mass, gravity):
            if ho is not None:  # where the previous model left it
                r, vel = ho.chain_r[k], ho.chain_v[k]
            else:
                r = r0 + offset * zeta
                vel = v * dr + np.cross(omega, r - r0)
            if k == 0:  # the base: its velocity is prescribed (_prescribe_base)
                vel = self._pose_v[0]
            return mbs.CreateMassPoint(referencePosition=r.tolist(), initialVelocity=vel.tolist(),
                                       mass=mass, gravity=[0, 0, -G] if gravity else [0, 0, 0])

        self.base = point(0, 0.0, 1.0, False)  # its mass does not matter: all coordinates prescribed
        self._base_end = (ho.chain_r[0] if ho is not None else r0).copy()  # where the step being taken ends
        self._aligned_frame = A0
        # the joints' rows, held between Jacobian refreshes (_align_with_track)
        self._rows = A0[:, :2].T.copy()
        if ho is not None:  # turned as little as possible from the previous model's
            self._rows = ho.rows.copy()
            self._rows = self._constraint_rows(zeta)
        self._held_zeta = zeta.copy()  # the direction the held rows are normal to
        self._offsets = np.zeros((3, 2))  # the joints' offsets and turn loads [N] on m1, m2, m3
        self._turn_force = np.zeros((3, 3))
        self._last_joint_acc: np.ndarray | None = None  # m1..m3 accelerations as last used (3, 3)
        self._jacobian_step, self.jacobian_refreshes = 0, 0
        self._holding = False  # the rows are held off zeta(t): offsets and turn loads are set
        self._prescribe_base()
        self.bodies = [point(k + 1, self.z0[k], float(pant.m[k]), True) for k in range(3)]
        base_coords = mbs.AddMarker(MarkerNodeCoordinates(nodeNumber=mbs.GetObject(self.base)["nodeNumber"]))
        # ConnectorCoordinateVector acts on the markers' current positions (reference plus
        # displacement; measured on Exudyn 1.13.6): S1 p_base - S0 p_mass = offset = 0 with
        # S0 = S1 = two rows normal to zeta (first [xi eta]^T) keeps the mass on the base's
        # normal line
        self.line_constraints, self.mass_loads = [], []
        for k, b in enumerate(self.bodies):
            coords = mbs.AddMarker(MarkerNodeCoordinates(nodeNumber=mbs.GetObject(b)["nodeNumber"]))
            self.line_constraints.append(mbs.AddObject(ObjectConnectorCoordinateVector(
                markerNumbers=[coords, base_coords], scalingMarker0=self._rows.tolist(),
                scalingMarker1=self._rows.tolist(), offset=[0.0, 0.0])))
            self.mass_loads.append(mbs.AddLoad(LoadForceVector(
                markerNumber=mbs.AddMarker(MarkerBodyPosition(bodyNumber=b, localPosition=[0, 0, 0])),
                loadVector=[0.0, 0.0, 0.0])))
        # stage springs, preloaded for static equilibrium at F0 on level track
        g_zeta = G * zeta[2]
        pre = pant.stage_preloads(self.start.force_N if self.head_load is None else 0.0, g_zeta)
        # a disturbed start changes only the upper stages: their preloads do not move the
        # static equilibrium (stage 1's would: it is the frame spring k1)
        pre[1:] = pant.stage_preloads(self.preload_force_N, g_zeta)[1:]
        chain = [self.base] + self.bodies
        lengths = np.diff(np.concatenate([[0.0], self.z0]))
        if ho is not None:
            pre, lengths = ho.stage_pre, ho.stage_len
        self.stage_pre, self.stage_len = pre, lengths
        # each stage: k (d - length zeta(t)) + c d' with d the upper point's position from the
        # lower's, the offset turned with zeta(t) (_align_with_track). Along zeta this is the
        # stage's spring-damper (method.md 7); across zeta the joints hold the masses.
        # Exudyn's SpringDamper along the points' line would do the same, but its Jacobian
        # turns with the line: kept between refreshes, it went stale in transitions and cost
        # a second Newton solve there (notes/performance.md, round 12)
        self.springs = []
        for k in range(3):
            ends = [mbs.AddMarker(MarkerBodyPosition(bodyNumber=b, localPosition=[0, 0, 0]))
                    for b in (chain[k], chain[k + 1])]
            self.springs.append(mbs.AddObject(ObjectConnectorCartesianSpringDamper(
                markerNumbers=ends, stiffness=[float(pant.k[k])] * 3, damping=[float(pant.c[k])] * 3,
                offset=(float(lengths[k]) * zeta).tolist())))
        # the stages' preloads (compressive: each pushes its upper mass up, its lower one
        # down) and the uplift on m1, constant forces along zeta(t) on m1, m2, m3 [N]; set
        # with the turn loads, on the same load per mass
        self.axial_N = np.asarray(pre, float) - np.append(np.asarray(pre[1:], float), 0.0)
        self.axial_N[0] += pant.uplift_N
        for ld, f in zip(self.mass_loads, np.outer(self.axial_N, zeta).tolist()):
            mbs.SetLoadParameter(ld, "loadVector", f)
        self.head_marker = mbs.AddMarker(MarkerBodyPosition(bodyNumber=self.bodies[2], localPosition=[0, 0, 0]))
        self.head_force = mbs.AddLoad(LoadForceVector(markerNumber=self.head_marker, loadVector=[0, 0, 0]))

    def _base_velocity(self, s) -> np.ndarray:
        """The base's velocity [m/s] (global) at track positions s (n,): central differences
        of the base pose BASE_VELOCITY_DS_M apart (the track's splines are C2), times the speed."""
        s = np.asarray(s, float)
        lo = np.maximum(s - BASE_VELOCITY_DS_M, 0.0)
        hi = np.minimum(s + BASE_VELOCITY_DS_M, self.state.track.length_m)
        dr = base_pose(self.state, self.pant, hi)[0] - base_pose(self.state, self.pant, lo)[0]
        return self.passage.speed_mps * dr / (hi - lo)[..., None]

    def _prescribe_base(self):
        """The base point follows the track: its three velocities are constrained to the
        track's (velocity-level constraints; offsets set before every step, which Exudyn
        evaluates at the step's end time), its position is their trapezoidal integral.

        Why not its positions: with positions prescribed, the trapezoidal rule leaves the
        base's velocity an undamped period-2 mode (v_n + v_n+1 = 2 (r_n+1 - r_n) / h, so an
        alternation of v is never seen by the positions); excited on curves, it kept the
        joints' multipliers alternating by hundreds of N at dt = 1.25 ms and Newton taking
        a second solve (notes/performance.md, round 6). The position this leaves to the
        integration drifts from the track's by ~2e-8 m per second of passage (5.4e-8 m
        after the 210 m of tests/data/short_curve.toml)."""
        mbs = self.mbs
        node = mbs.GetObject(self.base)["nodeNumber"]
        ground = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
        g_marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
        self.base_constraints = []
        for j in range(3):
            n_marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=j))
            self.base_constraints.append(mbs.AddObject(ObjectConnectorCoordinate(
                markerNumbers=[g_marker, n_marker], offset=float(self._pose_v[0][j]), velocityLevel=True)))

    def _move_base(self, t):
        """Set the base constraints' offsets to the track's velocity at t, and keep where
        the step ending at t takes the base (for the loads predicted in the step)."""
        k = self._step_at(t)
        vel = self._pose_v[k] if k is not None else self._base_velocity(float(self.passage.s_at(t)))
        g = self.chain_xyz[0]
        q, v = self._q, self._v  # at t - h
        self._base_end = self.chain_ref[0] + q[g] + 0.5 * self.passage.dt_s * (v[g] + vel)
        for j, c in enumerate(self.base_constraints):
            self.mbs.SetObjectParameter(c, "offset", float(vel[j]))

    def _align_with_track(self, t, step: int):
        """Keep the prismatic joints on the line base + z zeta(t), and the uplift along zeta(t).

        The joints' constraint rows R_J are held between Jacobian refreshes, so that the
        kept Jacobian stays exact: rows re-set every step left it stale, which cost a third
        residual per step in transitions (notes/performance.md, round 4). With R(t) the
        rows normal to zeta(t), two terms make the held joint the joint along zeta(t):
        - the offset R_J (p_b - p_m) = -z* R_J zeta(t) puts its line through p_b + z* zeta(t),
          z* the mass's height along zeta(t) predicted as q + h v + h^2/2 a;
        - the load (R(t) - R_J)^T lambda on the mass turns the reaction R_J^T lambda onto R(t),
          lambda the last step's multipliers (smooth: _smooth_joint_accelerations).
        What remains is the turn since the refresh (< JACOBIAN_TURN_RAD) times the step's
        changes in z and lambda: 1.2e-4 N in the contact force against the joint re-aligned
        every step on a transition into R = 1500 m (3e-5 N with a refresh every 25 steps
        instead of 100); 7e-3 N where a transition meets the circular curve (the roll
        rate's kink), on R = 6000 m, measured with refreshes every 25 steps."""
        A = self._frame_at(t)
        turning = _moved(A, self._aligned_frame, FRAME_TOL)
        if not turning and not self._holding:
            return  # straight, level track: nothing turns (and no allocations in Exudyn)
        self._aligned_frame = A
        zeta = A[:, 2]
        self._smooth_joint_accelerations()
        since = step - self._jacobian_step
        # where the track stops turning, the rows are aligned with it for good
        if not turning or since >= JACOBIAN_MAX_STEPS or (since >= JACOBIAN_MIN_STEPS and
                                                          self._refresh_due(zeta, step, since)):
            self._refresh_rows(zeta, step)
        self._holding = turning
        self._hold_joints(t, zeta)

    def _refresh_due(self, zeta: np.ndarray, step: int, since: int) -> bool:
        """Whether the held rows have turned off zeta by more than JACOBIAN_TURN_RAD, and
        would turn beyond JACOBIAN_END_TURN_RAD by the model's end at their rate since the
        last alignment `since` steps ago."""
        turn = _turn_off(self._rows, zeta)
        if turn <= JACOBIAN_TURN_RAD:
            return False
        return turn * (self.passage.n_steps - step + since) / since > JACOBIAN_END_TURN_RAD

    def _smooth_joint_accelerations(self):
        """Take the period-2 alternation out of the masses' accelerations across their joints.

        With the trapezoidal rule and index-3 constraints, the constrained components of
        the accelerations (and the joints' multipliers with them) carry an undamped
        alternation from step to step, excited wherever the joint's motion is not smooth
        to the scheme (window starts, refreshes, the rows held off zeta): hundreds of N in
        the multipliers along curves. For rows held fixed it is a null mode: positions and
        velocities do not see it (a_n + a_n+1 enters both), so replacing a_n across the held
        rows by its mean with the last step's changes neither, only the multipliers that
        follow (rows that turn would leak it along zeta, and so did the turn loads). Left in,
        it made the kept Jacobian's one solve leave mN of residual across the joints, and
        Newton take extra solves on curves (notes/performance.md, round 5). An alternation
        carried by the velocities across the rows it cannot reach: one of ~30 N stays
        through the R = 4000 m case's transition (round 12)."""
        a = self._a  # a view of Exudyn's: written in place
        self._last_joint_acc = _smoothed_across(a, self.chain_xyz[1:], self._rows, self._last_joint_acc)

    def _hold_joints(self, t, zeta: np.ndarray):
        """Set the held joints' offsets, the masses' loads (turn loads, and the preloads and
        uplift along zeta) and the stage springs' offsets for the step ending at t
        (_align_with_track)."""
        mbs = self.mbs
        q, v, a = self._q, self._v, self._a
        lam = self._lam  # the joints' multipliers of the last step: at line_ae_xy
        self._offsets, self._turn_force, loads, springs = _joint_holds(
            q, v, a, lam, self.chain_xyz[1:], self.chain_ref[1:], self.line_ae_xy, self._base_end, zeta,
            self.passage.dt_s, self._rows, self.axial_N, self.stage_len)
        for c, ld, spring, offset, force, rest in zip(self.line_constraints, self.mass_loads, self.springs,
                                                      self._offsets.tolist(), loads.tolist(), springs.tolist()):
            mbs.SetObjectParameter(c, "offset", offset)
            mbs.SetLoadParameter(ld, "loadVector", force)
            mbs.SetObjectParameter(spring, "offset", rest)

    def _refresh_rows(self, zeta: np.ndarray, step: int):
        """Re-align the held rows with zeta and ask Exudyn for a new Jacobian."""
        rows = self._rows = self._constraint_rows(zeta)
        self._held_zeta = zeta.copy()
        for c in self.line_constraints:
            self.mbs.SetObjectParameter(c, "scalingMarker0", rows.tolist())
            self.mbs.SetObjectParameter(c, "scalingMarker1", rows.tolist())
        self.mbs.solverSignalJacobianUpdate = True
        self._jacobian_step = step
        self.jacobian_refreshes += 1

    def _constraint_rows(self, zeta: np.ndarray) -> np.ndarray:
        """Two orthonormal rows spanning the plane normal to zeta, turned as little as
        possible from the previous ones (2, 3). Any such pair makes the same prismatic
        joint; turning them with the track's yaw instead (xi, eta) would make the kept
        Jacobian's constraint rows stale ten times faster on a canted curve, where zeta
        itself turns only by the yaw rate times the cant angle."""
        return _rows_normal_to(self._rows, zeta)

    # ---------------------------------------------------------- contact, droppers
    def _passage_nodes(self, wire) -> np.ndarray:
        """Which nodes of a contact wire (n,) lie where the strip passes: within
        MARKER_REACH_M (plan distance) of the track between the passage's ends, extended
        by MARKER_MARGIN_M along the track."""
        pas = self.passage
        s = np.arange(max(pas.start_m - MARKER_MARGIN_M, 0.0),
                      min(pas.end_m + MARKER_MARGIN_M, self.state.track.length_m) + 0.5, 0.5)
        s[-1] = min(s[-1], self.state.track.length_m)
        track = self.state.track.position(s)[:, :2]
        xy = wire.x0[:, :2]
        box = np.flatnonzero(((xy >= track.min(axis=0) - MARKER_REACH_M) &
                              (xy <= track.max(axis=0) + MARKER_REACH_M)).all(axis=1))
        near = np.zeros(len(wire.nodes), bool)
        d2 = ((xy[box, None] - track[None]) ** 2).sum(axis=2)
        near[box] = d2.min(axis=1) <= MARKER_REACH_M ** 2
        return near

    def _build_contact_loads(self):
        st = self.state
        # markers for the free coordinates of the contact-wire nodes the strip can reach:
        # -1 a coordinate the model does not have, MISSING_MARKER one it has but without a
        # marker (a contact there stops the run, _apply_contact)
        self.wire_markers = []
        self.wire_mesh_dofs = [node_dofs(w.nodes) for w in self.passage.wires]  # (n, 6) per wire
        for w, dofs in zip(self.passage.wires, self.wire_mesh_dofs):
            marks = np.where(self.local[dofs] >= 0, MISSING_MARKER, -1)
            near = self._passage_nodes(w)
            for idx in zip(*np.nonzero((self.local[dofs] >= 0) & near[:, None])):
                marks[idx] = int(self._marker(int(dofs[idx])))
            self.wire_markers.append(marks)
        # 12 coordinate loads per wire, re-targeted to the element in contact (none for a
        # wire held entirely outside a catenary window)
        self.wire_loads = []
        for marks in self.wire_markers:
            any_marker = int(marks[marks >= 0][0]) if (marks >= 0).any() else None
            self.wire_loads.append([self.mbs.AddLoad(LoadCoordinate(markerNumber=any_marker, load=0.0))
                                    for _ in range(12)] if any_marker is not None else [])
        # droppers: compensating loads on the vertical coordinates of both ends
        B = st.droppers.B
        e = np.asarray(B[:, 6 * st.mesh.dropper_nodes[:, 1] + 2].diagonal()).ravel()
        if not np.allclose(np.abs(e), 1.0, atol=1e-12):
            raise NotImplementedError("the Exudyn dropper path assumes vertical droppers")
        self.drop_dofs = 6 * st.mesh.dropper_nodes + 2  # (D, 2) [CW z, MW z]
        # droppers with a held end (outside a catenary window) stay as they are in K: taut
        self.drop_live = (self.local[self.drop_dofs] >= 0).all(axis=1)
        self.drop_markers = [[int(self._marker(int(d))) for d in pair] if live else None
                             for pair, live in zip(self.drop_dofs, self.drop_live)]
        # a pool of load pairs re-targeted to the droppers that are slack: Exudyn evaluates
        # every load in every residual, and one pair per dropper cost ~20 % of it
        n_slots = min(int(self.drop_live.sum()), self.dropper_slots)  # a window: only its own droppers can slacken
        first = self.drop_markers[int(np.argmax(self.drop_live))]
        self.slot_loads = [[self.mbs.AddLoad(LoadCoordinate(markerNumber=mk, load=0.0)) for mk in first]
                           for _ in range(n_slots)]
        self.free_slots = list(range(n_slots))[::-1]
        self.slot_of: dict[int, int] = {}

    def _index_coordinates(self):
        """Global ODE2 indices, available after Assemble."""
        st, mbs = self.state, self.mbs
        start = np.array([mbs.GetNodeODE2Index(nd) for nd in self.cat_nodes])
        node = self.cat_node_of[np.arange(st.mesh.n_dofs) // 6]
        self.gidx = np.where(self.local >= 0, start[np.maximum(node, 0)] + self.local, -1)
        # what a DOF the model does not have stays at (zero at supports, static outside a window)
        u_model = self.cat.u
        self.wire_dofs = [WireDofs(self.gidx[d], u_model[d], self.cat.frames.R[w.nodes])
                          for w, d in zip(self.passage.wires, self.wire_mesh_dofs)]
        # per wire node: global -> nodal axes of its displacements and rotations (6, 6)
        self.wire_to_nodal = [self.cat.frames.blocks(w.nodes) for w in self.passage.wires]
        self.drop_cw, self.drop_mw = self.gidx[self.drop_dofs].T.copy()  # each dropper's CW z and MW z coordinate
        arm_nodes = np.array([a.cw_node for a in st.mesh.arms], int)
        self.arm_gidx = self.gidx[6 * arm_nodes + 2]
        self.arm_static = st.u[6 * arm_nodes + 2]
        n = len(st.free)
        if not np.array_equal(self.gidx[st.free], np.arange(n)):
            raise AssertionError("the catenary's coordinates are expected first, in free-DOF order")
        self.n_cat = n
        # base, m1, m2, m3 (the head): ODE2 indices and reference positions
        chain_nodes = [mbs.GetObject(b)['nodeNumber'] for b in [self.base] + self.bodies]
        self.chain_xyz = np.array([mbs.GetNodeODE2Index(nd) for nd in chain_nodes])[:, None] + np.arange(3)  # (4, 3)
        self.chain_ref = np.array([mbs.GetNodeOutput(nd, exu.OutputVariableType.Position,
                                                     configuration=exu.ConfigurationType.Reference)
                                   for nd in chain_nodes])  # (4, 3)
        self.head_xyz, self.head_ref = self.chain_xyz[3], self.chain_ref[3]
        # the AE indices of the joints' two rows (3, 2)
        self.line_ae_xy = np.array([mbs.systemData.GetObjectLTGAE(c)[0] for c in self.line_constraints])[:, None] \
            + np.arange(2)
        self.head_step_inverse = np.linalg.inv(self.pant.step_matrix(self.passage.dt_s, NEWMARK_BETA, NEWMARK_GAMMA))
        self.k_drop = st.droppers.k(st.l0_m)
        self.N0_drop = st.droppers.N0(st.l0_m)
        self._all_droppers = np.arange(len(self.N0_drop))
        drop_s = st.mesh.node_s_m[st.mesh.dropper_nodes[:, 0]]  # track position of each dropper
        self._drop_order = np.argsort(drop_s, kind="stable")
        self._drop_s_sorted = drop_s[self._drop_order]
        self.beta = st.case.catenary.rayleigh_beta_s
        # a dropper's stiffness within one step, elastic plus Rayleigh viscous (step_compliance)
        self.k_step_drop = self.k_drop * (1.0 + self.beta * NEWMARK_GAMMA / (NEWMARK_BETA * self.passage.dt_s))
        self.slack = ~self.start.taut & self.drop_live
        self.elements = [0] * len(self.passage.wires)
        self.load_element = [-1] * len(self.passage.wires)
        self.applied_force = [0.0] * len(self.passage.wires)
        self.applied_at = [(-1, 0.0)] * len(self.passage.wires)  # (element, xi) of the applied contact loads
        self.drop_applied: dict[int, float] = {}
        ho = self.handover
        if ho is not None:  # the loads the handed-over state responded to
            self.elements, self.applied_force = list(ho.elements), list(ho.applied_force)
            self.drop_applied = {d: c for d, c in ho.drop_applied.items() if self.slack[d]}
        self.residual_calls = 0
        self._last_contact = None
        self._key_index: dict[tuple, np.ndarray] = {}  # _contact_key's coordinates per crossed elements
        self._predicted = False  # the last pre-Newton call solved the loads from a predictor
        self._kept_prediction = False  # the iterate Exudyn checks has the predicted loads
        self.predictions_refused = 0

    # ------------------------------------------------------------- per residual
    def _step_at(self, t) -> int | None:
        """The step whose time t is (the tables _pose_r, _pose_A, _pose_v), or None."""
        k = int(round(t / self.passage.dt_s))
        return k if 0 <= k < len(self._pose_r) and abs(t - k * self.passage.dt_s) <= 1e-9 else None

    def _base_at(self, t):
        """Prescribed base position and frame at t: from the table of step times, or
        evaluated (cached per time value: many calls share one t)."""
        k = self._step_at(t)
        if k is not None:
            return self._pose_r[k], self._pose_A[k]
        if t != getattr(self, "_base_t", None):
            self._base_t = t
            self._base = base_pose(self.state, self.pant, float(self.passage.s_at(t)))
        return self._base

    def _frame_at(self, t):
        return self._base_at(t)[1]

    def evaluate_contact(self, q, t, converged: bool = False):
        """Contact points of every wire the strip crosses, from coordinates q at time t.

        The search starts from the element of the last converged step; only a converged
        state moves that start (a Newton iterate far from convergence must not drag the
        search along the wire)."""
        A = self._frame_at(t)
        r3 = self.head_ref + q[self.head_xyz]
        ra, rb = strip_ends(r3, A, self.pant.strip_length_m)
        zeta = A[:, 2]
        pts = []
        for w_i, (wire, dofs) in enumerate(zip(self.passage.wires, self.wire_dofs)):
            cp = contact(wire, dofs, q, ra, rb, zeta, self.passage.contact_stiffness,
                         self.passage.wire_radius_m, self.elements[w_i], loads=self.compliance is None)
            if cp is not None and cp.on_strip and not self.wire_loads[w_i]:
                raise SimulationError(f"the strip touches contact wire {w_i} at t = {t:.4f} s, but the model "
                                      f"does not load that wire: it is outside the catenary window (make the "
                                      f"window larger) or more than {MARKER_REACH_M} m from the track")
            pts.append(cp)
            if cp is not None and converged:
                self.elements[w_i] = cp.element
        return pts, r3, zeta

    def _apply_contact(self, pts, r3, zeta):
        mbs = self.mbs
        total_f = np.zeros(3)
        for w_i, cp in enumerate(pts):
            loads = self.wire_loads[w_i]
            if cp is None or self.rigid_wire or not cp.on_strip:  # no force on this wire
                for ld in loads:
                    mbs.SetLoadParameter(ld, 'load', 0.0)
                continue
            marks = self.wire_markers[w_i][cp.element:cp.element + 2].ravel()
            if self.load_element[w_i] != cp.element:
                if (marks == MISSING_MARKER).any():
                    raise SimulationError(f"the strip touches contact wire {w_i} at element {cp.element}, outside "
                                          f"the stretch the model loads (monolithic.MARKER_MARGIN_M, _REACH_M)")
                for ld, mk in zip(loads, marks):
                    if mk >= 0:
                        mbs.SetLoadParameter(ld, 'markerNumber', int(mk))
                self.load_element[w_i] = cp.element
            forces = element_to_nodal(self.wire_to_nodal[w_i][cp.element:cp.element + 2], cp.node_forces)
            for ld, mk, f in zip(loads, marks, forces.tolist()):
                mbs.SetLoadParameter(ld, 'load', f if mk >= 0 else 0.0)
        for w_i, cp in enumerate(pts):
            self.applied_force[w_i] = cp.force_N if cp is not None and not self.rigid_wire else 0.0
            self.applied_at[w_i] = (cp.element, cp.xi) if cp is not None else (-1, 0.0)
            if cp is not None:
                total_f -= cp.force_N * zeta
        mbs.SetLoadParameter(self.head_force, 'loadVector', total_f.tolist())

    def _dropper_loads(self, q, v) -> tuple[np.ndarray, np.ndarray]:
        """The droppers in the slack set (fixed during a Newton solve) and their
        compensating loads f = N0 + k (d + beta_R d') [N] from the iterate."""
        idx = np.flatnonzero(self.slack)
        return idx, self._dropper_forces(q, v, idx)

    def _dropper_forces(self, q, v, idx: np.ndarray | None = None) -> np.ndarray:
        """Droppers' total (elastic + beta K viscous) forces N0 + k (d + beta_R d') [N] from
        coordinates q, v (droppers idx; default all)."""
        return _total_dropper_forces(self.N0_drop, self.k_drop, self.drop_cw, self.drop_mw, self.beta, q, v,
                                     self._all_droppers if idx is None else idx)

    def _apply_droppers(self, idx: np.ndarray, comp: np.ndarray):
        """Set the slack droppers' loads `comp` on their pool slots; free the slots of
        droppers that are taut again."""
        sl, mbs = self.slack, self.mbs
        for d in [d for d in self.slot_of if not sl[d]]:
            j = self.slot_of.pop(d)
            for ld in self.slot_loads[j]:
                mbs.SetLoadParameter(ld, 'load', 0.0)
            self.free_slots.append(j)
            self.drop_applied.pop(d, None)
        for d, c in zip(idx.tolist(), comp.tolist()):
            self.drop_applied[d] = c
            j = self.slot_of.get(d)
            if j is None:
                if not self.free_slots:
                    self._slots_full = True  # Exudyn re-raises a user function's error as its own
                    raise self._slots_full_error()
                j = self.free_slots.pop()
                self.slot_of[d] = j
                for ld, mk in zip(self.slot_loads[j], self.drop_markers[d]):
                    mbs.SetLoadParameter(ld, 'markerNumber', mk)
            mbs.SetLoadParameter(self.slot_loads[j][0], 'load', -c)
            mbs.SetLoadParameter(self.slot_loads[j][1], 'load', c)

    def _slots_full_error(self) -> DropperSlotsFull:
        return DropperSlotsFull(f"more than {len(self.slot_loads)} droppers slack at once near t = "
                                f"{self.recorder.k * self.passage.dt_s:.4f} s (MonolithicModel's dropper_slots, "
                                f"default monolithic.DROPPER_SLOTS)")

    def _post_newton(self, mbs, t):
        """Update the slack set from the converged step; a change repeats the step
        (Exudyn's discontinuous iteration), as the published scheme iterates f^d."""
        q, v = self._q, self._v
        # total (elastic + beta K viscous) force: with damping, the elastic part alone is
        # not monotone in the state and the slack set can chatter (notes/dynamics.md)
        N = self._dropper_forces(q, v)
        kept, self._kept_prediction = self._kept_prediction, False
        if kept and self._prediction_error(q, t, N) > PREDICTED_LOAD_TOL_N:
            self.predictions_refused += 1
            return [1.0, -1.0]  # repeat the step, loads re-solved in every iteration
        self.slack, changed = _slack_update(N, self.slack, self.drop_live, SLACK_TOL_N)
        return [float(changed), -1.0]

    def _prediction_error(self, q, t, N) -> float:
        """Largest difference [N] between the loads set from the first iteration's
        prediction and those of the converged state: contact forces (and their shift
        along the element) and slack droppers' loads. The contact evaluated here is the
        one the record reuses."""
        pts, r3, zeta = self.evaluate_contact(q, t)
        self._last_contact = (t, self._contact_key(q, pts), (pts, r3, zeta))
        off = 0.0
        for w, cp in enumerate(pts):
            f = cp.force_N if cp is not None and cp.on_strip else 0.0
            off = max(off, abs(f - self.applied_force[w]))
            if f > 0.0:
                e, xi = self.applied_at[w]
                if e != cp.element:
                    return math.inf
                off = max(off, f * abs(xi - cp.xi))
        for d, c in self.drop_applied.items():
            off = max(off, abs(float(N[d]) - c))
        return off

    def _pre_newton(self, mbs, t, newton_it, disc_it):
        self.residual_calls += 1
        if newton_it == 1 and disc_it == 0 and self._predicted:
            # the convergence check of a predicted step: the loads stay; _post_newton
            # checks them against the converged state
            self._kept_prediction, self._predicted = True, False
            return
        self._kept_prediction = False
        q, v = self._q, self._v
        idx, comp = self._dropper_loads(q, v)
        if self.head_load is not None:
            self._apply_droppers(idx, comp)
            f = float(self.head_load(t)) * self._frame_at(t)[:, 2]
            mbs.SetLoadParameter(self.head_force, 'loadVector', f.tolist())
            return
        # an iterate off the strip carries no contact force there; a converged state
        # off the strip stops the run (checked in _record)
        pts, r3, zeta = self.evaluate_contact(q, t)
        self._last_contact = (t, self._contact_key(q, pts), (pts, r3, zeta))
        self._predicted = self.compliance is not None and newton_it == 0
        if self.compliance is not None:
            # first iteration: the predictor has not responded to any load yet
            a = self._a if newton_it == 0 else None
            pts, idx, comp = self._solve_step_loads(pts, zeta, idx, comp, q, v, a, t)
        self._apply_droppers(idx, comp)
        self._apply_contact(pts, r3, zeta)

    def _slack_candidates(self, q, v, t) -> tuple[np.ndarray, np.ndarray]:
        """Taut droppers that may slacken in the step ending at t: from SLACK_BEHIND_M
        behind the pantograph to SLACK_AHEAD_M ahead of it, with a force below
        SLACK_CANDIDATE_N in the iterate; and those forces [N]."""
        s = float(self.passage.s_at(t))
        return _slack_candidates(self._drop_s_sorted, self._drop_order, self.slack, self.drop_live, s - SLACK_BEHIND_M,
                                 s + SLACK_AHEAD_M, self.N0_drop, self.k_drop, self.drop_cw, self.drop_mw, self.beta,
                                 q, v, SLACK_CANDIDATE_N)

    def _solve_step_loads(self, pts: list, zeta: np.ndarray, idx: np.ndarray, comp: np.ndarray, q, v, a, t):
        """Contact forces, the slack set and the slack droppers' loads of the step's
        linear model (step_compliance), the slack set predicted among the slack droppers
        and the _slack_candidates (the post-Newton check still decides it). a: the
        accelerations of a predictor that has not responded to any load (first iteration
        of a step), None for an iterate that responded to the loads applied before it.
        Returns the points with their loads, the slack droppers and their loads."""
        cand, cand_forces = self._slack_candidates(q, v, t)
        both = np.concatenate([idx, cand])
        drops = DropperLoads(np.concatenate([comp, cand_forces]),
                             np.array([self.drop_applied.get(d, 0.0) for d in both.tolist()]),
                             self.k_step_drop[both], both, self.drop_dofs[both],
                             np.arange(len(both)) < len(idx))
        on = [w for w, cp in enumerate(pts) if cp is not None and cp.on_strip]
        contacts = [ContactLoad(pts[w].gap_m, self.applied_force[w],
                                self.compliance.element(w, self.passage.wires[w], pts[w].element, zeta), pts[w].xi)
                    for w in on]
        predictor = None
        if a is not None:
            n = self.n_cat
            predictor = (q[:n], v[:n], a[:n])
            head = self._head_step(q, v, a, t, zeta)
            for c in contacts:  # the predictor's own step, without the contact loads
                c.gap_m -= head
                c.applied_N = 0.0
        forces, loads, slack = self.compliance.solve(contacts, drops, self.passage.contact_stiffness, SLACK_TOL_N,
                                                     predictor)
        self.slack[both] = slack
        pts = list(pts)  # the evaluated points stay as they were
        for w, f in zip(on, forces.tolist()):
            cp = pts[w]
            pts[w] = cp.loaded(f, nodal_load(self.passage.wires[w], cp.element, cp.xi, f * zeta))
        for w, cp in enumerate(pts):  # off the strip: no load
            if cp is not None and cp.node_forces is None:
                pts[w] = cp.loaded(cp.force_N, np.zeros(12))
        return pts, both[slack], loads[slack]

    def _head_step(self, q, v, a, t, zeta) -> float:
        """The head's displacement along zeta [m] that Exudyn's Newton step from this
        iterate makes without a contact force: the three masses' residuals along their
        joints' free direction (the stages' spring-dampers, preloads and the uplift along
        zeta, gravity, inertia, turn loads) and the base's offset from where the step takes it,
        through the pantograph's step matrix, plus the head's move across the held rows
        onto its joint's line (_align_with_track)."""
        pant, h = self.pant, self.passage.dt_s
        base_k = pant.k[0] + NEWMARK_GAMMA / (NEWMARK_BETA * h) * pant.c[0]
        return _head_step(q, v, a, self.chain_xyz, self.chain_ref, pant.k, pant.c, self.stage_len, self.axial_N,
                          pant.m, self._held_zeta, self._turn_force, self._base_end, self._rows, self._offsets[2],
                          zeta, self.head_step_inverse[2], base_k)

    # ------------------------------------------------------------------ stepping
    def _settings(self) -> exu.SimulationSettings:
        ss = exu.SimulationSettings()
        ti = ss.timeIntegration
        ti.numberOfSteps = self.passage.n_steps
        ti.endTime = self.passage.duration_s
        ti.generalizedAlpha.useNewmark = True
        ti.generalizedAlpha.newmarkBeta = NEWMARK_BETA
        ti.generalizedAlpha.newmarkGamma = NEWMARK_GAMMA
        ti.generalizedAlpha.useIndex2Constraints = False  # index 3: the rheonomic base joint needs it
        # a handed-over state goes on with its accelerations (_continue_integration)
        ti.generalizedAlpha.computeInitialAccelerations = not self._continued
        ti.generalizedAlpha.resetAccelerations = False
        ti.newton.useModifiedNewton = True
        ti.newton.modifiedNewtonJacUpdatePerStep = False
        # 1e-3 let a pantograph against a rigid wire on R = 1500 m gain energy and run away
        # after 13 s (the force of an unconverged iterate is what the step keeps); 1e-4 left
        # a bias of up to 0.3 % in the statistics on the R = 4000 m curve (the kept Jacobian
        # has the prismatic joints' old directions); 1e-5 matches a 1e-10 run to 0.002 N at
        # the same cost there, and straight steps still take one solve (notes/performance.md)
        ti.newton.relativeTolerance = 1e-5
        ti.newton.absoluteTolerance = 1e-9
        ti.newton.maxIterations = 25
        ti.verboseMode = 0
        ti.adaptiveStep = False
        ti.discontinuous.iterationTolerance = 0.5  # any change of the slack set repeats the step
        ti.discontinuous.maxIterations = 8
        ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
        ss.solution.file.write = False
        ss.show.statistics = False
        ss.show.computationTime = False
        return ss

    def _contact_key(self, q, pts) -> bytes:
        """The coordinates a contact evaluation depends on (head and crossing elements)."""
        elements = tuple(-1 if cp is None else cp.element for cp in pts)
        idx = self._key_index.get(elements)
        if idx is None:
            idx = np.concatenate([self.head_xyz] + [d.index[e:e + 2].ravel() for d, e in zip(self.wire_dofs, elements)
                                                    if e >= 0])
            idx = self._key_index[elements] = idx[idx >= 0]
        return q.take(idx).tobytes()

    def _converged_contact(self, q, t):
        """The contact at the accepted state of the step ending at t: the last residual's
        evaluation when the coordinates are unchanged since (Exudyn accepts the iterate
        of its last residual), else evaluated again."""
        last = self._last_contact
        if last is not None and last[0] == t and last[1] == self._contact_key(q, last[2][0]):
            pts, r3, zeta = last[2]
            for w_i, cp in enumerate(pts):
                if cp is not None:
                    self.elements[w_i] = cp.element
            return pts, r3, zeta
        return self.evaluate_contact(q, t, converged=True)

    def _record(self, t):
        q = self._q
        pts, r3, zeta = self._converged_contact(q, t)
        try:
            on = check_strip(pts, self.pant.strip_length_m / 2)
        except Dewirement as e:
            raise Dewirement(f"dewirement at t = {t:.4f} s, s = {float(self.passage.s_at(t)):.2f} m: {e}") from None
        wire_force = [p.force_N if p is not None else 0.0 for p in pts]
        force = sum(wire_force)
        active = [p for p in on if p.force_N > 0] or on
        lateral = sum(p.lateral_m * p.force_N for p in active) / force if force > 0 else active[0].lateral_m
        arm, largest = _arm_uplift(q, self.arm_gidx, self.arm_static)
        b = self._base_at(t)[0]
        head_dz = (r3[0] - b[0]) * zeta[0] + (r3[1] - b[1]) * zeta[1] + (r3[2] - b[2]) * zeta[2] - self.z0[2]
        if not (math.isfinite(force) and math.isfinite(largest)):
            raise SimulationError(f"the solution is no longer finite at t = {t:.4f} s "
                                  f"(s = {float(self.passage.s_at(t)):.2f} m)")
        if abs(head_dz) > RUNAWAY_M or largest > RUNAWAY_M:
            worst = int(np.argmax(np.abs(arm)))
            raise SimulationError(
                f"runaway displacement at t = {t:.4f} s (s = {float(self.passage.s_at(t)):.2f} m): head moved "
                f"{head_dz:+.2f} m, steady arm at {self.state.layout.pole_s_m[self.state.mesh.arms[worst].pole]:.0f} m "
                f"moved {arm[worst]:+.2f} m (limit {RUNAWAY_M} m)")
        if self.snapshots.due(self.recorder.k):
            u = self._in_mesh(q, self.cat.u).reshape(-1, 6)[:, :3]
            self.snapshots.add(t, float(self.passage.s_at(t)), u, r3)
        self.recorder.add(t, wire_force, lateral, arm)
        self.max_slack = max(self.max_slack, np.count_nonzero(self.slack))

    def simulate(self) -> Run:
        """Integrate the passage; returns the time series. Raises SimulationError if the
        run diverges or the wire leaves the strip."""
        mbs, pas = self.mbs, self.passage
        self.recorder = Recorder(pas.n_steps + 1, len(self.arm_gidx), len(pas.wires))
        self.snapshots = SnapshotRecorder(self.snapshot_every_s, pas.dt_s)
        self._failure = None
        self._slots_full = False
        self.max_slack = int(self.slack.sum())
        dt = pas.dt_s
        t_wall = time.perf_counter()
        last_report = [t_wall]
        self._bind_state_views()
        self._record(0.0)

        def pre_step(mbs, t):
            # t is the end of the step about to be taken: the stored state is at t - dt
            if self._failure or interrupt.pending() is not None:
                return False
            if mbs.systemData.GetODE2Coordinates(copy=False).__array_interface__["data"][0] != self._q_address:
                self._bind_state_views()  # Exudyn moved its state (it does not, in 1.13.6)
            if t > dt * 0.5 and self.recorder.k * dt < t - 0.5 * dt:
                try:
                    self._record(t - dt)
                except (SimulationError, Dewirement) as e:
                    self._failure = str(e)
                    return False
            self._move_base(t)
            self._align_with_track(t, int(round(t / dt)))
            now = time.perf_counter()
            if self.progress and now - last_report[0] > 2.0:
                last_report[0] = now
                print(f"  t = {t:6.3f} / {pas.duration_s:.3f} s, s = {float(pas.s_at(t)):7.1f} m, "
                      f"{self.recorder.k / (now - t_wall):6.0f} steps/s", file=sys.stderr)
            return True

        mbs.SetPreNewtonResidualUserFunction(self._pre_newton)
        mbs.SetPreStepUserFunction(pre_step)
        mbs.SetPostNewtonUserFunction(self._post_newton)
        # loads at t = 0 enter the initial accelerations; a handed-over state has responded
        # to its loads (not a predictor)
        self._pre_newton(mbs, 0.0, 0 if self.handover is None else 1, 0)
        # a failed solve makes Exudyn print a banner without the cause; the error raised
        # below names it (and a window that ran out of dropper slots is run again)
        console = exu.config.printToConsole
        exu.config.printToConsole = console and self.settings.timeIntegration.verboseMode > 0
        try:
            ok = mbs.SolveDynamic(self.settings, solverType=exu.DynamicSolverType.GeneralizedAlpha)
        except Exception as e:  # Exudyn raises on Newton failure or a user-function error
            interrupt.check(self.recorder.k * dt, float(pas.s_at(self.recorder.k * dt)))
            if self._slots_full:
                raise self._slots_full_error() from None
            raise SimulationError(f"the Exudyn solver failed near t = {self.recorder.k * dt:.4f} s "
                                  f"(s = {float(pas.s_at(self.recorder.k * dt)):.2f} m): {_exudyn_cause(e)}") from None
        finally:
            exu.config.printToConsole = console
            # the user functions hold the model and the model holds mbs: a cycle that only
            # Python's cyclic collector frees. A window run leaves 22 models so; the memory
            # they keep made each next window's first factorisation 3x slower (round 14)
            for unset in (mbs.SetPreNewtonResidualUserFunction, mbs.SetPreStepUserFunction,
                          mbs.SetPostNewtonUserFunction):
                unset(0)
        interrupt.check(self.recorder.k * dt, float(pas.s_at(self.recorder.k * dt)))
        if self._failure:
            raise SimulationError(self._failure)
        if not ok:
            raise SimulationError(f"the Exudyn solver stopped near t = {self.recorder.k * dt:.4f} s "
                                  f"(s = {float(pas.s_at(self.recorder.k * dt)):.2f} m): Newton did not converge")
        self._record(pas.duration_s)
        wall = time.perf_counter() - t_wall
        t, force, lateral, arm, wire_force = self.recorder.trimmed()
        case = self.state.case
        return Run(case.name, "exudyn", case.run.speed_kmh, dt, len(mbs.systemData.GetODE2Coordinates()), self.pant.F0,
                   case.run.window_m, case.run.filter_hz,
                   self.state.layout.pole_s_m[[a.pole for a in self.state.mesh.arms]],
                   t, pas.s_at(t), force, lateral, arm, wire_force, wall,
                   {"integrator": "Newmark beta=1/4 gamma=1/2, modified Newton",
                    "max_slack_droppers": self.max_slack, "start_force_N": self.start.force_N},
                   self.snapshots.result())

    def _bind_state_views(self):
        """Views of Exudyn's current coordinates, velocities, accelerations and multipliers
        for the user functions: Exudyn updates them in place during the solve, and each
        Get...(copy=False) costs 0.6-2 us (13 per curved step). pre_step checks every step
        that the coordinates' view is still Exudyn's."""
        sd = self.mbs.systemData
        self._q, self._v = sd.GetODE2Coordinates(copy=False), sd.GetODE2Coordinates_t(copy=False)
        self._a, self._lam = sd.GetODE2Coordinates_tt(copy=False), sd.GetAECoordinates(copy=False)
        self._q_address = self._q.__array_interface__["data"][0]

    def handover_state(self) -> Handover:
        """The current state, for a next model to go on from (after simulate())."""
        sd = self.mbs.systemData
        q, v, a = sd.GetODE2Coordinates(), sd.GetODE2Coordinates_t(), sd.GetODE2Coordinates_tt()
        zero = np.zeros_like(self.cat.u)
        u_all, v_all, a_all = self._in_mesh(q, self.cat.u), self._in_mesh(v, zero), self._in_mesh(a, zero)
        chain_r, chain_v = self.chain_ref + q[self.chain_xyz], v[self.chain_xyz]
        return Handover(u_all, v_all, chain_r, chain_v, self.z0.copy(), np.array(self.stage_len, float),
                        np.array(self.stage_pre, float), self._rows.copy(), self.slack.copy(), dict(self.drop_applied),
                        list(self.applied_force), list(self.elements), self.start.force_N,
                        dict(self.compliance.reach) if self.compliance is not None else None,
                        a_all, a[self.chain_xyz], np.array(sd.GetAECoordinates()))

    def _continue_integration(self):
        """Start the integration from the handed-over accelerations and multipliers, as the
        last model's steps left them, instead of Exudyn's initial accelerations from the
        equations (a factorisation of the system's mass matrix and constraints: 10-14 ms
        per catenary window, notes/performance.md round 13). The DOFs the last model held
        start at rest (a = 0), as they are in the static state. Without a handover, or one
        without accelerations, Exudyn computes them (_settings)."""
        ho, sd = self.handover, self.mbs.systemData
        self._continued = ho is not None and ho.a is not None and len(ho.ae) == sd.GetAECoordinates().size
        if not self._continued:
            return
        a = np.zeros(len(sd.GetODE2Coordinates()))
        a[:self.n_cat] = self.cat.frames.to_nodal(ho.a)[self.cat.free]
        a[self.chain_xyz] = ho.chain_a
        sd.SetODE2Coordinates_tt(a, configuration=exu.ConfigurationType.Initial)
        sd.SetAECoordinates(np.asarray(ho.ae, float), configuration=exu.ConfigurationType.Initial)

    def _in_mesh(self, x: np.ndarray, held: np.ndarray) -> np.ndarray:
        """A catenary vector (n_dofs,) in mesh numbering and global axes from Exudyn's
        coordinates x (nodal frames), the fixed DOFs at `held` (nodal frames)."""
        full = held.copy()
        full[self.state.free] = x[:self.n_cat]
        return self.cat.frames.to_global(full)

    def head_position(self) -> np.ndarray:
        """Current head displacement from its start [m] (global)."""
        return self.mbs.systemData.GetODE2Coordinates(copy=False)[self.head_xyz]

    def base_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Current position and rotation matrix of the base body."""
        node = self.mbs.GetObject(self.base)['nodeNumber']
        r = np.array(self.mbs.GetNodeOutput(node, exu.OutputVariableType.Position))
        return r, self._frame_at(self.mbs.systemData.GetTime())


# ------------------------------------------------------------------ compiled kernels
# Called once or twice per step; in numpy their few small array operations cost more in
# call overhead than in arithmetic.

@njit(cache=True)
def _head_step(q, v, a, g, ref, k, c, length0, axial, m, zj, turn, r_b, rows, offsets, zeta, inverse, base_k):
    """MonolithicModel._head_step's arithmetic: g (4, 3) the ODE2 indices and ref (4, 3)
    the reference positions of base, m1, m2, m3; k, c, length0 (3,) the stages, axial
    (3,) the forces along zeta on m1, m2, m3 (preloads, uplift); zj the joints' free
    direction, turn (3, 3) the turn loads, r_b the base's step end,
    rows (2, 3) and offsets (2,) the head's held joint, inverse (3,) the head's row of
    the pantograph's step matrix inverse, base_k the base stage's step stiffness."""
    P = np.empty((4, 3))
    V = np.empty((4, 3))
    for i in range(4):
        for j in range(3):
            P[i, j] = ref[i, j] + q[g[i, j]]
            V[i, j] = v[g[i, j]]
    along = zeta[0] * zj[0] + zeta[1] * zj[1] + zeta[2] * zj[2]
    tension = np.zeros(4)  # the stages' forces along zj (tension positive; none above the head)
    for s in range(3):
        stretch, rate = -length0[s] * along, 0.0
        for j in range(3):
            stretch += (P[s + 1, j] - P[s, j]) * zj[j]
            rate += (V[s + 1, j] - V[s, j]) * zj[j]
        tension[s] = k[s] * stretch + c[s] * rate
    step = 0.0
    for i in range(3):
        acc = a[g[i + 1, 0]] * zj[0] + a[g[i + 1, 1]] * zj[1] + a[g[i + 1, 2]] * zj[2]
        R = tension[i + 1] - tension[i] + axial[i] * along - m[i] * (G * zj[2] + acc) \
            + turn[i, 0] * zj[0] + turn[i, 1] * zj[1] + turn[i, 2] * zj[2]
        if i == 0:
            R += base_k * ((r_b[0] - P[0, 0]) * zeta[0] + (r_b[1] - P[0, 1]) * zeta[1]
                           + (r_b[2] - P[0, 2]) * zeta[2])
        step += inverse[i] * R
    for r in range(rows.shape[0]):  # the head's move onto its joint's line, across the held rows
        off = rows[r, 0] * (r_b[0] - P[3, 0]) + rows[r, 1] * (r_b[1] - P[3, 1]) + rows[r, 2] * (r_b[2] - P[3, 2]) \
            - offsets[r]
        step += off * (rows[r, 0] * zeta[0] + rows[r, 1] * zeta[1] + rows[r, 2] * zeta[2])
    return step


@njit(inline="always")
def _dropper_force(d, N0, k, cw, mw, beta, q, v):
    """Dropper d's total force N0 + k (e + beta e') [N], e = q[mw] - q[cw] its elongation
    (inlined where it is used: a call passing the arrays would cost more than it)."""
    return N0[d] + k[d] * (q[mw[d]] - q[cw[d]] + beta * (v[mw[d]] - v[cw[d]]))


@njit(cache=True)
def _total_dropper_forces(N0, k, cw, mw, beta, q, v, idx):
    """Droppers idx's total forces [N] (_dropper_force)."""
    out = np.empty(len(idx))
    for j in range(len(idx)):
        out[j] = _dropper_force(idx[j], N0, k, cw, mw, beta, q, v)
    return out


@njit(cache=True)
def _slack_update(N, slack, live, tol):
    """The slack set after a converged step (|N| <= tol keeps a dropper's state) and how
    many droppers changed."""
    new = slack.copy()
    changed = 0
    for d in range(len(N)):
        if N[d] < -tol:
            new[d] = True
        elif N[d] > tol:
            new[d] = False
        new[d] = new[d] and live[d]
        changed += new[d] != slack[d]
    return new, changed


@njit(cache=True)
def _arm_uplift(q, idx, static):
    """Each steady arm's contact-wire uplift [m] from static (0 for a DOF the model does
    not have) and the largest |uplift| (NaN if any is not finite)."""
    arm = np.zeros(len(idx))
    largest = 0.0
    for i in range(len(idx)):
        if idx[i] >= 0:
            arm[i] = q[idx[i]] - static[i]
        x = abs(arm[i])
        if not np.isfinite(x):
            largest = np.nan
        elif x > largest:
            largest = x
    return arm, largest


@njit(cache=True)
def _rows_normal_to(rows, zeta):
    """MonolithicModel._constraint_rows: `rows` (2, 3) made orthonormal and normal to zeta
    (Gram-Schmidt, in order)."""
    out = np.empty_like(rows)
    for i in range(rows.shape[0]):
        along = rows[i, 0] * zeta[0] + rows[i, 1] * zeta[1] + rows[i, 2] * zeta[2]
        r = np.empty(3)
        for k in range(3):
            r[k] = rows[i, k] - along * zeta[k]
        for j in range(i):
            c = rows[i, 0] * out[j, 0] + rows[i, 1] * out[j, 1] + rows[i, 2] * out[j, 2]
            for k in range(3):
                r[k] -= c * out[j, k]
        n = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
        for k in range(3):
            out[i, k] = r[k] / n
    return out


@njit(cache=True)
def _joint_holds(q, v, a, ae, g, ref, ae_xy, r_b, zeta, h, rows, axial, lengths):
    """MonolithicModel._hold_joints' offsets (3, 2), turn loads (3, 3), the masses' loads
    (3, 3) and the stage springs' offsets (3, 3) for m1, m2, m3 (ODE2 indices g (3, 3),
    reference positions ref (3, 3), multipliers at ae[ae_xy] (3, 2)): the held rows'
    offsets put each mass's line through r_b + z* zeta, z* its predicted height
    q + h v + h^2/2 a along zeta; the turn loads (R(t) - R_J)^T lambda, R(t) the rows
    normal to zeta; the loads are the turn loads plus axial (3,) along zeta, the springs'
    offsets lengths (3,) along zeta."""
    rows_now = _rows_normal_to(rows, zeta)
    offsets = np.empty((3, 2))
    turn = np.zeros((3, 3))
    for i in range(3):
        z = 0.0
        for j in range(3):
            k = g[i, j]
            z += (ref[i, j] + q[k] + h * (v[k] + 0.5 * h * a[k]) - r_b[j]) * zeta[j]
        for r in range(2):
            offsets[i, r] = -z * (rows[r, 0] * zeta[0] + rows[r, 1] * zeta[1] + rows[r, 2] * zeta[2])
            lam = ae[ae_xy[i, r]]
            for j in range(3):
                turn[i, j] += lam * (rows_now[r, j] - rows[r, j])
    loads = np.empty((3, 3))
    springs = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            loads[i, j] = turn[i, j] + axial[i] * zeta[j]
            springs[i, j] = lengths[i] * zeta[j]
    return offsets, turn, loads, springs


@njit(cache=True)
def _moved(A, B, tol):
    """Whether some entry of A differs from B's by more than tol."""
    for i in range(A.shape[0]):
        for j in range(A.shape[1]):
            if abs(A[i, j] - B[i, j]) > tol:
                return True
    return False


@njit(cache=True)
def _turn_off(rows, zeta):
    """|rows zeta|: how far the held rows (2, 3) are from normal to zeta [rad, small]."""
    s = 0.0
    for r in range(rows.shape[0]):
        d = rows[r, 0] * zeta[0] + rows[r, 1] * zeta[1] + rows[r, 2] * zeta[2]
        s += d * d
    return sqrt(s)


@njit(cache=True)
def _smoothed_across(a, g, rows, last):
    """MonolithicModel._smooth_joint_accelerations: the masses' accelerations a[g] (3, 3)
    with their components across the held rows replaced by the mean with the last
    step's (`last`, None at the first step); written into a, and returned."""
    cur = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            cur[i, j] = a[g[i, j]]
    if last is not None:
        for i in range(3):
            c = np.zeros(rows.shape[0])
            for r in range(rows.shape[0]):
                for j in range(3):
                    c[r] += (last[i, j] - cur[i, j]) * rows[r, j]
            for r in range(rows.shape[0]):
                for j in range(3):
                    cur[i, j] += 0.5 * c[r] * rows[r, j]
        for i in range(3):
            for j in range(3):
                a[g[i, j]] = cur[i, j]
    return cur


@njit(cache=True)
def _slack_candidates(s_sorted, order, slack, live, lo, hi, N0, k, cw, mw, beta, q, v, below):
    """MonolithicModel._slack_candidates: the taut, live droppers with track position in
    [lo, hi] (s_sorted: the droppers' positions sorted, order: their indices) whose total
    force is below `below` [N], and those forces."""
    out = np.empty(len(order), np.int64)
    forces = np.empty(len(order))
    n = 0
    for j in range(np.searchsorted(s_sorted, lo), np.searchsorted(s_sorted, hi)):
        d = order[j]
        if slack[d] or not live[d]:
            continue
        f = _dropper_force(d, N0, k, cw, mw, beta, q, v)
        if f < below:
            out[n], forces[n] = d, f
            n += 1
    return out[:n], forces[:n]


def _exudyn_cause(error: Exception) -> str:
    """An Exudyn solver error in one line: its first line and, for an error in a Python
    user function, the exception's own line (the rest is a stack dump)."""
    lines = [ln.strip() for ln in str(error).splitlines() if ln.strip() and ln.strip() != "At:"]
    return " ".join(lines[:2]) if lines else type(error).__name__
