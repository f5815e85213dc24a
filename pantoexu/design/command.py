"""`pantoexu design`: a layout designed from the criteria, and the rule it implies.

    pantoexu design CASE --out DIR [--wind-speed U] [--max-span M] [--max-stagger M] [--min-sweep M]
                    [--candidates K] [--speed KMH] [--dt S] [--dynamic-spans B A] [--jobs N] [--static-only]
    pantoexu design --rule --radii 1000 2000 inf --catenary CASE [--out DIR] [--wind-speed U] ...

The first takes the case's track and catenary (its poles and staggers are ignored),
designs up to K layouts (pantoexu.design.layout), checks them with the statics and runs
them at the design speed (the case's unless --speed; window runs), and writes
DIR/layout.toml (the best, a complete case), DIR/design.md and DIR/design.png. The second
prints (and with --out writes DIR/rule.md) the longest span and stagger pair per radius.
"""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

from ..errors import UsageError


def add_to(sub, positive, positive_int, add_dynamic_spans) -> None:
    d = sub.add_parser("design", help="poles, spans and staggers for a track, from the criteria; or the rule they imply")
    d.add_argument("case", nargs="?", metavar="CASE")
    d.add_argument("--out", help="output folder: layout.toml, design.md, design.png (rule.md with --rule)")
    d.add_argument("--wind-speed", type=float, help="the design wind [m/s] (default: the case's, or none)")
    d.add_argument("--max-span", type=positive("--max-span"), default=65.0, help="longest span [m] (default 65)")
    d.add_argument("--min-span", type=positive("--min-span"), default=27.0, help="shortest span [m] (default 27)")
    d.add_argument("--max-stagger", type=positive("--max-stagger"), default=0.3, help="largest |stagger| [m] (0.3)")
    d.add_argument("--min-sweep", type=float, default=0.2, help="least sweep of the strip across a span [m] (0.2)")
    d.add_argument("--candidates", type=positive_int("--candidates"), default=3, help="layouts to rank (default 3)")
    d.add_argument("--speed", type=positive("--speed"), help="the design speed [km/h] (default: the case's)")
    d.add_argument("--dt", type=positive("--dt"), default=0.0014, help="the ranking runs' time step [s] (1.4 ms)")
    add_dynamic_spans(d, "the ranking runs' window (default 2 3)")
    d.add_argument("--jobs", type=positive_int("--jobs"))
    d.add_argument("--static-only", action="store_true", help="design and check statically; run nothing")
    d.add_argument("--rule", action="store_true", help="derive the design rule for --radii on --catenary CASE")
    d.add_argument("--radii", nargs="+", help="radii [m] for --rule; inf for straight track")
    d.add_argument("--catenary", metavar="CASE", help="the catenary (and wind) --rule designs for")
    d.set_defaults(func=design_command)


def _limits(args, case):
    from .rule import DesignLimits

    if args.max_stagger > case.wind.usable_half_length_m:
        raise UsageError(f"--max-stagger {args.max_stagger:g}: the stagger must stay within the strip's usable "
                         f"half-length ({case.wind.usable_half_length_m:g} m)")
    if args.min_span >= args.max_span:
        raise UsageError(f"--min-span {args.min_span:g} --max-span {args.max_span:g}: the shortest span must be "
                         f"shorter than the longest")
    if not 0 <= args.min_sweep < 2 * args.max_stagger:
        raise UsageError(f"--min-sweep {args.min_sweep:g}: 0 up to twice --max-stagger ({2 * args.max_stagger:g} m)")
    return DesignLimits(max_span_m=args.max_span, min_span_m=args.min_span, max_stagger_m=args.max_stagger,
                        min_sweep_m=args.min_sweep, usable_half_length_m=case.wind.usable_half_length_m)


def design_command(args) -> int:
    from ..case import load_case
    from .layout import DesignError

    if args.rule:
        return _rule_command(args)
    if args.case is None or args.out is None:
        raise UsageError("design: give CASE and --out DIR (or --rule --radii ... --catenary CASE)")
    case = load_case(args.case)
    try:
        return _design(args, case, _limits(args, case))
    except DesignError as e:
        raise UsageError(str(e)) from None


def _design(args, case, limits) -> int:
    from ..case import case_data, vary
    from ..job import RunOptions
    from ..output import atomic_write_text, output_folder, toml_text
    from ..track import Track
    from .check import check_statically, rank_dynamically
    from .layout import candidates
    from .report import design_figure, design_markdown
    from .rule import LineData

    out = output_folder(args.out)
    wind = args.wind_speed if args.wind_speed is not None else case.wind.mean_speed_m_per_s
    if wind != case.wind.mean_speed_m_per_s:
        case = vary(case, {"wind.mean_speed_m_per_s": wind})
    track = Track.from_spec(case.track)
    t0 = time.perf_counter()
    found = candidates(case, track, LineData.of(case, wind), limits, args.candidates)
    search_s = time.perf_counter() - t0
    checked = check_statically(case, track, found, limits.usable_half_length_m)
    speed = args.speed or case.run.speed_kmh
    if not args.static_only:
        spans = tuple(args.dynamic_spans) if args.dynamic_spans else (2, 3)
        checked = rank_dynamically(checked, speed, out, RunOptions("exudyn", args.dt, spans), args.jobs, progress=True)
    best = next(ch for ch in checked if ch.ok)
    atomic_write_text(out / "layout.toml", toml_text(case_data(best.case)))
    design_figure(best, track, out / "design.png")
    atomic_write_text(out / "design.md", design_markdown(case, best, checked, limits, wind, speed, search_s,
                                                         args.static_only))
    n = len(best.candidate.pole_s_m)
    print(f"{case.name}: {n} poles, spans {best.candidate.spans_m.min():.0f}-{best.candidate.spans_m.max():.0f} m; "
          f"wrote {out}/layout.toml, design.md, design.png (search {search_s:.1f} s)")
    return 0


def _rule_command(args) -> int:
    from ..case import load_case
    from ..output import atomic_write_text, output_folder
    from .report import rule_markdown
    from .rule import LineData, rule_for_radius

    if not args.catenary or not args.radii:
        raise UsageError("design --rule: give --radii R... (inf for straight) and --catenary CASE")
    try:
        radii = [math.inf if r.lower() in ("inf", "infinity") else float(r) for r in args.radii]
    except ValueError:
        raise UsageError(f"--radii {' '.join(args.radii)}: radii in m, or inf for straight track") from None
    if any(r <= 0 for r in radii):
        raise UsageError(f"--radii {' '.join(args.radii)}: radii must be > 0 m")
    case = load_case(args.catenary)
    limits = _limits(args, case)
    wind = args.wind_speed if args.wind_speed is not None else case.wind.mean_speed_m_per_s
    line = LineData.of(case, wind)
    rows = []
    for r in radii:
        found = rule_for_radius(line, r, limits)
        rows.append(found[0] if found else None)
        if not found:
            print(f"warning: R = {r:g} m: no span of {limits.min_span_m:g}-{limits.max_span_m:g} m meets the criteria",
                  file=sys.stderr)
    text = rule_markdown(case, radii, rows, limits, wind)
    print(text)
    if args.out:
        atomic_write_text(Path(output_folder(args.out)) / "rule.md", text)
    return 0
