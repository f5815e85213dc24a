"""Wall time of whole-line runs, whole catenary against the moving window (issue 6).

    python notes/scripts/whole_line_timing.py [--dt S]

Runs the straight and R = 4000 m curve-insertion cases one after the other (run it alone
on the machine) and prints wall time, steps/s and real-time factor. Results:
notes/performance.md.
"""
import sys
import time
from pathlib import Path

from pantoexu import initialise, load_case, simulate

CASES = Path(__file__).resolve().parents[2] / "cases" / "curve_insertion"

dt = float(sys.argv[sys.argv.index("--dt") + 1]) if "--dt" in sys.argv else None  # default: the cases' 1 ms
for name in ("straight", "r4000"):
    state = initialise(load_case(CASES / f"{name}.toml"))
    for spans in (None, (2, 3)):
        t0 = time.perf_counter()
        run = simulate(state, dt_s=dt, dynamic_spans=spans)
        wall = time.perf_counter() - t0
        print(f"{name} {spans}: {wall:.1f} s for {run.t[-1]:.2f} s simulated, {len(run.t) - 1} steps, "
              f"{(len(run.t) - 1) / wall:.0f} steps/s, RTF {run.t[-1] / wall:.3f}, dofs {run.dofs}", flush=True)
