"""The monolithic model: catenary, pantograph and contact in one Exudyn system (method.md 9).

`MonolithicModel` assembles the physical parts of pantoexu.dynamics like an Exudyn
script: make the system, add the catenary, the pantograph, the contact's and the
droppers' loads, Assemble, set the solver, solve. The parts:

- the catenary (dynamics.catenary): one ObjectGenericODE2 with the static state's sparse
  M, K (droppers taut, stress stiffening included) and C and the constant load f0, its
  coordinates in nodal frames; fixed DOFs held at the state's displacement (zero at
  supports; a moving window holds the DOFs outside it at their static values);
- the pantograph (dynamics.pantograph, dynamics.base_motion): the base's prescribed
  motion along the track, three point masses on prismatic joints along the base normal,
  the stage spring-dampers, the uplift, gravity; a train has one such part per raised
  pantograph, each at its own offset behind the leading one, with its own contact;
- the droppers (dynamics.droppers): compensating loads f^d = N0 + k (e + beta e') on
  slack droppers (method.md 4);
- the contact (dynamics.contact_loads): the strip-wire penalty contact (method.md 8);
- the turbulent wind (dynamics.wind): its drag set into the catenary's load each step
  (the mean wind is in the static state).

The contact forces and the slack droppers' loads are computed from the current Newton
iterate in Exudyn's pre-Newton residual function, so they are implicit, and solved with
the step's linear model (step_compliance): in the first iteration from the predictor's
own Newton step, so that most steps take one solve. Exudyn's convergence check after
that solve keeps those loads; the post-Newton function compares them with the converged
state's and repeats the step if they differ by more than
options.NewtonOptions.predicted_load_tol_N, or if the slack set changed.

Time integration: Exudyn's implicit Newmark (beta 1/4, gamma 1/2) with modified Newton
and a sparse LU kept for the run. A model can go on from the state another one ended in
(`Handover`: the parts' states), which is how the moving window moves.

Example
-------
>>> from pantoexu import load_case, initialise
>>> from pantoexu.monolithic import MonolithicModel
>>> state = initialise(load_case("tests/data/short_straight.toml"))
>>> model = MonolithicModel(state, start_m=57.0, end_m=60.0)
>>> n_items = model.mbs.systemData.NumberOfObjects()  # the Exudyn MainSystem, for your own items
>>> run = model.simulate()
>>> 100.0 < float(run.force.mean()) < 250.0
True
"""
from __future__ import annotations

import sys
import time

import exudyn as exu
import numpy as np

from . import interrupt
from .catenary.frames import ModelCatenary, model_catenary, nodal_frames
from .catenary.statics import StaticState
from .constants import NEWMARK_BETA, NEWMARK_GAMMA
from .dynamics.base_motion import BaseMotion
from .dynamics.catenary import CatenaryPart
from .dynamics.contact_loads import ContactPart
from .dynamics.droppers import DropperPart, DropperSlotsFull
from .dynamics.pantograph import PantographPart
from .dynamics.record import PassageRecord
from .dynamics.settings import HOOK_SETTINGS, changed_numerics, flat_settings, solver_settings
from .dynamics.start import Handover, RunStart
from .dynamics.step_loads import StepLoads
from .dynamics.views import StateViews
from .dynamics.wind import WindPart
from .errors import SimulationError, UserItemError
from .options import ModelOptions
from .passage import Run, solver_inputs, train_run
from .step_compliance import StepCompliance

__all__ = ["MonolithicModel", "Handover", "RunStart", "DropperSlotsFull"]


class MonolithicModel:
    """Build the Exudyn system for a static state; `simulate()` runs the passage.

    Attributes users may touch before simulating: `mbs`, `SC`, `settings`
    (exu.SimulationSettings), `passage`, and the parts `catenary`, `pantographs` and their
    `contacts` (one each, the leading one first; `pantograph` and `contact` are the
    leading one's), `droppers`. After it: `residual_calls` and `jacobian_refreshes`."""

    def __init__(self, state: StaticState, dt_s: float | None = None, uplift_N: float | None = None,
                 start_m: float | None = None, end_m: float | None = None, progress: bool = False, *,
                 start: RunStart = RunStart(), snapshot_every_s: float = 0.0, catenary: ModelCatenary | None = None,
                 options: ModelOptions | None = None, on_build=None, time_offset_s: float = 0.0):
        """start: how the run starts (dynamics.start.RunStart: pressed on the static
        catenary by default; from a given static contact, continued from another model's
        handover, on a rigid wire, under a head load); snapshot_every_s: keep the deformed
        shape this often for images (0: never); catenary: the state's catenary in nodal
        frames if the caller has it; options: the numerical policy
        (pantoexu.options.ModelOptions); on_build(model): called once the parts' items are
        in `model.mbs` and before it is assembled, to add your own items (sensors, loads)
        — the parts' locators give their markers and nodes — and to set the output
        settings of `model.settings` (dynamics.settings.HOOK_SETTINGS: the sensors' write
        period, files, what is shown; a change to any other is a errors.UserItemError). An
        error Exudyn raises for such an item is a errors.UserItemError too.
        time_offset_s: the passage's time at this model's start [s] (a moving window's
        model: where its piece of the passage starts): Exudyn's time, which user functions
        and sensors see, runs from it, so that it is the passage's time in every model."""
        self.state, self.options = state, options if options is not None else ModelOptions()
        self.pantograph_models, self.passage = solver_inputs(state, dt_s, uplift_N, start_m, end_m)
        if self.passage.enters:
            raise ValueError(f"pantographs {[k for k, n in enumerate(self.passage.entry_steps) if n]} enter the line "
                             f"after the start: one model cannot add them; pantoexu.simulate runs such a train in "
                             f"phases (pantoexu.entering), or start the leading one further along (start_m)")
        self.passages = [self.passage.for_pantograph(k) for k in range(len(self.pantograph_models))]
        self.progress, self.snapshot_every_s, self.time_offset_s = progress, snapshot_every_s, float(time_offset_s)
        self.start = start.resolve(state, self.pantograph_models, self.passages)
        self.model_catenary = catenary if catenary is not None else model_catenary(state, nodal_frames(state.mesh))
        self._make_parts()
        self.SC = exu.SystemContainer()
        self.mbs = self.SC.AddSystem()
        for part in self.parts:
            part.add_to(self.mbs)
        self.settings = solver_settings(self.passage, self.options.newton, False, self.time_offset_s)
        self._user_items, self._user_sensors = self._add_user_items(on_build)
        self._assemble()
        self._index()
        self.settings.timeIntegration.generalizedAlpha.computeInitialAccelerations = not self._continued
        # the loads' step solve in the Newton iteration (not with a rigid wire or a head load)
        handover = self.start.handover
        self.compliance = (StepCompliance(self.model_catenary, self.pantograph_models, self.passage.dt_s,
                                          NEWMARK_BETA, NEWMARK_GAMMA,
                                          handover.patch_reach if handover is not None else None,
                                          self.options.step_solve)
                           if self._solving_loads else None)
        self.loads = StepLoads(self.passage, self.pantographs, self.contacts, self.droppers, self.compliance,
                               self.options, self.start.head_load)

    def _add_user_items(self, on_build) -> tuple[int, range]:
        """Call on_build(self); returns how many sensors, loads and objects it added, and
        its sensors' numbers. A change to a setting that is not output (HOOK_SETTINGS) is
        refused."""
        if on_build is None:
            return 0, range(0)
        sd = self.mbs.systemData
        sensors = sd.NumberOfSensors()
        before = sensors + sd.NumberOfLoads() + sd.NumberOfObjects() + sd.NumberOfMarkers()
        settings = flat_settings(self.settings)
        on_build(self)
        changed = changed_numerics(settings, self.settings)
        if changed:
            raise UserItemError(f"on_build changed model.settings.{changed[0]}, which sets the numerics (pantoexu's "
                                f"options do: pantoexu.options); the hook may set only output: "
                                f"{', '.join(h.rstrip('.') for h in HOOK_SETTINGS)}")
        added = sd.NumberOfSensors() + sd.NumberOfLoads() + sd.NumberOfObjects() + sd.NumberOfMarkers() - before
        return added, range(sensors, sd.NumberOfSensors())

    def _assemble(self) -> None:
        try:
            self.mbs.Assemble()
        except Exception as e:
            if self._user_items:
                raise UserItemError(f"Exudyn refused an item of your own when the model was assembled: "
                                    f"{_exudyn_cause(e)}") from None
            raise

    @property
    def _solving_loads(self) -> bool:
        return self.options.newton.contact_solve and self.start.loads_contact

    def _make_parts(self) -> None:
        st, start, o = self.state, self.start, self.options
        handover = start.handover
        self.catenary = CatenaryPart(st, self.model_catenary, start.contact.u,
                                     handover.v if handover is not None else None, o.node_group)
        self.pantographs, self.contacts = [], []
        for k, (model, passage) in enumerate(zip(self.pantograph_models, self.passages)):
            motion = BaseMotion(st, model, passage, o.base_velocity_ds_m)
            self.pantographs.append(PantographPart(model, motion, float(start.contact.z3s_m[k]), start.preloads_N(k),
                                                   start.of_pantograph(k), o.jacobian, o.stage_gap_m,
                                                   self.time_offset_s))
            self.contacts.append(ContactPart(st, passage, self.catenary, o.marker_margin_m, o.marker_reach_m,
                                             start.rigid_wire, not self._solving_loads, start.of_contact(k),
                                             model.strips))
        self.pantograph, self.contact = self.pantographs[0], self.contacts[0]
        self.droppers = DropperPart(st, self.catenary, o.droppers, self.passage.dt_s, ~start.contact.taut,
                                    handover.drop_applied if handover is not None else None)
        self.wind = WindPart(st, self.catenary, self.passage)
        # in the order their items enter the system
        self.parts = [self.catenary, *self.pantographs, *self.contacts, self.droppers, self.wind]

    def _index(self) -> None:
        """The parts' coordinate indices, after Assemble; the handed-over accelerations."""
        mbs = self.mbs
        for part in self.parts:
            part.index(mbs)
        self.n_cat = self.catenary.n
        self.residual_calls = 0
        self._continued = self._continue_integration()

    def _continue_integration(self) -> bool:
        """Start from the handed-over accelerations and multipliers, as the last model's
        steps left them, instead of Exudyn's initial accelerations from the equations (a
        factorisation of the mass matrix and constraints: 10-14 ms per window). The DOFs
        the last model held start at rest. Returns whether it did."""
        handover, sd = self.start.handover, self.mbs.systemData
        if handover is None or handover.a is None or handover.multipliers is None \
                or len(handover.multipliers) != sd.GetAECoordinates().size:
            return False
        a = np.zeros(len(sd.GetODE2Coordinates()))
        a[:self.n_cat] = self.catenary.initial_accelerations(handover.a)
        for pantograph, handed in zip(self.pantographs, handover.pantographs):
            a[pantograph.chain_xyz] = handed.chain_a
        sd.SetODE2Coordinates_tt(a, configuration=exu.ConfigurationType.Initial)
        sd.SetAECoordinates(np.asarray(handover.multipliers, float), configuration=exu.ConfigurationType.Initial)
        return True

    def _pre_newton(self, mbs, t, newton_it, disc_it):
        t = t - self.time_offset_s  # the model's own time, from its start
        self.residual_calls += 1
        self.loads.pre_newton(self.views, t, newton_it, disc_it)

    def _post_newton(self, mbs, t):
        t = t - self.time_offset_s
        return [self.loads.post_newton(self.views, t), -1.0]

    def s_at(self, t):
        """The leading pantograph's track position [m] at the passage's time t [s] (the time
        Exudyn gives user functions and sensors in every model of a run)."""
        return self.passage.s_at(np.asarray(t) - self.time_offset_s)

    @property
    def predictions_refused(self) -> int:
        return self.loads.predictions_refused

    @property
    def jacobian_refreshes(self) -> int:
        return sum(p.jacobian_refreshes for p in self.pantographs)

    @property
    def slot_loads(self) -> list:
        return self.droppers.slot_loads

    # ------------------------------------------------------------------ the run
    def simulate(self) -> Run:
        """Integrate the passage; returns the time series. Raises SimulationError if the
        run diverges or the wire leaves the strip, errors.Interrupted if a signal stops it."""
        mbs, passage = self.mbs, self.passage
        self.record = PassageRecord(passage, self.catenary, self.pantographs, self.droppers, self.loads,
                                    self.snapshot_every_s, self.options.runaway_m)
        self._failure = None
        self._t_wall = self._last_report = time.perf_counter()
        self.views = StateViews(mbs)
        self._record(0.0)
        mbs.SetPreNewtonResidualUserFunction(self._pre_newton)
        mbs.SetPreStepUserFunction(self._pre_step)
        mbs.SetPostNewtonUserFunction(self._post_newton)
        try:
            # loads at t = 0 enter the initial accelerations; a handed-over state has
            # responded to its loads (not a predictor)
            self.wind.before_step(self.views, 0.0, 0)
            self._pre_newton(mbs, self.time_offset_s, 0 if self.start.handover is None else 1, 0)
            ok = self._solve()
        except DropperSlotsFull:
            raise self._slots_full_error() from None
        finally:
            # the user functions hold the model and the model holds mbs: a cycle only
            # Python's cyclic collector frees, and the memory a window's finished models
            # keep made each next window's first factorisation 3x slower
            for unset in (mbs.SetPreNewtonResidualUserFunction, mbs.SetPreStepUserFunction,
                          mbs.SetPostNewtonUserFunction):
                unset(0)
        t_end = self.record.recorder.k * passage.dt_s
        interrupt.check(t_end, float(passage.s_at(t_end)))
        if self._failure:
            raise SimulationError(self._failure)
        if not ok:
            raise SimulationError(f"the Exudyn solver stopped near t = {t_end:.4f} s (s = {float(passage.s_at(t_end)):.2f} m): "
                                  f"Newton did not converge")
        self._record(passage.duration_s)
        return self._run(time.perf_counter() - self._t_wall)

    def _solve(self) -> bool:
        """Exudyn's solve. A failed one makes Exudyn print a banner without the cause; the
        error raised here names it (and a window out of dropper slots is run again)."""
        console = exu.config.printToConsole
        exu.config.printToConsole = console and self.settings.timeIntegration.verboseMode > 0
        try:
            return self.mbs.SolveDynamic(self.settings, solverType=exu.DynamicSolverType.GeneralizedAlpha)
        except Exception as e:  # Exudyn raises on Newton failure or a user-function error
            t = self.record.recorder.k * self.passage.dt_s
            interrupt.check(t, float(self.passage.s_at(t)))
            if self.droppers.full:
                raise self._slots_full_error() from None
            if self._user_items and _in_user_function(e):
                raise UserItemError(f"a user function of your own failed near t = {t:.4f} s: {_exudyn_cause(e)}") from None
            raise SimulationError(f"the Exudyn solver failed near t = {t:.4f} s "
                                  f"(s = {float(self.passage.s_at(t)):.2f} m): {_exudyn_cause(e)}") from None
        finally:
            exu.config.printToConsole = console

    def _run(self, wall_s: float) -> Run:
        t, force, lateral, arm, wire_force, strip_force = self.record.recorder.trimmed()
        case, passage = self.state.case, self.passage
        return train_run(passage, [p.F0 for p in self.pantograph_models], t, force, lateral, wire_force, strip_force,
                         [p.strips for p in self.pantograph_models], case=case.name,
                         solver="exudyn", speed_kmh=case.run.speed_kmh, dt_s=passage.dt_s,
                         dofs=len(self.mbs.systemData.GetODE2Coordinates()), window_m=case.run.window_m,
                         filter_hz=case.run.filter_hz, arm_s_m=self.catenary.arm_s_m, arm_dz=arm, wall_time_s=wall_s,
                         info={"integrator": "Newmark beta=1/4 gamma=1/2, modified Newton",
                               "max_slack_droppers": self.record.max_slack, "start_force_N": self.start.contact.force_N}
                         | ({"start_forces_N": self.start.contact.forces_N.tolist()} if len(self.pantograph_models) > 1 else {}),
                         snapshots=self.record.snapshots.result(), sensors=self._sensor_data())

    def _sensor_data(self) -> dict:
        """The on_build's sensors that store their data (storeInternal=True), by name:
        (T, 1 + k) arrays [t, values...], t the passage's time."""
        out = {}
        for s in self._user_sensors:
            if self.mbs.GetSensor(s).get("storeInternal"):
                out[self.mbs.GetSensor(s)["name"]] = np.array(self.mbs.GetSensorStoredData(s))
        return out

    def _slots_full_error(self) -> DropperSlotsFull:
        return DropperSlotsFull(f"more than {len(self.droppers.slot_loads)} droppers slack at once near t = "
                                f"{self.record.recorder.k * self.passage.dt_s:.4f} s (options.DropperOptions.slots)")

    def _pre_step(self, mbs, t) -> bool:
        # t is the end of the step about to be taken: the stored state is at t - dt
        t = t - self.time_offset_s
        if self._failure or interrupt.pending() is not None:
            return False
        self.views.check()
        dt = self.passage.dt_s
        if t > dt * 0.5 and self.record.recorder.k * dt < t - 0.5 * dt:
            try:
                self._record(t - dt)
            except SimulationError as e:
                self._failure = str(e)
                return False
        step = int(round(t / dt))
        for part in self.parts:
            part.before_step(self.views, t, step)
        now = time.perf_counter()
        if self.progress and now - self._last_report > 2.0:
            self._last_report = now
            print(f"  t = {t:6.3f} / {self.passage.duration_s:.3f} s, s = {float(self.passage.s_at(t)):7.1f} m, "
                  f"{self.record.recorder.k / (now - self._t_wall):6.0f} steps/s", file=sys.stderr)
        return True

    def _record(self, t):
        self.record.add(self.views.q, t)

    def handover_state(self) -> Handover:
        """The current state, for a next model to go on from (after simulate())."""
        sd = self.mbs.systemData
        q, v, a = sd.GetODE2Coordinates(), sd.GetODE2Coordinates_t(), sd.GetODE2Coordinates_tt()
        u_all, v_all, a_all = self.catenary.handover(q, v, a)
        return Handover(u_all, v_all, a_all, [p.handover(q, v, a) for p in self.pantographs],
                        self.droppers.slack.copy(), dict(self.droppers.applied),
                        [list(c.elements) for c in self.contacts], [list(c.applied_force) for c in self.contacts],
                        self.start.contact.forces_N.copy(), dict(self.compliance.reach) if self.compliance is not None else None,
                        np.array(sd.GetAECoordinates()))


_OWN_FUNCTIONS = ("PreNewtonResidualUserFunction", "PreStepUserFunction", "PostNewtonUserFunction",
                  "jacobianUserFunction")


def _in_user_function(error: Exception) -> bool:
    """Whether Exudyn's error comes from a Python user function that is not the model's own."""
    text = str(error)
    return "USER FUNCTION" in text and not any(name in text for name in _OWN_FUNCTIONS)


def _exudyn_cause(error: Exception) -> str:
    """An Exudyn solver error in one line: its first line and, for an error in a Python
    user function, the exception's own line (the rest is a stack dump)."""
    lines = [ln.strip() for ln in str(error).splitlines() if ln.strip() and ln.strip() != "At:"]
    return " ".join(lines[:2]) if lines else type(error).__name__
