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
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.signal import butter, sosfiltfilt

from .output import atomic_write_bytes, atomic_write_json, atomic_write_text
from .passage import Run, Snapshots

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


def statistics(run: Run, window_m: tuple[float, float] | None = None) -> dict:
    """The summary of a run (keys fixed by issue 3) in its window, or in `window_m` [m]."""
    if window_m is not None:
        run = replace(run, window_m=(float(window_m[0]), float(window_m[1])))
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
    """One row per step; with several contact wires (an overlap) also each wire's raw force."""
    ff = filtered_force(run)
    cols = ["t_s", "s_m", "force_raw_N", "force_filtered_N", "strip_lateral_m"]
    cols += [f"arm_{s:.0f}m_dz_m" for s in run.arm_s_m]
    data = [run.t, run.s, run.force, ff, run.lateral, run.arm_dz]
    if run.wire_force.shape[1] > 1:
        cols += [f"wire{i}_force_raw_N" for i in range(run.wire_force.shape[1])]
        data.append(run.wire_force)
    data = np.column_stack(data)
    buf = io.StringIO()
    np.savetxt(buf, data, delimiter=",", header=",".join(cols), comments="", fmt="%.9g")
    return buf.getvalue()


def write_run(run: Run, out: str | Path, windows=()) -> dict:
    """contact_force.csv, contact_force.png, windows.json (if further named `windows`
    ((name, (start, end)), ...) are given), snapshots.npz (if the run kept snapshots)
    and, last, summary.json in `out`."""
    from .plots import plot_contact_force

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    summary = statistics(run)
    atomic_write_text(out / "contact_force.csv", time_series_csv(run))
    plot_contact_force(run, filtered_force(run), summary, out / "contact_force.png")
    if windows:
        atomic_write_json(out / "windows.json", {name: statistics(run, w) for name, w in windows})
    if run.snapshots is not None:
        atomic_write_bytes(out / "snapshots.npz", snapshots_npz(run.snapshots))
    atomic_write_json(out / "summary.json", summary)
    return summary


# every file a run writes into its folder (runner.run_case, write_run), summary.json first
RUN_FILES = ("summary.json", "statics.json", "case.toml", "contact_force.csv", "contact_force.png",
             "windows.json", "snapshots.npz")


def clear_run(out: str | Path) -> None:
    """Remove every file an earlier run wrote into `out` (summary.json first), so that the
    folder never mixes two runs and an interrupted new run cannot look complete. Other
    files in the folder are left alone."""
    for name in RUN_FILES:
        (Path(out) / name).unlink(missing_ok=True)


def snapshots_npz(snaps: Snapshots) -> bytes:
    """snapshots.npz: the arrays of Snapshots, compressed (node translations float32)."""
    buf = io.BytesIO()
    np.savez_compressed(buf, t=snaps.t, s_m=snaps.s_m, node_u_m=snaps.node_u_m, head_m=snaps.head_m)
    return buf.getvalue()


def read_snapshots(path: str | Path) -> Snapshots:
    with np.load(path) as z:
        return Snapshots(z["t"], z["s_m"], z["node_u_m"], z["head_m"])
