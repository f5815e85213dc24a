"""The time-step criterion: statistics at a step within 1 % of those at half the step.

    python notes/scripts/time_step_convergence.py DT_S [CASE ...]     # the table of notes/performance.md
    python notes/scripts/time_step_convergence.py 0.0014 --quick      # a short case, for the tests

Runs each case (default: the four of cases/curve_insertion) with the moving catenary
window (2, 3) at DT_S and DT_S / 2 over the whole line and prints, for the statistics in
660-770 m and in 330-880 m, the change of F_m, sigma, max, min and the largest steady-arm
uplift at DT_S against DT_S / 2 [%], and the largest of them.
"""
import argparse
import json
import time
from pathlib import Path

from pantoexu import initialise, load_case, simulate, statistics

ROOT = Path(__file__).resolve().parents[2]
CASES = ROOT / "cases" / "curve_insertion"
KEYS = ("mean", "std", "max", "min", "uplift")


def window_statistics(run, ranges) -> list[dict]:
    out = []
    for w in ranges:
        s = statistics(run, w)
        f = s.contact_force_N
        out.append({"mean": f.mean, "std": f.std, "max": f.max, "min": f.min, "uplift": s.max_uplift_m})
    return out


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("dt", type=float, help="the time step [s] to check (against half of it)")
    p.add_argument("cases", nargs="*", default=["straight", "r6000", "r4000", "r4000_stagger_200_0"])
    p.add_argument("--quick", action="store_true", help="tests/data/short_straight.toml, window (1, 1)")
    args = p.parse_args(argv)
    if args.quick:
        paths, ranges, spans = {"short_straight": ROOT / "tests" / "data" / "short_straight.toml"}, [(55.0, 165.0)], (1, 1)
    else:
        paths, ranges, spans = {n: CASES / f"{n}.toml" for n in args.cases}, [(660.0, 770.0), (330.0, 880.0)], (2, 3)
    worst = {}
    for name, path in paths.items():
        state = initialise(load_case(path))
        stats = {}
        for h in (args.dt, args.dt / 2):
            t0 = time.perf_counter()
            stats[h] = window_statistics(simulate(state, dt_s=h, dynamic_spans=spans), ranges)
            print(f"  {name} dt {h:.6f} s: wall {time.perf_counter() - t0:.1f} s", flush=True)
        changes = [{k: round(100 * (a[k] / b[k] - 1), 3) for k in KEYS}
                   for a, b in zip(stats[args.dt], stats[args.dt / 2])]
        worst[name] = [max(abs(v) for v in c.values()) for c in changes]
        print(f"{name} {1e3 * args.dt:g} ms against {0.5e3 * args.dt:g} ms: worst "
              + " / ".join(f"{w:.2f} %" for w in worst[name]) + f" | {json.dumps(changes)}", flush=True)
    return worst


if __name__ == "__main__":
    main()
