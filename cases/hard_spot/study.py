"""How sensitive is the hard spot at the steep steady arm to what the published data leave open?

    python cases/hard_spot/study.py [--quick] [--out DIR] [--samples N]

The R = 4000 m curve with stagger (+200, -200) (cases/curve_insertion/r4000.toml): the
inner-side arm at 715 m stands at ~64 deg, and the contact force's sigma, F_max, contact
loss and that arm's uplift in 660-770 m depend on inputs no publication fixes. This
study varies each one alone over its plausible range (the others at the case's values),
then all together in a joint Monte-Carlo over the same ranges (uniform; log-uniform for
the stiffnesses), as one Dask sweep on both cores (moving window (2, 3), dt = 1.4 ms):

    steady-arm length 0.8-1.5 m, steady-arm mass 0.5-2 kg, its clamp 0.1-0.4 kg,
    the arm's axial stiffness EA 1e5-1e7 N over its length (the stand-in for its
    support's compliance: the hinge is held fixed in every run, "rigid"; the support's
    own band is cases/hard_spot/support_band.toml), contact stiffness 50-200 kN/m,
    messenger-support stiffness 1e5-2e6 N/m, and the time step 1.0 / 1.4 ms.

It prints, per input, each statistic at the range's ends and the swing (largest minus
smallest), ranks the inputs by their swing, prints the joint band (5 / 50 / 95 %,
min, max), and writes notes/figures/hard_spot/sensitivity.png (or --figure FILE).
--quick: the 4-span curved test line, two inputs, two samples (for the tests).
"""
import json
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
# input -> (its label, case field, low, high, log-uniform in the joint study)
INPUTS = {
    "arm_length": ("steady-arm length [m]", "catenary.steady_arm.length_m", 0.8, 1.5, False),
    "arm_mass": ("steady-arm mass [kg]", "catenary.steady_arm.mass_kg", 0.5, 2.0, False),
    "arm_clamp": ("steady-arm clamp [kg]", "catenary.steady_arm.clamp_kg", 0.1, 0.4, False),
    "arm_EA": ("arm EA (support) [N]", "catenary.steady_arm.EA_N", 1e5, 1e7, True),
    "contact_stiffness": ("contact stiffness [N/m]", "contact.stiffness_N_per_m", 5e4, 2e5, True),
    "messenger_support": ("messenger support [N/m]", "catenary.messenger_support.stiffness_N_per_m", 1e5, 2e6, True),
    "time_step": ("time step [s]", "run.dt_s", 0.001, 0.0014, False),
}
STATS = (("std_N", "σ [N]"), ("max_N", "F_max [N]"), ("loss", "loss [%]"), ("uplift_mm", "inner uplift [mm]"))


def inputs_of(quick: bool) -> dict:
    return dict(list(INPUTS.items())[:2]) if quick else INPUTS


def variants(quick: bool, samples: int, seed: int = 3) -> list[dict]:
    """The plan: the case as it is, each input at its range's ends (named <input>_low,
    <input>_high), and the joint samples (joint00, ...)."""
    out = [{"name": "baseline"}]
    for key, (_, field, lo, hi, _) in inputs_of(quick).items():
        for end, v in (("low", lo), ("high", hi)):
            out.append({"name": f"{key}_{end}", field: v})
    rng = np.random.default_rng(seed)
    for k in range(samples):
        v = {"name": f"joint{k:02d}"}
        for _, field, lo, hi, log in inputs_of(quick).values():
            if field == "run.dt_s":
                continue  # the joint band is at the converged step
            x = math.exp(rng.uniform(math.log(lo), math.log(hi))) if log else rng.uniform(lo, hi)
            v[field] = float(f"{x:.4g}")
        out.append(v)
    return out


def statistics_of(row: dict, pole_m: float) -> dict:
    s = row["summary"]
    up = [a["uplift_m"] for a in s["steady_arm_uplift_m"] if abs(a["pole_s_m"] - pole_m) < 1.0]
    return {"std_N": s["contact_force_N"]["std"], "max_N": s["contact_force_N"]["max"],
            "loss": s["contact_loss_percent"], "uplift_mm": 1000 * up[0] if up else float("nan")}


def run(quick: bool, out: Path, samples: int) -> tuple[dict, dict]:
    """Run the plan as one sweep on two workers; returns the sweep's results and each
    variant's statistics by its name."""
    from pantoexu.sweep import RunOptions, plan_sweep, run_sweep

    case = ROOT / "tests" / "data" / "short_curve.toml" if quick else ROOT / "cases" / "curve_insertion" / "r4000.toml"
    plan = variants(quick, samples)
    for v in plan:
        v.setdefault("catenary.steady_arm.support_stiffness_N_per_m", "rigid")  # EA stands in for it
        if not quick:
            v.setdefault("run.dt_s", 0.0014)  # the converged step, but for the time step's own variant
    jobs = plan_sweep([case], [], variants=plan)
    res = run_sweep(jobs, out, workers=2, options=RunOptions(dynamic_spans=(1, 1) if quick else (2, 3)))
    bad = [r for r in res["rows"] if r["status"] != "ok"]
    if bad:
        raise SystemExit(f"{len(bad)} run(s) did not finish: {bad[0]['name']}: {bad[0]['message']}")
    pole = 55.0 if quick else 715.0
    return res, {v["name"]: statistics_of(r, pole) for v, r in zip(plan, res["rows"])}


def main(argv=None):
    args = sys.argv[1:] if argv is None else argv
    quick = "--quick" in args
    out = Path(args[args.index("--out") + 1]) if "--out" in args else Path("out") / "hard_spot"
    samples = int(args[args.index("--samples") + 1]) if "--samples" in args else (2 if quick else 24)
    fig = Path(args[args.index("--figure") + 1]) if "--figure" in args else \
        ROOT / "notes" / "figures" / "hard_spot" / "sensitivity.png"
    res, stats = run(quick, out, samples)
    base = stats["baseline"]
    print("baseline: " + ", ".join(f"{lab} {base[k]:.2f}" for k, lab in STATS))
    swings = {}
    for key, (label, _, lo, hi, _) in inputs_of(quick).items():
        lo_s, hi_s = stats[f"{key}_low"], stats[f"{key}_high"]
        swings[label] = {k: max(lo_s[k], hi_s[k], base[k]) - min(lo_s[k], hi_s[k], base[k]) for k, _ in STATS}
        print(f"{label:26s} {lo:g} -> {hi:g}: " + "; ".join(
            f"{lab} {lo_s[k]:.2f} / {base[k]:.2f} / {hi_s[k]:.2f} (swing {swings[label][k]:.2f})" for k, lab in STATS))
    for k, lab in STATS:
        order = sorted(swings, key=lambda n: -swings[n][k])
        print(f"by {lab}: " + ", ".join(f"{n} {swings[n][k]:.2f}" for n in order))
    joint = [v for n, v in stats.items() if n.startswith("joint")]
    band = {}
    for k, lab in STATS:
        x = np.array([j[k] for j in joint])
        band[k] = [float(v) for v in (np.percentile(x, 5), np.median(x), np.percentile(x, 95), x.min(), x.max())]
        print(f"joint {len(joint)} samples, {lab}: 5 % {band[k][0]:.2f}, median {band[k][1]:.2f}, "
              f"95 % {band[k][2]:.2f}, min {band[k][3]:.2f}, max {band[k][4]:.2f}")
    print(f"{len(res['rows'])} runs: {res['simulated_time_s']:.0f} s simulated in {res['wall_time_s']:.0f} s")
    result = {"baseline": base, "swings": swings, "joint_band": band, "stats": stats}
    (out / "sensitivity.json").write_text(json.dumps(result, indent=1))
    if not quick:
        figure(swings, base, band, fig)
        print(f"wrote {fig}")
    return result


def figure(swings, base, band, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(STATS), figsize=(14, 4), sharey=True)
    names = sorted(swings, key=lambda n: swings[n]["std_N"])
    for ax, (k, lab) in zip(axes, STATS):
        ax.barh(names, [swings[n][k] for n in names], color="C0")
        ax.set_xlabel(f"swing of {lab}")
        ax.set_title(f"baseline {base[k]:.1f}; joint 5-95 %: {band[k][0]:.1f}-{band[k][2]:.1f}", fontsize=8)
    fig.suptitle("R = 4000 m (+200, -200), 660-770 m: how much each input moves the hard spot over its range",
                 fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
