"""A long train's pantographs enter the line one by one (passage.Passage.entry_steps).

A train runs with its pantographs within a span of the leading one starting together,
the last of them where the case starts (2 m past the first pole by default); each other
pantograph, offset_m behind the leading one, enters the line there at the first step it
reaches it. So no pantograph starts more than a span into the line: its start's
transient, sent back, reflects at the line's first anchor and overtakes it within a few
spans, instead of inside the statistics' window (a leading pantograph started 200 m in
carried it there: its σ 4–5 % low, notes/dynamics.md). Within a span the entering
pantograph's static deflection, added at once (below), would jolt the one ahead: 1.8 mm
of wire 40 m ahead of it on the benchmark line, 0.03 mm 80 m ahead.

The run goes in phases: a monolithic model per stretch between entries (and, with the
moving window, between its moves), each going on from the state the last one ended in.
At an entry the pantograph's quasi-static contact on the static line (its static force,
the wire's static deflection under it, the droppers it slackens) is added to that state
(`entered`, passage.entering_contact): the wire's displacement gets that deflection, the
pantograph starts pressed on the wire where it is then (its head raised by the wire's
dynamic displacement at the contact point), at the track's speed, as a run's pantograph
starts. Until it enters, a pantograph's record is NaN (its positions run on behind the
line's start); it starts with its first step on the line, in both solvers.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .catenary.statics import StaticState
from .dynamics.start import Entry, Handover
from .passage import Passage, Run, entering_contact


def with_pantographs(state: StaticState, count: int) -> StaticState:
    """The state with only the case's first `count` pantographs (no other change)."""
    case = state.case
    if count == len(case.pantographs):
        return state
    return dataclasses.replace(state, case=dataclasses.replace(case, pantographs=case.pantographs[:count]))


def entered(handover: Handover, line: StaticState, pantograph, passage: Passage, s_m: float) -> Handover:
    """The handover with `pantograph` (a pantographs.Pantograph, offset_m behind the
    leading one at s_m [m]) entering: its quasi-static contact on the static whole line
    `line` added to the state (module docstring)."""
    force, z3, du, taut = entering_contact(line, pantograph, passage, s_m, handover.u)
    n = len(passage.wires) * pantograph.strips
    return dataclasses.replace(
        handover, u=handover.u + du, slack=handover.slack | ~taut, pantographs=list(handover.pantographs) + [Entry(force, z3)],
        elements=list(handover.elements) + [[0] * n], applied_force=list(handover.applied_force) + [[0.0] * n],
        start_forces_N=np.append(handover.start_forces_N, force), multipliers=None)


def padded(run: Run, passage: Passage, pantographs) -> Run:
    """A phase's run with NaN records for the pantographs of `passage` (the whole run's;
    `pantographs` their models) not on the line yet: their followers' place filled, their
    positions offset_m behind the leading one's."""
    present, total = len(run.pantographs), len(passage.offsets_m)
    if present == total:
        return run
    missing = []
    for k in range(present, total):
        nan = np.full(len(run.t), np.nan)
        strips = pantographs[k].strips
        missing.append(dataclasses.replace(
            run, s=run.s - passage.offsets_m[k], force=nan, lateral=nan.copy(),
            wire_force=np.full_like(run.wire_force, np.nan), offset_m=passage.offsets_m[k],
            uplift_force_N=float(pantographs[k].F0), strip_force=np.full((len(run.t), strips), np.nan) if strips > 1
            else None, info={}, snapshots=None, sensors={}, followers=()))
    return dataclasses.replace(run, followers=tuple(run.followers) + tuple(missing))


def uplift_of(uplift_N, count: int):
    """The uplift override for the first `count` pantographs (one for all, or one each)."""
    if uplift_N is None or np.ndim(uplift_N) == 0:
        return uplift_N
    return tuple(uplift_N)[:count]
