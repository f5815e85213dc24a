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
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.signal import butter, sosfiltfilt

from .constants import FMAX_LIMIT_N, STD_LIMIT_FRACTION
from .output import atomic_write_bytes, atomic_write_json, atomic_write_text
from .passage import Run, Snapshots
from .summary import ArmUplift, ForceStatistics, Limits, PantographSummary, StripSweep, Summary



def filtered_force(run: Run) -> np.ndarray:
    """Zero-phase 4th-order Butterworth low-pass at run.filter_hz [N], of the record from
    where the pantograph is on the line (a train's pantograph entering later is NaN before:
    pantoexu.entering)."""
    fs = 1.0 / run.dt_s
    if run.filter_hz >= 0.5 * fs:
        raise ValueError(f"filter {run.filter_hz} Hz is above the Nyquist frequency {0.5 * fs:g} Hz")
    sos = butter(4, run.filter_hz, fs=fs, output="sos")
    on = np.flatnonzero(np.isfinite(run.force))
    if len(on) == len(run.force):
        return sosfiltfilt(sos, run.force)
    out = np.full(len(run.force), np.nan)
    if len(on) > 30:  # sosfiltfilt pads by ~15 samples each side
        out[on[0]:] = sosfiltfilt(sos, run.force[on[0]:])
    return out


def window_mask(run: Run) -> np.ndarray:
    a, b = run.window_m
    m = (run.s >= a) & (run.s <= b)
    if not m.any():
        raise ValueError(f"the run ({run.s[0]:.1f}..{run.s[-1]:.1f} m) does not cover the window {a}..{b} m")
    return m


def statistics(run: Run, window_m: tuple[float, float] | None = None) -> Summary:
    """The summary of a run in its window, or in `window_m` [m] (summary.Summary; its
    to_json() is summary.json): the leading pantograph's statistics, the steady-arm
    uplift over the whole passage, and each pantograph's own as it passes the window."""
    if window_m is not None:
        run = replace(run, window_m=(float(window_m[0]), float(window_m[1])),
                      followers=tuple(replace(f, window_m=(float(window_m[0]), float(window_m[1])))
                                      for f in run.followers))
    a, b = run.window_m
    arms = tuple(ArmUplift(float(s), float(np.max(run.arm_dz[:, i])))
                 for i, s in enumerate(run.arm_s_m) if a - 1e-6 <= s <= b + 1e-6)
    each = tuple(pantograph_statistics(p) for p in run.pantographs)
    lead = each[0]
    covered = all(p.window_covered for p in each)
    if not covered:
        parts = [f"pantograph {k} ({r.s[0]:.1f}..{r.s[-1]:.1f} m)" if len(each) > 1 else f"{r.s[0]:.1f}..{r.s[-1]:.1f} m"
                 for k, (r, p) in enumerate(zip(run.pantographs, each)) if not p.window_covered]
        warnings.warn(f"the run covers only part of the window {a:g}..{b:g} m ({', '.join(parts)}): its statistics "
                      f"are of that part (window_covered false)", PartialWindowWarning, stacklevel=2)
    return Summary(
        run.case, run.solver, float(run.speed_kmh), float(run.dt_s), int(run.dofs), float(run.uplift_force_N),
        (float(a), float(b)), lead.contact_force_N, lead.contact_loss_percent, arms, lead.strip_sweep_m, lead.limits,
        float(run.t[-1] - run.t[0]), float(run.wall_time_s), each, covered)


class PartialWindowWarning(UserWarning):
    """Statistics of a run that covers only part of its analysis window."""


def covers_window(run: Run) -> bool:
    """Whether the pantograph of `run` passes the whole window (to within half a step)."""
    a, b = run.window_m
    half_step = 0.5 * abs(float(run.s[1] - run.s[0])) if len(run.s) > 1 else 0.0
    return bool(run.s[0] <= a + half_step and run.s[-1] >= b - half_step)


def pantograph_statistics(run: Run) -> PantographSummary:
    """One pantograph's statistics in the run's window as it passes it (run: that
    pantograph's, Run.pantographs): the filtered force, the contact loss, the strip
    sweep, the limits and the steady-arm uplift while it passes each arm (passing_uplift)."""
    ff = filtered_force(run)
    w = window_mask(run)
    f = ff[w]
    mean, std = float(f.mean()), float(f.std())
    return PantographSummary(
        float(run.offset_m), float(run.uplift_force_N),
        ForceStatistics(mean, std, float(f.max()), float(f.min()), float(f.max() - f.min()), mean + 3 * std,
                        mean - 3 * std),
        float(100.0 * np.mean(run.force[w] <= 0.0)), passing_uplift(run),
        StripSweep(float(run.lateral[w].min()), float(run.lateral[w].max())),
        Limits(FMAX_LIMIT_N, bool(f.max() <= FMAX_LIMIT_N), STD_LIMIT_FRACTION * mean,
               bool(std <= STD_LIMIT_FRACTION * mean)), covers_window(run))


def passing_uplift(run: Run) -> tuple[ArmUplift, ...]:
    """The steady-arm uplift [m] as the pantograph of `run` passes each arm in the window:
    the largest displacement of the contact wire at the arm while the pantograph is
    between the middles of the spans on either side of it (half a span of the line's
    first or last arm). With one pantograph this is the uplift it causes; with a train,
    each pantograph's share at the arm rather than the largest over the passage."""
    a, b = run.window_m
    poles = np.unique(np.asarray(run.arm_s_m, float))
    mids = 0.5 * (poles[1:] + poles[:-1])
    half = np.diff(poles) / 2
    lo = np.concatenate([[poles[0] - half[0]], mids]) if len(poles) > 1 else poles - np.inf
    hi = np.concatenate([mids, [poles[-1] + half[-1]]]) if len(poles) > 1 else poles + np.inf
    out = []
    for i, s in enumerate(run.arm_s_m):
        if not a - 1e-6 <= s <= b + 1e-6:
            continue
        j = int(np.searchsorted(poles, s - 1e-6))
        passing = (run.s >= lo[j]) & (run.s <= hi[j])
        if passing.any():
            out.append(ArmUplift(float(s), float(np.max(run.arm_dz[passing, i]))))
    return tuple(out)


def time_series(run: Run) -> dict[str, np.ndarray]:
    """The run's time series as named columns, one value per recorded step (what
    contact_force.csv holds; `pandas.DataFrame(time_series(run))` makes a table of it):
    t_s [s], s_m [m] the pantograph's position, force_raw_N and force_filtered_N [N],
    strip_lateral_m [m] the contact point on the strip (left +), arm_<s>m_dz_m [m] the
    contact wire's vertical displacement at each steady arm, and with several contact
    wires (an overlap) wire<i>_force_raw_N [N], and with a head of several strips
    strip<j>_force_raw_N [N] (j = 0 the leading strip; force_raw_N is their sum). These are
    the leading pantograph's; a train's others follow as pantograph<k>_s_m, _force_raw_N,
    _force_filtered_N, _strip_lateral_m (and _wire<i>_force_raw_N, _strip<j>_force_raw_N),
    k = 1, 2, ... in order."""
    cols = {"t_s": run.t, "s_m": run.s, "force_raw_N": run.force, "force_filtered_N": filtered_force(run),
            "strip_lateral_m": run.lateral}
    cols.update({f"arm_{s:.0f}m_dz_m": run.arm_dz[:, i] for i, s in enumerate(run.arm_s_m)})
    if run.wire_force.shape[1] > 1:
        cols.update({f"wire{i}_force_raw_N": run.wire_force[:, i] for i in range(run.wire_force.shape[1])})
    if run.strip_force is not None:
        cols.update({f"strip{j}_force_raw_N": run.strip_force[:, j] for j in range(run.strip_force.shape[1])})
    for k, p in enumerate(run.followers, start=1):
        pre = f"pantograph{k}_"
        cols.update({pre + "s_m": p.s, pre + "force_raw_N": p.force, pre + "force_filtered_N": filtered_force(p),
                     pre + "strip_lateral_m": p.lateral})
        if p.wire_force.shape[1] > 1:
            cols.update({f"{pre}wire{i}_force_raw_N": p.wire_force[:, i] for i in range(p.wire_force.shape[1])})
        if p.strip_force is not None:
            cols.update({f"{pre}strip{j}_force_raw_N": p.strip_force[:, j] for j in range(p.strip_force.shape[1])})
    return cols


def time_series_csv(run: Run) -> str:
    """contact_force.csv: time_series(run), one row per step."""
    cols = time_series(run)
    buf = io.StringIO()
    np.savetxt(buf, np.column_stack(list(cols.values())), delimiter=",", header=",".join(cols), comments="",
               fmt="%.9g")
    return buf.getvalue()


def write_run(run: Run, out: str | Path, windows=()) -> Summary:
    """contact_force.csv, contact_force.png, windows.json (if further named `windows`
    ((name, (start, end)), ...) are given), snapshots.npz (if the run kept snapshots)
    and, last, summary.json in `out`."""
    from .plots import plot_contact_force

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    summary = statistics(run)
    atomic_write_text(out / "contact_force.csv", time_series_csv(run))
    plot_contact_force(run, [filtered_force(p) for p in run.pantographs], summary, out / "contact_force.png")
    if windows:
        atomic_write_json(out / "windows.json", {name: statistics(run, w).to_json() for name, w in windows})
    if run.snapshots is not None:
        atomic_write_bytes(out / "snapshots.npz", snapshots_npz(run.snapshots))
    atomic_write_json(out / "summary.json", summary.to_json())
    return summary


# every file a run writes into its folder (runner.run_case, write_run; a sweep adds
# job.json), summary.json first
RUN_FILES = ("summary.json", "statics.json", "case.toml", "contact_force.csv", "contact_force.png",
             "windows.json", "snapshots.npz", "job.json")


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
