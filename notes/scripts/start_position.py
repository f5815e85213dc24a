"""How much the statistics depend on where the pantograph starts (issue 6, round 7).

    python notes/scripts/start_position.py [CASE] [--dt S] [--starts M M ...]

Runs CASE (default: the straight curve-insertion case) with the moving window (2, 3) from
its default start (2 m past the first pole) and from each start position given (default:
poles 1, 2, 4, 7, 9 and 10, i.e. 57 ... 550 m), and prints, for analysis windows before
and after the middle of the line, each start's mean, standard deviation, maximum and
minimum of the filtered contact force against the default start's. Two runs at a time
(one per core). Results: notes/performance.md ("Round 7").
"""
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

CASES = Path(__file__).resolve().parents[2] / "cases" / "curve_insertion"
WINDOWS = ((605.0, 715.0), (660.0, 770.0), (770.0, 880.0), (880.0, 1100.0))


def stats(args):
    name, start, dt = args
    from pantoexu import initialise, load_case, simulate, statistics

    state = initialise(load_case(CASES / f"{name}.toml"))
    run = simulate(state, dt_s=dt, dynamic_spans=(2, 3), start_m=start)
    return {w: statistics(run, w)["contact_force_N"] for w in WINDOWS if run.s[0] < w[0]}


def main(argv):
    name = argv[0] if argv and not argv[0].startswith("--") else "straight"
    dt = float(argv[argv.index("--dt") + 1]) if "--dt" in argv else None
    starts = [float(a) for a in argv[argv.index("--starts") + 1:]] if "--starts" in argv else \
        [57.0, 112.0, 222.0, 385.0, 495.0, 550.0]
    with ProcessPoolExecutor(2) as pool:
        ref, *others = pool.map(stats, [(name, None, dt)] + [(name, s, dt) for s in starts])
    print(f"{name}, dt {dt or 'of the case'}; change against the default start, %")
    print(f"{'start':>7} {'window':>12}  {'mean':>7} {'std':>7} {'max':>7} {'min':>7}")
    for s, res in zip(starts, others):
        for w, cf in res.items():
            rel = [100.0 * (cf[k] - ref[w][k]) / abs(ref[w][k]) for k in ("mean", "std", "max", "min")]
            print(f"{s:7.0f} {w[0]:5.0f}-{w[1]:<5.0f}  " + " ".join(f"{r:+7.2f}" for r in rel))


if __name__ == "__main__":
    main(sys.argv[1:])
