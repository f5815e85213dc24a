"""The moving catenary window against the whole line on the curve-insertion cases (issue 6).

    python notes/scripts/window_validation.py [CASE ...] [--spans BEHIND AHEAD] [--dt S]

For each case (default: the four of cases/curve_insertion) runs the whole line with the
monolithic model, once with the whole catenary dynamic and once with the moving window,
and prints one markdown row per analysis window (the case's 660-770 m and 330-880 m):
whole-line value -> window value (difference) for F_m, sigma, max, min, contact loss and
the steady-arm uplift in the window, and both wall times; --dt: another time step than
the cases' (both runs). Results: notes/performance.md.
"""
import sys
import time
from pathlib import Path

from pantoexu import initialise, load_case, simulate, statistics

CASES = Path(__file__).resolve().parents[2] / "cases" / "curve_insertion"


def pct(a, b):
    return f"{100 * (b - a) / abs(a):+.2f} %"


def row(name, win, full, wind):
    f, w = full["contact_force_N"], wind["contact_force_N"]
    cells = [f"{f[k]:.2f} → {w[k]:.2f} ({pct(f[k], w[k])})" for k in ("mean", "std", "max", "min")]
    cells.append(f"{full['contact_loss_percent']:.2f} → {wind['contact_loss_percent']:.2f}")
    up_f = max(a["uplift_m"] for a in full["steady_arm_uplift_m"])
    up_w = max(a["uplift_m"] for a in wind["steady_arm_uplift_m"])
    cells.append(f"{1e3 * up_f:.1f} → {1e3 * up_w:.1f} ({pct(up_f, up_w)})")
    return f"| {name} | {win} | " + " | ".join(cells) + " |"


def main(argv):
    spans, dt = (2, 3), None
    if "--dt" in argv:
        i = argv.index("--dt")
        dt = float(argv[i + 1])
        argv = argv[:i] + argv[i + 2:]
    if "--spans" in argv:
        i = argv.index("--spans")
        spans = (int(argv[i + 1]), int(argv[i + 2]))
        argv = argv[:i] + argv[i + 3:]
    names = argv or ["straight", "r6000", "r4000", "r4000_stagger_200_0"]
    for name in names:
        state = initialise(load_case(CASES / f"{name}.toml"))
        t0 = time.perf_counter()
        full = simulate(state, dt_s=dt)
        t1 = time.perf_counter()
        wind = simulate(state, dt_s=dt, dynamic_spans=spans)
        t2 = time.perf_counter()
        for win in ((660.0, 770.0), (330.0, 880.0)):
            print(row(name, f"{win[0]:g}–{win[1]:g}", statistics(full, win), statistics(wind, win)), flush=True)
        print(f"| {name} | wall | whole line {t1 - t0:.0f} s ({full.dofs} DOFs) | window {spans} {t2 - t1:.0f} s "
              f"({wind.dofs} DOFs, {wind.info['dynamic_spans']['windows']} windows) | | | | |", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
