"""The monolithic model: catenary, pantograph and contact in one Exudyn system (method.md 9).

- Catenary: one ObjectGenericODE2 over one NodeGenericODE2 per FE node (its free DOFs),
  with the sparse M, K (droppers taut, stress stiffening included) and C of the static
  state, and the constant load f0; it starts at the static displacement.
- Pantograph: a base rigid body (Tait-Bryan rotation node) whose pose is prescribed by a GenericJoint offset
  function following the track frame; three rigid bodies on prismatic joints along the
  base normal; stage spring-dampers; the constant uplift on m1; gravity.
- Droppers are taut in K; a slack dropper (N <= 0) gets the compensating load
  f^d = (N + beta k v) B (method.md 4) on its two vertical coordinates, and the
  strip-wire penalty contact (method.md 8) loads the crossing element's nodes and the
  head. Both are computed from the current Newton iterate in Exudyn's pre-Newton
  residual function, so they are implicit (not lagged by a step).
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

import math
import sys
import time

import exudyn as exu
import numpy as np
from exudyn.utilities import (InertiaCuboid, LoadCoordinate, LoadForceVector, LoadTorqueVector,  # noqa: F401
                              MarkerBodyRigid, MarkerNodeCoordinate, NodeGenericODE2, ObjectGenericODE2)
from scipy.spatial.transform import Rotation

from .catenary.statics import StaticState
from .contact import Dewirement, check_strip, contact
from .pantograph import G, PantographModel
from .passage import (QuasiStaticContact, Recorder, Run, SimulationError, SnapshotRecorder, base_pose, plan_passage,
                      quasi_static_contact, rigid_wire_head_height, strip_ends)

# Tait-Bryan nodes: with rotation-vector (Lie group) or Euler-parameter nodes the head ran
# away after 10-14 s on curves (notes/dynamics.md); Rxyz costs a mass-matrix update per step
ROTATION_NODE = exu.NodeType.RotationRxyz
STAGE_GAP_M = 0.15  # geometric spacing of m1, m2 below the head along zeta (no physical effect)
RUNAWAY_M = 1.5  # a head or steady-arm displacement beyond this is a divergence
SLACK_TOL_N = 1e-3  # a dropper changes state only when |N| exceeds this (no chattering at N = 0)


def _sparse(csr) -> exu.MatrixContainer:
    mc = exu.MatrixContainer()
    mc.SetWithSparseMatrix(csr.tocsr())
    return mc


class MonolithicModel:
    """Build the Exudyn system for a static state; `simulate()` runs the passage.

    Attributes users may touch before simulating: `mbs`, `SC`, `settings`
    (exu.SimulationSettings), `passage`.
    """

    def __init__(self, state: StaticState, dt_s: float | None = None, uplift_N: float | None = None,
                 start_m: float | None = None, end_m: float | None = None, progress: bool = False,
                 rigid_wire: bool = False, head_load=None, preload_force_N: float | None = None,
                 snapshot_every_s: float = 0.0):
        """snapshot_every_s: keep the deformed shape this often for images (0: never);
        rigid_wire: contact with the static wire held rigid (no load on the catenary);
        head_load(t) -> N: a force on the head along zeta instead of the contact (for
        frequency responses); preload_force_N: preloads of stages 2 and 3 for this contact
        force instead of the equilibrium one (a deliberately disturbed start, for tests)."""
        case = state.case if uplift_N is None else state.case.with_uplift(uplift_N)
        self.state = state
        self.pant = PantographModel.from_spec(case.pantograph)
        self.passage = plan_passage(state, dt_s, start_m, end_m)
        self.progress = progress
        self.snapshot_every_s = snapshot_every_s
        self.rigid_wire, self.head_load = rigid_wire, head_load
        # start in static equilibrium of pantograph and elastic (or rigid) catenary
        if rigid_wire or head_load is not None:
            z3, _, _, _ = rigid_wire_head_height(state, self.pant, self.passage, self.passage.start_m)
            self.start = QuasiStaticContact(self.pant.F0, 0.0, state.u, z3, state.taut)
        else:
            self.start = quasi_static_contact(state, self.pant, self.passage, self.passage.start_m)
        if preload_force_N is None:  # equilibrium: with the contact force, or none under head_load
            preload_force_N = 0.0 if head_load is not None else self.start.force_N
        self.preload_force_N = preload_force_N
        self.SC = exu.SystemContainer()
        self.mbs = self.SC.AddSystem()
        self._build_catenary()
        self._build_pantograph()
        self._build_contact_loads()
        self.mbs.Assemble()
        self._index_coordinates()
        self.settings = self._settings()

    # ------------------------------------------------------------------ catenary
    def _build_catenary(self):
        st, mbs = self.state, self.mbs
        free = st.free
        node_of_dof = free // 6
        counts = np.bincount(node_of_dof, minlength=st.mesh.n_nodes)
        u0 = self.start.u[free]
        self.cat_nodes = []
        start = 0
        for k in range(st.mesh.n_nodes):
            c = int(counts[k])
            q = u0[start:start + c]
            self.cat_nodes.append(mbs.AddNode(NodeGenericODE2(
                numberOfODE2Coordinates=c, referenceCoordinates=[0.0] * c,
                initialCoordinates=q.tolist(), initialCoordinates_t=[0.0] * c)))
            start += c
        # position of every FE DOF inside its node (-1: fixed)
        self.local = np.full(st.mesh.n_dofs, -1)
        self.local[free] = np.arange(len(free)) - np.repeat(np.cumsum(counts) - counts, counts)
        n = len(free)

        def jacobian(mbs, t, itemNumber, q, q_t, fODE2, fODE2_t):
            jac = exu.MatrixContainer()
            jac.Initialize(n, n, False)  # empty: Exudyn adds K and C itself (no dense numerics)
            return jac

        self.cat_object = mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=self.cat_nodes, massMatrix=_sparse(st.M[free][:, free]),
            stiffnessMatrix=_sparse(st.K[free][:, free]), dampingMatrix=_sparse(st.C[free][:, free]),
            forceVector=st.f0[free].tolist(), jacobianUserFunction=jacobian))

    def _marker(self, dof: int):
        node = self.cat_nodes[dof // 6]
        return self.mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=int(self.local[dof])))

    # ---------------------------------------------------------------- pantograph
    def _build_pantograph(self):
        mbs, pant, st, pas = self.mbs, self.pant, self.state, self.passage
        r0, A0 = base_pose(st, pant, pas.start_m)
        dr, _, dA = st.track.pose_rates(pas.start_m, [0, 0, pant.roof_height_m])
        v = pas.speed_mps
        omega_skew = v * dA @ A0.T
        omega = np.array([omega_skew[2, 1], omega_skew[0, 2], omega_skew[1, 0]])
        z3 = self.start.z3_m
        self.z0 = np.array([z3 - 2 * STAGE_GAP_M, z3 - STAGE_GAP_M, z3])
        zeta = A0[:, 2]
        ground = mbs.CreateGround()
        node_type = ROTATION_NODE

        def body(offset, mass, gravity):
            r = r0 + offset * zeta
            vel = v * dr + np.cross(omega, r - r0)
            return mbs.CreateRigidBody(referencePosition=r, referenceRotationMatrix=A0,
                                       initialVelocity=vel, initialAngularVelocity=omega,
                                       inertia=InertiaCuboid(density=(mass or 1.0) / 0.2**3, sideLengths=[0.2] * 3),
                                       gravity=[0, 0, -G] if gravity else [0, 0, 0], nodeType=node_type)

        self.base = body(0.0, 0.0, False)
        self.r0_init, self.A0_init = r0, A0
        track = st.track
        h = [0.0, 0.0, pant.roof_height_m]
        s0 = pas.start_m

        cache = {}

        def base_offset(mbs, t, itemNumber, par):
            # called at every residual and Jacobian: evaluate the track once per time value
            if cache.get("t") != t:
                r, A = track.pose(s0 + v * t, h)
                ang = Rotation.from_matrix(A @ A0.T).as_euler("XYZ")
                d = r - r0
                cache["t"], cache["value"] = t, [d[0], d[1], d[2], ang[0], ang[1], ang[2]]
            return cache["value"]

        mbs.CreateGenericJoint(itemNumbers=[ground, self.base], position=r0, constrainedAxes=[1] * 6,
                               useGlobalFrame=True, offsetUserFunction=base_offset)
        self.bodies = []
        for k in range(3):
            b = body(self.z0[k], pant.m[k], True)
            mbs.CreateGenericJoint(itemNumbers=[self.base, b], position=r0 + self.z0[k] * zeta,
                                   constrainedAxes=[1, 1, 0, 1, 1, 1], useGlobalFrame=False)
            self.bodies.append(b)
        # stage springs, preloaded for static equilibrium at F0 on level track
        g_zeta = G * zeta[2]
        pre = pant.stage_preloads(self.start.force_N if self.head_load is None else 0.0, g_zeta)
        # a disturbed start changes only the upper stages: their preloads do not move the
        # static equilibrium (stage 1's would: it is the frame spring k1)
        pre[1:] = pant.stage_preloads(self.preload_force_N, g_zeta)[1:]
        chain = [self.base] + self.bodies
        lengths = np.diff(np.concatenate([[0.0], self.z0]))
        self.springs = []
        for k in range(3):
            self.springs.append(mbs.CreateSpringDamper(
                itemNumbers=[chain[k], chain[k + 1]], referenceLength=float(lengths[k]),
                stiffness=float(pant.k[k]), damping=float(pant.c[k]), force=-float(pre[k])))
        mbs.CreateForce(itemNumber=self.bodies[0], loadVector=[0, 0, pant.uplift_N], bodyFixed=True)
        self.head_marker = mbs.AddMarker(MarkerBodyRigid(bodyNumber=self.bodies[2], localPosition=[0, 0, 0]))
        self.head_force = mbs.AddLoad(LoadForceVector(markerNumber=self.head_marker, loadVector=[0, 0, 0]))
        self.head_torque = mbs.AddLoad(LoadTorqueVector(markerNumber=self.head_marker, loadVector=[0, 0, 0]))

    # ---------------------------------------------------------- contact, droppers
    def _build_contact_loads(self):
        st = self.state
        # markers for every free coordinate of every contact-wire node
        self.wire_markers = []
        for w in self.passage.wires:
            dofs = 6 * w.nodes[:, None] + np.arange(6)
            marks = np.full(dofs.shape, -1)
            for idx in zip(*np.nonzero(self.local[dofs] >= 0)):
                marks[idx] = int(self._marker(int(dofs[idx])))
            self.wire_markers.append(marks)
        # 12 coordinate loads per wire, re-targeted to the element in contact
        self.wire_loads = []
        for marks in self.wire_markers:
            any_marker = int(marks[marks >= 0][0])
            self.wire_loads.append([self.mbs.AddLoad(LoadCoordinate(markerNumber=any_marker, load=0.0))
                                    for _ in range(12)])
        # droppers: compensating loads on the vertical coordinates of both ends
        B = st.droppers.B
        e = np.asarray(B[:, 6 * st.mesh.dropper_nodes[:, 1] + 2].diagonal()).ravel()
        if not np.allclose(np.abs(e), 1.0, atol=1e-12):
            raise NotImplementedError("the Exudyn dropper path assumes vertical droppers")
        self.drop_dofs = 6 * st.mesh.dropper_nodes + 2  # (D, 2) [CW z, MW z]
        self.drop_loads = [[self.mbs.AddLoad(LoadCoordinate(markerNumber=self._marker(int(d)), load=0.0))
                            for d in pair] for pair in self.drop_dofs]

    def _index_coordinates(self):
        """Global ODE2 indices, available after Assemble."""
        st, mbs = self.state, self.mbs
        start = np.array([mbs.GetNodeODE2Index(nd) for nd in self.cat_nodes])
        self.gidx = np.where(self.local >= 0, start[np.arange(st.mesh.n_dofs) // 6] + self.local, -1)
        self.wire_gidx = [self.gidx[6 * w.nodes[:, None] + np.arange(6)] for w in self.passage.wires]
        self.drop_gidx = self.gidx[self.drop_dofs]
        arm_nodes = np.array([a.cw_node for a in st.mesh.arms], int)
        self.arm_gidx = self.gidx[6 * arm_nodes + 2]
        self.arm_static = st.u[6 * arm_nodes + 2]
        head_node = mbs.GetObject(self.bodies[2])['nodeNumber']
        self.head_gidx = mbs.GetNodeODE2Index(head_node)
        self.head_ref = np.array(mbs.GetNodeOutput(head_node, exu.OutputVariableType.Position,
                                                   configuration=exu.ConfigurationType.Reference))
        self.k_drop = st.droppers.k(st.l0_m)
        self.N0_drop = st.droppers.N0(st.l0_m)
        self.beta = st.case.catenary.rayleigh_beta_s
        self.drop_comp = np.zeros(len(self.k_drop))
        self.slack = ~self.start.taut.copy()
        self.elements = [0] * len(self.passage.wires)
        self.load_element = [-1] * len(self.passage.wires)

    # ------------------------------------------------------------- per residual
    def _base_at(self, t):
        """Prescribed base position and frame (cached per time value: many residuals share one t)."""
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
        h = self.head_gidx
        r3 = self.head_ref + np.array([q[h], q[h + 1], q[h + 2]])
        ra, rb = strip_ends(r3, A, self.pant.strip_length_m)
        zeta = A[:, 2]
        pts = []
        for w_i, (wire, gi) in enumerate(zip(self.passage.wires, self.wire_gidx)):
            def nodal(k, gi=gi):
                g = gi[k]
                return np.array([q[j] if j >= 0 else 0.0 for j in g])
            cp = contact(wire, nodal, ra, rb, zeta, self.passage.contact_stiffness,
                         self.passage.wire_radius_m, self.elements[w_i])
            pts.append(cp)
            if cp is not None and converged:
                self.elements[w_i] = cp.element
        return pts, r3, zeta

    def _apply_contact(self, pts, r3, zeta):
        mbs = self.mbs
        total_f = np.zeros(3)
        total_m = np.zeros(3)
        for w_i, cp in enumerate(pts):
            loads = self.wire_loads[w_i]
            if cp is None or self.rigid_wire:
                for ld in loads:
                    mbs.SetLoadParameter(ld, 'load', 0.0)
                continue
            marks = self.wire_markers[w_i][cp.element:cp.element + 2].ravel()
            if self.load_element[w_i] != cp.element:
                for ld, mk in zip(loads, marks):
                    if mk >= 0:
                        mbs.SetLoadParameter(ld, 'markerNumber', int(mk))
                self.load_element[w_i] = cp.element
            for ld, mk, f in zip(loads, marks, cp.node_forces):
                mbs.SetLoadParameter(ld, 'load', float(f) if mk >= 0 else 0.0)
        for cp in pts:
            if cp is None:
                continue
            fh = -cp.force_N * zeta
            total_f += fh
            total_m += np.cross(cp.r_d - r3, fh)
        mbs.SetLoadParameter(self.head_force, 'loadVector', total_f.tolist())
        mbs.SetLoadParameter(self.head_torque, 'loadVector', total_m.tolist())

    def _apply_droppers(self, q, v):
        """Compensating loads of the droppers in the slack set (fixed during a Newton solve)."""
        gi = self.drop_gidx
        comp = np.zeros(len(self.k_drop))
        sl = self.slack
        if sl.any():
            dz = q[gi[sl, 1]] - q[gi[sl, 0]]
            dv = v[gi[sl, 1]] - v[gi[sl, 0]]
            comp[sl] = self.N0_drop[sl] + self.k_drop[sl] * (dz + self.beta * dv)
        mbs = self.mbs
        for d in np.flatnonzero((comp != 0.0) | (self.drop_comp != 0.0)):
            c = float(comp[d])
            mbs.SetLoadParameter(self.drop_loads[d][0], 'load', -c)
            mbs.SetLoadParameter(self.drop_loads[d][1], 'load', c)
        self.drop_comp = comp

    def _post_newton(self, mbs, t):
        """Update the slack set from the converged step; a change repeats the step
        (Exudyn's discontinuous iteration), as the published scheme iterates f^d."""
        sd = mbs.systemData
        q, v = sd.GetODE2Coordinates(copy=False), sd.GetODE2Coordinates_t(copy=False)
        gi = self.drop_gidx
        # total (elastic + beta K viscous) force: with damping, the elastic part alone is
        # not monotone in the state and the slack set can chatter (notes/dynamics.md)
        N = self.N0_drop + self.k_drop * (q[gi[:, 1]] - q[gi[:, 0]] + self.beta * (v[gi[:, 1]] - v[gi[:, 0]]))
        new = self.slack.copy()
        new[N < -SLACK_TOL_N] = True
        new[N > SLACK_TOL_N] = False
        changed = int((new != self.slack).sum())
        self.slack = new
        return [float(changed), -1.0]

    def _pre_newton(self, mbs, t, newton_it, disc_it):
        sd = mbs.systemData
        q = sd.GetODE2Coordinates(copy=False)
        v = sd.GetODE2Coordinates_t(copy=False)
        self._apply_droppers(q, v)
        if self.head_load is not None:
            f = float(self.head_load(t)) * self._frame_at(t)[:, 2]
            mbs.SetLoadParameter(self.head_force, 'loadVector', f.tolist())
            return
        # an iterate off the strip carries no contact force there; a converged state
        # off the strip stops the run (checked in _record)
        pts, r3, zeta = self.evaluate_contact(q, t)
        self._apply_contact(pts, r3, zeta)

    # ------------------------------------------------------------------ stepping
    def _settings(self) -> exu.SimulationSettings:
        ss = exu.SimulationSettings()
        ti = ss.timeIntegration
        ti.numberOfSteps = self.passage.n_steps
        ti.endTime = self.passage.duration_s
        ti.generalizedAlpha.useNewmark = True
        ti.generalizedAlpha.newmarkBeta = 0.25
        ti.generalizedAlpha.newmarkGamma = 0.5
        ti.generalizedAlpha.useIndex2Constraints = False  # index 3: the rheonomic base joint needs it
        ti.generalizedAlpha.computeInitialAccelerations = True
        ti.newton.useModifiedNewton = True
        ti.newton.modifiedNewtonJacUpdatePerStep = False
        # contraction ~0.07 per iteration (contact stiffness not in the Jacobian): 1e-3 is
        # reached in 3 iterations and changes the statistics by < 0.05 % (notes/dynamics.md)
        ti.newton.relativeTolerance = 1e-3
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

    def _record(self, t):
        q = self.mbs.systemData.GetODE2Coordinates(copy=False)
        pts, r3, zeta = self.evaluate_contact(q, t, converged=True)
        try:
            on = check_strip(pts, self.pant.strip_length_m / 2)
        except Dewirement as e:
            raise Dewirement(f"dewirement at t = {t:.4f} s, s = {float(self.passage.s_at(t)):.2f} m: {e}") from None
        wire_force = [p.force_N if p is not None else 0.0 for p in pts]
        force = sum(wire_force)
        active = [p for p in on if p.force_N > 0] or on
        lateral = sum(p.lateral_m * p.force_N for p in active) / force if force > 0 else active[0].lateral_m
        arm = q[self.arm_gidx] - self.arm_static
        head_dz = float((r3 - self._base_at(t)[0]) @ zeta) - self.z0[2]
        if not (math.isfinite(force) and np.all(np.isfinite(arm))):
            raise SimulationError(f"the solution is no longer finite at t = {t:.4f} s "
                                  f"(s = {float(self.passage.s_at(t)):.2f} m)")
        if abs(head_dz) > RUNAWAY_M or np.abs(arm).max() > RUNAWAY_M:
            worst = int(np.argmax(np.abs(arm)))
            raise SimulationError(
                f"runaway displacement at t = {t:.4f} s (s = {float(self.passage.s_at(t)):.2f} m): head moved "
                f"{head_dz:+.2f} m, steady arm at {self.state.layout.pole_s_m[self.state.mesh.arms[worst].pole]:.0f} m "
                f"moved {arm[worst]:+.2f} m (limit {RUNAWAY_M} m)")
        if self.snapshots.due(self.recorder.k):
            g = self.gidx.reshape(-1, 6)[:, :3]
            self.snapshots.add(t, float(self.passage.s_at(t)), np.where(g >= 0, q[np.maximum(g, 0)], 0.0), r3)
        self.recorder.add(t, wire_force, lateral, arm)
        self.max_slack = max(self.max_slack, int(self.slack.sum()))

    def simulate(self) -> Run:
        """Integrate the passage; returns the time series. Raises SimulationError if the
        run diverges or the wire leaves the strip."""
        mbs, pas = self.mbs, self.passage
        self.recorder = Recorder(pas.n_steps + 1, len(self.arm_gidx), len(pas.wires))
        self.snapshots = SnapshotRecorder(self.snapshot_every_s, pas.dt_s)
        self._failure = None
        self.max_slack = int(self.slack.sum())
        dt = pas.dt_s
        t_wall = time.perf_counter()
        last_report = [t_wall]
        self._record(0.0)

        def pre_step(mbs, t):
            # t is the end of the step about to be taken: the stored state is at t - dt
            if self._failure:
                return False
            if t > dt * 0.5 and self.recorder.k * dt < t - 0.5 * dt:
                try:
                    self._record(t - dt)
                except (SimulationError, Dewirement) as e:
                    self._failure = str(e)
                    return False
            if int(round(t / dt)) % 200 == 0:
                mbs.solverSignalJacobianUpdate = True  # the joints turn with the base on curves
            now = time.perf_counter()
            if self.progress and now - last_report[0] > 2.0:
                last_report[0] = now
                print(f"  t = {t:6.3f} / {pas.duration_s:.3f} s, s = {float(pas.s_at(t)):7.1f} m, "
                      f"{self.recorder.k / (now - t_wall):6.0f} steps/s", file=sys.stderr)
            return True

        mbs.SetPreNewtonResidualUserFunction(self._pre_newton)
        mbs.SetPreStepUserFunction(pre_step)
        mbs.SetPostNewtonUserFunction(self._post_newton)
        self._pre_newton(mbs, 0.0, 0, 0)  # loads at t = 0 enter the initial accelerations
        try:
            ok = mbs.SolveDynamic(self.settings, solverType=exu.DynamicSolverType.GeneralizedAlpha)
        except Exception as e:  # Exudyn raises on Newton failure or a user-function error
            raise SimulationError(f"the Exudyn solver failed near t = {self.recorder.k * dt:.4f} s "
                                  f"(s = {float(pas.s_at(self.recorder.k * dt)):.2f} m): {e}") from None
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

    def head_position(self) -> np.ndarray:
        """Current head displacement along zeta from its start [m] (rigid body, global)."""
        q = self.mbs.systemData.GetODE2Coordinates(copy=False)
        h = self.head_gidx
        return np.array([q[h], q[h + 1], q[h + 2]])

    def base_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Current position and rotation matrix of the base body."""
        node = self.mbs.GetObject(self.base)['nodeNumber']
        r = np.array(self.mbs.GetNodeOutput(node, exu.OutputVariableType.Position))
        A = np.array(self.mbs.GetNodeOutput(node, exu.OutputVariableType.RotationMatrix)).reshape(3, 3)
        return r, A
