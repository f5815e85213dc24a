"""Identifying a lumped chain from a measured frequency response (method.md 13): the
masses, springs and dampers of n stages whose head receptance matches the measurement.

The fit minimises, over the logarithms of the 3 n parameters, the complex logarithm of
the ratio of the model's receptance to the measured one at every frequency (its real
part the relative error of the magnitude, its imaginary part the phase error), by scipy's
least squares from several starts: one from the response's own asymptotes (the static
compliance sum(1/k_i) at the lowest frequency, the head's mass -1/(w^2 X) at the highest)
and the rest drawn around them; the best is kept. A driving-point response determines a
chain uniquely (ladder synthesis), so the fit's parameters are the chain's where the
measurement covers its modes.

>>> import numpy as np
>>> from pantoexu.pantographs.frf import Response
>>> truth = chain_response(np.geomspace(0.1, 20, 200), [6.0, 9.0, 7.5], [160.0, 15500.0, 7000.0], [100.0, 0.1, 45.0])
>>> fit = fit_chain(Response(np.geomspace(0.1, 20, 200), truth), 3)
>>> [round(float(x), 1) for x in fit.masses_kg], fit.rms_error < 1e-6
([6.0, 9.0, 7.5], True)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from ..errors import SimulationError
from .frf import Response
from .lumped import LumpedChain

MAX_FIT_ERROR = 0.10  # a fit whose rms error (magnitude and phase, relative) exceeds this did not converge
# the parameters' search range: masses [kg], springs [N/m], dampers [N s/m]
BOUNDS = ((0.01, 1e3), (1.0, 1e8), (1e-4, 1e5))
STARTS = 24  # least-squares starts (the asymptotes' and random ones about them)


class FitError(SimulationError):
    """A fit that did not reach the measurement: one line (exit code 3)."""


@dataclass(frozen=True)
class ChainFit:
    """The identified chain from the base to the head [kg, N/m, N s/m], its rms error
    (relative magnitude and phase in radians, together) and how many starts reached it."""

    masses_kg: np.ndarray
    stiffness_N_per_m: np.ndarray
    damping_Ns_per_m: np.ndarray
    rms_error: float
    starts: int

    def stages(self) -> list[tuple[float, float, float]]:
        return [(float(m), float(k), float(c)) for m, k, c in zip(self.masses_kg, self.stiffness_N_per_m,
                                                                  self.damping_Ns_per_m)]


def chain_response(f_hz, masses, stiffness, damping) -> np.ndarray:
    """The head's receptance [m/N] of a chain (base fixed) at f_hz: the chain's own
    (LumpedChain.frequency_response)."""
    return LumpedChain.bare(masses, stiffness, damping).frequency_response(f_hz)


def fit_chain(response: Response, stages: int, seed: int = 0) -> ChainFit:
    """The n-stage chain whose head receptance fits `response` best (FitError if no
    start reaches an rms error below MAX_FIT_ERROR)."""
    f, H = response.f_hz, response.receptance
    n = int(stages)

    def residual(theta):
        m, k, c = np.split(np.exp(theta), 3)
        r = np.log(chain_response(f, m, k, c) / H)
        return np.concatenate([r.real, r.imag])

    rng = np.random.default_rng(seed)
    lo = np.log(np.repeat([b[0] for b in BOUNDS], n))
    hi = np.log(np.repeat([b[1] for b in BOUNDS], n))
    best, reached = None, 0
    for start in _starts(response, n, rng):
        res = least_squares(residual, np.clip(start, lo + 1e-9, hi - 1e-9), bounds=(lo, hi), method="trf",
                            max_nfev=400 * n)
        rms = float(np.sqrt(np.mean(res.fun**2)))
        reached += rms <= MAX_FIT_ERROR
        if best is None or rms < best[0]:
            best = (rms, res.x)
    rms, theta = best
    if rms > MAX_FIT_ERROR:
        raise FitError(f"the {n}-stage fit did not reach the response: rms error {100 * rms:.1f} % at best over "
                       f"{STARTS} starts (at most {100 * MAX_FIT_ERROR:g} %); try another number of stages")
    m, k, c = np.split(np.exp(theta), 3)
    return ChainFit(m, k, c, rms, reached)


def _starts(response: Response, n: int, rng) -> list[np.ndarray]:
    """Starting points in log parameters: the asymptotes' (static compliance, head mass),
    then STARTS - 1 drawn about them."""
    f, H = response.f_hz, response.receptance
    compliance = max(abs(H[0].real), 1e-9)
    head = max(-1.0 / ((2 * np.pi * f[-1]) ** 2 * H[-1].real), 0.1) if H[-1].real < 0 else 5.0
    k0 = np.full(n, n / compliance)  # springs in series giving the static compliance
    k0[1:] *= 30.0  # the frame's spring is the soft one
    base = np.log(np.concatenate([np.full(n, head), k0, np.full(n, 30.0)]))
    out = [base]
    for _ in range(STARTS - 1):
        out.append(base + rng.normal(0.0, [1.0] * n + [1.5] * n + [1.5] * n))
    return out
