"""The `pantoexu` command line.

Exit codes: 0 success; 2 bad input — a case file, a field, an option or an output folder
(one line on stderr naming it, the value and what is allowed), always before any
simulation; 3 a run that failed (went unstable, left the wire, the solver did not
converge: one line saying when and where); 130 / 143 a run stopped by SIGINT (Ctrl-C) /
SIGTERM ("interrupted at t = ... s"); 1 anything else.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import interrupt
from .case import Case, CaseError, load_case, vary, with_pantograph_offsets
from .constants import STD_LIMIT_FRACTION
from .errors import Interrupted, SimulationError, UsageError
from .cli_options import check_workers, tolerance_plan
from .output import OutputError, output_file, output_folder


def _load(path: str, args=None) -> Case:
    """The case, with the options that change it (--dt, --uplift) applied and validated as
    its fields would be; its warnings printed."""
    case = load_case(path)
    offsets = getattr(args, "pantograph_offsets", None)
    if offsets is not None:
        try:
            case = with_pantograph_offsets(case, offsets)
        except CaseError as e:
            raise UsageError(f"--pantograph-offsets {' '.join(f'{o:g}' for o in offsets)}: {e}") from None
    uplift = getattr(args, "uplift", None)
    for option, field, value in [("--dt", "run.dt_s", getattr(args, "dt", None))] + [
            ("--uplift", _pantograph_field(case, k, "static_force_N"), uplift) for k in range(len(case.pantographs))]:
        if value is not None:
            case = _with_option(case, option, field, value)
    for warning in case.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    return case


def _pantograph_field(case: Case, k: int, name: str) -> str:
    """The dotted path of pantograph k's field `name`: [pantograph] or [[pantographs]]."""
    return f"pantograph.{name}" if "pantograph" in (case.data or {}) else f"pantographs.{k}.{name}"


def _with_option(case: Case, option: str, field: str, value: float) -> Case:
    """The case with `field` set by the command-line `option`, checked as the field is."""
    try:
        return vary(case, {field: value})
    except CaseError as e:
        raise UsageError(f"{option} {value:g}: {e}") from None


def _cmd_check(args) -> int:
    from .model import describe

    case = _load(args.case)
    d = describe(case)
    print(f"{args.case}: valid case '{d['case']}'")
    print(f"  track      {d['track_length_m']:.1f} m")
    print(f"  poles      {d['poles']}  spans {d['spans']}  sections {len(d['sections'])} "
          + " ".join(f"[{s['first_pole']}-{s['last_pole']}]" for s in d["sections"]))
    print(f"  droppers   {d['droppers']}  steady arms {d['steady_arms']}")
    if any(d["anchored_ends"]):
        ends = "spans at both ends" if all(d["anchored_ends"]) else \
            f"span at the {'first' if d['anchored_ends'][0] else 'last'} end"
        print(f"  running    poles {d['running_poles'][0]}-{d['running_poles'][1]} (anchoring {ends})")
    print(f"  mesh       {d['nodes']} nodes, {d['beam_elements']} beam elements, {d['dofs']} DOFs")
    offsets = d["pantograph_offsets_m"]
    if len(offsets) > 1:
        print(f"  train      {len(offsets)} pantographs, at " + ", ".join(f"{o:g}" for o in offsets)
              + " m behind the leading one")
    from .catenary.design_checks import arm_checks, checks_summary
    from .model import initialise

    state = initialise(case)  # the statics: the steady arms' design checks need their forces
    checks = checks_summary(arm_checks(state))
    print(f"  statics    steady arms {'meet' if checks['ok'] else 'do not all meet'} |f_lat| >= "
          f"{checks['f_lat_min_N']:g} N and angle <= {checks['angle_max_deg']:g} deg")
    _print_design_checks(state)
    return 0


def _cmd_statics(args) -> int:
    from .catenary.elasticity import elasticity
    from .model import initialise, statics_summary
    from .output import atomic_write_json
    from .plots import plot_elasticity, plot_statics

    case = _load(args.case)
    out = output_folder(args.out)
    print(f"initialising {case.name} ...", file=sys.stderr)
    state = initialise(case)
    spans = elasticity(state)
    summary = statics_summary(state) | {"elasticity": [sp.to_json() for sp in spans]}
    plot_statics(state, out / "statics.png")
    plot_elasticity(case.name, spans, out / "elasticity.png")
    atomic_write_json(out / "statics.json", summary)
    worst = max(state.arms, key=lambda p: p.angle_deg) if state.arms else None
    print(f"max CW deviation {summary['max_cw_deviation_m'] * 1000:.3f} mm, all droppers taut: "
          f"{summary['all_droppers_taut']}" + (f", steepest arm {worst.angle_deg:.1f} deg at "
                                               f"{worst.s_m:.0f} m" if worst else ""))
    inner = spans[1:-1] or spans
    e_mid = [float(sp.e_m_per_N[len(sp.s_m) // 2]) * 1e3 for sp in inner]
    print(f"elasticity at mid-span {min(e_mid):.3f}-{max(e_mid):.3f} mm/N, non-uniformity of the inner spans "
          f"{min(sp.non_uniformity for sp in inner):.3f}-{max(sp.non_uniformity for sp in inner):.3f}")
    _print_design_checks(state)
    print(f"wrote {out / 'statics.json'}, {out / 'statics.png'} and {out / 'elasticity.png'}")
    return 0


def _print_design_checks(state) -> None:
    """The steady arms' design checks (a line per failing group of poles) and the wind's
    blow-out, on stderr like every warning."""
    from .catenary.design_checks import arm_checks, wind_line
    from .catenary.design_checks import warnings as arm_warnings

    for line in arm_warnings(arm_checks(state)) + [w for w in [wind_line(state)] if w]:
        print(line, file=sys.stderr)


def _positive(name):
    def parse(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        if not v > 0:
            raise argparse.ArgumentTypeError(f"{name} must be > 0, got {text!r}")
        return v
    return parse


def _print_window(label: str, summary) -> None:
    cf, lim = summary.contact_force_N, summary.limits
    print(f"{label} window {summary.window_m[0]:g}-{summary.window_m[1]:g} m: "
          f"mean {cf.mean:.1f} N, std {cf.std:.1f} N, max {cf.max:.1f} N, min {cf.min:.1f} N, "
          f"loss {summary.contact_loss_percent:.2f} %")
    print(f"  limits: F_max <= {lim.fmax_N:g} N {'OK' if lim.fmax_ok else 'EXCEEDED'}, std <= {STD_LIMIT_FRACTION:g} F_m "
          f"{'OK' if lim.std_ok else 'EXCEEDED'}; uplift at arms: "
          + ", ".join(f"{a.pole_s_m:.0f} m {a.uplift_m * 1000:.1f} mm" for a in summary.steady_arm_uplift_m))
    if len(summary.pantographs) > 1:  # a train: the lines above are the leading pantograph's
        for k, p in enumerate(summary.pantographs):
            cf, lim = p.contact_force_N, p.limits
            up = max((a.uplift_m for a in p.steady_arm_uplift_m), default=float("nan"))
            print(f"  pantograph {k} (+{p.offset_m:g} m): mean {cf.mean:.1f} N, std {cf.std:.1f} N, max {cf.max:.1f} N, "
                  f"min {cf.min:.1f} N, loss {p.contact_loss_percent:.2f} %, largest uplift as it passes "
                  f"{up * 1000:.1f} mm; limits {'OK' if lim.fmax_ok and lim.std_ok else 'EXCEEDED'}")


def _cmd_run(args) -> int:
    import time

    from .results import statistics
    from .runner import run_case

    case = _load(args.case, args)
    t0 = time.perf_counter()
    spans = _dynamic_spans(args, case)
    snapshots = args.snapshots if args.snapshots is not None else (0.0 if spans else 0.1)
    if spans:
        print(f"  moving catenary window: {spans[0]} spans behind, {spans[1]} ahead (no snapshots)",
              file=sys.stderr)
    run, summary = run_case(case, args.out, solver=args.solver,
                            snapshot_every_s=snapshots, dynamic_spans=spans,  # resolved from the options and the case
                            progress=True)
    _print_window(f"{case.name} [{args.solver}]", summary)
    for name, w in case.run.windows:
        _print_window(f"  {name}", statistics(run, w))
    print(f"  {summary.simulated_time_s:.2f} s simulated in {summary.wall_time_s:.1f} s "
          f"({time.perf_counter() - t0:.1f} s in all); wrote {args.out}/summary.json, contact_force.csv, "
          f"contact_force.png")
    return 0


def _dynamic_spans(args, case):
    """The moving window of the run: --whole-line, else --dynamic-spans, else the case's
    [run] dynamic_spans (which the co-simulation reference ignores: it runs the whole line)."""
    if args.whole_line:
        return None
    _check_window_solver(args)
    if args.dynamic_spans is not None:
        spans = tuple(args.dynamic_spans)
    else:
        spans = case.run.dynamic_spans if args.solver == "exudyn" else None
    if spans and args.snapshots:
        raise UsageError(f"--snapshots {args.snapshots:g}: snapshots need the whole catenary dynamic; "
                         f"add --whole-line (or --snapshots 0)")
    return spans


def _check_window_solver(args) -> None:
    """--dynamic-spans asks for the moving window, which only the Exudyn solver has."""
    if args.dynamic_spans is not None and args.solver != "exudyn":
        raise UsageError(f"--dynamic-spans {' '.join(map(str, args.dynamic_spans))}: the moving window is "
                         f"for --solver exudyn only; the co-simulation reference runs the whole line")


def _cmd_sweep(args) -> int:
    from .cluster import SchedulerError
    from .sweep import RunOptions, Variation, parse_value, plan_sweep, read_plan, run_sweep, worker_count

    variations = []
    for field, *values in args.vary or []:
        if not values:
            raise UsageError(f"--vary {field}: give the field and at least one value, e.g. --vary run.speed_kmh 250 300")
        variations.append(Variation(field, tuple(parse_value(v) for v in values)))
    _check_window_solver(args)
    for option, value, field, what in (("--dt", args.dt, "run.dt_s", "the time step"),
                                       ("--dynamic-spans", args.dynamic_spans, "run.dynamic_spans", "the window")):
        if value is not None and any(v.field == field for v in variations):
            raise UsageError(f"{option} and --vary {field}: give {what} either for all jobs or as a variation")
    spans = None if args.whole_line else (tuple(args.dynamic_spans) if args.dynamic_spans else "case")
    tolerance = tolerance_plan(args)
    check_workers(args)
    variants = read_plan(args.plan) if args.plan else None
    jobs = plan_sweep(args.cases, variations, args.pantograph_offsets, variants, tolerance, args.plan or "<plan>")
    if args.dt is not None:
        for job in jobs:
            _with_option(job.case, "--dt", "run.dt_s", args.dt)
    output_folder(args.out)
    for warning in dict.fromkeys(w for job in jobs for w in job.case.warnings):
        print(f"warning: {warning}", file=sys.stderr)
    where = f"on the cluster at {args.scheduler}" if args.scheduler else f"in up to {worker_count(args.jobs, len(jobs))} worker process(es)"
    print(f"sweep: {len(jobs)} run(s) {where} into {args.out}", file=sys.stderr)
    try:
        res = run_sweep(jobs, args.out, args.jobs, RunOptions(args.solver, args.dt, spans), progress=True,
                        scheduler=args.scheduler, force=args.force)
    except SchedulerError as e:
        raise UsageError(str(e)) from None
    except KeyboardInterrupt as e:
        print(f"interrupted: the sweep stopped; {args.out}/sweep_results.json lists the jobs that finished, "
              f"that were interrupted and that did not run", file=sys.stderr)
        return 128 + getattr(e, "signum", 2)
    rows = res["rows"]
    ok = [r for r in rows if r["status"] == "ok"]
    earlier = f" ({res['resumed']} of them in an earlier sweep, not run again)" if res["resumed"] else ""
    print(f"{len(ok)} of {len(rows)} run(s) finished{earlier}: {res['simulated_time_s']:.1f} s simulated in "
          f"{res['wall_time_s']:.1f} s ({res['throughput']:.2f} s simulated per second); wrote "
          f"{args.out}/sweep_results.json, sweep_results.csv" + (", report.md" if ok else ""))
    if any(r["status"] == "failed" for r in rows):
        return 3
    return 0 if len(ok) == len(rows) else 1


def _cmd_tune(args) -> int:
    from .model import initialise
    from .simulate import tune_uplift

    case = _load(args.case, args)
    state = initialise(case)
    F0, stats = tune_uplift(state, args.mean_force, args.solver, progress=True, all_pantographs=args.all_pantographs)
    if not args.all_pantographs:
        print(f"{F0:.2f}")
        print(f"static uplift {F0:.2f} N gives mean contact force {stats.contact_force_N.mean:.2f} N "
              f"in {stats.window_m[0]:g}-{stats.window_m[1]:g} m" +
              (" (the leading pantograph; the others keep their static force)" if len(case.pantographs) > 1 else ""),
              file=sys.stderr)
        return 0
    print(" ".join(f"{f:.2f}" for f in F0))
    for k, (f, p) in enumerate(zip(F0, stats.pantographs)):
        print(f"pantograph {k}: static uplift {f:.2f} N gives mean contact force {p.contact_force_N.mean:.2f} N "
              f"in {stats.window_m[0]:g}-{stats.window_m[1]:g} m", file=sys.stderr)
    return 0


def _cmd_report(args) -> int:
    from .report import ReportError, write_report

    output_folder(args.out)
    try:
        path = write_report(args.dirs, args.out)
    except ReportError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"wrote {path}")
    return 0


def _cmd_bench(args) -> int:
    from .bench import bench
    from .output import atomic_write_json

    for n in args.spans:
        if n < 3:
            raise UsageError(f"--spans {n}: a bench catenary has at least 3 spans")
    if any(k > 1 for k in args.pantographs) and not args.dynamic_spans:
        raise UsageError(f"--pantographs {' '.join(map(str, args.pantographs))}: trains are measured with the "
                         f"moving window; add --dynamic-spans B A")
    if args.json:
        output_file(args.json, "--json")
    rows = bench(tuple(args.spans), args.steps, dynamic_spans=tuple(args.dynamic_spans) if args.dynamic_spans else None,
                 dt_s=args.dt, repeat=args.repeat, trains=tuple(k for k in args.pantographs if k > 1),
                 spacing_m=args.spacing, strips=args.strips, stitch=args.stitch)
    if args.json:
        atomic_write_json(args.json, {"rows": rows})
    return 0


def _cmd_render(args) -> int:
    from .render import RenderError, render_case, render_run

    src = Path(args.source)
    output_file(args.out)
    try:
        if src.is_dir():
            paths = render_run(src, args.out, args.time, args.frames, args.scale)
        else:
            from .model import initialise

            paths = render_case(initialise(_load(str(src))), args.out, args.time, args.frames, args.scale)
    except RenderError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"wrote {len(paths)} image(s): {paths[0]}" + (f" ... {paths[-1]}" if len(paths) > 1 else ""))
    return 0


def _non_negative(name, integer=False):
    def parse(text):
        try:
            v = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a {'whole ' if integer else ''}number, "
                                             f"got {text!r}") from None
        if not v >= 0:
            raise argparse.ArgumentTypeError(f"{name} must be >= 0, got {text!r}")
        return v
    return parse


def _positive_int(name):
    def parse(text):
        v = _non_negative(name, integer=True)(text)
        if v < 1:
            raise argparse.ArgumentTypeError(f"{name} must be >= 1, got {text!r}")
        return v
    return parse


def _add_dynamic_spans(parser, help_text: str) -> None:
    parser.add_argument("--dynamic-spans", type=_non_negative("--dynamic-spans", integer=True), nargs=2,
                        metavar=("BEHIND", "AHEAD"), help=help_text)


class _Parser(argparse.ArgumentParser):
    """argparse with its usage errors in one line (exit code 2)."""

    def error(self, message):
        self.exit(2, f"error: {self.prog}: {_one_line(message, 300)} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="pantoexu", description="3D pantograph-catenary interaction")
    sub = p.add_subparsers(dest="command", required=True)
    c = sub.add_parser("check", help="validate a case and describe it")
    c.add_argument("case")
    c.set_defaults(func=_cmd_check)
    s = sub.add_parser("statics", help="static initialisation: dropper lengths, support forces")
    s.add_argument("case")
    s.add_argument("--out", required=True, help="output folder")
    s.set_defaults(func=_cmd_statics)
    _add_run(sub)
    _add_sweep(sub)
    _add_other(sub)
    from .approval.command import add_to as add_approve
    from .design.command import add_to as add_design
    from .pantograph_commands import add_to

    add_to(sub)
    add_approve(sub, _positive, _positive_int, _add_dynamic_spans)
    add_design(sub, _positive, _positive_int, _add_dynamic_spans)
    return p


def _add_run(sub) -> None:
    r = sub.add_parser("run", help="simulate the passage and report contact quality")
    r.add_argument("case")
    r.add_argument("--out", required=True, help="output folder")
    r.add_argument("--solver", choices=("exudyn", "cosim"), default="exudyn")
    r.add_argument("--uplift", type=_positive("--uplift"), help="static uplift force F0 [N] (overrides the case)")
    r.add_argument("--dt", type=_positive("--dt"), help="time step [s] (overrides the case)")
    _add_offsets(r)
    r.add_argument("--snapshots", type=_non_negative("--snapshots"),
                   help="keep the deformed catenary every this many seconds for 'pantoexu render' "
                        "(snapshots.npz; 0: none; default 0.1, none with the moving window)")
    _add_dynamic_spans(r, "only these spans around the pantograph dynamic (the moving catenary window; "
                          "overrides the case's [run] dynamic_spans)")
    r.add_argument("--whole-line", action="store_true", help="the whole catenary dynamic, whatever the case says")
    r.set_defaults(func=_cmd_run)


def _add_sweep(sub) -> None:
    sw = sub.add_parser("sweep", help="many runs on all cores: case files times parameter variations")
    sw.add_argument("cases", nargs="+", metavar="CASE")
    sw.add_argument("--out", required=True, help="output folder: one run directory per job, sweep_results.json/.csv")
    sw.add_argument("--vary", nargs="+", action="append", metavar=("FIELD", "VALUE"),
                    help="a case field by its dotted path and its values, e.g. --vary run.speed_kmh 250 300 "
                         "(repeat for more fields: every combination runs)")
    sw.add_argument("--jobs", type=_positive_int("--jobs"),
                    help="worker processes on this machine (default: one per core)")
    sw.add_argument("--scheduler", metavar="ADDRESS",
                    help="run on an existing Dask cluster (e.g. tcp://10.0.0.5:8786; workers started with "
                         "'dask worker ADDRESS --nthreads 1')")
    sw.add_argument("--force", action="store_true", help="run every job again, also those finished before in --out")
    sw.add_argument("--plan", metavar="FILE.toml", help="an explicit list of variants ([[variant]] tables of "
                                                        "field = value), combined with the --vary values")
    sw.add_argument("--tolerance", nargs=4, action="append", metavar=("NAME", "DIST", "P1", "P2"),
                    help="a Monte-Carlo installation tolerance: NAME dropper_length | stagger | height, DIST "
                         "normal MEAN STD | uniform LOW HIGH [mm] (repeat for more)")
    sw.add_argument("--samples", type=_positive_int("--samples"), help="tolerance samples (with --tolerance)")
    sw.add_argument("--seed", type=int, default=0, help="the tolerance samples' seed (default 0)")
    sw.add_argument("--solver", choices=("exudyn", "cosim"), default="exudyn")
    sw.add_argument("--dt", type=_positive("--dt"), help="time step [s] (overrides the cases)")
    _add_offsets(sw)
    _add_dynamic_spans(sw, "only these spans around the pantograph dynamic (overrides the cases)")
    sw.add_argument("--whole-line", action="store_true", help="the whole catenary dynamic, whatever the cases say")
    sw.set_defaults(func=_cmd_sweep)


def _add_offsets(p) -> None:
    p.add_argument("--pantograph-offsets", nargs="+", type=float, metavar="M",
                   help="run a one-pantograph case as a train: copies of its pantograph at these distances "
                        "behind the leading one [m], the first 0 (e.g. 0 200)")


def _add_other(sub) -> None:
    t = sub.add_parser("tune", help="find the static uplift that gives a mean contact force (of a train's "
                                    "leading pantograph alone, unless --all-pantographs)")
    t.add_argument("case")
    t.add_argument("--mean-force", type=_positive("--mean-force"), required=True, help="target mean force [N]")
    t.add_argument("--solver", choices=("exudyn", "cosim"), default="exudyn")
    t.add_argument("--dt", type=_positive("--dt"), help="time step [s]")
    _add_offsets(t)
    t.add_argument("--all-pantographs", action="store_true",
                   help="tune every pantograph's static force for its own mean force (default: the leading "
                        "pantograph's alone, the others keep theirs)")
    t.set_defaults(func=_cmd_tune)
    rp = sub.add_parser("report", help="gather run directories into one table and figures")
    rp.add_argument("dirs", nargs="+")
    rp.add_argument("--out", required=True)
    rp.set_defaults(func=_cmd_report)
    im = sub.add_parser("render", help="offscreen image(s) of the deformed catenary and the pantograph")
    im.add_argument("source", help="a case file (static state, or a passage simulated for the images) "
                                   "or a run directory written by 'pantoexu run'")
    im.add_argument("--out", required=True, help="image file (.png); with --frames, OUT_000.png, ...")
    im.add_argument("--time", type=_non_negative("--time"), help="time of the image [s] (default: "
                    "mid-window for a run, the static state for a case)")
    im.add_argument("--frames", type=_non_negative("--frames", integer=True), default=0, help="a sequence of this many images over the passage")
    im.add_argument("--scale", type=_positive("--scale"), default=10.0,
                    help="exaggeration of the dynamic displacements (default 10)")
    im.set_defaults(func=_cmd_render)
    b = sub.add_parser("bench", help="speed of the monolithic path against the linear-solver limit")
    b.add_argument("--spans", type=int, nargs="+", default=[5, 11, 22, 44])
    b.add_argument("--steps", type=int, default=300, help="time steps measured per row")
    b.add_argument("--json", help="also write the rows to this JSON file")
    _add_dynamic_spans(b, "also measure the moving catenary window")
    b.add_argument("--dt", type=_positive("--dt"), help="time step [s] (default: the cases' 1 ms)")
    b.add_argument("--repeat", type=_positive_int("--repeat"), default=3,
                   help="medians of this many alternated measurements per row (default 3: within 4 %% from call to "
                        "call on an idle machine, against 13 %% for one)")
    b.add_argument("--pantographs", type=_positive_int("--pantographs"), nargs="+", default=[1],
                   help="with --dynamic-spans, also trains of these many pantographs (e.g. 2 3)")
    b.add_argument("--spacing", type=_positive("--spacing"), default=200.0,
                   help="the trains' pantograph spacing [m] (default 200)")
    b.add_argument("--stitch", action="store_true",
                   help="also the straight case stitched at every support (its own limit and floor)")
    b.add_argument("--strips", type=int, choices=(1, 2), default=1,
                   help="2: also the whole line with a head of two strips 0.4 m apart (its cost against one strip's)")
    b.set_defaults(func=_cmd_bench)


def _one_line(text: str, limit: int = 600) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[:limit - 3] + "..."


def main(argv: list[str] | None = None) -> int:
    import warnings

    from .pantographs.frf import ResponseFileError
    from .pantographs.identify import FitError
    from .results import PartialWindowWarning

    args = build_parser().parse_args(argv)
    args.argv = list(argv) if argv is not None else sys.argv[1:]  # the command as given (approve's dossier)
    try:
        with interrupt.handled(), warnings.catch_warnings():
            warnings.simplefilter("always", PartialWindowWarning)
            warnings.showwarning = _print_warning
            return args.func(args)
    except (CaseError, UsageError, OutputError, ResponseFileError) as e:
        print(f"error: {_one_line(e)}", file=sys.stderr)
        return 2
    except FitError as e:
        print(f"error: {_one_line(e)}", file=sys.stderr)
        return 3
    except SimulationError as e:
        print(f"error: simulation failed: {_one_line(e)}", file=sys.stderr)
        return 3
    except Interrupted as e:
        print(e.message, file=sys.stderr)
        return e.exit_code
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


def _print_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A warning as one line on stderr, like the case's."""
    print(f"warning: {message}", file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
