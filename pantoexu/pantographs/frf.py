"""A pantograph's frequency response as a table and a file (EN 50318 asks that a model
reproduce the measured one): the head's receptance X/F [m/N] and apparent mass
F/a = -1 / (w^2 X) [kg], base fixed, for a harmonic force on the head.

A response file is CSV with a column f_hz [Hz] and the response in one of four pairs of
columns: receptance_re_m_per_N and receptance_im_m_per_N, receptance_abs_m_per_N and
receptance_phase_deg, apparent_mass_re_kg and apparent_mass_im_kg, or apparent_mass_abs_kg
and apparent_mass_phase_deg. `pantoexu pantograph frf` writes all of them.

>>> import numpy as np
>>> from pantoexu.pantographs import LumpedChain
>>> p = LumpedChain(np.array([10.0]), np.array([4000.0]), np.array([0.0]), 100.0, 198.1, 1.2, 4.05)
>>> f = np.array([1.0, 100.0])
>>> H = p.frequency_response(f)
>>> bool(abs(H[0].real - 1 / (4000.0 - (2 * np.pi) ** 2 * 10.0)) < 1e-12), round(float(apparent_mass(f, H)[1].real), 2)
(True, 9.99)
"""
from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

COLUMNS = ("f_hz", "receptance_re_m_per_N", "receptance_im_m_per_N", "receptance_abs_m_per_N",
           "receptance_phase_deg", "apparent_mass_re_kg", "apparent_mass_im_kg", "apparent_mass_abs_kg",
           "apparent_mass_phase_deg")
# the pairs of columns a response may be given by, and how each becomes the receptance
PAIRS = (("receptance_re_m_per_N", "receptance_im_m_per_N"), ("receptance_abs_m_per_N", "receptance_phase_deg"),
         ("apparent_mass_re_kg", "apparent_mass_im_kg"), ("apparent_mass_abs_kg", "apparent_mass_phase_deg"))
DEFAULT_BAND_HZ = (0.1, 20.0)


class ResponseFileError(ValueError):
    """A file that is not a frequency response: one line (exit code 2)."""


@dataclass(frozen=True)
class Response:
    """A frequency response: f_hz (F,) [Hz] and the head's receptance (F,) complex [m/N]."""

    f_hz: np.ndarray
    receptance: np.ndarray


def apparent_mass(f_hz: np.ndarray, receptance: np.ndarray) -> np.ndarray:
    """F / a = -1 / (w^2 X) [kg]."""
    w = 2 * np.pi * np.asarray(f_hz, float)
    return -1.0 / (w**2 * receptance)


def response_of(pantograph, band_hz=DEFAULT_BAND_HZ, points: int = 400) -> Response:
    """The pantograph's head response on a logarithmic grid over band_hz."""
    f = np.geomspace(band_hz[0], band_hz[1], points)
    return Response(f, pantograph.frequency_response(f))


def response_text(r: Response) -> str:
    """The response as CSV, every column of COLUMNS."""
    m = apparent_mass(r.f_hz, r.receptance)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for f, x, a in zip(r.f_hz, r.receptance, m):
        w.writerow([f"{f:.12g}", f"{x.real:.9g}", f"{x.imag:.9g}", f"{abs(x):.9g}", f"{math.degrees(np.angle(x)):.6g}",
                    f"{a.real:.9g}", f"{a.imag:.9g}", f"{abs(a):.9g}", f"{math.degrees(np.angle(a)):.6g}"])
    return buf.getvalue()


def read_response(path: str | Path) -> Response:
    """A response file (the module docstring); ResponseFileError, one line, if it is not one."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ResponseFileError(f"{path}: cannot be read as a CSV text file ({type(e).__name__})") from None
    rows = list(csv.reader(io.StringIO(text)))
    if not rows or "f_hz" not in rows[0]:
        raise ResponseFileError(f"{path}: not a frequency response: its first line must name the columns, f_hz "
                                f"and one of {', '.join(' + '.join(p) for p in PAIRS)}")
    head = rows[0]
    pair = next((p for p in PAIRS if all(c in head for c in p)), None)
    if pair is None:
        raise ResponseFileError(f"{path}: no response columns; give one of {', '.join(' + '.join(p) for p in PAIRS)}")
    try:
        table = np.array([[float(row[head.index(c)]) for c in ("f_hz", *pair)] for row in rows[1:] if row])
    except (ValueError, IndexError):
        raise ResponseFileError(f"{path}: every row needs a number in f_hz, {pair[0]} and {pair[1]}") from None
    if len(table) < 10 or not np.all(np.isfinite(table)):
        raise ResponseFileError(f"{path}: {len(table)} rows; a response needs at least 10 finite ones")
    f, a, b = table.T
    if np.any(f <= 0) or np.any(np.diff(f) <= 0):
        raise ResponseFileError(f"{path}: f_hz must be positive and increase strictly")
    value = a + 1j * b if pair[0].endswith(("_re_m_per_N", "_re_kg")) else a * np.exp(1j * np.radians(b))
    if not np.all(np.abs(value) > 0):
        raise ResponseFileError(f"{path}: a response of zero at some frequency")
    receptance = value if pair[0].startswith("receptance") else -1.0 / ((2 * np.pi * f) ** 2 * value)
    return Response(f, receptance)
