"""What turbulent wind costs: the same run calm, in steady wind and in turbulent wind.

    python notes/scripts/wind_cost.py [--repeat N] [--quick]

cases/environment/straight_wind_25ms.toml (25 m/s, turbulence 15 %) with the moving
window (2, 3) at dt = 1.4 ms, run calm (no wind), with the steady 25 m/s only, and with
the turbulence, alternately N times in this process (the machine's drift falls on all
three alike); prints each run's wall time and the median ratios turbulent / calm and
turbulent / steady. Generating the field and building the static state are outside the
timed run (initialise is timed separately). --quick: the 4-span test line, one repeat.
"""
import argparse
import statistics
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    from pantoexu import initialise, load_case, simulate, vary

    if args.quick:
        base = vary(load_case(ROOT / "tests" / "data" / "short_straight.toml"),
                    {"wind.mean_speed_m_per_s": 25.0, "wind.turbulence_intensity": 0.15})
        spans, repeat, run_kw = None, 1, {"start_m": 57.0, "end_m": 108.0}
    else:
        base = vary(load_case(ROOT / "cases" / "environment" / "straight_wind_25ms.toml"), {"run.dt_s": 0.0014})
        spans, repeat, run_kw = (2, 3), args.repeat, {}
    variants = {"calm": {"wind.mean_speed_m_per_s": 0.0, "wind.turbulence_intensity": 0.0},
                "steady": {"wind.turbulence_intensity": 0.0}, "turbulent": {}}
    states, init_s = {}, {}
    for name, v in variants.items():
        t0 = time.perf_counter()
        states[name] = initialise(vary(base, v))
        init_s[name] = time.perf_counter() - t0
    wall = {name: [] for name in variants}
    for _ in range(repeat):
        for name, st in states.items():
            t0 = time.perf_counter()
            run = simulate(st, dynamic_spans=spans, **run_kw)
            wall[name].append(time.perf_counter() - t0)
            print(f"{name:9s}: {wall[name][-1]:6.2f} s for {run.t[-1]:.2f} s simulated, "
                  f"sigma {run.force.std():.2f} N (raw)")
    med = {name: statistics.median(w) for name, w in wall.items()}
    ratios = {"turbulent/calm": med["turbulent"] / med["calm"], "turbulent/steady": med["turbulent"] / med["steady"],
              "steady/calm": med["steady"] / med["calm"]}
    print("initialise: " + ", ".join(f"{n} {t:.2f} s" for n, t in init_s.items()))
    print("median ratios: " + ", ".join(f"{n} {r:.3f}" for n, r in ratios.items()))
    return {"wall_s": wall, "ratios": ratios, "initialise_s": init_s}


if __name__ == "__main__":
    main()
