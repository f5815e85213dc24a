"""A sweep's results read by the varied value: sweep_results.csv with one column per varied
field (and the solver, time step and window each job ran with), the report's table with
the same columns, and for each numeric varied field a figure of the statistics against it
(per pantograph for trains, the limits drawn): statistics_vs_<field>.png.

>>> field_value({"run": {"speed_kmh": 250.0}, "track": {"segments": [{"radius_m": 4000.0}]}},
...             "track.segments.0.radius_m")
4000.0
"""
from __future__ import annotations

import csv
import io
import math
from pathlib import Path

from .output import atomic_write_text
from .summary import Summary

RESULTS_CSV = "sweep_results.csv"
# the leading pantograph's statistics, then a train's last pantograph's (empty for one)
STAT_COLUMNS = ("mean_N", "std_N", "max_N", "min_N", "stat_max_N", "stat_min_N", "loss_percent", "max_arm_uplift_mm",
                "fmax_ok", "std_ok", "last_pantograph_offset_m", "last_pantograph_mean_N", "last_pantograph_std_N",
                "last_pantograph_max_N", "last_pantograph_loss_percent", "simulated_s", "run_wall_s")


def field_value(data: dict, path: str):
    """The value at the dotted path of a case's TOML document ("" where it is not given)."""
    node = data
    for key in path.split("."):
        if isinstance(node, list) and key.isdigit() and int(key) < len(node):
            node = node[int(key)]
        elif isinstance(node, dict) and key in node:
            node = node[key]
        else:
            return ""
    return node


def varied_fields(rows: list[dict]) -> list[str]:
    """The fields any job set (its overrides but lists, a tolerance sample's), in order."""
    return list(dict.fromkeys(f for r in rows for f in r["overrides"]))


def run_settings(job, options) -> dict:
    """What a job ran with: solver, time step [s] and window ("whole line" or "B A")."""
    spans = job.case.run.dynamic_spans if options.dynamic_spans == "case" else options.dynamic_spans
    return {"solver": options.solver, "dt_s": options.dt_s or job.case.run.dt_s,
            "dynamic_spans": "whole line" if spans is None or options.solver != "exudyn" else f"{spans[0]} {spans[1]}"}


def write_results(out: Path, rows: list[dict], jobs: dict, options) -> None:
    """sweep_results.csv, the report of the finished runs (with the varied fields as
    columns), the statistics against each numeric varied field and a tolerance study's
    report."""
    from .plots import plot_statistics_against
    from .report import write_report
    from .tolerance import write_tolerance_report

    fields = varied_fields(rows)
    values = {r["name"]: {f: field_value(jobs[r["name"]].data, f) for f in fields} for r in rows}
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["name", "status", "sample", *fields, "solver", "dt_s", "dynamic_spans", "overrides", *STAT_COLUMNS,
                "message"])
    for r in rows:
        settings = run_settings(jobs[r["name"]], options)
        w.writerow([r["name"], r["status"], r.get("sample", ""), *values[r["name"]].values(), *settings.values(),
                    ";".join(f"{f}={v}" for f, v in r["overrides"].items()), *_stats(r),
                    r.get("message", "") if r["status"] != "ok" else ""])
    atomic_write_text(out / RESULTS_CSV, buf.getvalue())
    ok = [r for r in rows if r["status"] == "ok"]
    for stale in out.glob("statistics_vs_*.png"):  # an earlier sweep's
        stale.unlink()
    if ok:
        trends = []
        for f in fields:
            numeric = [r for r in ok if _number(values[r["name"]][f]) is not None]
            if len({values[r["name"]][f] for r in numeric}) > 1:
                trends.append(f"statistics_vs_{f}.png")
                plot_statistics_against([(values[r["name"]], Summary.from_json(r["summary"])) for r in numeric],
                                        f, out / trends[-1])
        write_report([r["dir"] for r in ok], out, {r["dir"]: values[r["name"]] for r in ok}, trends)
    write_tolerance_report(rows, out)


def _stats(r: dict) -> list:
    if r["status"] != "ok":
        return [""] * len(STAT_COLUMNS)
    s = Summary.from_json(r["summary"])
    cf, uplift = s.contact_force_N, s.max_uplift_m
    last = s.pantographs[-1] if len(s.pantographs) > 1 else None
    train = ([last.offset_m, last.contact_force_N.mean, last.contact_force_N.std, last.contact_force_N.max,
              last.contact_loss_percent] if last is not None else [""] * 5)
    return [cf.mean, cf.std, cf.max, cf.min, cf.stat_max, cf.stat_min, s.contact_loss_percent,
            1000 * uplift if uplift is not None else "", s.limits.fmax_ok, s.limits.std_ok] + train + \
        [s.simulated_time_s, s.wall_time_s]


def _number(v) -> float | None:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) else None
