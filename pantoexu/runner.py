"""One passage from a case into a run directory: what `pantoexu run` and each job of
`pantoexu sweep` do.

The directory gets statics.json and case.toml (the case as run, for `pantoexu render`)
first, then the run's files with summary.json last (results.write_run); a summary.json
from an earlier run is removed before anything else, so an interrupted run never leaves
a directory that looks finished.

>>> from pantoexu.case import load_case                                  # doctest: +SKIP
>>> case = load_case("cases/curve_insertion/straight.toml")              # doctest: +SKIP
>>> run, summary = run_case(case, "out/straight", dynamic_spans=(2, 3))  # doctest: +SKIP
"""
from __future__ import annotations

import sys
from pathlib import Path

from .case import Case
from .passage import Run


def run_case(case: Case, out: str | Path, *, case_toml: str | None = None, solver: str = "exudyn",
             dt_s: float | None = None, uplift_N: float | None = None, snapshot_every_s: float = 0.0,
             dynamic_spans: tuple[int, int] | None | str = "case", progress: bool = False) -> tuple[Run, dict]:
    """Initialise `case`, simulate it (pantoexu.simulate's options) and write the run to `out`.

    case_toml: the case file's text to keep as out/case.toml (default: the case's file).
    Returns the run and its summary (results.statistics in the case's window)."""
    from .model import initialise, statics_summary
    from .output import atomic_write_json, atomic_write_text
    from .results import clear_run, write_run
    from .simulate import simulate

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    clear_run(out)
    if progress:
        print(f"initialising {case.name} ...", file=sys.stderr)
    state = initialise(case)
    atomic_write_json(out / "statics.json", statics_summary(state))
    atomic_write_text(out / "case.toml", case_toml if case_toml is not None else Path(case.file).read_text())
    if progress:
        print(f"simulating with {solver} ...", file=sys.stderr)
    run = simulate(state, solver, dt_s, uplift_N, progress=progress, snapshot_every_s=snapshot_every_s,
                   dynamic_spans=dynamic_spans)
    return run, write_run(run, out, case.run.windows)
