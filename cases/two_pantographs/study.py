"""Two raised pantographs: the trailing one's contact quality against their spacing.

    python cases/two_pantographs/study.py [--quick] [--out DIR] [--figure FILE]

1. plans a sweep of cases/two_pantographs/straight_200m.toml over the trailing
   pantograph's offset, 50-250 m in 25 m steps at 300 km/h, plus 85 m at 250 km/h (the
   TSI spacing for 120-250 km/h), 400 m (far behind) and the one-pantograph straight
   case at the same step and window (the reference: a pantograph alone);
2. runs it on both cores (pantoexu.sweep, one Dask worker per core);
3. prints, per spacing, the trailing and the leading pantograph's sigma, F_max and
   contact loss in 660-770 m, and what a wave-arrival estimate predicts (below);
4. writes the figure (default notes/figures/two_pantographs/spacing.png).

The wave-arrival estimate. The leading pantograph excites the wires periodically in its
position, with the span L (the steady arms' stiffness) and the dropper spacing. A wave
it sends backwards travels at c relative to the ground and meets the trailing pantograph
(D behind) after D / (c + v), at a point c D / (c + v) behind where it was sent. It
arrives in phase with the trailing pantograph's own excitation by the same span when
c D / ((c + v) L) is a whole number, D_n = n L (c + v) / c, and in counter-phase half-way
between. With c = sqrt(T / rho) of the contact wire (127.7 m/s) or the messenger
(122.3 m/s) and v = 83.3 m/s: in phase at about 91, 182, 273 m, against at 45, 136, 227 m.
The simulated trailing pantograph runs smoothest near the in-phase spacings and worst
near the counter-phase ones (notes/validation.md has the table and the figure).

--quick runs the 4-span test line with two spacings (a minute), for the test suite.
The full study is 12 runs of ~20 s each on two cores: about 3 minutes.
"""
import json
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
OFFSETS_M = tuple(range(50, 251, 25))


def plan(quick: bool):
    """The sweep's jobs: the train at every spacing (and 85 m at 250 km/h), and one
    pantograph alone; quick: the 4-span test line at two spacings and alone."""
    from pantoexu.sweep import Variation, plan_sweep

    if quick:
        train = ROOT / "tests" / "data" / "short_straight.toml"
        jobs = plan_sweep([train], [Variation("pantographs.1.offset_m", (40.0, 50.0))], pantograph_offsets_m=[0, 40])
        alone = plan_sweep([train], [])
        return jobs + alone
    train = HERE / "straight_200m.toml"
    jobs = plan_sweep([train], [Variation("pantographs.1.offset_m", tuple(float(o) for o in OFFSETS_M) + (400.0,))])
    jobs += plan_sweep([train], [Variation("pantographs.1.offset_m", (85.0,)), Variation("run.speed_kmh", (250.0,))])
    alone = plan_sweep([ROOT / "cases" / "curve_insertion" / "straight.toml"], [])
    return jobs + alone


def run(quick: bool, out: Path):
    from pantoexu.sweep import RunOptions, run_sweep

    jobs = plan(quick)
    options = RunOptions("exudyn", None if quick else 0.0014, (1, 1) if quick else (2, 3))
    res = run_sweep(jobs, out, workers=2, options=options)
    rows = [r for r in res["rows"] if r["status"] == "ok"]
    if len(rows) != len(jobs):
        bad = [r for r in res["rows"] if r["status"] != "ok"]
        raise SystemExit(f"{len(jobs) - len(rows)} run(s) did not finish: {bad[0]['message'] if bad else ''}")
    return rows, res


def arrival_estimate(c: float, v: float, L: float, offsets) -> np.ndarray:
    """The phase c D / ((c + v) L) of the leading pantograph's backward wave at the
    trailing one, in spans (whole: in phase with its own excitation)."""
    return c * np.asarray(offsets, float) / ((c + v) * L)


def table(rows):
    """Per job: speed, offset, and each pantograph's sigma, F_max, loss."""
    out = []
    for r in rows:
        s = r["summary"]
        pants = s["pantographs"]
        offset = pants[-1]["offset_m"] if len(pants) > 1 else None
        out.append({"job": r["name"], "speed_kmh": s["speed_kmh"], "offset_m": offset,
                    "pantographs": [{k: p[k] for k in ("offset_m", "contact_loss_percent")}
                                    | {"std_N": p["contact_force_N"]["std"], "max_N": p["contact_force_N"]["max"],
                                       "mean_N": p["contact_force_N"]["mean"]} for p in pants]})
    return out


def report(entries, c_cw: float, c_mw: float, v: float, L: float) -> None:
    alone = next((e for e in entries if e["offset_m"] is None), None)
    if alone is not None:
        a = alone["pantographs"][0]
        print(f"one pantograph alone: sigma {a['std_N']:.1f} N, F_max {a['max_N']:.1f} N, "
              f"loss {a['contact_loss_percent']:.2f} %")
    print(f"{'speed':>6s} {'D [m]':>6s} | {'trailing: sigma':>15s} {'F_max':>6s} {'loss %':>6s} | "
          f"{'leading: sigma':>14s} {'F_max':>6s} | {'phase CW':>8s} {'MW':>5s} [spans]")
    for e in sorted((e for e in entries if e["offset_m"] is not None), key=lambda e: (e["speed_kmh"], e["offset_m"])):
        lead, trail = e["pantographs"][0], e["pantographs"][-1]
        vv = e["speed_kmh"] / 3.6
        ph_cw = arrival_estimate(c_cw, vv, L, [e["offset_m"]])[0]
        ph_mw = arrival_estimate(c_mw, vv, L, [e["offset_m"]])[0]
        print(f"{e['speed_kmh']:6.0f} {e['offset_m']:6.0f} | {trail['std_N']:15.1f} {trail['max_N']:6.1f} "
              f"{trail['contact_loss_percent']:6.2f} | {lead['std_N']:14.1f} {lead['max_N']:6.1f} | "
              f"{ph_cw:8.2f} {ph_mw:5.2f}")


def figure(entries, c_cw: float, v: float, L: float, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    main = sorted((e for e in entries if e["offset_m"] is not None and e["speed_kmh"] == v * 3.6
                   and e["offset_m"] <= max(OFFSETS_M)), key=lambda e: e["offset_m"])
    if not main:
        return
    D = np.array([e["offset_m"] for e in main])
    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for i, (key, label) in enumerate((("std_N", "sigma [N]"), ("max_N", "F_max [N]"),
                                      ("contact_loss_percent", "contact loss [%]"))):
        ax[i].plot(D, [e["pantographs"][-1][key] for e in main], "o-", color="C3", label="trailing pantograph")
        ax[i].plot(D, [e["pantographs"][0][key] for e in main], "s--", color="C0", ms=4, label="leading pantograph")
        alone = next((e for e in entries if e["offset_m"] is None), None)
        if alone is not None:
            ax[i].axhline(alone["pantographs"][0][key], color="0.5", lw=0.8, ls=":", label="one pantograph alone")
        other = [e for e in entries if e["offset_m"] is not None and e["speed_kmh"] != v * 3.6]
        for e in other:
            ax[i].plot(e["offset_m"], e["pantographs"][-1][key], "^", color="C2",
                       label=f"trailing, {e['speed_kmh']:.0f} km/h" if i == 0 else None)
        ax[i].set_ylabel(label)
    lo, hi = ax[0].get_ylim()
    for n in range(1, 4):  # in phase with the trailing pantograph's own span excitation
        for a in ax:
            a.axvline(n * L * (c_cw + v) / c_cw, color="C1", lw=0.8, alpha=0.6)
            a.axvline((n - 0.5) * L * (c_cw + v) / c_cw, color="C1", lw=0.8, ls="--", alpha=0.6)
    ax[0].legend(fontsize=8)
    ax[0].set_title("two pantographs, 22 spans of 55 m, 300 km/h, 660-770 m; orange: the wave-arrival "
                    "estimate\n(solid: the leading pantograph's backward wave in phase, dashed: against)", fontsize=9)
    ax[-1].set_xlabel("spacing D (trailing pantograph's offset) [m]")
    ax[-1].set_xlim(D.min() - 10, D.max() + 10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None):
    from pantoexu.case import load_case, wave_speed_mps

    args = sys.argv[1:] if argv is None else argv
    quick = "--quick" in args
    out = Path(args[args.index("--out") + 1]) if "--out" in args else Path("out") / "two_pantographs"
    fig_path = Path(args[args.index("--figure") + 1]) if "--figure" in args else \
        ROOT / "notes" / "figures" / "two_pantographs" / "spacing.png"
    rows, res = run(quick, out)
    case = load_case(ROOT / "tests" / "data" / "short_straight.toml" if quick else HERE / "straight_200m.toml")
    c_cw = wave_speed_mps(case)
    mw = case.catenary.messenger_wire
    c_mw = math.sqrt(mw.tension_N / mw.mass_kg_per_m)
    v = case.run.speed_kmh / 3.6
    L = float(np.median(case.catenary.span_lengths_m))
    entries = table(rows)
    report(entries, c_cw, c_mw, v, L)
    print(f"{len(rows)} runs: {res['simulated_time_s']:.0f} s simulated in {res['wall_time_s']:.0f} s on 2 processes")
    (out / "spacing_study.json").write_text(json.dumps(entries, indent=1))
    if not quick:
        figure(entries, c_cw, v, L, fig_path)
        print(f"wrote {fig_path}")
    return entries


if __name__ == "__main__":
    main()
