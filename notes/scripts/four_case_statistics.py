"""Statistics of the four curve-insertion cases, whole line (issue 6: before/after records).

    python notes/scripts/four_case_statistics.py [CASE ...]

Runs each case (default: the four of cases/curve_insertion) with the monolithic model on
the whole catenary and prints one markdown row: F_m, sigma, max, min [N] in the case's
analysis window, contact loss [%], the steady-arm uplift [mm] in the window, residual
evaluations per step, Jacobian refreshes and the wall time. Results: notes/performance.md.
"""
import sys
import time
from pathlib import Path

from pantoexu import initialise, load_case, statistics
from pantoexu.monolithic import MonolithicModel

CASES = Path(__file__).resolve().parents[2] / "cases" / "curve_insertion"

for name in sys.argv[1:] or ["straight", "r6000", "r4000", "r4000_stagger_200_0"]:
    state = initialise(load_case(CASES / f"{name}.toml"))
    model = MonolithicModel(state)
    t0 = time.perf_counter()
    run = model.simulate()
    wall = time.perf_counter() - t0
    st = statistics(run)
    f = st["contact_force_N"]
    uplift = " / ".join(f"{1e3 * a['uplift_m']:.1f}" for a in st["steady_arm_uplift_m"])
    steps = len(run.t) - 1
    print(f"| {name} | {f['mean']:.2f} | {f['std']:.2f} | {f['max']:.2f} | {f['min']:.2f} | "
          f"{st['contact_loss_percent']:.2f} | {uplift} | {model.residual_calls / steps:.2f} | "
          f"{model.jacobian_refreshes} | {wall:.0f} |", flush=True)
