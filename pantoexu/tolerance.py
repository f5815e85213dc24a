"""Installation tolerances: Monte-Carlo samples of the line as built, and their statistics.

A tolerance is a field of the line as built (case.Installation), a distribution and its
two parameters in mm: `dropper_length` (per dropper: the unstressed length as cut),
`stagger` (per steady arm: its hinge off along the track's left normal), `height` (per
steady arm: its cantilever higher); `normal MEAN STD` or `uniform LOW HIGH`. Sample k
of seed S draws every dropper's or arm's error from numpy's generator seeded by (S, k),
so any sample can be made again alone, and its case.toml records the errors it ran with.

    pantoexu sweep CASE --tolerance dropper_length normal 0 5 --tolerance stagger normal 0 10 \\
                        --samples 32 --seed 1 --out DIR

>>> t = parse_tolerance("dropper_length", "normal", ["0", "5"])
>>> errors = sample([t], {"droppers": 4, "steady arms": 2}, seed=1, k=0)
>>> list(errors), len(errors["catenary.installation.dropper_length_errors_mm"])
(['catenary.installation.dropper_length_errors_mm'], 4)
>>> errors == sample([t], {"droppers": 4, "steady arms": 2}, seed=1, k=0)
True
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

# tolerance name -> (the case field it sets, what it has one value per)
FIELDS = {"dropper_length": ("catenary.installation.dropper_length_errors_mm", "droppers"),
          "stagger": ("catenary.installation.stagger_errors_mm", "steady arms"),
          "height": ("catenary.installation.height_errors_mm", "steady arms")}
DISTRIBUTIONS = ("normal", "uniform")
MAX_STD_MM = 30.0  # installation tolerances are millimetres (EN 50119: a few mm to +-30 mm)
STATISTICS = (("mean", "F_m [N]"), ("std", "σ [N]"), ("max", "F_max [N]"), ("min", "F_min [N]"),
              ("loss", "contact loss [%]"), ("uplift", "uplift [mm]"))


class ToleranceError(ValueError):
    """A --tolerance that cannot be sampled: one line (exit code 2)."""


@dataclass(frozen=True)
class Tolerance:
    """One installation tolerance: name (FIELDS), distribution, its parameters [mm]."""

    name: str
    distribution: str
    params: tuple[float, float]

    @property
    def field(self) -> str:
        return FIELDS[self.name][0]


def parse_tolerance(name: str, distribution: str, params) -> Tolerance:
    """A tolerance from the command line's words, checked (ToleranceError names what is wrong)."""
    what = f"--tolerance {name} {distribution} {' '.join(map(str, params))}"
    if name not in FIELDS:
        raise ToleranceError(f"{what}: unknown tolerance {name!r}; allowed: {', '.join(FIELDS)}")
    if distribution not in DISTRIBUTIONS:
        raise ToleranceError(f"{what}: unknown distribution {distribution!r}; allowed: {', '.join(DISTRIBUTIONS)}")
    try:
        a, b = (float(p) for p in params)
    except ValueError:
        raise ToleranceError(f"{what}: give two numbers in mm (normal: mean std; uniform: low high)") from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise ToleranceError(f"{what}: the parameters must be finite")
    if distribution == "normal" and not 0.0 < b <= MAX_STD_MM:
        raise ToleranceError(f"{what}: the standard deviation must be > 0 and <= {MAX_STD_MM:g} mm")
    if distribution == "uniform" and not (a < b and b - a <= 4 * MAX_STD_MM):
        raise ToleranceError(f"{what}: uniform needs low < high, at most {4 * MAX_STD_MM:g} mm apart")
    if abs(a) > MAX_STD_MM or (distribution == "uniform" and abs(b) > 2 * MAX_STD_MM):
        raise ToleranceError(f"{what}: a systematic error beyond {MAX_STD_MM:g} mm is a design change, not a tolerance")
    return Tolerance(name, distribution, (a, b))


def sample(tolerances, counts: dict, seed: int, k: int) -> dict[str, list[float]]:
    """Sample k's errors [mm] per case field (dotted path -> one value per dropper or
    steady arm), drawn in the order of `tolerances` from the generator seeded by (seed, k);
    counts: {"droppers": n, "steady arms": m} of the line. Rounded to 1 µm."""
    rng = np.random.default_rng([int(seed), int(k)])
    out = {}
    for t in tolerances:
        n = counts[FIELDS[t.name][1]]
        a, b = t.params
        x = rng.normal(a, b, n) if t.distribution == "normal" else rng.uniform(a, b, n)
        out[t.field] = [round(float(v), 3) for v in x]
    return out


# ------------------------------------------------------------------ the study's statistics

def sample_statistics(rows: list[dict]) -> dict[str, np.ndarray]:
    """Per statistic (STATISTICS), the values of the finished sample rows."""
    from .summary import Summary

    vals = {k: [] for k, _ in STATISTICS}
    for r in rows:
        s = Summary.from_json(r["summary"])
        cf = s.contact_force_N
        vals["mean"].append(cf.mean)
        vals["std"].append(cf.std)
        vals["max"].append(cf.max)
        vals["min"].append(cf.min)
        vals["loss"].append(s.contact_loss_percent)
        vals["uplift"].append(1000 * (s.max_uplift_m or 0.0))
    return {k: np.asarray(v, float) for k, v in vals.items()}


def breaks_a_limit(row: dict) -> bool:
    lim = row["summary"]["limits"]
    return not (lim["fmax_ok"] and lim["std_ok"])


def write_tolerance_report(rows: list[dict], out: Path) -> Path | None:
    """tolerance.md and tolerance.png in `out` for the sample rows of a sweep (rows with a
    "sample" index; the nominal run is the row with sample "nominal"): per statistic the
    nominal value, the 5th / 50th / 95th percentiles, min and max of the samples, the
    share of samples that break an EN 50367 limit, and histograms. None without samples."""
    from .output import atomic_save_figure, atomic_write_text

    samples = [r for r in rows if r.get("status") == "ok" and isinstance(r.get("sample"), int)]
    if not samples:
        return None
    nominal = next((r for r in rows if r.get("sample") == "nominal" and r.get("status") == "ok"), None)
    vals = sample_statistics(samples)
    nom = sample_statistics([nominal]) if nominal else None
    lines = ["# Installation tolerances\n",
             f"{len(samples)} samples" + (f" and the nominal line ({nominal['name']})" if nominal else "")
             + f"; {sum(breaks_a_limit(r) for r in samples)} of {len(samples)} "
             f"({100 * np.mean([breaks_a_limit(r) for r in samples]):.0f} %) break an EN 50367 limit "
             f"(F_max or σ).\n",
             "| statistic | nominal | 5 % | median | 95 % | min | max |", "|---|---|---|---|---|---|---|"]
    for key, label in STATISTICS:
        v = vals[key]
        p5, p50, p95 = np.percentile(v, [5, 50, 95])
        n = f"{nom[key][0]:.2f}" if nom else "–"
        lines.append(f"| {label} | {n} | {p5:.2f} | {p50:.2f} | {p95:.2f} | {v.min():.2f} | {v.max():.2f} |")
    lines.append("\n![tolerance.png](tolerance.png)\n")
    _histograms(vals, nom, out / "tolerance.png", atomic_save_figure)
    return atomic_write_text(out / "tolerance.md", "\n".join(lines) + "\n")


def _histograms(vals, nom, path, save) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(11, 6))
    for ax, (key, label) in zip(axes.ravel(), STATISTICS):
        ax.hist(vals[key], bins=max(5, min(20, len(vals[key]) // 2)), color="C0", alpha=0.8)
        if nom is not None:
            ax.axvline(nom[key][0], color="C3", lw=1.2, label="nominal")
        ax.set_xlabel(label)
        ax.set_ylabel("samples")
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    save(fig, path, dpi=110)
    plt.close(fig)
