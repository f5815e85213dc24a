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

    def __init__(self, passage: Passage, catenary: CatenaryPart, pantographs: list[PantographPart],
                 droppers: DropperPart, loads: StepLoads, snapshot_every_s: float, runaway_m: float):
        self.passage, self.catenary, self.pantographs = passage, catenary, pantographs
        self.droppers, self.loads, self.runaway_m = droppers, loads, runaway_m
        self.recorder = Recorder(passage.n_steps + 1, len(catenary.arm_gidx), len(passage.wires), len(pantographs),
                                 max(part.pantograph.strips for part in pantographs))
        self.snapshots = SnapshotRecorder(snapshot_every_s, passage.dt_s)
        self.max_slack = int(droppers.slack.sum())

    def add(self, q, t: float) -> None:
        """Record the converged state q at t; stop the run if it left the wire or diverged."""
        passage = self.passage
        contacts = self.loads.converged_contact(q, t)
        wire_forces, laterals, strip_forces = [], [], []
        for k, (part, (pts, r3, zeta)) in enumerate(zip(self.pantographs, contacts)):
            wire_force, lateral, strip_force = self._contact(k, part, pts, t)
            wire_forces.append(wire_force)
            laterals.append(lateral)
            strip_forces.append(strip_force)
        arm, largest = self.catenary.arm_uplift(q)
        if not (all(math.isfinite(sum(w)) for w in wire_forces) and math.isfinite(largest)):
            raise SimulationError(f"the solution is no longer finite at t = {t:.4f} s (s = {float(passage.s_at(t)):.2f} m)")
        for part, (_, r3, _) in zip(self.pantographs, contacts):
            self._check_runaway(part.head_rise(r3, t), arm, largest, t)
        if self.snapshots.due(self.recorder.k):
            u = self.catenary.in_mesh(q, self.catenary.model_catenary.u).reshape(-1, 6)[:, :3]
            self.snapshots.add(t, float(passage.s_at(t)), u, contacts[0][1])
        self.recorder.add(t, wire_forces, laterals, arm, strip_forces)
        self.max_slack = max(self.max_slack, np.count_nonzero(self.droppers.slack))

    def _contact(self, k: int, part: PantographPart, pts, t: float) -> tuple[list, float, list]:
        """Pantograph k's contact force per wire [N] (its strips' together), contact point
        on the strip [m] (force-weighted over its strips) and force per strip [N], from
        its contact points by slot (ContactPart.slot)."""
        n_wires = len(self.passage.wires)
        strips = [pts[j:j + n_wires] for j in range(0, len(pts), n_wires)]
        on = []
        for j, strip in enumerate(strips):
            try:
                on += check_strip(strip, part.pantograph.strip_length_m / 2)
            except SimulationError as e:
                who = f" (pantograph {k}, {part.pantograph.offset_m:g} m behind the leading one)" if k else ""
                which = f" (strip {j})" if len(strips) > 1 else ""
                raise type(e)(f"dewirement at t = {t:.4f} s, s = {float(part.passage.s_at(t)):.2f} m{who}{which}: "
                              f"{e}") from None
        point_force = [[p.force_N if p is not None else 0.0 for p in strip] for strip in strips]
        wire_force = point_force[0] if len(strips) == 1 else [sum(f) for f in zip(*point_force)]
        force = sum(wire_force)
        active = [p for p in on if p.force_N > 0] or on
        lateral = sum(p.lateral_m * p.force_N for p in active) / force if force > 0 else active[0].lateral_m
        return wire_force, lateral, [sum(f) for f in point_force]

    def _check_runaway(self, head_dz: float, arm: np.ndarray, largest: float, t: float) -> None:
        limit, passage = self.runaway_m, self.passage
        if abs(head_dz) > limit or largest > limit:
            worst = int(np.argmax(np.abs(arm)))
            raise SimulationError(
                f"runaway displacement at t = {t:.4f} s (s = {float(passage.s_at(t)):.2f} m): head moved "
                f"{head_dz:+.2f} m, steady arm at {self.catenary.arm_s_m[worst]:.0f} m "
                f"moved {arm[worst]:+.2f} m (limit {limit} m)")
