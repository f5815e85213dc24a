"""The issue-6 time-step criterion on the four curve-insertion cases, window (2, 3).

    python notes/scripts/time_step_convergence.py DT_S [CASE ...]

Runs each case with the moving catenary window at DT_S and DT_S / 2 over the whole line
and prints, for the statistics in 660-770 m and in 330-880 m, the change of F_m, sigma,
max, min and the largest steady-arm uplift at DT_S against DT_S / 2 [%], and the largest
of them. Converged (issue 6): every change within 1 %. Results: notes/performance.md.
"""
import json
import sys
import time
from pathlib import Path

from pantoexu import initialise, load_case, simulate, statistics

CASES = Path(__file__).resolve().parents[2] / "cases" / "curve_insertion"
RANGES = [(660.0, 770.0), (330.0, 880.0)]
KEYS = ("mean", "std", "max", "min", "uplift")


def window_statistics(run) -> list[dict]:
    out = []
    for w in RANGES:
        s = statistics(run, w)
        f = s["contact_force_N"]
        out.append({"mean": f["mean"], "std": f["std"], "max": f["max"], "min": f["min"],
                    "uplift": max(a["uplift_m"] for a in s["steady_arm_uplift_m"])})
    return out


if __name__ == "__main__":
    dt = float(sys.argv[1])
    for name in sys.argv[2:] or ["straight", "r6000", "r4000", "r4000_stagger_200_0"]:
        state = initialise(load_case(CASES / f"{name}.toml"))
        stats = {}
        for h in (dt, dt / 2):
            t0 = time.perf_counter()
            run = simulate(state, dt_s=h, dynamic_spans=(2, 3))
            stats[h] = window_statistics(run)
            print(f"  {name} dt {h:.6f} s: wall {time.perf_counter() - t0:.1f} s", flush=True)
        changes = [{k: round(100 * (a[k] / b[k] - 1), 3) for k in KEYS} for a, b in zip(stats[dt], stats[dt / 2])]
        worst = " / ".join(f"{max(abs(v) for v in c.values()):.2f} %" for c in changes)
        print(f"{name} {1e3 * dt:g} ms against {0.5e3 * dt:g} ms: worst {worst} | {json.dumps(changes)}", flush=True)
