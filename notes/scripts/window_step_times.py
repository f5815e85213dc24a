"""Where the bench's window passage spends its time, step by step.

    python notes/scripts/window_step_times.py [CASE] [PASSES]

Runs the bench's window measurement (pantoexu.bench.windowed_steps_per_s: 22 spans,
window (2, 3), Δt = 1.4 ms, two spans mid-line; CASE straight or r4000, default r4000)
PASSES times (default 3) after one warm-up pass, with a timestamp at the start of every
step (MonolithicModel._move_base is the first thing its pre-step does). Prints for each
pass:
- the steps/s the bench would report;
- the median and mean step;
- the switch between windows (from the last step of one to the first of the next);
- the steps more than 2 ms above the median (first factorisations, Jacobian refreshes),
  as (index in the pass, excess in ms).

Round 14's account of the curved window's excess comes from it (notes/performance.md).
Run it from outside the checkout with PYTHONPATH set to compare two codes: `python -c`
and scripts run from the checkout import the checkout's pantoexu first.
"""
import dataclasses
import sys
import time

import numpy as np

from pantoexu import initialise, load_case
from pantoexu import monolithic
from pantoexu.bench import CASES, case_with_spans, windowed_steps_per_s

CASE = sys.argv[1] if len(sys.argv) > 1 else "r4000"
PASSES = int(sys.argv[2]) if len(sys.argv) > 2 else 3

stamps: list[tuple[int, float]] = []
_move_base = monolithic.MonolithicModel._move_base


def stamped(self, t):
    stamps.append((id(self), time.perf_counter()))
    return _move_base(self, t)


monolithic.MonolithicModel._move_base = stamped
case = load_case(CASES / f"{CASE}.toml")
case = dataclasses.replace(case, run=dataclasses.replace(case.run, dt_s=0.0014))
state = initialise(case_with_spans(case, 22, CASE == "r4000"))
windowed_steps_per_s(state, (2, 3), 300)  # warm-up: numba's kernels, first allocations
for _ in range(PASSES):
    stamps.clear()
    rate, _, _ = windowed_steps_per_s(state, (2, 3), 300)
    model = [m for m, _ in stamps]
    t = np.array([s for _, s in stamps])
    dt = np.diff(t)
    switch = np.array([a != b for a, b in zip(model[:-1], model[1:])])
    steps = dt[~switch]
    median = np.median(steps)
    index = np.flatnonzero(~switch)
    big = [(int(index[i]), round(float(1e3 * (steps[i] - median)), 1)) for i in np.flatnonzero(steps - median > 2e-3)]
    print(f"{CASE}: {rate:.1f} steps/s; step median {1e3 * median:.3f} ms, mean {1e3 * steps.mean():.3f} ms; "
          f"switch {np.round(1e3 * dt[switch], 1).tolist()} ms; big steps {big}")
