"""The designed layouts checked by the statics of the lines they make, and ranked by runs
at the design speed (pantoexu.design.layout proposes them).

Statics: every steady arm's lateral force and angle (catenary.design_checks) and, under
the design wind, the running wire within the strip's usable half-length (statics.json's
strip check). Dynamics: a window run per layout at the design speed on the sweep
machinery, judged by the approval criteria (pantoexu.approval) where they apply, then
ranked by σ, the maximum and contact loss.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..case import Case
from .layout import Candidate, DesignError, layout_case


@dataclass
class Checked:
    """A candidate, its case, its static state's checks (per arm dicts), whether the line
    passes them and, after the ranking, its run's summary and verdict entry."""

    candidate: Candidate
    case: Case
    arms: list
    max_lateral_m: float | None
    ok: bool
    why: str = ""
    summary: dict | None = None
    judged: dict | None = None


def check_statically(case: Case, track, candidates: list[Candidate], usable_half_length_m: float) -> list[Checked]:
    """Each candidate's line through the statics: its arms' rules, and the strip under the
    design wind."""
    from ..catenary.design_checks import arm_checks
    from ..model import initialise

    out = []
    for c in candidates:
        lc = layout_case(case, track, c)
        state = initialise(lc)
        arms = arm_checks(state)
        bad = [a for a in arms if not (a["f_lat_ok"] and a["angle_ok"])]
        why = ""
        if bad:
            a = bad[0]
            why = (f"the statics: steady arm at pole {a['pole']} ({a['s_m']:.0f} m) {a['f_lat_N']:.0f} N, "
                   f"{a['angle_deg']:.1f} deg")
        if state.max_lateral_m is not None and state.max_lateral_m > usable_half_length_m:
            why = why or f"the statics: the wire blown {state.max_lateral_m:.3f} m off the centreline"
        out.append(Checked(c, lc, arms, state.max_lateral_m, not why, why))
    if not any(ch.ok for ch in out):
        raise DesignError(f"no designed layout passes the statics: {out[0].why} (the closed forms accepted "
                          f"{len(out)} layout(s); raise --max-stagger or lower --max-span)")
    return out


def rank_dynamically(checked: list[Checked], speed_kmh: float, out: Path, options, workers=None, scheduler=None,
                     progress: bool = False) -> list[Checked]:
    """Run each statically sound layout at speed_kmh into out/runs and rank them: those
    that meet every approval criterion first, then by σ, the maximum and contact loss."""
    from ..approval.verdict import StudyRun, judge_group
    from ..job import SweepJob
    from ..sweep import run_sweep
    from ..case import case_data, vary

    good = [ch for ch in checked if ch.ok]
    jobs = []
    for i, ch in enumerate(good):
        case = vary(ch.case, {"run.speed_kmh": speed_kmh})
        jobs.append(SweepJob(f"layout{i}", case.file, case_data(case), case, (("run.speed_kmh", speed_kmh),)))
    results = run_sweep(jobs, out / "runs", workers=workers, options=options, progress=progress, scheduler=scheduler)
    for ch, row in zip(good, results["rows"]):
        ch.summary = row.get("summary")
        if row["status"] == "ok":
            ch.judged = judge_group([StudyRun(speed_kmh, "1 pantograph", row["name"], "ok", ch.summary)], "AC",
                                    ch.case.run.uplift_allowance_m)
        else:
            ch.ok, ch.why = False, f"its run {row['status']}: {row.get('message', '')}"

    def key(ch: Checked):
        if ch.summary is None:
            return (2, 0.0, 0.0, 0.0)
        cf = ch.summary["contact_force_N"]
        return (0 if ch.judged and ch.judged["ok"] else 1, cf["std"], cf["max"], ch.summary["contact_loss_percent"])
    return sorted(good, key=key) + [ch for ch in checked if not ch.ok and ch not in good]
