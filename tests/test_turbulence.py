"""The turbulent wind field against its target spectrum, variance and coherence."""
import numpy as np
import pytest
from scipy.signal import csd, welch

from pantoexu.turbulence import coherence, spectrum, turbulent_field

U, I, L, C = 25.0, 0.15, 100.0, 8.0


@pytest.mark.parametrize("kind", ["kaimal", "von_karman"])
def test_the_field_has_its_spectrum_variance_and_coherence(kind):
    """Eight independent half-hours at 10 Hz at 6 points 10 m apart: the variance is the
    target's sum over the harmonics made (the spectrum's integral up to the Nyquist
    frequency) within 6 %, and within 10 % of (I U)^2; the Welch spectrum follows the
    target within 15 % in octave bands from 0.02 to 1.28 Hz; the coherence (real part of
    the normalised cross-spectrum) of points 10 and 30 m apart follows exp(-C f dx / U)
    within 0.04 in the same bands. (One realisation alone scatters by ~10 % in variance: the spectrum's energy lies
    in a few hundred harmonics with random amplitudes.)"""
    fs, nper = 10.0, 2048
    fields = [turbulent_field(6, 10.0, 1800.0, 0.1, U, I, L, C, kind, seed=seed).u for seed in range(8)]
    df = 1.0 / 1800.0
    made = np.sum(spectrum(np.arange(1, 9000) * df, U, I, L, kind) * df)
    var = np.mean([u.var() for u in fields])
    assert var == pytest.approx(made, rel=0.06) and var == pytest.approx((I * U) ** 2, rel=0.10)
    f, P = welch(np.concatenate(fields), fs=fs, nperseg=nper, axis=1)
    S = P.mean(axis=0)
    edges = 0.02 * 2.0 ** np.arange(7)
    for lo, hi in zip(edges[:-1], edges[1:]):
        band = (f >= lo) & (f < hi)
        assert S[band].mean() == pytest.approx(spectrum(f[band], U, I, L, kind).mean(), rel=0.15), (lo, hi)
    for lag in (1, 3):
        pairs = [(u[j], u[j + lag]) for u in fields for j in range(6 - lag)]
        num = np.mean([csd(a, b, fs=fs, nperseg=nper)[1] for a, b in pairs], axis=0)
        den = np.mean([np.sqrt(welch(a, fs=fs, nperseg=nper)[1] * welch(b, fs=fs, nperseg=nper)[1])
                       for a, b in pairs], axis=0)
        got = np.real(num) / den
        for lo, hi in zip(edges[:-1], edges[1:]):  # octave bands: single bins scatter by ~0.05
            band = (f >= lo) & (f < hi)
            assert got[band].mean() == pytest.approx(coherence(10.0 * lag, f[band], U, C).mean(), abs=0.04), (lag, lo)


def test_the_field_is_reproducible_from_its_seed():
    a = turbulent_field(3, 5.0, 100.0, 0.05, U, I, L, seed=3)
    b = turbulent_field(3, 5.0, 100.0, 0.05, U, I, L, seed=3)
    c = turbulent_field(3, 5.0, 100.0, 0.05, U, I, L, seed=4)
    assert np.array_equal(a.u, b.u) and not np.array_equal(a.u, c.u)


def test_the_spectra_integrate_to_the_variance():
    f = np.logspace(-5, 4, 200_000)
    for kind in ("kaimal", "von_karman"):
        assert np.trapezoid(spectrum(f, U, I, L, kind), f) == pytest.approx((I * U) ** 2, rel=0.01), kind
    with pytest.raises(ValueError, match="allowed: kaimal, von_karman"):
        spectrum(f, U, I, L, "davenport")
