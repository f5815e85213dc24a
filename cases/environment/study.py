"""The catenary in wind and the pantograph on a bouncing car body (method.md 12).

    python cases/environment/study.py [--quick] [--out DIR]

Two bundled cases, cases/environment/straight_wind_25ms.toml (the 22-span straight
benchmark, wind across the track to its left) and r4000_wind.toml (R = 4000 m with
(+200, 0) stagger, wind towards the curve's outside), turbulence intensity 15 %:

1. statics against the mean wind 0-60 m/s: the largest mid-span blow-out, the contact
   wire's largest lateral distance from the track's centreline and the speed at which it
   reaches the strip's usable half-length (0.4 m), interpolated between the speeds;
2. dynamics against the mean wind 0-35 m/s with turbulence (and 30, 35 m/s steady, and
   35 m/s with four more realisations of the turbulence, seeds 2-5), and a 1 Hz
   car-body bounce of 20 mm on the straight case in calm air, as one Dask sweep on
   both cores (moving window (2, 3), dt = 1.4 ms, 660-770 m): F_m, sigma, F_max, F_min,
   contact loss, the contact point's sweep on the strip.

It prints both tables and writes DIR/environment.json and notes/figures/environment/wind.png
(DIR/wind.png with --quick). --quick: the 4-span test line, two speeds, no bounce.
"""
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
CASES = {"straight": HERE / "straight_wind_25ms.toml", "r4000": HERE / "r4000_wind.toml"}
STATIC_SPEEDS = (0.0, 10.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0, 55.0, 60.0)
DYNAMIC_SPEEDS = (0.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0)
BOUNCE = [{"direction": "vertical", "amplitude_m": 0.02, "frequency_hz": 1.0}]
SEEDS = (2, 3, 4, 5)  # the fastest wind again with these realisations (the cases' own is seed 1)


def wind_variant(speed: float, turbulent: bool = True) -> dict:
    name = f"U{speed:g}" + ("" if turbulent or speed == 0 else "_steady")
    v = {"name": name, "wind.mean_speed_m_per_s": speed}
    if speed == 0 or not turbulent:
        v["wind.turbulence_intensity"] = 0.0
    return v


def static_sweep(cases: dict, speeds) -> dict:
    """Per case: the speeds, each one's largest mid-span blow-out and largest lateral
    distance [m], and the speed [m/s] at which that distance reaches the usable half
    (None: not within the speeds)."""
    from pantoexu import initialise, load_case, vary
    out = {}
    for name, path in cases.items():
        base = load_case(path)
        half = base.wind.usable_half_length_m
        blow, lat = [], []
        for u in speeds:
            st = initialise(vary(base, {"wind.mean_speed_m_per_s": u, "wind.turbulence_intensity": 0.0}))
            blow.append(max((abs(b[2]) for b in st.wind_blowout_m), default=0.0))
            lat.append(st.max_lateral_m)  # None without wind
        out[name] = {"speeds": list(speeds), "blowout_m": blow, "max_lateral_m": lat,
                     "leaves_usable_strip_at_m_per_s": _crossing(speeds, lat, half), "usable_half_m": half}
    return out


def _crossing(x, y, level):
    pairs = [(a, b) for a, b in zip(x, y) if b is not None]
    for (x0, y0), (x1, y1) in zip(pairs, pairs[1:]):
        if y0 < level <= y1:
            return float(x0 + (level - y0) * (x1 - x0) / (y1 - y0))
    return None


def dynamic_sweep(cases: dict, speeds, bounce: bool, out: Path, quick: bool, seeds=()) -> dict:
    """The runs, as one sweep: every speed turbulent, the two fastest steady too, the
    fastest again with each of `seeds` (other realisations of the turbulence) and, with
    `bounce`, the calm straight case on a bouncing car body."""
    from pantoexu.sweep import RunOptions, plan_sweep, run_sweep
    variants = [wind_variant(u) for u in speeds] + [wind_variant(u, turbulent=False) for u in speeds[-2:] if u > 0]
    top = speeds[-1]
    variants += [dict(wind_variant(top), name=f"U{top:g}_seed{k}", **{"wind.seed": k}) for k in seeds]
    if not quick:
        for v in variants:
            v["run.dt_s"] = 0.0014
    jobs = plan_sweep(list(cases.values()), [], variants=variants)
    if bounce:
        extra = {"name": "bounce_1Hz_20mm", "wind.mean_speed_m_per_s": 0.0, "wind.turbulence_intensity": 0.0,
                 "run.dt_s": 0.0014, "base_excitation.sine": BOUNCE}
        jobs += plan_sweep([cases["straight"]], [], variants=[extra])
    res = run_sweep(jobs, out, workers=2, options=RunOptions(dynamic_spans=(1, 1) if quick else (2, 3)))
    bad = [r for r in res["rows"] if r["status"] != "ok"]
    if bad:
        raise SystemExit(f"{len(bad)} run(s) did not finish: {bad[0]['name']}: {bad[0]['message']}")
    rows = []
    for r in res["rows"]:
        s, o = r["summary"], dict(r["overrides"])
        f = s["contact_force_N"]
        rows.append({"case": Path(r["case_file"]).stem, "speed_m_per_s": float(o["wind.mean_speed_m_per_s"]),
                     "turbulent": o.get("wind.turbulence_intensity", 1.0) != 0.0,
                     "bounce": "bounce" in r["name"],  # (list-valued overrides are not in the row)
                     "seed": int(o.get("wind.seed", 1)),
                     "mean_N": f["mean"], "std_N": f["std"], "max_N": f["max"], "min_N": f["min"],
                     "loss_percent": s["contact_loss_percent"],
                     "sweep_m": [s["strip_sweep_m"]["min"], s["strip_sweep_m"]["max"]]})
    return {"rows": rows, "wall_time_s": res["wall_time_s"], "simulated_time_s": res["simulated_time_s"]}


def figure(static: dict, dynamic: dict, cases: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    for k, (name, st) in enumerate(static.items()):
        lat = [(u, x) for u, x in zip(st["speeds"], st["max_lateral_m"]) if x is not None]
        axes[0].plot([u for u, _ in lat], [1000 * x for _, x in lat], "o-", color=f"C{k}", label=name)
        axes[0].axhline(1000 * st["usable_half_m"], color="k", ls="--", lw=0.8)
        turb = sorted((r for r in dynamic["rows"] if r["case"] == Path(cases[name]).stem
                       and (r["turbulent"] or r["speed_m_per_s"] == 0) and not r["bounce"] and r["seed"] == 1),
                      key=lambda r: r["speed_m_per_s"])
        u = [r["speed_m_per_s"] for r in turb]
        axes[1].plot(u, [r["std_N"] for r in turb], "o-", color=f"C{k}", label=f"{name} sigma")
        axes[1].plot(u, [r["max_N"] for r in turb], "s--", color=f"C{k}", label=f"{name} F_max")
        axes[2].plot(u, [1000 * r["sweep_m"][0] for r in turb], "o-", color=f"C{k}", label=name)
        axes[2].plot(u, [1000 * r["sweep_m"][1] for r in turb], "o-", color=f"C{k}")
    axes[0].set(xlabel="mean wind [m/s]", ylabel="largest lateral distance, statics [mm]",
                title="the contact wire against the usable strip (dashed)")
    axes[1].set(xlabel="mean wind [m/s], turbulence 15 %", ylabel="[N]", title="contact force, 660-770 m")
    axes[1].axhline(350.0, color="k", ls="--", lw=0.8)
    axes[2].set(xlabel="mean wind [m/s], turbulence 15 %", ylabel="contact point on the strip [mm]",
                title="strip sweep (min, max)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    args = sys.argv[1:] if argv is None else argv
    quick = "--quick" in args
    out = Path(args[args.index("--out") + 1]) if "--out" in args else Path("out") / "environment"
    cases = {"straight": _quick_case(out)} if quick else CASES
    static = static_sweep(cases, (0.0, 25.0, 50.0) if quick else STATIC_SPEEDS)
    dynamic = dynamic_sweep(cases, (0.0, 25.0) if quick else DYNAMIC_SPEEDS, not quick, out / "runs", quick,
                            seeds=() if quick else SEEDS)
    for name, st in static.items():
        print(f"{name}: statics, mean wind " + "; ".join(
            f"{u:g} m/s: blow-out {1000 * b:.0f} mm, max lateral {1000 * x:.0f} mm"
            for u, b, x in zip(st["speeds"], st["blowout_m"], st["max_lateral_m"]) if x is not None))
        at = st["leaves_usable_strip_at_m_per_s"]
        print(f"  the wire reaches the usable half-length {1000 * st['usable_half_m']:.0f} mm at "
              + (f"{at:.1f} m/s" if at is not None else f"no speed up to {st['speeds'][-1]:g} m/s"))
    for r in dynamic["rows"]:
        print(f"{r['case']}, {_label(r)}: F_m {r['mean_N']:.1f} N, sigma {r['std_N']:.1f} N, max {r['max_N']:.1f} N, "
              f"min {r['min_N']:.1f} N, loss {r['loss_percent']:.2f} %, sweep {1000 * r['sweep_m'][0]:.0f} / "
              f"{1000 * r['sweep_m'][1]:.0f} mm")
    print(f"{len(dynamic['rows'])} runs: {dynamic['simulated_time_s']:.0f} s simulated in "
          f"{dynamic['wall_time_s']:.0f} s")
    result = {"statics": static, "dynamics": dynamic}
    out.mkdir(parents=True, exist_ok=True)
    (out / "environment.json").write_text(json.dumps(result, indent=1))
    fig = out / "wind.png" if quick else ROOT / "notes" / "figures" / "environment" / "wind.png"
    figure(static, dynamic, cases, fig)
    print(f"wrote {out / 'environment.json'}, {fig}")
    return result


def _label(row: dict) -> str:
    if row["bounce"]:
        return "bounce 1 Hz 20 mm"
    gusts = row["turbulent"] and row["speed_m_per_s"] > 0
    return f"{row['speed_m_per_s']:g} m/s" + (f" turbulent, seed {row['seed']}" if gusts else "")


def _quick_case(out: Path) -> Path:
    """The 4-span test line with the straight case's wind table, as a case file in `out`."""
    text = (ROOT / "tests" / "data" / "short_straight.toml").read_text()
    wind = (HERE / "straight_wind_25ms.toml").read_text().split("[wind]", 1)[1]
    out.mkdir(parents=True, exist_ok=True)
    path = out / "short_wind.toml"
    path.write_text(text.rstrip() + "\n\n[wind]" + wind)
    return path


if __name__ == "__main__":
    main()
