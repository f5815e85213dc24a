"""Command-line options that several commands read alike (pantoexu sweep, approve)."""
from __future__ import annotations

from .errors import UsageError


def tolerance_plan(args):
    """--tolerance NAME DIST P1 P2 ... with --samples N --seed S as a sweep.TolerancePlan
    (None without --tolerance); UsageError for one without the other or a bad tolerance."""
    from .sweep import TolerancePlan
    from .tolerance import ToleranceError, parse_tolerance

    if not args.tolerance:
        if args.samples is not None:
            raise UsageError(f"--samples {args.samples}: give the tolerances to sample (--tolerance NAME DIST P1 P2)")
        return None
    if args.samples is None:
        raise UsageError("--tolerance: give the number of samples too (--samples N)")
    try:
        return TolerancePlan(tuple(parse_tolerance(*t[:2], t[2:]) for t in args.tolerance), args.samples, args.seed)
    except ToleranceError as e:
        raise UsageError(str(e)) from None


def check_workers(args) -> None:
    """--jobs and --scheduler exclude each other."""
    if args.scheduler is not None and args.jobs is not None:
        raise UsageError(f"--jobs {args.jobs} with --scheduler: the cluster's workers decide how many jobs run at once")
