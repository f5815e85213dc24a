"""A stationary Gaussian process from its one-sided PSD, as a sum of harmonics.

`harmonics(band, at, psd, n, seed)` draws one harmonic in each of n equal bins of the
band [f_lo, f_hi] (its frequency uniform within the bin, so the sum does not repeat),
amplitude sqrt(2 S(f) df) with S interpolated log-log in the table (at, psd), and a
uniform phase; all from the seed. The sum's variance is the midpoint rule of the
integral of S over the band. The independent variable is whatever the table's is: time
(the base's motion, excitation.py, f in Hz) or distance along the track (the contact
wire's height irregularity, catenary/line_parts.py, f in cycles per metre).

>>> a, f, phase = harmonics((0.5, 2.0), (0.5, 2.0), (1e-4, 1e-4), 50, seed=1)
>>> len(a), round(float((a ** 2 / 2).sum()), 6)  # the variance: 1e-4 * 1.5
(50, 0.00015)
"""
from __future__ import annotations

import numpy as np


def harmonics(band: tuple[float, float], at, psd, n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Amplitudes, frequencies and phases [rad] (n,) of the process (module docstring);
    band (f_lo, f_hi), the PSD psd tabulated at frequencies `at` (increasing, positive)."""
    f_lo, f_hi = band
    rng = np.random.default_rng(seed)
    df = (f_hi - f_lo) / n
    f = f_lo + df * (np.arange(n) + rng.uniform(size=n))
    S = np.exp(np.interp(np.log(f), np.log(at), np.log(psd)))
    return np.sqrt(2.0 * S * df), f, rng.uniform(0.0, 2 * np.pi, n)


def sample(amplitude: np.ndarray, frequency: np.ndarray, phase: np.ndarray, x) -> np.ndarray:
    """The sum of the harmonics sum_i a_i cos(2 pi f_i x + phase_i) at x (any shape)."""
    x = np.asarray(x, float)
    return np.cos(2 * np.pi * x[..., None] * frequency + phase) @ amplitude
