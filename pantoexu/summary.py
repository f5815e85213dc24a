"""The run summary: contact-quality statistics of one window of a run, as typed data.

`results.statistics(run)` makes it; `Summary.to_json()` gives exactly the content of a
run folder's summary.json (a public format: its keys do not change), and
`Summary.from_json` reads one back.

Units: forces in N, lengths in m, speed in km/h, times in s.

>>> s = Summary.from_json({"case": "c", "solver": "exudyn", "speed_kmh": 300.0, "dt_s": 0.001,
...     "dofs": 10, "uplift_force_N": 163.0, "window_m": [660.0, 770.0],
...     "contact_force_N": {"mean": 157.3, "std": 39.3, "max": 257.6, "min": 94.9,
...                         "amplitude": 162.7, "stat_max": 275.2, "stat_min": 39.4},
...     "contact_loss_percent": 0.3, "steady_arm_uplift_m": [{"pole_s_m": 715.0, "uplift_m": 0.045}],
...     "strip_sweep_m": {"min": -0.2, "max": 0.2},
...     "limits": {"fmax_N": 350.0, "fmax_ok": True, "std_max_N": 47.19, "std_ok": True},
...     "simulated_time_s": 14.47, "wall_time_s": 30.0})
>>> s.contact_force_N.mean, s.max_uplift_m, s.limits.fmax_ok
(157.3, 0.045, True)
>>> Summary.from_json(s.to_json()) == s
True
"""
from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class ForceStatistics:
    """The filtered contact force in the window [N]: mean F_m, standard deviation sigma,
    max, min, amplitude max - min, statistical max F_m + 3 sigma and min F_m - 3 sigma."""

    mean: float
    std: float
    max: float
    min: float
    amplitude: float
    stat_max: float
    stat_min: float


@dataclass(frozen=True)
class ArmUplift:
    """The largest vertical displacement [m] of the contact wire at the steady arm of the
    pole at pole_s_m [m], relative to its static position, over the run."""

    pole_s_m: float
    uplift_m: float


@dataclass(frozen=True)
class StripSweep:
    """The range of the contact point's lateral position on the strip [m] (left +)."""

    min: float
    max: float


@dataclass(frozen=True)
class Limits:
    """EN 50367's checks: F_max <= fmax_N, sigma <= std_max_N (0.3 F_m)."""

    fmax_N: float
    fmax_ok: bool
    std_max_N: float
    std_ok: bool


@dataclass(frozen=True)
class PantographSummary:
    """One pantograph of a train in the window, as it passes it: offset_m [m] behind the
    leading one, its static uplift [N], its contact force statistics, contact loss [%], the steady-arm uplift as
    it passes each arm (the largest while it is within half a span of the arm), its
    strip sweep and the EN 50367 checks."""

    offset_m: float
    uplift_force_N: float
    contact_force_N: ForceStatistics
    contact_loss_percent: float
    steady_arm_uplift_m: tuple[ArmUplift, ...]
    strip_sweep_m: StripSweep
    limits: Limits
    window_covered: bool = True  # False: the run covers only part of the window (the figures are partial)

    def to_json(self) -> dict:
        d = asdict(self)
        d["steady_arm_uplift_m"] = [asdict(a) for a in self.steady_arm_uplift_m]
        return d

    @classmethod
    def from_json(cls, d: dict) -> "PantographSummary":
        return cls(float(d["offset_m"]), float(d["uplift_force_N"]), ForceStatistics(**d["contact_force_N"]), float(d["contact_loss_percent"]),
                   tuple(ArmUplift(**a) for a in d["steady_arm_uplift_m"]), StripSweep(**d["strip_sweep_m"]),
                   Limits(**d["limits"]), bool(d.get("window_covered", True)))


@dataclass(frozen=True)
class Summary:
    """The statistics of one run in one window (method.md 10), and what the run was.

    The top-level statistics are the leading pantograph's; the steady-arm uplift is the
    largest over the passage (of every pantograph). `pantographs`: each pantograph's own
    (PantographSummary), the leading one first (empty when read from an older summary)."""

    case: str
    solver: str
    speed_kmh: float
    dt_s: float
    dofs: int
    uplift_force_N: float
    window_m: tuple[float, float]
    contact_force_N: ForceStatistics
    contact_loss_percent: float
    steady_arm_uplift_m: tuple[ArmUplift, ...]
    strip_sweep_m: StripSweep
    limits: Limits
    simulated_time_s: float
    wall_time_s: float
    pantographs: tuple[PantographSummary, ...] = ()
    # False: the run covers only part of the window (of some pantograph): the figures are
    # of that part only (results.statistics warns)
    window_covered: bool = True

    @property
    def max_uplift_m(self) -> float | None:
        """The largest steady-arm uplift in the window [m] (None: no arm in it)."""
        return max((a.uplift_m for a in self.steady_arm_uplift_m), default=None)

    def to_json(self) -> dict:
        """summary.json's content (lists where JSON has no tuples)."""
        d = asdict(self)
        d["window_m"] = list(self.window_m)
        d["steady_arm_uplift_m"] = [asdict(a) for a in self.steady_arm_uplift_m]
        d["pantographs"] = [p.to_json() for p in self.pantographs]
        return d

    @classmethod
    def from_json(cls, d: dict) -> "Summary":
        """A Summary from summary.json's content (KeyError names a missing key)."""
        return cls(d["case"], d["solver"], float(d["speed_kmh"]), float(d["dt_s"]), int(d["dofs"]),
                   float(d["uplift_force_N"]), (float(d["window_m"][0]), float(d["window_m"][1])),
                   ForceStatistics(**d["contact_force_N"]), float(d["contact_loss_percent"]),
                   tuple(ArmUplift(**a) for a in d["steady_arm_uplift_m"]), StripSweep(**d["strip_sweep_m"]),
                   Limits(**d["limits"]), float(d["simulated_time_s"]), float(d["wall_time_s"]),
                   tuple(PantographSummary.from_json(p) for p in d.get("pantographs", [])),
                   bool(d.get("window_covered", True)))
