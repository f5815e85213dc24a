"""Where a sweep's jobs run: Dask workers, on this machine or a cluster (pantoexu.sweep).

`connect` gives a `dask.distributed.Client`: by default on a LocalCluster of one
single-threaded worker process per core (a run uses one core: Exudyn's solver is
single-threaded here), or on an existing scheduler by its address, whose workers were
started with Dask's own commands (README):

    dask scheduler                                  # prints its address, tcp://HOST:8786
    dask worker tcp://HOST:8786 --nthreads 1        # on each machine, one per core

A job runs on a worker as `pantoexu run` would (runner.run_case) into a temporary folder
there, and comes back as its row and its files' bytes, which the client writes under
--out: workers need not share a file system with the client. A worker whose pantoexu is
not the client's version refuses the job in one line. Each worker process imports
pantoexu, Exudyn and the compiled kernels once (the Warmup plugin), not per job.

A worker that dies loses only the job it ran: the scheduler runs it once more elsewhere
(allowed-failures = 1 on the LocalCluster; an external scheduler's own setting decides
there), and the row says it was retried. A second loss is an error row.
"""
from __future__ import annotations

import logging
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from . import __version__

CONNECT_TIMEOUT_S = 10.0


class SchedulerError(ValueError):
    """A scheduler that cannot be reached: one line (exit code 2)."""


def connect(scheduler: str | None = None, workers: int | None = None, timeout_s: float = CONNECT_TIMEOUT_S):
    """A Client on `scheduler` (an address such as tcp://10.0.0.5:8786), or on a new
    LocalCluster of `workers` single-threaded worker processes (default: one per core).
    Returns (client, cluster), cluster None for an external scheduler. SchedulerError if
    the scheduler does not answer within timeout_s."""
    import dask
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=f"{timeout_s}s")
        except (OSError, TimeoutError, ValueError) as e:
            raise SchedulerError(f"--scheduler {scheduler}: no Dask scheduler answered within {timeout_s:g} s "
                                 f"({type(e).__name__}: {str(e).splitlines()[0] if str(e) else 'no reply'}); start "
                                 f"one with 'dask scheduler' and workers with 'dask worker ADDRESS --nthreads 1'") \
                from None
        try:
            client.wait_for_workers(1, timeout=timeout_s)
        except (TimeoutError, OSError):
            client.close()
            raise SchedulerError(f"--scheduler {scheduler}: the scheduler has no workers (none joined within "
                                 f"{timeout_s:g} s); start them with 'dask worker {scheduler} --nthreads 1'") from None
        _warm(client)
        return client, None
    import os

    n = workers or os.cpu_count() or 1
    with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=logging.ERROR)
    client = Client(cluster)
    _warm(client)
    return client, cluster


def _warm(client) -> None:
    """Import pantoexu and compile its kernels once in every worker (now and on any
    worker that joins later)."""
    from distributed.diagnostics.plugin import WorkerPlugin

    class Warmup(WorkerPlugin):
        name = "pantoexu-warmup"

        def setup(self, worker):
            warm_worker()

    client.register_plugin(Warmup(), name="pantoexu-warmup")


def warm_worker() -> str:
    """Import the model and its compiled kernels (numba caches them on disk; loading takes
    ~1 s once per process). Returns this worker's pantoexu version."""
    from . import monolithic, step_compliance  # noqa: F401  (the kernels load with their modules)

    return __version__


@dataclass(frozen=True)
class JobResult:
    """What a job sends back: its row (as job.run_job makes it) and its run folder's
    files by name (bytes), summary.json among them only for a finished run."""

    row: dict
    files: dict


def run_remote(job, options, version: str) -> JobResult:
    """Run `job` (job.SweepJob) on this worker into a temporary folder and return its
    row and files. version: the client's pantoexu version (a different one here is an
    error row)."""
    from .job import job_row, run_job

    if version != __version__:
        row = job_row(job, ".") | {"status": "error", "job_wall_s": 0.0,
                                "message": f"this worker has pantoexu {__version__}, the client {version}: "
                                           f"install the same version on every worker"}
        return JobResult(row, {})
    tmp = Path(tempfile.mkdtemp(prefix="pantoexu-job-"))
    try:
        row = run_job(job, str(tmp), options)
        folder = tmp / job.name
        files = {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()} if folder.is_dir() else {}
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return JobResult(row, files)


def times_lost(client, key: str) -> int:
    """How often the scheduler saw the worker running task `key` die (0: never; the task
    was then run again elsewhere)."""
    def lost(dask_scheduler, key):
        ts = dask_scheduler.tasks.get(key)
        return int(ts.suspicious) if ts is not None else 0
    try:
        return int(client.run_on_scheduler(lost, key=key))
    except Exception:  # a scheduler that does not allow it: not known
        return 0


class Progress:
    """One line per finished job and a count of done / running / failed with an
    estimate of the time left (from the mean wall time of the jobs done so far)."""

    def __init__(self, n_jobs: int, workers: int, stream):
        self.n, self.workers, self.stream = n_jobs, max(1, workers), stream
        self.t0 = time.perf_counter()
        self.walls: list[float] = []

    def line(self, done: int, failed: int, running: int, row_text: str, wall_s: float | None) -> None:
        if wall_s:
            self.walls.append(wall_s)
        left = self.n - done
        eta = (sum(self.walls) / len(self.walls)) * left / self.workers if self.walls and left else 0.0
        print(f"[{done}/{self.n} done, {running} running, {failed} failed, ~{eta:.0f} s left] {row_text}",
              file=self.stream, flush=True)
