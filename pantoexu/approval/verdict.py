"""The verdict of an approval study: each criterion at each speed and pantograph
arrangement, for each pantograph (leading, trailing), worst over the tolerance samples
and wind seeds, with the spread; and the highest speed up to which everything passes.

Input: the study's finished runs, each (speed [km/h], arrangement, its summary.json as a
dict or None with the failure's message).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

from .criteria import Criterion, criteria_for


@dataclass(frozen=True)
class StudyRun:
    """One run of a study: its speed [km/h], arrangement ("1 pantograph", "2 pantographs
    200 m apart"), job name, status ("ok" or the sweep's failure status), summary (the
    run's summary.json) and message."""

    speed_kmh: float
    arrangement: str
    name: str
    status: str
    summary: dict | None
    message: str = ""


@dataclass(frozen=True)
class Judged:
    """One criterion for one pantograph: the worst run's value and limit, its margin (>= 0
    on the safe side), ok, the value's spread over the runs (lo, hi) and how many."""

    name: str
    pantograph: str
    value: float
    limit: float
    margin: float
    ok: bool
    spread: tuple[float, float]
    runs: int
    verified: bool


def quantities(p: dict) -> dict[str, float]:
    """What the criteria judge, from one pantograph's entry of summary.json."""
    cf = p["contact_force_N"]
    uplift = max((u["uplift_m"] for u in p["steady_arm_uplift_m"]), default=0.0)
    return {"mean": cf["mean"], "std": cf["std"], "max": cf["max"], "stat_max": cf["stat_max"],
            "stat_min": cf["stat_min"], "contact_loss_percent": p["contact_loss_percent"], "uplift_2s0_m": 2 * uplift}


def roles(n: int) -> list[str]:
    return ["single"] if n == 1 else ["leading"] + (["trailing"] if n == 2 else [f"pantograph {k}" for k in range(1, n)])


def judge_group(runs: list[StudyRun], system: str, free_space_m: float) -> dict:
    """One speed x arrangement: every criterion for every pantograph, worst over the runs."""
    speed = runs[0].speed_kmh
    failed = [r for r in runs if r.status != "ok"]
    done = [r for r in runs if r.status == "ok"]
    table = criteria_for(system, speed)
    judged = []
    n = len(done[0].summary["pantographs"]) if done else 0
    for k, role in enumerate(roles(n) if n else []):
        per_run = [quantities(r.summary["pantographs"][k]) for r in done]
        for c in table:
            judged.append(_judge(c, role, per_run, speed, free_space_m))
    ok = not failed and bool(judged) and all(j.ok for j in judged)
    return {"speed_kmh": speed, "arrangement": runs[0].arrangement, "runs": len(runs),
            "criteria": [asdict(j) | {"spread": list(j.spread)} for j in judged], "ok": ok,
            "failed_runs": [{"name": r.name, "status": r.status, "message": r.message} for r in failed]}


def _judge(c: Criterion, role: str, per_run: list[dict], speed: float, free_space_m: float) -> Judged:
    values = [q[c.quantity] for q in per_run]
    judged = []
    for q, value in zip(per_run, values):
        limit = c.limit_at(speed, q["mean"], free_space_m)
        margin, ok = c.judge(value, limit)
        judged.append((margin, ok, value, limit))
    margin, ok, value, limit = min(judged, key=lambda j: (j[1], j[0]))  # a failing run first, then the least margin
    return Judged(c.name, role, value, limit, margin, ok, (min(values), max(values)), len(values), c.verified)


def verdict(runs: list[StudyRun], system: str, free_space_m: float) -> dict:
    """verdict.json: per speed and arrangement (judge_group), the highest speed up to which
    every arrangement passes at every speed studied (None if the lowest fails), and the
    one-line answer."""
    groups: dict[tuple, list[StudyRun]] = {}
    for r in runs:
        groups.setdefault((r.speed_kmh, r.arrangement), []).append(r)
    entries = [judge_group(g, system, free_space_m) for _, g in sorted(groups.items())]
    speeds = sorted({e["speed_kmh"] for e in entries})
    by_arrangement = {a: _max_speed([e for e in entries if e["arrangement"] == a], speeds)
                      for a in sorted({e["arrangement"] for e in entries})}
    max_speed = _max_speed(entries, speeds)
    return {"system": system, "free_space_m": free_space_m, "speeds": entries, "max_speed_kmh": max_speed,
            "max_speed_by_arrangement_kmh": by_arrangement, "answer": answer(entries, speeds, max_speed, by_arrangement)}


def _max_speed(entries: list[dict], speeds: list[float]) -> float | None:
    """The highest speed up to which every entry passes at every speed studied."""
    best = None
    for s in speeds:
        if not all(e["ok"] for e in entries if e["speed_kmh"] == s):
            break
        best = s
    return best


def answer(entries: list[dict], speeds: list[float], max_speed: float | None, by_arrangement: dict) -> str:
    """The one-line verdict."""
    span = f"{speeds[0]:g}-{speeds[-1]:g} km/h" if len(speeds) > 1 else f"{speeds[0]:g} km/h"
    if max_speed == speeds[-1]:
        return f"meets every criterion at every speed studied ({span}; {', '.join(by_arrangement)})"
    first = next(s for s in speeds if max_speed is None or s > max_speed)
    bad = [e for e in entries if e["speed_kmh"] == first and not e["ok"]][0]
    if bad["failed_runs"]:
        why = f"a run {bad['failed_runs'][0]['status']}: {bad['failed_runs'][0]['message']}"
    else:
        c = min((c for c in bad["criteria"] if not c["ok"]), key=lambda c: c["margin"])
        who = "" if c["pantograph"] == "single" else f" of the {c['pantograph']} pantograph"
        why = f"{c['name']}{who} {c['value']:.4g} against the limit {c['limit']:.4g}"
    each = "" if len(by_arrangement) == 1 else " (" + "; ".join(
        f"{a}: {'up to ' + format(m, 'g') + ' km/h' if m is not None else 'none'}" for a, m in by_arrangement.items()) + ")"
    if max_speed is None:
        return f"fails at the lowest speed studied, {first:g} km/h{each}: {bad['arrangement']}, {why}"
    return f"meets every criterion up to {max_speed:g} km/h{each}; from {first:g} km/h ({bad['arrangement']}): {why}"
