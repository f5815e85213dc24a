"""What a run keeps of each converged step, and the checks that stop it.

After every step: the contact of the accepted state (all contact wires), the force, the
contact point on the strip, the contact wire's displacement at each steady arm, and
every so often the deformed shape (snapshots). A state whose contact wire left the strip
(a dewirement), that is no longer finite, or whose head or steady arm moved farther than
the runaway limit stops the run with a SimulationError that says when and where.
"""
from __future__ import annotations

import math

import numpy as np

from ..contact import check_strip
from ..errors import SimulationError
from ..passage import Passage, Recorder, SnapshotRecorder
from .catenary import CatenaryPart
from .droppers import DropperPart
from .pantograph import PantographPart
from .step_loads import StepLoads


class PassageRecord:
    """The time series of a run (`recorder`, `snapshots`) and the largest number of
    droppers slack at once (`max_slack`)."""

    def __init__(self, passage: Passage, catenary: CatenaryPart, pantograph: PantographPart, droppers: DropperPart,
                 loads: StepLoads, snapshot_every_s: float, runaway_m: float):
        self.passage, self.catenary, self.pantograph = passage, catenary, pantograph
        self.droppers, self.loads, self.runaway_m = droppers, loads, runaway_m
        self.recorder = Recorder(passage.n_steps + 1, len(catenary.arm_gidx), len(passage.wires))
        self.snapshots = SnapshotRecorder(snapshot_every_s, passage.dt_s)
        self.max_slack = int(droppers.slack.sum())

    def add(self, q, t: float) -> None:
        """Record the converged state q at t; stop the run if it left the wire or diverged."""
        pas = self.passage
        pts, r3, zeta = self.loads.converged_contact(q, t)
        try:
            on = check_strip(pts, self.pantograph.pant.strip_length_m / 2)
        except SimulationError as e:
            raise type(e)(f"dewirement at t = {t:.4f} s, s = {float(pas.s_at(t)):.2f} m: {e}") from None
        wire_force = [p.force_N if p is not None else 0.0 for p in pts]
        force = sum(wire_force)
        active = [p for p in on if p.force_N > 0] or on
        lateral = sum(p.lateral_m * p.force_N for p in active) / force if force > 0 else active[0].lateral_m
        arm, largest = self.catenary.arm_uplift(q)
        head_dz = self.pantograph.head_rise(r3, t)
        if not (math.isfinite(force) and math.isfinite(largest)):
            raise SimulationError(f"the solution is no longer finite at t = {t:.4f} s (s = {float(pas.s_at(t)):.2f} m)")
        limit = self.runaway_m
        if abs(head_dz) > limit or largest > limit:
            worst = int(np.argmax(np.abs(arm)))
            raise SimulationError(
                f"runaway displacement at t = {t:.4f} s (s = {float(pas.s_at(t)):.2f} m): head moved "
                f"{head_dz:+.2f} m, steady arm at {self.catenary.arm_s_m[worst]:.0f} m "
                f"moved {arm[worst]:+.2f} m (limit {limit} m)")
        if self.snapshots.due(self.recorder.k):
            u = self.catenary.in_mesh(q, self.catenary.cat.u).reshape(-1, 6)[:, :3]
            self.snapshots.add(t, float(pas.s_at(t)), u, r3)
        self.recorder.add(t, wire_force, lateral, arm)
        self.max_slack = max(self.max_slack, np.count_nonzero(self.droppers.slack))
