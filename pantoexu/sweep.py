"""Many runs: case files, each with parameter variations, plans or tolerance samples (a sweep).

    pantoexu sweep CASE... --out DIR [--vary FIELD VALUE...]... [--plan FILE.toml]
                   [--tolerance NAME DIST P1 P2 ... --samples N --seed S]
                   [--jobs N | --scheduler ADDRESS] [--force]
                   [--solver exudyn|cosim] [--dt S] [--dynamic-spans B A | --whole-line]

The jobs are every case file combined with every variant of a --plan file (an explicit
list; default: the case as it is), with every value of every --vary (their product),
and, with --tolerance, with each of --samples Monte-Carlo samples of the line as built
plus the nominal line (pantoexu.tolerance). FIELD is a field's dotted path in the case
file: ``run.speed_kmh``, ``pantograph.static_force_N``,
``catenary.contact_wire.tension_N``, or, in an array of tables,
``track.segments.2.radius_m`` (0-based). Values are written as in TOML (a word that is
not TOML is taken as a string). Every variant is validated before any job runs, so a
bad value stops the sweep at once with the case error naming the field.

A plan file lists variants, each a table of field = value (dotted paths quoted) and an
optional name::

    [[variant]]
    name = "soft_droppers"
    "catenary.droppers.EA_N" = 1.5e5
    "run.speed_kmh" = 250

The jobs run on Dask workers (pantoexu.cluster): a LocalCluster of one single-threaded
worker process per core by default (--jobs N to choose), or an existing cluster by its
scheduler's address. Each job is one `pantoexu run` (pantoexu.runner) and writes, under
DIR/<case>_<field><value>.../, what `pantoexu run` writes, case.toml being the varied
case, plus job.json: the job's identity (a hash of the case as run, the run options and
pantoexu's version). A job whose folder holds a finished run (summary.json) or a failed
one with the same identity is not run again (--force runs it again): an interrupted
sweep goes on where it stopped when run again. DIR/sweep_results.json is written when
the sweep starts (the planned jobs) and again after every finished job, with "complete":
false until the last one; at the end come DIR/sweep_results.csv (one row per job) and,
over the finished runs, DIR/report.md and its figures (pantoexu report), and for a
tolerance study DIR/tolerance.md and tolerance.png. A job that fails (a run that went
unstable, or any error) is recorded with its message and the others go on. Ctrl-C (or
SIGTERM) stops the sweep: the jobs that were running are recorded as "interrupted"
(their folders have no summary.json), those not started have no row and are listed in
"not_run".

>>> from pantoexu.sweep import Variation, plan_sweep
>>> jobs = plan_sweep(["tests/data/short_straight.toml"], [Variation("run.speed_kmh", (250.0, 280.0))])
>>> [job.name for job in jobs], jobs[1].case.run.speed_kmh
(['short_straight_speed_kmh250', 'short_straight_speed_kmh280'], 280.0)

`run_sweep(jobs, "out/speeds", workers=2)` runs them, one worker process per core;
`run_sweep(jobs, out, client=dask.distributed.Client(...))` on a cluster of yours.
"""
from __future__ import annotations

import copy
import itertools
import json
import os
import sys
import time
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .case import Case, CaseError, parse_case, read_case_data, set_field, train_data
from .job import RunOptions, SweepJob, job_identity, job_row, run_job  # noqa: F401  (run_job: the API)
from .sweep_output import RESULTS_CSV, write_results
from .summary import Summary

RESULTS_JSON = "sweep_results.json"
JOB_JSON = "job.json"


@dataclass(frozen=True)
class Variation:
    """A case field (dotted path in the case file) and the values the sweep gives it."""

    field: str
    values: tuple


@dataclass(frozen=True)
class TolerancePlan:
    """A Monte-Carlo study of installation errors: the tolerances (pantoexu.tolerance),
    how many samples and the seed."""

    tolerances: tuple
    samples: int
    seed: int = 0


def parse_value(text: str) -> Any:
    """A --vary value as TOML reads it (250 -> int, 2.5e4 -> float, true, "x", [1, 2]);
    a word that is not TOML is the string itself."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def _label(overrides) -> str:
    """The job name's part for the overrides: _<leaf field><value>..., safe as a file name
    (lists, a tolerance sample's errors, are left out: the sample index names those)."""
    text = "".join(f"_{f.split('.')[-1]}{v:g}" if isinstance(v, (int, float)) and not isinstance(v, bool)
                   else f"_{f.split('.')[-1]}-{v}" for f, v in overrides if not isinstance(v, list))
    return "".join(c if c.isascii() and (c.isalnum() or c in "._+-") else "_" for c in text)


def read_plan(path: str | Path) -> list[dict]:
    """The variants of a plan file: [[variant]] tables of field = value and an optional
    name (CaseError naming the file and the variant)."""
    file = str(path)
    data = read_case_data(path)  # the same reading and its errors as a case file's
    variants = data.get("variant")
    if not isinstance(variants, list) or not variants or not all(isinstance(v, dict) for v in variants):
        raise CaseError(file, "variant", variants if variants is not None else "<missing>",
                        "a plan file is a list of [[variant]] tables of field = value")
    extra = sorted(set(data) - {"variant"})
    if extra:
        raise CaseError(file, extra[0], data[extra[0]], "unknown key; a plan file has only [[variant]] tables")
    for k, v in enumerate(variants):
        if not set(v) - {"name"}:
            raise CaseError(file, f"variant.{k}", "an empty table", "give at least one field = value")
        if "name" in v and not isinstance(v["name"], str):
            raise CaseError(file, f"variant.{k}.name", v["name"], "a string")
    return variants


def plan_sweep(case_files: list[str | Path], variations: list[Variation], pantograph_offsets_m=None,
               variants: list[dict] | None = None, tolerance: TolerancePlan | None = None,
               plan_file: str = "<plan>") -> list[SweepJob]:
    """Every case file with every variant (default: the case as it is), every combination
    of the variations' values and, for a tolerance study, the nominal line and every
    sample; each varied case validated (CaseError names the file, the field and the
    value; a plan variant's, its file and variant too). pantograph_offsets_m: run each
    (one-pantograph) case as a train with copies of its pantograph at these offsets [m]
    (case.with_pantograph_offsets), before the variations apply."""
    jobs, names = [], set()
    for case_file in case_files:
        file = str(case_file)
        base = read_case_data(case_file)
        if pantograph_offsets_m is not None:
            base = train_data(base, pantograph_offsets_m, file)
        for k, variant in enumerate(variants or [{}]):
            fixed = tuple((f, v) for f, v in variant.items() if f != "name")
            for values in itertools.product(*(v.values for v in variations)):
                overrides = fixed + tuple((v.field, value) for v, value in zip(variations, values))
                data, case = _varied(base, overrides, file, f"{plan_file}: variant {k}: " if fixed else "")
                stem = Path(file).stem + (f"_{variant['name']}" if "name" in variant else "") + _label(overrides)
                for sample, extra in _samples(case, tolerance):
                    job_data, job_case = (data, case) if not extra else _varied(data, tuple(extra.items()), file, "")
                    name = stem + ("" if sample is None else
                                   "_nominal" if sample == "nominal" else f"_sample{sample:03d}")
                    while name in names:  # the same case file twice, or labels that coincide
                        name += "+"
                    names.add(name)
                    jobs.append(SweepJob(name, file, job_data, job_case, overrides + tuple(extra.items()), sample))
    return jobs


def _varied(base: dict, overrides, file: str, where: str) -> tuple[dict, Case]:
    data = copy.deepcopy(base)
    try:
        for f, value in overrides:
            set_field(data, f, value, file)
        return data, parse_case(data, file)
    except CaseError as e:
        raise CaseError(e.file, e.field, e.value, f"{where}{e.allowed}") from None


def _samples(case: Case, tolerance: TolerancePlan | None):
    """(sample, its installation errors) for each job of one variant: the case as it is
    (None), or for a tolerance study the nominal line and every sample."""
    if tolerance is None:
        return [(None, {})]
    from .model import geometry
    from .tolerance import sample

    mesh = geometry(case)[2]
    counts = {"droppers": len(mesh.dropper_layout), "steady arms": len(mesh.arms)}
    return [("nominal", {})] + [(k, sample(tolerance.tolerances, counts, tolerance.seed, k))
                                for k in range(tolerance.samples)]


def worker_count(workers: int | None, n_jobs: int) -> int:
    """Worker processes for n_jobs runs: `workers`, default one per core, at most one per job."""
    return max(1, min(workers or os.cpu_count() or 1, n_jobs))


def run_sweep(jobs: list[SweepJob], out: str | Path, workers: int | None = None,
              options: RunOptions = RunOptions(), progress: bool = False, client=None,
              scheduler: str | None = None, force: bool = False) -> dict:
    """Run the jobs on Dask workers: `client`'s, or a scheduler's at `scheduler`, or a
    LocalCluster of `workers` processes (default: one per core, at most one per job),
    writing out/sweep_results.json after every finished job and, at the end,
    out/sweep_results.csv and the reports of the finished runs. Jobs finished before into
    `out` with the same identity are not run again unless `force`. Returns what
    sweep_results.json holds: "rows" (one per job, in the order of `jobs`: name, status,
    message, overrides, dir, summary, job_wall_s, retried, resumed), "wall_time_s",
    "simulated_time_s" and "throughput" (simulated seconds of the finished runs per
    wall second)."""
    from .output import atomic_write_json

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows: dict[str, dict] = {}
    identity = {job.name: job_identity(job, options) for job in jobs}
    for stale in (RESULTS_CSV, "report.md", "tolerance.md"):  # an earlier sweep's must not pass for this one's
        (out / stale).unlink(missing_ok=True)
    todo = []
    for job in jobs:
        earlier = None if force else _done_before(job, out, identity[job.name])
        if earlier is not None:
            rows[job.name] = earlier
        else:
            todo.append(job)
    n_workers = worker_count(workers, len(todo)) if client is None and scheduler is None else 0
    t0 = time.perf_counter()
    atomic_write_json(out / RESULTS_JSON, _results(jobs, rows, n_workers, 0.0))
    timing = {}
    if todo:
        n_workers = _run_on_dask(todo, out, options, identity, rows, jobs, client, scheduler, n_workers, progress, t0,
                                 timing)
    results = _results(jobs, rows, n_workers, time.perf_counter() - t0) | timing
    atomic_write_json(out / RESULTS_JSON, results)
    write_results(out, results["rows"], {job.name: job for job in jobs}, options)
    return results


def _run_on_dask(todo, out, options, identity, rows, jobs, client, scheduler, n_workers, progress, t0,
                 timing: dict) -> int:
    """Submit the jobs, write each one's files as it finishes, record its row; on Ctrl-C
    cancel the rest (the running ones recorded as interrupted). Returns the workers'
    count; timing gets "start_s" (the cluster's start) and "jobs_s" (from the jobs'
    submission until the last one's files were written)."""
    from distributed import as_completed

    from . import __version__
    from .cluster import Progress, connect, run_remote, times_lost
    from .output import atomic_write_json

    own = client is None
    cluster = None
    if own:
        client, cluster = connect(scheduler, n_workers or None)
    n_workers = len(client.scheduler_info().get("workers", {})) or n_workers
    submitted = time.perf_counter()
    timing["start_s"] = submitted - t0
    bar = Progress(len(todo), n_workers, sys.stderr) if progress else None
    keys = {job.name: f"pantoexu-{job.name}-{identity[job.name][:12]}" for job in todo}
    futures = {client.submit(run_remote, job, options, __version__, key=keys[job.name], pure=False): job
               for job in todo}
    failed = 0
    try:
        for fut in as_completed(futures):
            job = futures[fut]
            row = _collect(fut, job, out, identity[job.name], times_lost(client, fut.key))
            rows[job.name] = row
            failed += row["status"] != "ok"
            atomic_write_json(out / RESULTS_JSON, _results(jobs, rows, n_workers, time.perf_counter() - t0))
            if bar is not None:
                done = sum(1 for j in todo if j.name in rows)
                bar.line(done, failed, min(n_workers, len(todo) - done), _line(row), row.get("job_wall_s"))
        timing["jobs_s"] = time.perf_counter() - submitted
    except BaseException:  # Ctrl-C, SIGTERM: stop; the running jobs' folders stay unfinished
        running = {k for ks in _processing(client).values() for k in ks}
        for fut, job in futures.items():
            if job.name not in rows and fut.key in running:
                rows[job.name] = job_row(job, out) | {"status": "interrupted", "job_wall_s": 0.0,
                                                   "message": "the sweep was interrupted while this job ran"}
        client.cancel(list(futures))
        atomic_write_json(out / RESULTS_JSON, _results(jobs, rows, n_workers, time.perf_counter() - t0))
        raise
    finally:
        if own:
            client.close()
            if cluster is not None:
                cluster.close()
    return n_workers


def _processing(client) -> dict:
    try:
        return client.processing()
    except Exception:  # the scheduler is gone: nothing runs
        return {}


def _collect(fut, job: SweepJob, out: Path, identity: str, lost: int) -> dict:
    """A finished future's row, its files written under out/job.name (summary.json last,
    after job.json); lost: how often its worker died (retried: it ran again elsewhere);
    a job whose worker was lost twice is an error row."""
    from distributed import KilledWorker

    try:
        res = fut.result()
    except KilledWorker:
        return job_row(job, out) | {"status": "error", "job_wall_s": 0.0, "retried": True,
                                 "message": "its worker died twice (the job was retried once elsewhere)"}
    except Exception as e:
        return job_row(job, out) | {"status": "error", "job_wall_s": 0.0, "message": f"{type(e).__name__}: {e}"}
    row = dict(res.row, dir=str(out / job.name), retried=lost > 0)
    _write_job(out / job.name, res.files, row, identity)
    return row


def _write_job(folder: Path, files: dict, row: dict, identity: str) -> None:
    """The job's files into `folder` as a run writes them: the earlier run's removed
    first (summary.json first), summary.json last; job.json records its identity."""
    from .output import atomic_write_bytes, atomic_write_json
    from .results import clear_run

    folder.mkdir(parents=True, exist_ok=True)
    clear_run(folder)
    for name, data in files.items():
        if name != "summary.json":
            atomic_write_bytes(folder / name, data)
    atomic_write_json(folder / JOB_JSON, {"name": row["name"], "identity": identity, "status": row["status"],
                                          "message": row.get("message", "")})
    if "summary.json" in files:
        atomic_write_bytes(folder / "summary.json", files["summary.json"])


def _done_before(job: SweepJob, out: Path, identity: str) -> dict | None:
    """The row of this job from an earlier sweep into `out` with the same identity: a
    finished run (summary.json) or a failed one (a deterministic failure); else None."""
    folder = out / job.name
    try:
        record = json.loads((folder / JOB_JSON).read_text())
    except (OSError, ValueError):
        return None
    if record.get("identity") != identity:
        return None
    row = job_row(job, out) | {"job_wall_s": 0.0, "resumed": True}
    if record.get("status") == "ok" and (folder / "summary.json").exists():
        return row | {"status": "ok", "message": "", "summary": json.loads((folder / "summary.json").read_text())}
    if record.get("status") == "failed":
        return row | {"status": "failed", "message": record.get("message", "")}
    return None


def _results(jobs, rows, workers, wall_s) -> dict:
    done = [r for r in rows.values() if r["status"] == "ok" and not r.get("resumed")]  # run by this sweep
    simulated = sum(Summary.from_json(r["summary"]).simulated_time_s for r in done)
    finished = sum(r["status"] != "interrupted" for r in rows.values())
    return {"complete": finished == len(jobs), "jobs": len(jobs), "finished": finished, "workers": workers,
            "resumed": sum(bool(r.get("resumed")) for r in rows.values()),
            "not_run": [j.name for j in jobs if j.name not in rows],  # not started (yet)
            "planned": [j.name for j in jobs],
            "wall_time_s": wall_s, "simulated_time_s": simulated,
            "throughput": simulated / wall_s if wall_s > 0 else 0.0,  # simulated s per wall s, all runs together
            "rows": [rows[j.name] for j in jobs if j.name in rows]}


def _line(r: dict) -> str:
    note = " (retried after its worker died)" if r.get("retried") else ""
    if r["status"] != "ok":
        return f"{r['name']}: {r['status']}{note}: {r['message']}"
    s = Summary.from_json(r["summary"])
    cf = s.contact_force_N
    return (f"{r['name']}: F_m {cf.mean:.1f} N, std {cf.std:.1f} N, max {cf.max:.1f} N, "
            f"min {cf.min:.1f} N, loss {s.contact_loss_percent:.2f} %; "
            f"{s.simulated_time_s:.2f} s simulated in {s.wall_time_s:.1f} s{note}")
