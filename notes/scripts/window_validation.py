"""The moving catenary window against the whole line: the table of notes/performance.md.

    python notes/scripts/window_validation.py [CASE ...] [--spans BEHIND AHEAD] [--dt S]
    python notes/scripts/window_validation.py --quick     # a short case, for the tests

For each case (default: the four of cases/curve_insertion) runs the whole line with the
monolithic model, once with the whole catenary dynamic and once with the moving window,
and prints one markdown row per analysis window (660-770 m and 330-880 m): whole-line
value -> window value (difference) for F_m, sigma, max, min, contact loss and the
steady-arm uplift in the window, and both wall times.
"""
import argparse
import time
from pathlib import Path

from pantoexu import initialise, load_case, simulate, statistics

ROOT = Path(__file__).resolve().parents[2]
CASES = ROOT / "cases" / "curve_insertion"


def pct(a, b):
    return f"{100 * (b - a) / abs(a):+.3f} %"


def row(name, win, full, wind) -> tuple[str, float]:
    """The table's row and the largest difference [%] of F_m, sigma, max, min, uplift."""
    f, w = full.contact_force_N, wind.contact_force_N
    keys = ("mean", "std", "max", "min")
    cells = [f"{getattr(f, k):.2f} → {getattr(w, k):.2f} ({pct(getattr(f, k), getattr(w, k))})" for k in keys]
    cells.append(f"{full.contact_loss_percent:.2f} → {wind.contact_loss_percent:.2f}")
    up_f, up_w = full.max_uplift_m, wind.max_uplift_m
    cells.append(f"{1e3 * up_f:.1f} → {1e3 * up_w:.1f} ({pct(up_f, up_w)})")
    worst = max([abs(getattr(w, k) / getattr(f, k) - 1) for k in keys] + [abs(up_w / up_f - 1)]) * 100
    return f"| {name} | {win} | " + " | ".join(cells) + " |", worst


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("cases", nargs="*", default=["straight", "r6000", "r4000", "r4000_stagger_200_0"])
    p.add_argument("--spans", type=int, nargs=2, default=(2, 3), metavar=("BEHIND", "AHEAD"))
    p.add_argument("--dt", type=float, help="another time step than the cases' (both runs)")
    p.add_argument("--quick", action="store_true", help="tests/data/short_straight.toml, window (1, 1)")
    args = p.parse_args(argv)
    if args.quick:
        paths, ranges, spans = {"short_straight": ROOT / "tests" / "data" / "short_straight.toml"}, [(55.0, 165.0)], (1, 1)
    else:
        paths, ranges, spans = ({n: CASES / f"{n}.toml" for n in args.cases}, [(660.0, 770.0), (330.0, 880.0)],
                                tuple(args.spans))
    print("| case | window [m] | F_m [N] | σ [N] | max [N] | min [N] | loss [%] | uplift [mm] |\n" + "|---" * 8 + "|")
    worst = {}
    for name, path in paths.items():
        state = initialise(load_case(path))
        t0 = time.perf_counter()
        full = simulate(state, dt_s=args.dt, dynamic_spans=None)
        t1 = time.perf_counter()
        wind = simulate(state, dt_s=args.dt, dynamic_spans=spans)
        t2 = time.perf_counter()
        for win in ranges:
            text, worst[(name, win)] = row(name, f"{win[0]:g}–{win[1]:g}", statistics(full, win), statistics(wind, win))
            print(text, flush=True)
        print(f"| {name} | wall | whole line {t1 - t0:.0f} s ({full.dofs} DOFs) | window {spans} {t2 - t1:.0f} s "
              f"({wind.dofs} DOFs, {wind.info['dynamic_spans']['windows']} windows) | | | | |", flush=True)
    return worst


if __name__ == "__main__":
    main()
