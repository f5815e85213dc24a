"""How much do installation errors spread the contact quality of the straight line?

    python cases/tolerances/study.py [--quick] [--out DIR] [--samples N]

The straight curve-insertion case (cases/curve_insertion/straight.toml) as built: every
dropper cut with an error of sigma = 5 mm and every steady arm's registration off by
sigma = 10 mm laterally (normal distributions), 32 Monte-Carlo samples (seed 1) and the
nominal line, as one Dask sweep on both cores (moving window (2, 3), dt = 1.4 ms). The
same as

    pantoexu sweep cases/curve_insertion/straight.toml --tolerance dropper_length normal 0 5 \\
        --tolerance stagger normal 0 10 --samples 32 --seed 1 --dt 0.0014 --dynamic-spans 2 3 --out DIR

It prints the nominal value, the percentiles and the range of F_m, sigma, F_max, F_min,
contact loss and uplift, and the share of samples that break an EN 50367 limit; DIR
gets tolerance.md and tolerance.png (copied to notes/figures/tolerances/ unless --quick).
--quick: the 4-span test line, 2 samples.
"""
import json
import shutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent


def main(argv=None):
    from pantoexu.sweep import RunOptions, TolerancePlan, plan_sweep, run_sweep
    from pantoexu.tolerance import breaks_a_limit, parse_tolerance, sample_statistics

    args = sys.argv[1:] if argv is None else argv
    quick = "--quick" in args
    out = Path(args[args.index("--out") + 1]) if "--out" in args else Path("out") / "tolerances"
    samples = int(args[args.index("--samples") + 1]) if "--samples" in args else (2 if quick else 32)
    case = ROOT / "tests" / "data" / "short_straight.toml" if quick else ROOT / "cases" / "curve_insertion" / "straight.toml"
    plan = TolerancePlan((parse_tolerance("dropper_length", "normal", [0, 5]),
                          parse_tolerance("stagger", "normal", [0, 10])), samples, seed=1)
    jobs = plan_sweep([case], [], tolerance=plan)
    options = RunOptions(dynamic_spans=(1, 1)) if quick else RunOptions(dt_s=0.0014, dynamic_spans=(2, 3))
    res = run_sweep(jobs, out, workers=2, options=options)
    rows = [r for r in res["rows"] if r["status"] == "ok"]
    if len(rows) != len(jobs):
        bad = next(r for r in res["rows"] if r["status"] != "ok")
        raise SystemExit(f"{bad['name']}: {bad['status']}: {bad['message']}")
    nominal = sample_statistics([r for r in rows if r["sample"] == "nominal"])
    spread = sample_statistics([r for r in rows if isinstance(r["sample"], int)])
    broken = sum(breaks_a_limit(r) for r in rows if isinstance(r["sample"], int))
    print(f"{samples} samples: {broken} break an EN 50367 limit")
    for key, values in spread.items():
        print(f"  {key:7s} nominal {nominal[key][0]:8.2f}; samples {values.min():8.2f} .. {values.max():8.2f} "
              f"(std {values.std():.2f})")
    print(f"{len(rows)} runs: {res['simulated_time_s']:.0f} s simulated in {res['wall_time_s']:.0f} s")
    result = {"nominal": {k: float(v[0]) for k, v in nominal.items()},
              "samples": {k: [float(x) for x in v] for k, v in spread.items()}, "broken": broken}
    (out / "tolerance_study.json").write_text(json.dumps(result, indent=1))
    if not quick:
        dest = ROOT / "notes" / "figures" / "tolerances"
        dest.mkdir(parents=True, exist_ok=True)
        for name in ("tolerance.md", "tolerance.png"):
            shutil.copy(out / name, dest / name)
        print(f"wrote {dest}/tolerance.md and tolerance.png")
    return result


if __name__ == "__main__":
    main()
