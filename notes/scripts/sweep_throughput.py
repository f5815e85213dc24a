"""Sweep throughput on Dask: one worker against two, and the overhead per job.

    python notes/scripts/sweep_throughput.py [--jobs N] [--quick]

Runs the same N jobs (the straight curve-insertion case at N speeds around 300 km/h,
moving window (2, 3), Δt = 1.4 ms: ~15 s each) as a sweep on a LocalCluster of one
worker and then of two, alternately twice, and prints per sweep the wall time, the jobs
per hour, the cluster's start (connect, workers, warm-up), the report at the end, and the
overhead per job: (time from submission to the last job's files written) * workers / N -
the mean job's own wall time (what scheduling, moving the files back and writing them
cost a job; a worker idle while the last jobs run on the other one counts in it too). --quick: the 4-span test line (~2 s jobs).
"""
import argparse
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def measure(jobs, workers: int, options) -> dict:
    from pantoexu.cluster import connect
    from pantoexu.sweep import run_sweep

    t0 = time.perf_counter()
    client, cluster = connect(workers=workers)
    start = time.perf_counter() - t0
    try:
        with tempfile.TemporaryDirectory() as out:
            res = run_sweep(jobs, out, options=options, client=client)
    finally:
        client.close()
        cluster.close()
    wall = time.perf_counter() - t0
    own = [r["job_wall_s"] for r in res["rows"]]
    assert all(r["status"] == "ok" for r in res["rows"]), [r["message"] for r in res["rows"]]
    return {"workers": workers, "wall_s": wall, "start_s": start, "jobs_s": res["jobs_s"],
            "report_s": wall - start - res["jobs_s"], "jobs_per_hour": 3600 * len(jobs) / wall,
            "overhead_per_job_s": res["jobs_s"] * workers / len(jobs) - sum(own) / len(own),
            "mean_job_s": sum(own) / len(own)}


def main(argv=None) -> dict:
    from pantoexu.sweep import RunOptions, Variation, plan_sweep

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--jobs", type=int, default=6)
    p.add_argument("--quick", action="store_true")
    args = p.parse_args(argv)
    speeds = tuple(float(300 - 5 * k) for k in range(args.jobs))
    if args.quick:
        jobs = plan_sweep([ROOT / "tests" / "data" / "short_straight.toml"], [Variation("run.speed_kmh", speeds)])
        options = RunOptions(dynamic_spans=(1, 1))
    else:
        jobs = plan_sweep([ROOT / "cases" / "curve_insertion" / "straight.toml"], [Variation("run.speed_kmh", speeds)])
        options = RunOptions(dt_s=0.0014, dynamic_spans=(2, 3))
    rows = []
    for _ in range(1 if args.quick else 2):
        for workers in (1, 2):
            rows.append(measure(jobs, workers, options))
            r = rows[-1]
            print(f"{workers} worker(s): {len(jobs)} jobs in {r['wall_s']:.1f} s ({r['jobs_per_hour']:.0f} jobs/h): "
                  f"cluster start {r['start_s']:.1f} s, jobs {r['jobs_s']:.1f} s, report and CSV {r['report_s']:.1f} s; "
                  f"mean job {r['mean_job_s']:.1f} s, overhead per job {r['overhead_per_job_s']:+.2f} s", flush=True)
    pairs = [(a, b) for a, b in zip(rows[0::2], rows[1::2])]
    ratios = [b["jobs_per_hour"] / a["jobs_per_hour"] for a, b in pairs]
    print("two workers / one, jobs per hour: " + " / ".join(f"{x:.2f}" for x in ratios))
    return {"rows": rows, "ratios": ratios}


if __name__ == "__main__":
    main()
