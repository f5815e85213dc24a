"""An approval study: a case judged over a range of speeds, with one and two raised
pantographs, installation tolerances and wind seeds, on the sweep machinery (so it
resumes, shows progress and runs on a cluster).

The jobs: for each arrangement (1 pantograph; n pantographs at the TSI ENE design spacing
for the speed — 200 m at >= 250 km/h, 85 m at 120-250, 15 m at 80-120, 8 m below — or a
given spacing) and each speed, the case at that speed, with each tolerance sample (and the
nominal line) and each wind seed. Their runs go to DIR/runs/ (pantoexu sweep's layout);
DIR/verdict.json and DIR/report.html follow from them (pantoexu.approval.verdict, .dossier).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from pathlib import Path

from ..case import CaseError
from ..job import RunOptions, SweepJob
from ..sweep import TolerancePlan, Variation, plan_sweep, run_sweep
from .verdict import StudyRun, verdict


@dataclass(frozen=True)
class ApprovalStudy:
    """What `pantoexu approve` studies: the case file, its speeds [km/h], the arrangements
    (numbers of raised pantographs), their spacing [m] (None: the TSI's for the speed), a
    tolerance study, the wind (mean speed [m/s], number of turbulence seeds), the current
    system, the design's free space for the steady arms' uplift [m] (None: the case's
    run.uplift_allowance_m) and the run options."""

    case_file: str
    speeds_kmh: tuple[float, ...]
    pantographs: tuple[int, ...] = (1,)
    spacing_m: float | None = None
    tolerance: TolerancePlan | None = None
    wind_m_per_s: float | None = None
    seeds: int = 1
    system: str = "AC"
    free_space_m: float | None = None
    options: RunOptions = RunOptions()


def tsi_spacing_m(speed_kmh: float) -> float:
    """The TSI ENE design spacing of two raised pantographs at speed_kmh (method.md 12)."""
    return 200.0 if speed_kmh >= 250 else 85.0 if speed_kmh >= 120 else 15.0 if speed_kmh >= 80 else 8.0


def parse_speeds(text: str) -> tuple[float, ...]:
    """FROM:TO:STEP (both ends included) or one speed [km/h]; ValueError (one line) else."""
    parts = text.split(":")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise ValueError(f"--speeds {text}: FROM:TO:STEP in km/h (e.g. 200:320:20) or one speed") from None
    if len(values) == 1:
        speeds = values
    elif len(values) == 3:
        a, b, step = values
        if not step > 0 or not b >= a or a <= 0:
            raise ValueError(f"--speeds {text}: an increasing range of positive speeds, FROM <= TO, STEP > 0")
        n = int(math.floor((b - a) / step + 1e-9))
        speeds = [a + k * step for k in range(n + 1)]
    else:
        raise ValueError(f"--speeds {text}: FROM:TO:STEP in km/h (e.g. 200:320:20) or one speed")
    if not all(v > 0 for v in speeds):
        raise ValueError(f"--speeds {text}: speeds must be > 0 km/h")
    return tuple(speeds)


def arrangement(n: int, spacing_m: float) -> str:
    return "1 pantograph" if n == 1 else f"{n} pantographs {spacing_m:g} m apart"


def plan_study(study: ApprovalStudy) -> list[tuple[SweepJob, float, str]]:
    """The study's jobs, each with its speed and arrangement (every case validated:
    CaseError, one line, names the field: a speed at the wave speed, a train the line
    cannot hold)."""
    out = []
    for n in study.pantographs:
        for speed in study.speeds_kmh:
            spacing = study.spacing_m if study.spacing_m is not None else tsi_spacing_m(speed)
            variations = [Variation("run.speed_kmh", (speed,))]
            if study.wind_m_per_s is not None:
                variations.append(Variation("wind.mean_speed_m_per_s", (study.wind_m_per_s,)))
                if study.seeds > 1:
                    variations.append(Variation("wind.seed", tuple(range(study.seeds))))
            offsets = None if n == 1 else [k * spacing for k in range(n)]
            try:
                jobs = plan_sweep([study.case_file], variations, offsets, tolerance=study.tolerance)
            except CaseError as e:
                raise CaseError(e.file, e.field, e.value, f"at {speed:g} km/h with {arrangement(n, spacing)}: "
                                                          f"{e.allowed}") from None
            out += [(replace(job, name=f"p{n}_{job.name}"), speed, arrangement(n, spacing)) for job in jobs]
    return out


def run_study(study: ApprovalStudy, out: str | Path, workers: int | None = None, client=None,
              scheduler: str | None = None, progress: bool = False, command: str = "") -> dict:
    """Run the study's jobs into out/runs (resuming what is done), then write
    out/verdict.json and out/report.html; returns the verdict."""
    from ..output import atomic_write_json
    from .dossier import write_dossier

    out = Path(out)
    planned = plan_study(study)
    t0 = time.perf_counter()
    results = run_sweep([job for job, _, _ in planned], out / "runs", workers=workers, options=study.options,
                        progress=progress, client=client, scheduler=scheduler)
    rows = {r["name"]: r for r in results["rows"]}
    runs = []
    for job, speed, arr in planned:
        row = rows.get(job.name, {"status": "not run"})
        runs.append(StudyRun(speed, arr, job.name, row["status"], row.get("summary"), row.get("message", "")))
    case = planned[0][0].case
    free = study.free_space_m if study.free_space_m is not None else case.run.uplift_allowance_m
    v = verdict(runs, study.system, free)
    complete = all(r.status in ("ok", "failed", "error") for r in runs)  # none interrupted or not run
    v |= {"case": case.name, "case_file": study.case_file, "complete": complete, "jobs": len(runs),
          "wall_time_s": time.perf_counter() - t0, "runs_dir": str(out / "runs")}
    atomic_write_json(out / "verdict.json", v)
    write_dossier(out, study, planned, v, command)
    return v
