"""Where a run starts, and what its window's statistics keep of that: the table of
notes/dynamics.md (start independence).

    python notes/scripts/start_independence.py [--dt S] [--starts 2 82.5 202] [--window-only]
    python notes/scripts/start_independence.py --quick     # the short case from 2 and 10 m, for the tests
    python notes/scripts/start_independence.py --train     # also the two-pantograph case's leading one

Runs the straight benchmark case from each start, with the whole line dynamic and with
the moving window (2, 3), and prints per analysis window (the case's 660-770 m, and
990-1100 m, which waves sent back from the first 202 m and reflected at the anchor
have passed: they overtake the pantograph at (c + v) / (c - v) times their distance
from the anchor) F_m and sigma per start.
"""
import argparse
import time
from pathlib import Path

from pantoexu import initialise, load_case, simulate, statistics
from pantoexu.case import vary

ROOT = Path(__file__).resolve().parents[2]
WINDOWS = ((660.0, 770.0), (990.0, 1100.0))


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--dt", type=float, default=0.0014)
    p.add_argument("--starts", type=float, nargs="+", default=[2.0, 82.5, 202.0])
    p.add_argument("--window-only", action="store_true", help="only the moving window")
    p.add_argument("--quick", action="store_true")
    p.add_argument("--train", action="store_true", help="also cases/two_pantographs/straight_200m.toml's pantographs")
    a = p.parse_args(argv)
    windows = WINDOWS
    base = load_case(ROOT / "cases" / "curve_insertion" / "straight.toml")
    models = (("window 2,3", (2, 3)),) if a.window_only else (("whole line", None), ("window 2,3", (2, 3)))
    if a.quick:  # both starts before 55 m (c - v) / (c + v) = 11.6 m
        base, windows, models, a.starts = load_case(ROOT / "tests" / "data" / "short_straight.toml"), \
            ((55.0, 165.0),), (("whole line", None),), [2.0, 10.0]
    found = {}
    for label, spans in models:
        for s in a.starts:
            t0 = time.perf_counter()
            run = simulate(initialise(vary(base, {"run.start_m": s})), dt_s=a.dt, dynamic_spans=spans)
            for w in windows:
                st = statistics(run, window_m=w).contact_force_N
                found[(label, s, w)] = (st.mean, st.std)
            print(f"{label} from {s:g} m: {time.perf_counter() - t0:.0f} s", flush=True)
        if a.train:  # the leading pantograph starts at 2 m, the trailing one enters the line there
            run = simulate(initialise(load_case(ROOT / "cases" / "two_pantographs" / "straight_200m.toml")), dt_s=a.dt,
                           dynamic_spans=spans)
            for w in windows:
                for k, name in enumerate(("train's leading", "train's trailing")):
                    st = statistics(run, window_m=w).pantographs[k].contact_force_N
                    found[(label, name, w)] = (st.mean, st.std)
    print("| model | window [m] | " + " | ".join(f"from {s:g} m: F_m, σ [N]" for s in a.starts) + " | σ spread |")
    print("|---|---|" + "---|" * (len(a.starts) + 1))
    for label, _ in models:
        for w in windows:
            cells = [found[(label, s, w)] for s in a.starts]
            sig = [c[1] for c in cells]
            print(f"| {label} | {w[0]:g}-{w[1]:g} | " + " | ".join(f"{m:.2f}, {sd:.2f}" for m, sd in cells)
                  + f" | {100 * (max(sig) / min(sig) - 1):.2f} % |")
    if a.train:
        print("| model | window [m] | pantograph | F_m, σ [N] | σ against one alone from 2 m |")
        print("|---|---|---|---|---|")
        for label, _ in models:
            for w in windows:
                for name in ("train's leading", "train's trailing"):
                    m, sd = found[(label, name, w)]
                    print(f"| {label} | {w[0]:g}-{w[1]:g} | {name} | {m:.2f}, {sd:.2f} | "
                          f"{100 * (sd / found[(label, 2.0, w)][1] - 1):+.2f} % |")
    return found


if __name__ == "__main__":
    main()
