"""`pantoexu approve`: an approval study in one command.

    pantoexu approve CASE --speeds 200:320:20 --out DIR [--pantographs 1 2] [--spacing M]
                     [--tolerance NAME DIST P1 P2 ... --samples N --seed S]
                     [--wind SPEED [--seeds K]] [--system AC] [--free-space M]
                     [--dt S] [--dynamic-spans B A | --whole-line] [--jobs N | --scheduler ADDRESS]
                     [--plan]

Writes DIR/runs/ (one run per job, as pantoexu sweep does: an interrupted study resumes
there), DIR/verdict.json and DIR/report.html, and prints the one-line verdict. --plan
prints the jobs and an estimate of their time from this machine's measured speed, and
runs nothing.
"""
from __future__ import annotations

import shlex
import sys
import time

from ..errors import UsageError


def add_to(sub, positive, positive_int, add_dynamic_spans) -> None:
    a = sub.add_parser("approve", help="an approval study: a speed range, one and two pantographs, judged against "
                                       "EN 50367 and the TSI, with a dossier")
    a.add_argument("case", metavar="CASE")
    a.add_argument("--speeds", required=True, help="FROM:TO:STEP [km/h], both ends included (e.g. 200:320:20)")
    a.add_argument("--out", required=True, help="output folder: runs/, verdict.json, report.html")
    a.add_argument("--pantographs", type=positive_int("--pantographs"), nargs="+", default=[1],
                   help="the arrangements: numbers of raised pantographs (e.g. 1 2)")
    a.add_argument("--spacing", type=positive("--spacing"),
                   help="their spacing [m] (default: the TSI's for each speed: 200 m at >= 250 km/h, 85 m below)")
    a.add_argument("--tolerance", nargs=4, action="append", metavar=("NAME", "DIST", "P1", "P2"),
                   help="installation tolerances, as pantoexu sweep takes them (with --samples)")
    a.add_argument("--samples", type=positive_int("--samples"))
    a.add_argument("--seed", type=int, default=0)
    a.add_argument("--wind", type=float, metavar="SPEED", help="mean wind speed [m/s] for every run")
    a.add_argument("--seeds", type=positive_int("--seeds"), default=1, help="turbulence seeds (with --wind)")
    a.add_argument("--system", default="AC", help="the criteria's current system (default AC)")
    a.add_argument("--free-space", type=positive("--free-space"),
                   help="the design's free space for the steady arms' uplift [m] (default: run.uplift_allowance_m)")
    a.add_argument("--dt", type=positive("--dt"), help="time step [s]")
    add_dynamic_spans(a, "only these spans around the pantograph dynamic (default: the case's)")
    a.add_argument("--whole-line", action="store_true", help="the whole catenary dynamic")
    a.add_argument("--jobs", type=positive_int("--jobs"), help="worker processes (default: one per core)")
    a.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask cluster's scheduler")
    a.add_argument("--plan", action="store_true", help="print the jobs and their estimated time; run nothing")
    a.set_defaults(func=approve_command)


def _study(args):
    from ..cli_options import check_workers, tolerance_plan
    from ..job import RunOptions
    from .criteria import CriteriaError, check_system
    from .study import ApprovalStudy, parse_speeds

    try:
        speeds = parse_speeds(args.speeds)
        check_system(args.system)
    except (ValueError, CriteriaError) as e:
        raise UsageError(str(e)) from None
    tolerance = tolerance_plan(args)
    if args.seeds > 1 and args.wind is None:
        raise UsageError(f"--seeds {args.seeds}: turbulence seeds need a wind (--wind SPEED)")
    if args.wind is not None and not 0 <= args.wind <= 60:
        raise UsageError(f"--wind {args.wind:g}: a mean wind speed of 0-60 m/s")
    check_workers(args)
    spans = None if args.whole_line else (tuple(args.dynamic_spans) if args.dynamic_spans else "case")
    return ApprovalStudy(args.case, speeds, tuple(sorted(set(args.pantographs))), args.spacing, tolerance, args.wind,
                         args.seeds, args.system, args.free_space, RunOptions("exudyn", args.dt, spans))


def approve_command(args) -> int:
    from ..output import output_folder
    from .study import plan_study, run_study

    study = _study(args)
    planned = plan_study(study)  # validates every job's case (exit 2 on a bad one)
    if args.seeds > 1 and planned[0][0].case.wind.turbulence_intensity == 0.0:
        raise UsageError(f"--seeds {args.seeds}: the case's wind has no turbulence (wind.turbulence_intensity = 0): "
                         f"its seeds would all give the same run")
    if args.plan:
        return _print_plan(planned, study, args)
    output_folder(args.out)
    for warning in dict.fromkeys(w for job, _, _ in planned for w in job.case.warnings):
        print(f"warning: {warning}", file=sys.stderr)
    print(f"approve: {len(planned)} run(s) into {args.out}/runs", file=sys.stderr)
    command = "pantoexu " + " ".join(shlex.quote(a) for a in getattr(args, "argv", []))
    v = run_study(study, args.out, args.jobs, scheduler=args.scheduler, progress=True, command=command)
    print(f"{v['case']}: {v['answer']}" + ("" if v["complete"] else " (incomplete: run again to finish)"))
    print(f"wrote {args.out}/verdict.json and {args.out}/report.html", file=sys.stderr)
    return 0 if v["complete"] else 1


def _print_plan(planned, study, args) -> int:
    """The jobs, and their time estimated from a short measured run of the first job's case."""
    from ..bench import monolithic_steps_per_s, windowed_steps_per_s
    from ..model import initialise
    from ..sweep import worker_count

    job = planned[0][0]
    state = initialise(job.case)
    spans = study.options.dynamic_spans
    spans = job.case.run.dynamic_spans if spans == "case" else spans
    t0 = time.perf_counter()
    rate = windowed_steps_per_s(state, spans, 100)[0] if spans is not None else monolithic_steps_per_s(state, 100)[0]
    setup = time.perf_counter() - t0
    total = 0.0
    for job, speed, arrangement in planned:
        steps = _steps(job.case)
        n = len(job.case.pantographs)
        seconds = steps / rate * (1.0 + 0.6 * (n - 1)) + 3.0  # trains: notes/performance.md; + statics
        total += seconds
        print(f"  {job.name}: {speed:g} km/h, {arrangement}, ~{seconds:.0f} s")
    workers = worker_count(args.jobs, len(planned))
    print(f"{len(planned)} run(s), ~{total / 60:.1f} min of work, ~{total / workers / 60:.1f} min on {workers} "
          f"worker(s) (measured here: {rate:.0f} steps/s, {setup:.0f} s to measure); nothing run")
    return 0


def _steps(case) -> int:
    """The passage's steps: from its start to 2 m before the last pole, the leading
    pantograph's way (the train's length less)."""
    from ..model import geometry

    layout = geometry(case)[1]
    first, last = layout.running_poles
    start = case.run.start_m if case.run.start_m is not None else float(layout.pole_s_m[first]) + 2.0
    length = float(layout.pole_s_m[last]) - 2.0 - start - case.max_offset_m
    return int(length / (case.run.speed_kmh / 3.6) / case.run.dt_s)
