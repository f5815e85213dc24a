"""The `pantoexu` command line.

Exit codes: 0 success, 2 bad input (one line on stderr naming file, field, value and
what is allowed), 3 a simulation that failed (diverged, dewired), 1 anything else.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .case import CaseError, load_case


def _cmd_check(args) -> int:
    from .model import describe

    case = load_case(args.case)
    d = describe(case)
    print(f"{args.case}: valid case '{d['case']}'")
    print(f"  track      {d['track_length_m']:.1f} m")
    print(f"  poles      {d['poles']}  spans {d['spans']}  sections {len(d['sections'])} "
          + " ".join(f"[{s['first_pole']}-{s['last_pole']}]" for s in d["sections"]))
    print(f"  droppers   {d['droppers']}  steady arms {d['steady_arms']}")
    print(f"  mesh       {d['nodes']} nodes, {d['beam_elements']} beam elements, {d['dofs']} DOFs")
    return 0


def _cmd_statics(args) -> int:
    from .model import initialise, statics_summary
    from .output import atomic_write_json
    from .plots import plot_statics

    case = load_case(args.case)
    out = Path(args.out)
    print(f"initialising {case.name} ...", file=sys.stderr)
    state = initialise(case)
    summary = statics_summary(state)
    plot_statics(state, out / "statics.png")
    atomic_write_json(out / "statics.json", summary)
    worst = max(state.poles, key=lambda p: p.angle_deg) if state.poles else None
    print(f"max CW deviation {summary['max_cw_deviation_m'] * 1000:.3f} mm, all droppers taut: "
          f"{summary['all_droppers_taut']}" + (f", steepest arm {worst.angle_deg:.1f} deg at "
                                               f"{worst.s_m:.0f} m" if worst else ""))
    print(f"wrote {out / 'statics.json'} and {out / 'statics.png'}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="pantoexu", description="3D pantograph-catenary interaction")
    sub = p.add_subparsers(dest="command", required=True)
    c = sub.add_parser("check", help="validate a case and describe it")
    c.add_argument("case")
    c.set_defaults(func=_cmd_check)
    s = sub.add_parser("statics", help="static initialisation: dropper lengths, support forces")
    s.add_argument("case")
    s.add_argument("--out", required=True, help="output folder")
    s.set_defaults(func=_cmd_statics)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except CaseError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
