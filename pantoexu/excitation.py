"""The car body's motion under the pantograph (method.md 12): the base's offsets from
the track frame, from the case's [base_excitation].

Three kinds of input, summed:

- sines (case.SineMotion), functions of the train's time t;
- a table (case.MotionTable) of lateral, vertical and roll offsets against the train's
  time or along the track (the pantograph's own position s), through a cubic spline
  (twice differentiable, as the base's velocity and acceleration need), held at its
  end values beyond its ends (case.check_case warns if it does not cover the line);
- a stationary Gaussian process from a one-sided PSD (case.MotionPSD): `harmonics`
  sines at one frequency in each of that many equal bins of the PSD's band (drawn
  uniformly within the bin, so the sum does not repeat), amplitude sqrt(2 S(f) df) with
  S interpolated log-log in the table, phases uniform; all from the PSD's seed
  (pantoexu.spectral). Its variance is the midpoint rule of the integral of S over the band.

Offsets: lateral [m] along eta_t, vertical [m] along zeta_t, roll [rad] about xi_t
(passage.base_pose applies them).

>>> from pantoexu.case import BaseExcitation, MotionPSD
>>> psd = MotionPSD("vertical", (0.5, 2.0), (1e-4, 1e-4), harmonics=50, seed=1)
>>> sines = psd_sines(psd)
>>> len(sines), round(sum(m.amplitude**2 / 2 for m in sines), 6)  # the variance: 1e-4 * 1.5 Hz
(50, 0.00015)
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.interpolate import CubicSpline

from .case import DIRECTIONS, BaseExcitation, MotionPSD, MotionTable, SineMotion
from .spectral import harmonics


@lru_cache(maxsize=64)
def psd_sines(psd: MotionPSD) -> tuple[SineMotion, ...]:
    """The sines that represent the PSD's process (module docstring; spectral.harmonics)."""
    band = (psd.frequency_hz[0], psd.frequency_hz[-1])
    amp, f, phase = harmonics(band, psd.frequency_hz, psd.psd, psd.harmonics, psd.seed)
    return tuple(SineMotion(psd.direction, float(a), float(x), float(p)) for a, x, p in zip(amp, f, phase))


def all_sines(exc: BaseExcitation) -> tuple[SineMotion, ...]:
    """The case's sines and those of its PSDs."""
    return exc.sines + tuple(m for psd in exc.psds for m in psd_sines(psd))


@lru_cache(maxsize=16)
def _table_splines(table: MotionTable) -> tuple[CubicSpline, ...]:
    x = np.asarray(table.x)
    return tuple(CubicSpline(x, np.asarray(v), bc_type="natural")
                 for v in (table.lateral_m, table.vertical_m, table.roll_rad))


def base_offset(exc: BaseExcitation, t, s=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The base's lateral [m], vertical [m] and roll [rad] offsets from the track frame at
    the train's times t [s] and, for a table along the track, the pantograph's positions
    s [m] (same shape as t)."""
    t = np.asarray(t, float)
    out = {d: np.zeros_like(t) for d in DIRECTIONS}
    for m in all_sines(exc):
        out[m.direction] = out[m.direction] + m.amplitude * np.sin(2 * np.pi * m.frequency_hz * t + m.phase_rad)
    if exc.table is not None:
        x = t if exc.table.axis == "time" else np.broadcast_to(np.asarray(s, float), t.shape)
        x = np.clip(x, exc.table.x[0], exc.table.x[-1])
        for d, spline in zip(DIRECTIONS, _table_splines(exc.table)):
            out[d] = out[d] + spline(x)
    return out["lateral"], out["vertical"], out["roll"]


def max_frequency_hz(exc: BaseExcitation, speed_mps: float) -> float:
    """The fastest content of the excitation [Hz] (0: none): the fastest sine or PSD
    harmonic, and a table's Nyquist frequency (half its finest sampling rate; along the
    track at the train's speed)."""
    f = [m.frequency_hz for m in all_sines(exc)]
    if exc.table is not None:
        step = float(np.min(np.diff(exc.table.x)))
        f.append(0.5 / step if exc.table.axis == "time" else 0.5 * speed_mps / step)
    return max(f, default=0.0)
