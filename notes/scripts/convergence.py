"""Time-step and mesh convergence of the window statistics on the straight case.

    python notes/scripts/convergence.py [--start M --end M]     # the figures of notes/dynamics.md
    python notes/scripts/convergence.py --quick                 # a short case, for the tests

Runs the monolithic model on cases/curve_insertion/straight.toml over START..END (default
330..800 m: six spans of run-in before the 660-770 m window) with the case's step, half of
it, and twice the mesh density, and prints the statistics side by side.
"""
import argparse
import time
from pathlib import Path

from pantoexu import initialise, load_case, simulate, statistics, vary

ROOT = Path(__file__).resolve().parents[2]


def run(case, start, end, dt=None, label=""):
    st = initialise(case)
    t0 = time.perf_counter()
    r = simulate(st, "exudyn", dt, start_m=start, end_m=end)
    s = statistics(r)
    cf = s.contact_force_N
    print(f"{label:22s} dofs {s.dofs:6d} dt {r.dt_s:.0e}  mean {cf.mean:8.3f}  std {cf.std:7.3f}  "
          f"max {cf.max:7.2f}  min {cf.min:7.2f}  loss {s.contact_loss_percent:.2f} %  "
          f"largest uplift {s.max_uplift_m * 1000:.2f} mm  wall {time.perf_counter() - t0:.0f} s", flush=True)
    return cf


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--start", type=float, default=330.0)
    p.add_argument("--end", type=float, default=800.0)
    p.add_argument("--quick", action="store_true", help="tests/data/short_straight.toml, 2-165 m")
    args = p.parse_args(argv)
    if args.quick:
        case, start, end = load_case(ROOT / "tests" / "data" / "short_straight.toml"), 2.0, 170.0
    else:
        case, start, end = load_case(ROOT / "cases" / "curve_insertion" / "straight.toml"), args.start, args.end
    base = run(case, start, end, None, "reference (dt, 6 el.)")
    half = run(case, start, end, case.run.dt_s / 2, "half step")
    fine = run(vary(case, {"catenary.elements_between_droppers": 12}), start, end, None, "12 elements/interval")
    out = {}
    for name, other in (("half step", half), ("12 elements", fine)):
        out[name] = {k: 100 * (getattr(other, k) / getattr(base, k) - 1) for k in ("mean", "std", "max", "min")}
        print(name + ": " + ", ".join(f"{k} {v:+.2f} %" for k, v in out[name].items()))
    return out


if __name__ == "__main__":
    main()
