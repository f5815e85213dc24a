"""The stitched catenary against the same line without its stitch wires and against the
benchmark catenary: the elasticity along a span, and the contact force at 250-350 km/h
with one pantograph and two 200 m apart (notes/validation.md, stitched catenary).

    python cases/stitched/study.py [--out DIR] [--figure FILE]
    python cases/stitched/study.py --quick     # the 4-span test line, stitched and not (the tests)

1. the statics and elasticity of cases/stitched/line.toml, of the same line without
   [catenary.stitch] and of cases/curve_insertion/straight.toml: per line the elasticity
   at mid-span and at a support, its largest and smallest, the non-uniformity (an inner
   span); a figure of e(s) over an inner span;
2. the stitched line's elasticity held along the track in four ways: fixed anchors and
   cantilevers held along the track, then anchoring spans, balance weights, and hinged
   cantilevers with a midpoint anchor (the case as built);
3. a sweep (pantoexu.sweep, both cores) of the stitched and the simple line at 250, 300
   and 350 km/h, one pantograph and two 200 m apart, the moving window (2, 3) at 1.4 ms:
   each pantograph's F_m, σ, maximum, minimum, contact loss and its largest steady-arm
   uplift as it passes the window. 12 runs, about 3 minutes on two cores.
"""
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
SPEEDS_KMH = (250.0, 300.0, 350.0)


def lines(quick: bool) -> dict:
    """The lines compared: name -> Case (the stitched one, it without its stitch wires, the
    benchmark catenary)."""
    from pantoexu.case import Stitch, Wire, check_case, load_case

    if quick:
        short = load_case(ROOT / "tests" / "data" / "short_straight.toml")
        wire = Wire(tension_N=3500.0, mass_kg_per_m=0.31, EA_N=3.5e6, EI_Nm2=1.0, GJ_Nm2=1.0, radius_m=0.0038)
        stitched = check_case(dataclasses.replace(short, name="short_stitched", catenary=dataclasses.replace(
            short.catenary, stitch=Stitch(wire, 18.0))))
        return {"stitched": stitched, "simple": short}
    stitched = load_case(HERE / "line.toml")
    simple = check_case(dataclasses.replace(stitched, name="stitched_without_stitch",
                                            catenary=dataclasses.replace(stitched.catenary, stitch=None)))
    return {"stitched": stitched, "simple": simple,
            "benchmark": load_case(ROOT / "cases" / "curve_insertion" / "straight.toml")}


def elasticities(cases: dict) -> dict:
    """Per line: an inner span's e(s) [mm/N] and its figures."""
    from pantoexu import initialise
    from pantoexu.catenary.elasticity import elasticity

    out = {}
    for name, case in cases.items():
        spans = elasticity(initialise(case))
        span = spans[len(spans) // 2]
        e = 1e3 * span.e_m_per_N
        out[name] = {"s_m": (span.s_m - span.s_m[0]).tolist(), "e_mm_per_N": e.tolist(), "support": float(e[0]),
                     "mid": float(e[len(e) // 2]), "max": float(e.max()), "min": float(e.min()),
                     "non_uniformity": float(span.non_uniformity)}
    return out


def holdings(stitched) -> dict:
    """The stitched line held along the track in four ways: name -> Case (elasticity only)."""
    from pantoexu.case import check_case

    c = stitched.catenary
    held = dataclasses.replace(c.messenger_support, along_track_N_per_m=None)
    steps = {"fixed anchors, cantilevers held along the track":
             dict(anchoring=None, tensioning=None, midpoint_anchor=None, messenger_support=held),
             "+ anchoring spans": dict(tensioning=None, midpoint_anchor=None, messenger_support=held),
             "+ balance weights": dict(midpoint_anchor=None, messenger_support=held),
             "+ cantilevers hinged, a midpoint anchor (the case)": {}}
    return {name: check_case(dataclasses.replace(stitched, catenary=dataclasses.replace(c, **change)))
            for name, change in steps.items()}


def sweep(cases: dict, quick: bool, out: Path) -> list[dict]:
    """The stitched and the simple line at each speed, one pantograph and two: the rows."""
    from pantoexu.case import case_data, with_pantograph_offsets
    from pantoexu.output import atomic_write_text, toml_text
    from pantoexu.sweep import RunOptions, Variation, plan_sweep, run_sweep

    out.mkdir(parents=True, exist_ok=True)
    files = []
    for name in ("stitched", "simple"):
        for train in ((),) if quick else ((), (0.0, 200.0)):
            case = cases[name] if not train else with_pantograph_offsets(cases[name], list(train))
            path = out / f"{name}{'_2p' if train else ''}.toml"  # its own file: its own jobs' names
            atomic_write_text(path, toml_text(case_data(dataclasses.replace(case, name=path.stem))))
            files.append(path)
    speeds = (300.0,) if quick else SPEEDS_KMH
    jobs = plan_sweep(files, [Variation("run.speed_kmh", speeds)])
    res = run_sweep(jobs, out / "runs", workers=2,
                    options=RunOptions("exudyn", None if quick else 0.0014, (1, 1) if quick else (2, 3)))
    bad = [r for r in res["rows"] if r["status"] != "ok"]
    if bad:
        raise SystemExit(f"{len(bad)} run(s) did not finish: {bad[0]['message']}")
    rows = []
    for r in res["rows"]:
        s = r["summary"]
        for k, p in enumerate(s["pantographs"]):
            f = p["contact_force_N"]
            rows.append({"line": "stitched" if s["case"].startswith("stitched") else "simple",
                         "speed_kmh": s["speed_kmh"], "pantographs": len(s["pantographs"]), "which": k,
                         "mean_N": f["mean"], "std_N": f["std"], "max_N": f["max"], "min_N": f["min"],
                         "loss_percent": p["contact_loss_percent"],
                         "uplift_mm": 1e3 * max((a["uplift_m"] for a in p.get("steady_arm_uplift_m", [])), default=np.nan)})
    return sorted(rows, key=lambda r: (r["speed_kmh"], r["pantographs"], r["line"], r["which"]))


def report(el: dict, rows: list[dict], held: dict) -> None:
    for table in (el, held):
        if not table:
            continue
        print("| line | e at the support [mm/N] | e at mid-span | e max | e min | non-uniformity |")
        print("|---|---|---|---|---|---|")
        for name, d in table.items():
            print(f"| {name} | {d['support']:.3f} | {d['mid']:.3f} | {d['max']:.3f} | {d['min']:.3f} | "
                  f"{d['non_uniformity']:.3f} |")
        print()
    print("| speed [km/h] | pantographs | line | pantograph | F_m [N] | σ [N] | max [N] | min [N] | loss [%] | uplift [mm] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        who = "single" if r["pantographs"] == 1 else ("leading", "trailing")[r["which"]]
        print(f"| {r['speed_kmh']:.0f} | {r['pantographs']} | {r['line']} | {who} | {r['mean_N']:.1f} | {r['std_N']:.1f} | "
              f"{r['max_N']:.1f} | {r['min_N']:.1f} | {r['loss_percent']:.2f} | {r['uplift_mm']:.1f} |")


def figure(el: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4))
    for name, d in el.items():
        ax.plot(d["s_m"], d["e_mm_per_N"], label=f"{name} (non-uniformity {d['non_uniformity']:.3f})")
    ax.set_xlabel("distance from the support [m]")
    ax.set_ylabel("elasticity [mm/N]")
    ax.set_title("static elasticity along an inner span")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> dict:
    args = sys.argv[1:] if argv is None else argv
    quick = "--quick" in args
    out = Path(args[args.index("--out") + 1]) if "--out" in args else Path("out") / "stitched"
    fig_path = Path(args[args.index("--figure") + 1]) if "--figure" in args else \
        ROOT / "notes" / "figures" / "stitched" / "elasticity.png"
    cases = lines(quick)
    el = elasticities(cases)
    held = {} if quick else elasticities(holdings(cases["stitched"]))
    rows = sweep(cases, quick, out)
    report(el, rows, held)
    (out / "stitched_study.json").write_text(json.dumps({"elasticity": el, "held": held, "runs": rows}, indent=1))
    if not quick:
        figure(el, fig_path)
        print(f"wrote {fig_path}")
    return {"elasticity": el, "runs": rows}


if __name__ == "__main__":
    main()
