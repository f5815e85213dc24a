"""Contact quality from a Run (method.md 10; EN 50367 / EN 50318 conventions).

- Contact force low-pass filtered 0-20 Hz: 4th-order Butterworth applied forwards and
  backwards over the whole run (zero phase), then cut to the analysis window.
- In the window: mean F_m, standard deviation, max, min, amplitude, statistical max
  F_m + 3 sigma and min F_m - 3 sigma of the filtered force; contact loss = share of
  raw samples at zero force [%].
- Steady-arm uplift: for each steady arm inside the window, the largest vertical
  displacement of the CW at the arm relative to its static position over the run.
- Strip sweep: range of the contact point's lateral position on the strip in the window.
- Limits: F_max <= 350 N, sigma <= 0.3 F_m.

Writers are atomic; `write_run` writes summary.json last, so a run directory with a
summary.json is a complete one.
"""
from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from scipy.signal import butter, sosfiltfilt

from .output import atomic_write_json, atomic_write_text
from .passage import Run

FMAX_LIMIT_N = 350.0
STD_LIMIT_FRACTION = 0.3


def filtered_force(run: Run) -> np.ndarray:
    """Zero-phase 4th-order Butterworth low-pass at run.filter_hz [N]."""
    fs = 1.0 / run.dt_s
    if run.filter_hz >= 0.5 * fs:
        raise ValueError(f"filter {run.filter_hz} Hz is above the Nyquist frequency {0.5 * fs:g} Hz")
    sos = butter(4, run.filter_hz, fs=fs, output="sos")
    return sosfiltfilt(sos, run.force)


def window_mask(run: Run) -> np.ndarray:
    a, b = run.window_m
    m = (run.s >= a) & (run.s <= b)
    if not m.any():
        raise ValueError(f"the run ({run.s[0]:.1f}..{run.s[-1]:.1f} m) does not cover the window {a}..{b} m")
    return m


def statistics(run: Run) -> dict:
    """The summary of a run (keys fixed by issue 3)."""
    ff = filtered_force(run)
    w = window_mask(run)
    f = ff[w]
    mean, std = float(f.mean()), float(f.std())
    a, b = run.window_m
    arms = [{"pole_s_m": float(s), "uplift_m": float(np.max(run.arm_dz[:, i]))}
            for i, s in enumerate(run.arm_s_m) if a - 1e-6 <= s <= b + 1e-6]
    return {
        "case": run.case, "solver": run.solver, "speed_kmh": float(run.speed_kmh), "dt_s": float(run.dt_s),
        "dofs": int(run.dofs), "uplift_force_N": float(run.uplift_force_N), "window_m": [float(a), float(b)],
        "contact_force_N": {"mean": mean, "std": std, "max": float(f.max()), "min": float(f.min()),
                            "amplitude": float(f.max() - f.min()), "stat_max": mean + 3 * std,
                            "stat_min": mean - 3 * std},
        "contact_loss_percent": float(100.0 * np.mean(run.force[w] <= 0.0)),
        "steady_arm_uplift_m": arms,
        "strip_sweep_m": {"min": float(run.lateral[w].min()), "max": float(run.lateral[w].max())},
        "limits": {"fmax_N": FMAX_LIMIT_N, "fmax_ok": bool(f.max() <= FMAX_LIMIT_N),
                   "std_max_N": STD_LIMIT_FRACTION * mean, "std_ok": bool(std <= STD_LIMIT_FRACTION * mean)},
        "simulated_time_s": float(run.t[-1] - run.t[0]), "wall_time_s": float(run.wall_time_s),
    }


def time_series_csv(run: Run) -> str:
    ff = filtered_force(run)
    cols = ["t_s", "s_m", "force_raw_N", "force_filtered_N", "strip_lateral_m"]
    cols += [f"arm_{s:.0f}m_dz_m" for s in run.arm_s_m]
    data = np.column_stack([run.t, run.s, run.force, ff, run.lateral, run.arm_dz])
    buf = io.StringIO()
    np.savetxt(buf, data, delimiter=",", header=",".join(cols), comments="", fmt="%.9g")
    return buf.getvalue()


def write_run(run: Run, out: str | Path) -> dict:
    """contact_force.csv, contact_force.png and, last, summary.json in `out`."""
    from .plots import plot_contact_force

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    summary = statistics(run)
    atomic_write_text(out / "contact_force.csv", time_series_csv(run))
    plot_contact_force(run, filtered_force(run), summary, out / "contact_force.png")
    atomic_write_json(out / "summary.json", summary)
    return summary


def clear_run(out: str | Path) -> None:
    """Remove a previous summary.json so an interrupted new run cannot look complete."""
    p = Path(out) / "summary.json"
    if p.exists():
        p.unlink()
