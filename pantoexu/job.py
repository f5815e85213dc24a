"""One job of a sweep: what it runs (its case and options), its identity (what makes two
jobs the same run) and its run with its result row. The local and the Dask paths of a
sweep (pantoexu.sweep, pantoexu.cluster) both run jobs through this module.
"""
from __future__ import annotations

import hashlib
import json
import time
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

from .case import Case


@dataclass(frozen=True)
class SweepJob:
    """One run of a sweep: its name (the run directory's), the case file it varies, the
    varied case's TOML document, that case validated, the (field, value) pairs set in it,
    and for a tolerance study its sample index ("nominal" for the line as designed)."""

    name: str
    case_file: str
    data: dict = field(repr=False)
    case: Case = field(repr=False)
    overrides: tuple[tuple[str, Any], ...]
    sample: int | str | None = None


@dataclass(frozen=True)
class RunOptions:
    """What every job of a sweep runs with (pantoexu.simulate's options)."""

    solver: str = "exudyn"
    dt_s: float | None = None
    dynamic_spans: tuple[int, int] | None | str = "case"


def job_identity(job: SweepJob, options: RunOptions) -> str:
    """The hash that says two jobs are the same run: the case as run (its TOML document),
    the run options, pantoexu's version and its code (code_fingerprint: a sweep resumed
    after the code changed runs its jobs again instead of keeping another code's results)."""
    from . import __version__

    text = json.dumps({"case": job.data, "options": asdict(options), "version": __version__,
                       "code": code_fingerprint()}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


@lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """The SHA-256 of the installed package's source and data files (*.py, *.toml), in
    path order: what a result was computed with."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for path in sorted(p for p in root.rglob("*") if p.suffix in (".py", ".toml") and "__pycache__" not in p.parts):
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def run_job(job: SweepJob, out: str, options: RunOptions) -> dict:
    """Run one job into out/job.name (on a worker) and return its row: status "ok",
    "failed" (the simulation went unstable or off the wire), "interrupted" (by a signal:
    not a failure, the job can run again) or "error"."""
    from .errors import Interrupted, SimulationError
    from .output import toml_text
    from .runner import run_case

    row = job_row(job, out)
    t0 = time.perf_counter()
    try:
        _, summary = run_case(job.case, row["dir"], case_toml=toml_text(job.data), solver=options.solver,
                              dt_s=options.dt_s, dynamic_spans=options.dynamic_spans)
        row.update(status="ok", message="", summary=summary.to_json())
    except SimulationError as e:
        row.update(status="failed", message=str(e))
    except Interrupted as e:
        row.update(status="interrupted", message=e.message)
    except Exception as e:  # a job's error must not stop the other jobs; it is reported with the rest
        row.update(status="error", message=f"{type(e).__name__}: {e}")
    row["job_wall_s"] = time.perf_counter() - t0
    return row


def job_row(job: SweepJob, out: str | Path) -> dict:
    """The part of a job's row known before it runs."""
    row = {"name": job.name, "case_file": job.case_file,
           "overrides": {f: v for f, v in job.overrides if not isinstance(v, list)}, "dir": str(Path(out) / job.name)}
    if job.sample is not None:
        row["sample"] = job.sample
    return row
