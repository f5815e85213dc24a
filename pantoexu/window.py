"""The moving catenary window: only the spans around the pantograph dynamic.

While the pantograph runs through span k (pole k to pole k + 1), the catenary DOFs from
`behind` spans behind it to `ahead` spans ahead of it, plus a `sponge` span at either
cut end, are dynamic; the rest is held at its static displacement (its load on the
window enters the constant load f0). In the sponge spans, waves leaving the window are
absorbed instead of reflected at the held DOFs: extra mass-proportional damping
sigma(d) M_ii with sigma = sponge_1ps (d / sponge)^2, d the depth into the layer
(options.WindowOptions). Where
the window reaches an end of the line, the line's own anchors bound it (no sponge).

A train's pantographs share one window: from `behind` spans behind the last pantograph
(or from the line's start, while one has still to enter the line there:
pantoexu.entering) to `ahead` spans ahead of the leading one (so its cost grows with
their spacing), moved whenever either of them passes a pole, and rebuilt when a
pantograph enters. `run_phases` is that sequence of models, handovers and entries;
`simulate_entering` runs it for a long train on the whole line (one model per stretch
between entries).

At every pole the window moves: the monolithic model is built for the new window and
goes on from the state the last one ended in (monolithic.Handover): DOFs kept keep their
displacement, velocity and acceleration, new ones start static and at rest; the
pantograph, the joints' multipliers, the slack set and the loads carry over. A window
that covers the whole line therefore reproduces the whole-line run (tests/test_window.py),
and the cost per step depends on the window, not on the line's length.

What it changes: waves that leave the window are gone, so their reflections at the
line's anchors and far droppers never come back. The window (2 behind, 3 ahead, 1 sponge)
gives the whole line's statistics within 1 % on the curve-insertion cases and the
two-section line at 300 km/h (and at 250 km/h); smaller ones do not ((2, 2, 1): the
overlap's minimum -1.06 %, notes/performance.md), and at 200 or 350 km/h
single extremes move by up to 1.5 % (notes/performance.md). Check a new
design or speed once against the whole line.

Example
-------
>>> import pantoexu
>>> state = pantoexu.initialise(pantoexu.load_case("tests/data/short_straight.toml"))
>>> run = pantoexu.simulate(state, dynamic_spans=(1, 1), start_m=106.0, end_m=114.0)
>>> run.info["dynamic_spans"]["windows"]  # the window moved at the pole at 110 m
2
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import replace
import sys
import time

import numpy as np
import scipy.sparse as sp

from .catenary.frames import model_catenary, nodal_frames, restricted_catenary
from .catenary.statics import StaticState
from . import interrupt
from .errors import Interrupted
from .monolithic import DropperSlotsFull, MonolithicModel, RunStart
from .entering import entered, padded, uplift_of, with_pantographs
from .options import ModelOptions, WindowOptions
from .passage import Run, SimulationError, Snapshots, quasi_static_contact, solver_inputs

def window_state(state: StaticState, lo_m: float, hi_m: float, sponge_lo_m: float = 0.0,
                 sponge_hi_m: float = 0.0, sponge_1ps: float = WindowOptions.sponge_1ps) -> StaticState:
    """The static state with only the DOFs of FE nodes at track position lo_m <= s <= hi_m
    dynamic; the others held at their static displacement (fixed, at state.u). The sponge
    layers are the first sponge_lo_m and the last sponge_hi_m [m] of the window (0: none).

    For MonolithicModel with a start from the whole line (RunStart.from_contact,
    RunStart.continued): the static solvers (catenary.statics,
    passage.quasi_static_contact) take fixed DOFs as zero."""
    return _window(state, lo_m, hi_m, sponge_lo_m, sponge_hi_m, sponge_1ps)[0]


def _window(state: StaticState, lo_m: float, hi_m: float, sponge_lo_m: float, sponge_hi_m: float,
            sponge_1ps: float, with_damping: bool = True) -> tuple[StaticState, np.ndarray]:
    """window_state and the sponge's damping added to C's diagonal (n_dofs,), global axes.

    with_damping False leaves the state's C None: simulate_windowed's models take their
    matrices from restricted_catenary, which adds the sponge itself, and adding it to the
    whole line's C here would cost ~2.5 ms per window for nothing."""
    n = state.mesh.n_dofs
    s = state.mesh.node_s_m[np.arange(n) // 6]
    held = ((s < lo_m) | (s > hi_m)) & ~state.fixed
    f0 = state.f0 - state.K @ np.where(held, state.u, 0.0)  # the held DOFs' load (a column slice costs 4x)
    depth = np.zeros(n)
    if sponge_lo_m > 0:
        depth = np.maximum(depth, (lo_m + sponge_lo_m - s) / sponge_lo_m)
    if sponge_hi_m > 0:
        depth = np.maximum(depth, (s - (hi_m - sponge_hi_m)) / sponge_hi_m)
    depth = np.where(held | state.fixed, 0.0, np.clip(depth, 0.0, 1.0))
    sponge = sponge_1ps * depth**2 * state.M.diagonal()
    C = (state.C + sp.diags(sponge)).tocsr() if with_damping else None
    return dataclasses.replace(state, fixed=state.fixed | held, f0=f0, C=C), sponge


def span_window(state: StaticState, k: int, behind: int, ahead: int,
                options: WindowOptions = WindowOptions(), k_last: int | None = None) -> StaticState:
    """window_state for the pantograph in span k (pole k to k + 1); for a train, the
    leading pantograph in span k and the last one in span k_last."""
    return _window(state, *_span_bounds(state, k, behind, ahead, options.sponge_spans, k_last),
                   options.sponge_1ps)[0]


def _span_bounds(state: StaticState, k: int, behind: int, ahead: int, sponge: int,
                 k_last: int | None = None) -> tuple[float, ...]:
    """window_state's (lo_m, hi_m, sponge_lo_m, sponge_hi_m) for the leading pantograph in
    span k and the last in span k_last (None: k, one pantograph): `behind` spans behind
    the last one to `ahead` spans ahead of the leading one."""
    poles = state.layout.pole_s_m
    lo_i, hi_i = (k if k_last is None else k_last) - behind - sponge, k + 1 + ahead + sponge
    lo, s_lo = (-math.inf, 0.0) if lo_i <= 0 else (poles[lo_i], poles[lo_i + sponge] - poles[lo_i])
    hi, s_hi = (math.inf, 0.0) if hi_i >= len(poles) - 1 else (poles[hi_i], poles[hi_i] - poles[hi_i - sponge])
    return lo, hi, s_lo, s_hi


def simulate_windowed(state: StaticState, behind: int, ahead: int, dt_s: float | None = None,
                      uplift_N: float | None = None, start_m: float | None = None, end_m: float | None = None,
                      progress: bool = False, options: WindowOptions | None = None, on_build=None) -> Run:
    """The monolithic model's passage with the moving window (behind, ahead) [spans].

    Starts, like the whole-line run, from the whole line's static state with the
    pantograph pressed on (a train's others enter the line later: pantoexu.entering).
    Returns one Run over the whole passage (dofs: the largest window's coordinates).
    on_build(model) is called on every window's model before it is assembled
    (MonolithicModel's on_build)."""
    for name, val in (("behind", behind), ("ahead", ahead)):
        if int(val) != val or val < 0:
            raise ValueError(f"dynamic_spans {name} = {val!r}; allowed: a whole number of spans >= 0")
    options = options if options is not None else WindowOptions()
    t_wall = time.perf_counter()
    pantographs, passage = solver_inputs(state, dt_s, uplift_N, start_m, end_m)
    line = model_catenary(state, nodal_frames(state.mesh))  # rotated once: each window takes its part
    poles, step = state.layout.pole_s_m, passage.speed_mps * passage.dt_s

    def window_of(s_a: float):
        # from behind the last pantograph, or the line's start while one has still to enter
        # there (so it enters the wire as the whole line has it)
        k = int(np.searchsorted(poles, s_a + 0.5 * step)) - 1
        k_last = max(int(np.searchsorted(poles, s_a - passage.offsets_m[-1] + 0.5 * step)) - 1, 0)
        window, sponge = _window(state, *_span_bounds(state, k, int(behind), int(ahead), options.sponge_spans,
                                                      k_last), options.sponge_1ps, with_damping=False)
        return window, restricted_catenary(line, window, sponge)

    run = run_phases(state, pantographs, passage, _cuts(poles, passage), window_of, t_wall, uplift_N, progress,
                     options, on_build, "moving catenary window")
    run.info["dynamic_spans"] = {"behind": int(behind), "ahead": int(ahead), "sponge": options.sponge_spans,
                                 "sponge_1ps": options.sponge_1ps, "windows": run.info.pop("phases"),
                                 "setup_s": run.info.pop("setup_s")}
    return run


def simulate_entering(state: StaticState, dt_s: float | None = None, uplift_N=None, start_m: float | None = None,
                      end_m: float | None = None, progress: bool = False, snapshot_every_s: float = 0.0,
                      options: ModelOptions | None = None, on_build=None) -> Run:
    """The whole line's passage of a train whose pantographs enter the line one by one
    (pantoexu.entering): a monolithic model of the whole line per stretch between entries."""
    t_wall = time.perf_counter()
    pantographs, passage = solver_inputs(state, dt_s, uplift_N, start_m, end_m)
    line = model_catenary(state, nodal_frames(state.mesh))
    cuts = sorted({0, passage.n_steps} | {n for n in passage.entry_steps if 0 < n < passage.n_steps})
    window_options = WindowOptions(model=options if options is not None else ModelOptions())
    run = run_phases(state, pantographs, passage, cuts, lambda s_a: (state, line), t_wall, uplift_N,
                     progress, window_options, on_build, "train entering the line", snapshot_every_s)
    run.info["entering"] = {"models": run.info.pop("phases"), "setup_s": run.info.pop("setup_s")}
    return run


def run_phases(state, pantographs, passage, cuts, window_of, t_wall, uplift_N, progress, options: WindowOptions,
               on_build, what: str, snapshot_every_s: float = 0.0) -> Run:
    """The passage as one model per stretch between `cuts` (steps), each from the state the
    last ended in, pantographs entering where the passage says (pantoexu.entering);
    window_of(s_a) gives the (state, catenary) of the stretch from s_a [m]."""
    first = passage.entered(0)
    start = quasi_static_contact(state, pantographs[:first], passage, passage.start_m)
    setup_s = time.perf_counter() - t_wall  # the whole line's start, once per run
    runs, handover, max_dofs, shown = [], None, 0, time.perf_counter()
    slots = options.dropper_slots
    for j, (a, b) in enumerate(zip(cuts[:-1], cuts[1:])):
        s_a, s_b = float(passage.s_at(a * passage.dt_s)), float(passage.s_at(b * passage.dt_s))
        count = passage.entered(a)
        window, catenary = window_of(s_a)
        for k in range(len(handover.pantographs) if handover is not None else count, count):
            handover = entered(handover, state, pantographs[k], passage, s_a)
        window = with_pantographs(window, count)
        interrupt.check(a * passage.dt_s, s_a)
        while True:
            model_options = replace(options.model, droppers=replace(options.model.droppers, slots=slots))
            model = MonolithicModel(window, passage.dt_s, uplift_of(uplift_N, count), s_a, s_b,
                                    start=RunStart.from_contact(start) if handover is None
                                    else RunStart.continued(handover), catenary=catenary, options=model_options,
                                    on_build=on_build, time_offset_s=a * passage.dt_s,
                                    snapshot_every_s=snapshot_every_s)
            try:
                runs.append(padded(model.simulate(), passage, pantographs))
                break
            except Interrupted as e:  # its times count from the window's start
                raise e.at(a * passage.dt_s + e.t_s, e.s_m) from None
            except SimulationError as e:
                if isinstance(e, DropperSlotsFull) and len(model.slot_loads) == slots:
                    slots *= 2  # the same window again, from the same handover
                    continue
                raise SimulationError(f"{e} [{what}: model {j + 1} of {len(cuts) - 1}, its t = 0 is "
                                      f"t = {a * passage.dt_s:.4f} s of the passage]") from None
        handover = model.handover_state()
        max_dofs = max(max_dofs, runs[-1].dofs)
        now = time.perf_counter()
        if progress and (now - shown > 2.0 or b == passage.n_steps):
            shown = now
            print(f"  t = {b * passage.dt_s:6.3f} / {passage.duration_s:.3f} s, s = {s_b:7.1f} m, model {j + 1}/"
                  f"{len(cuts) - 1} ({model.n_cat} DOFs), {b / (now - t_wall):6.0f} steps/s", file=sys.stderr)
    run = _joined(runs, cuts, passage, max_dofs, time.perf_counter() - t_wall)
    run.info.update(phases=len(runs), setup_s=setup_s)
    return run


def _cuts(poles: np.ndarray, passage) -> list[int]:
    """The steps at which the window moves: the first step on or after each pole, of the
    leading pantograph and (a train's) of the last one."""
    step = passage.speed_mps * passage.dt_s
    starts = {passage.start_m, passage.start_m - passage.offsets_m[-1]}
    moves = {int(math.ceil((p - s) / step - 1e-9)) for s in starts for p in poles
             if s < p < s + (passage.end_m - passage.start_m)}
    moves |= set(passage.entry_steps)  # a pantograph enters the line (pantoexu.entering)
    return sorted({0, passage.n_steps} | {m for m in moves if 0 < m < passage.n_steps})


def _joined(runs: list[Run], cuts: list[int], passage, dofs: int, wall: float) -> Run:
    """One Run from the models' runs (each starts where the last ended: drop its first
    sample), its times and positions the passage's own (as one model's), each model's
    snapshots at the passage's times."""

    def joined(name, k=None):
        arrays = [getattr(r if k is None else r.followers[k], name) for r in runs]
        return np.concatenate([arrays[0]] + [x[1:] for x in arrays[1:]])

    def strips(k=None):
        return joined("strip_force", k) if (runs[0] if k is None else runs[0].followers[k]).strip_force is not None \
            else None

    t, arm_dz = np.arange(cuts[-1] + 1) * passage.dt_s, joined("arm_dz")
    followers = tuple(dataclasses.replace(f, dofs=dofs, t=t, s=passage.s_at(t) - f.offset_m, force=joined("force", k),
                                          lateral=joined("lateral", k), arm_dz=arm_dz, wire_force=joined("wire_force", k),
                                          strip_force=strips(k), wall_time_s=wall)
                      for k, f in enumerate(runs[0].followers))
    snapshots = [dataclasses.replace(r.snapshots, t=r.snapshots.t + a * passage.dt_s) if r.snapshots is not None else None
                 for r, a in zip(runs, cuts[:-1])]
    info = dict(runs[0].info)
    sensors = _joined_sensors([r.sensors for r in runs])
    info["max_slack_droppers"] = max(r.info["max_slack_droppers"] for r in runs)
    return dataclasses.replace(runs[0], dofs=dofs, t=t, s=passage.s_at(t), force=joined("force"),
                               lateral=joined("lateral"), arm_dz=arm_dz, wire_force=joined("wire_force"),
                               strip_force=strips(), wall_time_s=wall, info=info,
                               snapshots=_joined_snapshots(snapshots), followers=followers, sensors=sensors)


def _joined_snapshots(pieces) -> Snapshots | None:
    """The models' snapshots in time order (None: none kept)."""
    pieces = [p for p in pieces if p is not None and len(p.t)]
    if not pieces:
        return None
    return Snapshots(*(np.concatenate([getattr(p, f.name) for p in pieces]) for f in dataclasses.fields(Snapshots)))


def _joined_sensors(pieces: list[dict]) -> dict:
    """Each sensor's series over the whole passage: the windows' pieces by name, in time
    order, each piece's first sample dropped where the last piece already has its time
    (the models' times are the passage's: MonolithicModel's time_offset_s)."""
    out: dict[str, np.ndarray] = {}
    for piece in pieces:
        for name, data in piece.items():
            if name in out and len(data) and len(out[name]):
                data = data[data[:, 0] > out[name][-1, 0] + 1e-9]
                out[name] = np.concatenate([out[name], data])
            elif len(data) or name not in out:
                out[name] = data
    return out
