"""Many runs on all cores: case files, each with parameter variations (a sweep).

    pantoexu sweep CASE... --out DIR [--vary FIELD VALUE...]... [--jobs N]
                   [--solver exudyn|cosim] [--dt S] [--dynamic-spans B A | --whole-line]

The jobs are every case file combined with every value of every --vary (their product).
FIELD is a field's dotted path in the case file: ``run.speed_kmh``,
``pantograph.static_force_N``, ``catenary.contact_wire.tension_N``, or, in an array of
tables, ``track.segments.2.radius_m`` (0-based). Values are written as in TOML (a word
that is not TOML is taken as a string). Every variant is validated before any job runs,
so a bad value stops the sweep at once with the case error naming the field.

Each job is one `pantoexu run` (pantoexu.runner) in its own process, into
DIR/<case>_<field><value>.../, and writes there what `pantoexu run` writes, case.toml
being the varied case (no snapshots: render a job again with `pantoexu run`
if it needs images). A run uses one core (Exudyn's solver is single-threaded here),
so N processes on N cores give about N times the throughput of one run at a time
(notes/performance.md). DIR/sweep_results.json is written when the sweep starts
(the planned jobs) and again after every finished job, with "complete": false until the
last one; at the end come DIR/sweep_results.csv (one row per job) and, over the finished
runs, DIR/report.md and its figures (pantoexu report). A job that fails (a run that went
unstable, or any error) is recorded with its message and the others go on. Ctrl-C
(or SIGTERM) stops every job at once: each job that ran is recorded as "interrupted"
(not failed), the jobs not started have no row, and a stopped job's directory has no
summary.json.

>>> from pantoexu.sweep import Variation, plan_sweep
>>> jobs = plan_sweep(["tests/data/short_straight.toml"], [Variation("run.speed_kmh", (250.0, 280.0))])
>>> [job.name for job in jobs], jobs[1].case.run.speed_kmh
(['short_straight_speed_kmh250', 'short_straight_speed_kmh280'], 280.0)

`run_sweep(jobs, "out/speeds", workers=2)` runs them, one process per core.
"""
from __future__ import annotations

import copy
import itertools
import multiprocessing
import multiprocessing.connection
import os
import signal
import sys
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .case import Case, parse_case, read_case_data, set_field, train_data
from .summary import Summary

RESULTS_JSON = "sweep_results.json"
RESULTS_CSV = "sweep_results.csv"


@dataclass(frozen=True)
class Variation:
    """A case field (dotted path in the case file) and the values the sweep gives it."""

    field: str
    values: tuple


@dataclass(frozen=True)
class SweepJob:
    """One run of a sweep: its name (the run directory's), the case file it varies, the
    varied case's TOML document, that case validated, and the (field, value) pairs set in it."""

    name: str
    case_file: str
    data: dict = field(repr=False)
    case: Case = field(repr=False)
    overrides: tuple[tuple[str, Any], ...]


@dataclass(frozen=True)
class RunOptions:
    """What every job of a sweep runs with (pantoexu.simulate's options)."""

    solver: str = "exudyn"
    dt_s: float | None = None
    dynamic_spans: tuple[int, int] | None | str = "case"


def parse_value(text: str) -> Any:
    """A --vary value as TOML reads it (250 -> int, 2.5e4 -> float, true, "x", [1, 2]);
    a word that is not TOML is the string itself."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def _label(overrides) -> str:
    """The job name's part for the overrides: _<leaf field><value>..., safe as a file name."""
    text = "".join(f"_{f.split('.')[-1]}{v:g}" if isinstance(v, (int, float)) and not isinstance(v, bool)
                   else f"_{f.split('.')[-1]}-{v}" for f, v in overrides)
    return "".join(c if c.isascii() and (c.isalnum() or c in "._+-") else "_" for c in text)


def plan_sweep(case_files: list[str | Path], variations: list[Variation],
               pantograph_offsets_m=None) -> list[SweepJob]:
    """Every case file with every combination of the variations' values, each varied case
    validated (CaseError names the file, the field and the value). pantograph_offsets_m:
    run each (one-pantograph) case as a train with copies of its pantograph at these
    offsets [m] (case.with_pantograph_offsets), before the variations apply."""
    jobs, names = [], set()
    for case_file in case_files:
        file = str(case_file)
        base = read_case_data(case_file)
        if pantograph_offsets_m is not None:
            base = train_data(base, pantograph_offsets_m, file)
        for values in itertools.product(*(v.values for v in variations)):
            data = copy.deepcopy(base)
            overrides = tuple((v.field, value) for v, value in zip(variations, values))
            for f, value in overrides:
                set_field(data, f, value, file)
            case = parse_case(data, file)
            name = Path(file).stem + _label(overrides)
            while name in names:  # the same case file twice, or labels that coincide
                name += "+"
            names.add(name)
            jobs.append(SweepJob(name, file, data, case, overrides))
    return jobs


def run_job(job: SweepJob, out: str, options: RunOptions) -> dict:
    """Run one job into out/job.name (in a worker process) and return its row: status
    "ok", "failed" (the simulation went unstable or off the wire), "interrupted" (by a
    signal: not a failure, the job can run again) or "error"."""
    from .errors import Interrupted, SimulationError
    from .output import toml_text
    from .runner import run_case

    row = _row(job, out)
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


def _row(job: SweepJob, out: str | Path) -> dict:
    """The part of a job's row known before it runs."""
    return {"name": job.name, "case_file": job.case_file, "overrides": dict(job.overrides),
            "dir": str(Path(out) / job.name)}


def worker_count(workers: int | None, n_jobs: int) -> int:
    """Processes a sweep of n_jobs runs in: `workers`, default one per core, at most one per job."""
    return max(1, min(workers or os.cpu_count() or 1, n_jobs))


def run_sweep(jobs: list[SweepJob], out: str | Path, workers: int | None = None,
              options: RunOptions = RunOptions(), progress: bool = False) -> dict:
    """Run the jobs in `workers` processes (default: one per core, at most one per job),
    writing out/sweep_results.json after every finished job and, at the end,
    out/sweep_results.csv and the report of the finished runs. Returns what
    sweep_results.json holds: "rows" (one per job, in the order of `jobs`: name, status,
    message, overrides, dir, summary, job_wall_s), "wall_time_s", "simulated_time_s" and
    "throughput" (simulated seconds of the finished runs per wall second)."""
    from .output import atomic_write_json

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    workers = worker_count(workers, len(jobs))
    rows: dict[str, dict] = {}
    t0 = time.perf_counter()

    def record(row: dict) -> None:
        rows[row["name"]] = row
        atomic_write_json(out / RESULTS_JSON, _results(jobs, rows, workers, time.perf_counter() - t0))
        if progress:
            print(f"[{len(rows)}/{len(jobs)}] {_line(row)}", file=sys.stderr)

    for stale in (RESULTS_CSV, "report.md"):  # an earlier sweep's must not pass for this one's
        (out / stale).unlink(missing_ok=True)
    atomic_write_json(out / RESULTS_JSON, _results(jobs, rows, workers, 0.0))
    pending = list(jobs)
    live: dict = {}  # the result pipe of each running job -> (job, its process)
    try:
        while pending or live:
            while pending and len(live) < workers:
                job = pending.pop(0)
                proc, conn = _start(job, out, options)
                live[conn] = (job, proc)
            for conn in multiprocessing.connection.wait(list(live)):
                job, proc = live.pop(conn)
                record(_receive(conn, proc, job, out))
    except BaseException:  # Ctrl-C: stop the jobs that run (their directories stay unfinished)
        _stop([proc for _, proc in live.values()])
        for conn in live:
            conn.close()
        for job, _ in live.values():
            rows[job.name] = _row(job, out) | {"status": "interrupted", "job_wall_s": 0.0,
                                               "message": "the sweep was interrupted while this job ran"}
        atomic_write_json(out / RESULTS_JSON, _results(jobs, rows, workers, time.perf_counter() - t0))
        raise
    results = _results(jobs, rows, workers, time.perf_counter() - t0)
    _finish(out, results["rows"])
    return results


# Each job runs in a process of its own, started fresh (spawn: nothing of this process's
# Exudyn is shared) and reaped by this thread alone, so that Ctrl-C stops them all for
# certain. A process pool was used before; its manager thread also waits for the workers,
# and once a terminated worker still looked alive after the pool shut down.
_SPAWN = multiprocessing.get_context("spawn")


def _start(job: SweepJob, out: Path, options: RunOptions):
    """Start job's process; return it and the pipe its row will come back on."""
    receive, send = _SPAWN.Pipe(duplex=False)
    proc = _SPAWN.Process(target=_job_process, args=(job, str(out), options, send),
                          name=f"pantoexu sweep {job.name}", daemon=True)
    proc.start()
    send.close()  # the child holds the sending end now: its exit closes the pipe
    return proc, receive


def _job_process(job: SweepJob, out: str, options: RunOptions, send) -> None:
    """A job's process: run it and send back its row. Ctrl-C is ignored here: the parent
    stops every job at once (SIGTERM, which ends the run as an interrupt), instead of
    each abandoning its own."""
    from . import interrupt

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    with interrupt.handled():
        send.send(run_job(job, out, options))
    send.close()


def _receive(conn, proc, job: SweepJob, out: Path) -> dict:
    """The row a finished job's process sent, or an error row if it died without one."""
    try:
        row = conn.recv()
    except EOFError:
        row = None
    conn.close()
    proc.join()
    if row is None:
        row = _row(job, out) | {"status": "error", "job_wall_s": 0.0,
                                "message": f"worker process lost (exit code {proc.exitcode})"}
    return row


def _stop(procs, grace_s: float = 5.0) -> None:
    """Terminate the processes, kill any still there after grace_s, and reap them all."""
    for proc in procs:
        proc.terminate()
    deadline = time.monotonic() + grace_s
    for proc in procs:
        proc.join(max(0.0, deadline - time.monotonic()))
    for proc in procs:
        if proc.exitcode is None:
            proc.kill()
            proc.join()


def _results(jobs, rows, workers, wall_s) -> dict:
    done = [r for r in rows.values() if r["status"] == "ok"]
    simulated = sum(Summary.from_json(r["summary"]).simulated_time_s for r in done)
    finished = sum(r["status"] != "interrupted" for r in rows.values())
    return {"complete": finished == len(jobs), "jobs": len(jobs), "finished": finished, "workers": workers,
            "planned": [j.name for j in jobs],
            "wall_time_s": wall_s, "simulated_time_s": simulated,
            "throughput": simulated / wall_s if wall_s > 0 else 0.0,  # simulated s per wall s, all runs together
            "rows": [rows[j.name] for j in jobs if j.name in rows]}


# the leading pantograph's statistics, then a train's last pantograph's (empty for one)
CSV_COLUMNS = ("name", "status", "overrides", "mean_N", "std_N", "max_N", "min_N", "stat_max_N", "stat_min_N",
               "loss_percent", "max_arm_uplift_mm", "fmax_ok", "std_ok", "last_pantograph_offset_m",
               "last_pantograph_mean_N", "last_pantograph_std_N", "last_pantograph_max_N",
               "last_pantograph_loss_percent", "simulated_s", "run_wall_s", "message")


def _csv_row(r: dict) -> list:
    over = ";".join(f"{f}={v}" for f, v in r["overrides"].items())
    if r["status"] != "ok":
        return [r["name"], r["status"], over] + [""] * (len(CSV_COLUMNS) - 4) + [r["message"]]
    s = Summary.from_json(r["summary"])
    cf, uplift = s.contact_force_N, s.max_uplift_m
    last = s.pantographs[-1] if len(s.pantographs) > 1 else None
    train = ([last.offset_m, last.contact_force_N.mean, last.contact_force_N.std, last.contact_force_N.max,
              last.contact_loss_percent] if last is not None else [""] * 5)
    return [r["name"], "ok", over, cf.mean, cf.std, cf.max, cf.min, cf.stat_max, cf.stat_min,
            s.contact_loss_percent, 1000 * uplift if uplift is not None else "", s.limits.fmax_ok,
            s.limits.std_ok] + train + [s.simulated_time_s, s.wall_time_s, ""]


def _finish(out: Path, rows: list[dict]) -> None:
    import csv
    import io

    from .output import atomic_write_text
    from .report import write_report

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    w.writerows(_csv_row(r) for r in rows)
    atomic_write_text(out / RESULTS_CSV, buf.getvalue())
    ok = [r["dir"] for r in rows if r["status"] == "ok"]
    if ok:
        write_report(ok, out)


def _line(r: dict) -> str:
    if r["status"] != "ok":
        return f"{r['name']}: {r['status']}: {r['message']}"
    s = Summary.from_json(r["summary"])
    cf = s.contact_force_N
    return (f"{r['name']}: F_m {cf.mean:.1f} N, std {cf.std:.1f} N, max {cf.max:.1f} N, "
            f"min {cf.min:.1f} N, loss {s.contact_loss_percent:.2f} %; "
            f"{s.simulated_time_s:.2f} s simulated in {s.wall_time_s:.1f} s")
