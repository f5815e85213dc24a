"""The turbulent part of a crosswind along the line: a Gaussian field u(x, t) [m/s] with a
target along-wind spectrum at every point and Davenport's coherence between points.

Spectral representation: at frequencies f_m = m df the field is a sum of harmonics,
u(x_j, t) = sum_m sqrt(2 S(f_m) df) Re[c_jm exp(2 pi i f_m t)], with complex standard
normal amplitudes c_jm (E |c|^2 = 1). Along equally spaced points the coherence
exp(-C f dx / U) is exactly that of a first-order autoregression in space,
c_jm = r_m c_(j-1)m + sqrt(1 - r_m^2) e_jm with r_m = exp(-C f_m dx / U): O(points x
frequencies), no Cholesky factor of a coherence matrix per frequency. The time series of
each point is one inverse FFT.

Spectra (one-sided, integrating to sigma^2 = (I U)^2), L the integral length scale:
- Kaimal: f S(f) / sigma^2 = 4 f L/U / (1 + 6 f L/U)^(5/3);
- von Karman: f S(f) / sigma^2 = 4 f L/U / (1 + 70.8 (f L/U)^2)^(5/6).

This module makes the field; loading the wires with its drag (and the aerodynamic
damping of the wires' own velocity) is not wired into the dynamic models yet.

>>> import numpy as np
>>> field = turbulent_field(n_points=4, dx_m=10.0, duration_s=60.0, dt_s=0.1, mean_m_per_s=25.0,
...                         intensity=0.15, length_m=100.0, seed=1)
>>> field.u.shape, bool(abs(field.u.std() / (0.15 * 25.0) - 1) < 0.5)
((4, 600), True)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .case.schema import SPECTRA  # the names a case may give


def spectrum(f_hz, mean_m_per_s: float, intensity: float, length_m: float, kind: str = "kaimal") -> np.ndarray:
    """One-sided along-wind spectrum S(f) [(m/s)^2/Hz] at f_hz (> 0)."""
    f = np.asarray(f_hz, float)
    sigma2 = (intensity * mean_m_per_s) ** 2
    n = f * length_m / mean_m_per_s
    if kind == "kaimal":
        return sigma2 * 4.0 * (length_m / mean_m_per_s) / (1.0 + 6.0 * n) ** (5.0 / 3.0)
    if kind == "von_karman":
        return sigma2 * 4.0 * (length_m / mean_m_per_s) / (1.0 + 70.8 * n * n) ** (5.0 / 6.0)
    raise ValueError(f"spectrum {kind!r}; allowed: {', '.join(SPECTRA)}")


def coherence(dx_m, f_hz, mean_m_per_s: float, decay: float) -> np.ndarray:
    """Davenport's coherence exp(-decay f dx / U) between points dx_m apart."""
    return np.exp(-decay * np.asarray(f_hz, float) * np.asarray(dx_m, float) / mean_m_per_s)


@dataclass(frozen=True)
class TurbulentField:
    """u (points, steps) [m/s]: the fluctuation about the mean at x_m (points,) [m] and
    t_s (steps,) [s]."""

    x_m: np.ndarray
    t_s: np.ndarray
    u: np.ndarray


def turbulent_field(n_points: int, dx_m: float, duration_s: float, dt_s: float, mean_m_per_s: float,
                    intensity: float, length_m: float, decay: float = 8.0, kind: str = "kaimal",
                    seed: int = 0) -> TurbulentField:
    """The field at n_points points dx_m apart over duration_s at steps of dt_s,
    reproducible from `seed` (the module docstring). Periodic over duration_s."""
    n_t = int(round(duration_s / dt_s))
    df = 1.0 / (n_t * dt_s)
    f = np.arange(1, n_t // 2) * df  # the harmonics below the Nyquist frequency (the mean excluded)
    amp = np.sqrt(2.0 * spectrum(f, mean_m_per_s, intensity, length_m, kind) * df)
    r = coherence(dx_m, f, mean_m_per_s, decay)
    rng = np.random.default_rng(seed)
    noise = (rng.standard_normal((n_points, len(f))) + 1j * rng.standard_normal((n_points, len(f)))) / np.sqrt(2.0)
    c = np.empty_like(noise)
    c[0] = noise[0]
    for j in range(1, n_points):
        c[j] = r * c[j - 1] + np.sqrt(1.0 - r * r) * noise[j]
    X = np.zeros((n_points, n_t), complex)
    X[:, 1:len(f) + 1] = amp * c
    u = np.real(np.fft.ifft(X, axis=1)) * n_t
    return TurbulentField(np.arange(n_points) * dx_m, np.arange(n_t) * dt_s, u)
