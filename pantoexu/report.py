"""Gather run directories into one markdown table and comparison figures.

    pantoexu report DIR... --out REPORT_DIR

Reads each DIR/summary.json and DIR/contact_force.csv (and DIR/statics.json and
DIR/windows.json when the run wrote them) and writes REPORT_DIR/report.md, contact_force.png (filtered force of
every run on shared axes, window and limit drawn), strip_plan.png (contact point on the
strip against track position: the wire's zig-zag as the pantograph sees it) and, with statics,
supports.png (lateral force and steady-arm angle per pole) and, for runs with several
contact wires (overlaps), wire_forces.png (each wire's force where the strip touches
more than one).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .constants import FMAX_LIMIT_N, STD_LIMIT_FRACTION
from .output import atomic_write_text
from .summary import Summary


class ReportError(ValueError):
    pass


def load_run_dir(d: Path) -> dict:
    s = d / "summary.json"
    if not s.exists():
        raise ReportError(f"{d}: no summary.json (not a finished run directory)")
    data = {"dir": d, "summary": Summary.from_json(json.loads(s.read_text()))}
    csv = np.genfromtxt(d / "contact_force.csv", delimiter=",", names=True)
    data["s"], data["filtered"], data["lateral"] = csv["s_m"], csv["force_filtered_N"], csv["strip_lateral_m"]
    data["followers"] = [(csv[f"pantograph{k}_s_m"], csv[f"pantograph{k}_force_filtered_N"])
                         for k in range(1, len(data["summary"].pantographs))]
    wires = [n for n in csv.dtype.names if n.startswith("wire") and n.endswith("_force_raw_N")]
    data["wire_forces"] = (np.column_stack([csv[n] for n in wires]) if wires
                           else np.asarray(csv["force_raw_N"])[:, None])
    st = d / "statics.json"
    data["statics"] = json.loads(st.read_text()) if st.exists() else None
    win = d / "windows.json"
    data["windows"] = ({name: Summary.from_json(w) for name, w in json.loads(win.read_text()).items()}
                       if win.exists() else {})
    return data


def label_runs(runs: list[dict]) -> None:
    """Each run's label in the table and figures: its case name, or, where several runs
    share a case name (a sweep of one case, say), the case name and its directory's."""
    names = [r["summary"].case for r in runs]
    for r, name in zip(runs, names):
        r["label"] = name if names.count(name) == 1 else f"{name} ({Path(r['dir']).name})"


def table(runs: list[dict], values: dict | None = None) -> str:
    """One row per run and analysis window (the case's window, then any named windows);
    for a train's run one row per pantograph (its statistics as it passes the window,
    the steady-arm uplift it causes as it passes each arm). values: per run directory,
    the varied fields' values (a sweep's), a column each after the case's."""
    fields = list(dict.fromkeys(f for v in (values or {}).values() for f in v))
    head = ("| case | " + "".join(f"{f} | " for f in fields) + "solver | window [m] | F_m [N] | σ [N] | max [N] | "
            "min [N] | amplitude [N] | F_m+3σ [N] | F_m−3σ [N] | loss [%] | steady-arm uplift [mm] | limits |")
    rows = [head, "|" + "---|" * (13 + len(fields))]
    entries = [e for r in runs for e in [(r, r["summary"], "")] + [(r, w, name) for name, w in r["windows"].items()]]
    for r, s, name in entries:
        w = f"{s.window_m[0]:g}–{s.window_m[1]:g}" + (f" ({name})" if name else "")
        varied = "".join(f"{(values or {}).get(str(r['dir']), {}).get(f, '')} | " for f in fields)
        if len(s.pantographs) <= 1:
            rows.append(_row(r["label"], varied + s.solver, w, s, s.steady_arm_uplift_m))
            continue
        for k, p in enumerate(s.pantographs):  # a train: a row per pantograph, as it passes
            who = f"{r['label']}, pantograph {k}" + (f" (+{p.offset_m:g} m)" if k else " (leading)")
            rows.append(_row(who, varied + s.solver, w, p, p.steady_arm_uplift_m))
    return "\n".join(rows) + "\n"


def _row(label: str, solver: str, window: str, s, uplift) -> str:
    """A table row of statistics s (a Summary or PantographSummary)."""
    c, lim = s.contact_force_N, s.limits
    up = ", ".join(f"{a.pole_s_m:.0f} m: {a.uplift_m * 1000:.1f}" for a in uplift)
    ok = ("F_max ok" if lim.fmax_ok else f"**F_max > {lim.fmax_N:g} N**") + ", " + \
         ("σ ok" if lim.std_ok else f"**σ > {STD_LIMIT_FRACTION:g} F_m**")
    return (f"| {label} | {solver} | {window} | {c.mean:.1f} | {c.std:.1f} | {c.max:.1f} | "
            f"{c.min:.1f} | {c.amplitude:.1f} | {c.stat_max:.1f} | {c.stat_min:.1f} | "
            f"{s.contact_loss_percent:.2f} | {up} | {ok} |")


def write_report(dirs: list[str | Path], out: str | Path, values: dict | None = None,
                 more_figures: list[str] = ()) -> Path:
    """report.md and its figures for the run directories; values: per directory the
    varied fields' values, a column each in the table (a sweep's); more_figures: figures
    already in `out` to show too (a sweep's statistics against the varied values)."""
    from .plots import plot_report_forces, plot_report_strip_plan, plot_report_supports, plot_report_wire_forces

    runs = [load_run_dir(Path(d)) for d in dirs]
    label_runs(runs)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    plot_report_forces(runs, out / "contact_force.png")
    plot_report_strip_plan(runs, out / "strip_plan.png")
    figures = ["contact_force.png", "strip_plan.png"]
    if any(r["wire_forces"].shape[1] > 1 for r in runs):
        plot_report_wire_forces(runs, out / "wire_forces.png")
        figures.append("wire_forces.png")
    if any(r["statics"] for r in runs):
        plot_report_supports([r for r in runs if r["statics"]], out / "supports.png")
        figures.append("supports.png")
    w = runs[0]["summary"].window_m
    md = ["# Contact quality report\n", f"Analysis window {w[0]:g}–{w[1]:g} m (and the cases' named windows); "
          f"statistics of the 0–20 Hz filtered contact force; limits F_max ≤ {FMAX_LIMIT_N:g} N, "
          f"σ ≤ {STD_LIMIT_FRACTION:g} F_m.\n", table(runs, {str(k): v for k, v in (values or {}).items()})]
    md += [f"![{f}]({f})\n" for f in [*figures, *more_figures]]
    return atomic_write_text(out / "report.md", "\n".join(md))
