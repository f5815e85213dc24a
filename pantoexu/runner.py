"""One passage from a case into a run directory: what `pantoexu run` and each job of
`pantoexu sweep` do.

The directory gets statics.json and case.toml (the case as run, for `pantoexu render`)
first, then the run's files with summary.json last (results.write_run). Every file an
earlier run wrote there is removed before anything else (results.RUN_FILES), so a folder
never mixes two runs and an interrupted run never leaves one that looks finished.

>>> import tempfile
>>> from pathlib import Path
>>> from pantoexu.case import load_case
>>> out = Path(tempfile.mkdtemp())
>>> run, summary = run_case(load_case("tests/data/short_straight.toml"), out, dynamic_spans=(1, 1))
>>> sorted(p.name for p in out.iterdir())
['case.toml', 'contact_force.csv', 'contact_force.png', 'statics.json', 'summary.json']
"""
from __future__ import annotations

import sys
from pathlib import Path

from .case import Case
from .passage import Run
from .summary import Summary


def run_case(case: Case, out: str | Path, *, case_toml: str | None = None, solver: str = "exudyn",
             dt_s: float | None = None, uplift_N: float | None = None, snapshot_every_s: float = 0.0,
             dynamic_spans: tuple[int, int] | None | str = "case", progress: bool = False) -> tuple[Run, Summary]:
    """Initialise `case`, simulate it (pantoexu.simulate's options) and write the run to `out`.

    case_toml: the case file's text to keep as out/case.toml (default: the case's file;
    for a case changed by case.vary, its changed TOML document).
    Returns the run and its summary (results.statistics in the case's window)."""
    from .model import initialise, statics_summary
    from .output import atomic_write_json, atomic_write_text, output_folder
    from .results import clear_run, write_run
    from .simulate import simulate

    out = output_folder(out)
    clear_run(out)
    if progress:
        print(f"initialising {case.name} ...", file=sys.stderr)
    state = initialise(case)
    atomic_write_json(out / "statics.json", statics_summary(state))
    atomic_write_text(out / "case.toml", case_toml if case_toml is not None else _case_text(state.case))
    if progress:
        print(f"simulating with {solver} ...", file=sys.stderr)
    run = simulate(state, solver, dt_s, uplift_N, progress=progress, snapshot_every_s=snapshot_every_s,
                   dynamic_spans=dynamic_spans)
    return run, write_run(run, out, case.run.windows)


def _case_text(case: Case) -> str:
    """The case file's own text (its comments kept), or the TOML document of a case that
    was changed in code (case.vary, dataclasses.replace)."""
    from .case import document
    from .case.files import read_toml
    from .output import toml_text

    path, data = Path(case.file), document(case)
    if not path.is_file() or read_toml(path) != data:  # changed in code, or with its pantograph `from` a file
        return toml_text(data)
    return path.read_text(encoding="utf-8")
