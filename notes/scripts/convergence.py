"""Time-step and mesh convergence of the window statistics on the straight case.

    python notes/scripts/convergence.py [START_M END_M]

Runs the monolithic model on cases/curve_insertion/straight.toml over START..END
(default 330..800 m: six spans of run-in before the 660-770 m window) with the case's
step, half of it, and twice the mesh density, and prints the statistics side by side.
"""
import dataclasses
import sys
import time
from pathlib import Path

from pantoexu import initialise, load_case, simulate, statistics

ROOT = Path(__file__).resolve().parents[2]


def run(case, dt=None, label=""):
    st = initialise(case)
    t0 = time.perf_counter()
    r = simulate(st, "exudyn", dt, start_m=START, end_m=END)
    s = statistics(r)
    cf = s["contact_force_N"]
    print(f"{label:22s} dofs {s['dofs']:6d} dt {r.dt_s:.0e}  mean {cf['mean']:8.3f}  std {cf['std']:7.3f}  "
          f"max {cf['max']:7.2f}  min {cf['min']:7.2f}  loss {s['contact_loss_percent']:.2f} %  "
          f"uplift 715 m {s['steady_arm_uplift_m'][1]['uplift_m'] * 1000:.2f} mm  wall {time.perf_counter() - t0:.0f} s",
          flush=True)
    return cf


if __name__ == "__main__":
    START, END = (float(sys.argv[1]), float(sys.argv[2])) if len(sys.argv) > 2 else (330.0, 800.0)
    case = load_case(ROOT / "cases" / "curve_insertion" / "straight.toml")
    base = run(case, None, "reference (dt, 6 el.)")
    half = run(case, case.run.dt_s / 2, "half step")
    fine = run(dataclasses.replace(case, catenary=dataclasses.replace(case.catenary, elements_between_droppers=12)),
               None, "12 elements/interval")
    for name, other in (("half step", half), ("12 elements", fine)):
        print(name + ": " + ", ".join(f"{k} {100 * (other[k] / base[k] - 1):+.2f} %"
                                      for k in ("mean", "std", "max", "min")))
