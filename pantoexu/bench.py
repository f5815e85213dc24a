"""Speed benchmark: the monolithic Exudyn path against the linear-solver limit and floor.

For each case and number of spans it measures, in the same process and one after the
other, on the same mesh and time step:

- the monolithic model: steps per second of `MonolithicModel.simulate()` over a short
  passage in the middle of the line (model building excluded);
- the limit and the floor (pantoexu.reference_loops): the catenary's Newmark step with
  one factorisation and the contact of a strip at a prescribed height, per step — the
  limit with scipy's sparse LU and products, the floor on a band Cholesky of the DOFs
  ordered along the line with the whole step compiled (numba): what this linear algebra
  costs at least on the machine.

ratio = limit steps/s / monolithic steps/s; ratio_to_floor = floor steps/s / monolithic
steps/s; realtime_factor = simulated / wall time. With --repeat N a row whose N model
measurements spread by more than 10 % (max / min) prints a warning: its figures are not
stable (another load on the machine).

With --dynamic-spans B A each row gets a second one for the moving catenary window
(pantoexu.window), case "<case> window B,A": steps/s over two spans mid-line, the
window's rebuilds at the poles included (the run's one-time start excluded); dofs and
the limit on the window's DOFs (the same reduced model), and also
ratio_to_whole_line_limit, against the whole line's limit loop. With --pantographs 2 3
(and --spacing M, default 200 m) the window also runs with trains of that many
pantographs, measured alternately with the one-pantograph window: their rows' cost
ratio_to_one_pantograph is per simulated second (the same steps; the leading pantograph
where the one-pantograph row's is, the others behind it).

With --stitch the straight case is also measured stitched at every support (case
"straight stitched": an 18 m, 3.5 kN stitch wire per steady arm), against its own limit
and floor.

With --strips 2 each whole-line row gets a second one, case "<case> 2 strips": the
same pantograph with its head stage split into two collector strips 0.4 m apart
(case.with_strip_pair), measured alternately with the one-strip row; its
ratio_to_one_strip is the median of the pairs' cost ratios per step.

With --repeat N (default 3) each row's figures are the medians of N measurements of the monolithic
path and the limit taken alternately, and its ratio the median of the N pairs' ratios
(each pair measured back to back: these machines' speed wanders by 10–50 % within
minutes, notes/performance.md, which a ratio of medians taken minutes
apart would carry).

    pantoexu bench [--spans 5 11 22 44] [--steps 300] [--json FILE] [--dynamic-spans B A] [--dt S] [--repeat N]
                   [--pantographs 2 3] [--spacing M] [--strips 2] [--stitch]
"""
from __future__ import annotations

import dataclasses
import sys

import numpy as np

from .benchmarks import BENCH_CASES
from .case import Case, CaseError, Segment, Stitch, Wire, load_case, with_pantograph_offsets, with_strip_pair
from .model import initialise
from .monolithic import MonolithicModel
from .reference_loops import floor_steps_per_s, limit_steps_per_s
from .window import simulate_windowed, span_window

CASES = BENCH_CASES  # package data: the bench runs from any install


def case_with_spans(case: Case, n_spans: int, curved: bool) -> Case:
    """The curve-insertion case on n_spans spans of 55 m: on straight track, or entirely on
    the circular curve of the R = 4000 m case (the catenary starts where the curve does)."""
    span = case.catenary.span_lengths_m[0]
    if curved:
        segs = case.track.segments
        start = segs[0].length_m + segs[1].length_m
        circ = dataclasses.replace(segs[2], length_m=n_spans * span + 1.0)
        track = dataclasses.replace(case.track, segments=(segs[0], segs[1], circ))
    else:
        start = 0.0
        track = dataclasses.replace(case.track, segments=(Segment("straight", n_spans * span + 1.0),))
    design = dataclasses.replace(case.catenary, span_lengths_m=(span,) * n_spans, start_s_m=start,
                              staggers=case.catenary.staggers[:1])
    mid = start + span * (n_spans // 2)
    run = dataclasses.replace(case.run, window_m=(mid - span / 2, mid + span / 2), start_m=None)
    return dataclasses.replace(case, name=f"{case.name}_{n_spans}spans", track=track, catenary=design, run=run)


def _passage_middle(state, steps: int):
    v = state.case.run.speed_kmh / 3.6
    mid = float(np.mean(state.layout.pole_s_m[[0, -1]]))
    return mid, mid + steps * v * state.case.run.dt_s


def monolithic_steps_per_s(state, steps: int) -> tuple[float, int]:
    a, b = _passage_middle(state, steps)
    model = MonolithicModel(state, start_m=a, end_m=b)
    run = model.simulate()
    return (len(run.t) - 1) / run.wall_time_s, len(model.mbs.systemData.GetODE2Coordinates())


def windowed_steps_per_s(state, spans: tuple[int, int], steps: int) -> tuple[float, int, object]:
    """Steps/s of the moving window over max(steps, two spans) mid-line (rebuilds included,
    the one-time start excluded), its largest DOF count and the window state mid-line."""
    span = float(np.median(np.diff(state.layout.pole_s_m)))
    steps = max(steps, int(round(2 * span / (state.case.run.speed_kmh / 3.6) / state.case.run.dt_s)))
    a, b = _passage_middle(state, steps)
    run = simulate_windowed(state, *spans, start_m=a, end_m=b)
    k = int(np.searchsorted(state.layout.pole_s_m, a)) - 1
    wall = run.wall_time_s - run.info["dynamic_spans"]["setup_s"]
    return (len(run.t) - 1) / wall, run.dofs, span_window(state, k, *spans)


def bench(spans=(5, 11, 22, 44), steps: int = 300, out=None, dynamic_spans: tuple[int, int] | None = None,
          dt_s: float | None = None, repeat: int = 1, trains: tuple[int, ...] = (), spacing_m: float = 200.0,
          strips: int = 1, stitch: bool = False) -> list[dict]:
    """The rows of the benchmark (module docstring); dt_s [s] overrides the cases' time
    step; with repeat > 1 each row's steps/s are the medians of that many alternated
    measurements of the monolithic path and the limit. trains: with dynamic_spans, also
    the window with that many pantographs spacing_m [m] apart (counts > 1); strips 2:
    also the whole line with a two-strip head; stitch: also the straight case stitched at
    every support (with_bench_stitch), against its own limit and floor."""
    out = out or sys.stdout
    rows = []
    print(f"{'case':10s} {'spans':>5s} {'dofs':>7s} {'dt_s':>8s} {'steps/s':>9s} {'RTF':>7s} "
          f"{'limit/s':>9s} {'ratio':>6s} {'floor/s':>9s} {'÷floor':>6s}", file=out, flush=True)
    lines = (("straight", False, False), ("r4000", True, False)) + ((("straight", False, True),) if stitch else ())
    for name, curved, stitched in lines:
        base = load_case(CASES / f"{name}.toml")
        if stitched:
            base, name = with_bench_stitch(base), f"{name} stitched"
        if dt_s is not None:
            base = dataclasses.replace(base, run=dataclasses.replace(base.run, dt_s=float(dt_s)))
        for n in spans:
            state = initialise(case_with_spans(base, n, curved))
            paired = initialise(with_strip_pair(state.case, STRIP_SPACING_M)) if strips == 2 else None
            monos, limits, floors, twos = [], [], [], []
            for _ in range(repeat):  # alternated, so that the machine's noise falls on both alike
                monos.append(monolithic_steps_per_s(state, steps))
                limits.append(limit_steps_per_s(state, steps))
                floors.append(floor_steps_per_s(state, steps)[0])
                if paired is not None:
                    twos.append(monolithic_steps_per_s(paired, steps)[0])
            mono, limit, dofs = float(np.median([m for m, _ in monos])), float(np.median(limits)), monos[-1][1]
            ratio = _paired_ratio(limits, [m for m, _ in monos])
            dt = state.case.run.dt_s
            floor = float(np.median(floors))
            row = {"case": name, "spans": n, "dofs": dofs, "dt_s": dt, "steps_per_s": mono,
                   "realtime_factor": mono * dt, "limit_steps_per_s": limit, "ratio": ratio,
                   "floor_steps_per_s": floor, "ratio_to_floor": _paired_ratio(floors, [m for m, _ in monos])}
            rows.append(row)
            print(f"{name:10s} {n:5d} {dofs:7d} {dt:8.1e} {mono:9.1f} {mono * dt:7.3f} {limit:9.1f} "
                  f"{ratio:6.2f} {floor:9.1f} {row['ratio_to_floor']:6.2f}", file=out, flush=True)
            _warn_if_unstable(row, [m for m, _ in monos], out)
            if paired is not None:
                rows.append(_strip_row(name, n, dofs + 3, dt, twos, [m for m, _ in monos], out))
            if dynamic_spans is not None:
                rows += _window_rows(name, state, n, dynamic_spans, steps, repeat, limit, trains, spacing_m, out)
    return rows


STRIP_SPACING_M = 0.4  # the bench's two-strip head: its strips' spacing along the track [m]


def with_bench_stitch(case: Case) -> Case:
    """The case stitched at every steady arm: 18 m stitch wires of bronze 35 mm^2 at 3.5 kN
    (cases/stitched/line.toml's), each carrying the two droppers 4.5 m from its support."""
    wire = Wire(tension_N=3500.0, mass_kg_per_m=0.312, EA_N=3.5e6, EI_Nm2=1.0, GJ_Nm2=1.0, radius_m=0.0038)
    return dataclasses.replace(case, catenary=dataclasses.replace(case.catenary, stitch=Stitch(wire, 18.0)))


def _strip_row(name, n, dofs, dt, twos, ones, out) -> dict:
    """The two-strip head's row: its steps/s (median) and its cost per step against the
    one-strip head's, the median of the alternated pairs' ratios."""
    rate = float(np.median(twos))
    row = {"case": f"{name} 2 strips", "spans": n, "dofs": dofs, "dt_s": dt, "steps_per_s": rate,
           "realtime_factor": rate * dt, "strips": 2, "ratio_to_one_strip": _paired_ratio(ones, twos)}
    print(f"{row['case']:10s} {n:5d} {dofs:7d} {dt:8.1e} {rate:9.1f} {rate * dt:7.3f} {'':9s} {'':6s}  "
          f"(cost per step / one strip's: {row['ratio_to_one_strip']:.2f})", file=out, flush=True)
    return row


def _window_rows(name, state, n, dynamic_spans, steps, repeat, limit, trains, spacing_m, out) -> list[dict]:
    """The moving window's row and, for each train of `trains` pantographs (counts > 1)
    spacing_m [m] apart that fits on the line, its row: measured alternately with the
    one-pantograph window, ratio_to_one_pantograph the median of the pairs' cost ratios
    per simulated second."""
    states = {1: state}
    for k in trains:
        try:
            states[k] = initialise(with_pantograph_offsets(state.case, [i * spacing_m for i in range(k)]))
        except CaseError as e:
            print(f"  ({k} pantographs {spacing_m:g} m apart do not fit on {n} spans: {e.allowed})", file=out)
    windows = {k: [] for k in states}
    w_limits, w_floors = [], []
    for _ in range(repeat):
        for k, st in states.items():
            windows[k].append(windowed_steps_per_s(st, dynamic_spans, steps))
        w_limits.append(limit_steps_per_s(windows[1][-1][2], steps))
        w_floors.append(floor_steps_per_s(windows[1][-1][2], steps)[0])
    dt = state.case.run.dt_s
    one = [w[0] for w in windows[1]]
    rows = []
    for k, measured in windows.items():
        rate = float(np.median([w[0] for w in measured]))
        w_dofs = measured[-1][1]
        label = f"{name} window {dynamic_spans[0]},{dynamic_spans[1]}" + (f" x{k} at {spacing_m:g} m" if k > 1 else "")
        row = {"case": label, "spans": n, "dofs": w_dofs, "dt_s": dt, "steps_per_s": rate,
               "realtime_factor": rate * dt}
        if k == 1:
            w_limit, w_floor = float(np.median(w_limits)), float(np.median(w_floors))
            row |= {"limit_steps_per_s": w_limit, "ratio": _paired_ratio(w_limits, one),
                    "ratio_to_whole_line_limit": limit / rate, "floor_steps_per_s": w_floor,
                    "ratio_to_floor": _paired_ratio(w_floors, one)}
            note = (f"{w_limit:9.1f} {row['ratio']:6.2f} {w_floor:9.1f} {row['ratio_to_floor']:6.2f}  "
                    f"(whole-line limit / window: {limit / rate:.2f})")
        else:
            row |= {"pantographs": k, "ratio_to_one_pantograph": _paired_ratio(one, [w[0] for w in measured])}
            note = f"{'':9s} {'':6s}  (cost per simulated second / one pantograph's: {row['ratio_to_one_pantograph']:.2f})"
        rows.append(row)
        print(f"{label:10s} {n:5d} {w_dofs:7d} {dt:8.1e} {rate:9.1f} {rate * dt:7.3f} {note}", file=out, flush=True)
        _warn_if_unstable(row, [w[0] for w in measured], out)
    return rows


UNSTABLE_SPREAD = 0.10  # a row whose repeats spread by more than this (max / min - 1) is flagged


def _warn_if_unstable(row: dict, rates: list[float], out) -> None:
    """With repeats: their spread in the row ("spread"), and a warning line above
    UNSTABLE_SPREAD (the machine's speed moved between them)."""
    if len(rates) < 2:
        return
    row["spread"] = spread = max(rates) / min(rates) - 1
    if spread > UNSTABLE_SPREAD:
        print(f"  warning: {row['case']}: its {len(rates)} measurements spread by {100 * spread:.0f} % "
              f"(> {100 * UNSTABLE_SPREAD:.0f} %): the machine's speed moved; measure again when it is idle",
              file=out, flush=True)


def _paired_ratio(limits: list[float], monos: list[float]) -> float:
    """The median of limit / monolithic over the alternated pairs of measurements."""
    return float(np.median(np.asarray(limits) / np.asarray(monos)))
