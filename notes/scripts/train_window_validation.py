"""A train's moving window against the whole line, per pantograph, and how much the
trailing pantograph disturbs the leading one: the tables of notes/validation.md.

    python notes/scripts/train_window_validation.py [--dt S]
    python notes/scripts/train_window_validation.py --quick    # the 4-span test line, for the tests

Runs cases/two_pantographs/straight_200m.toml (two pantographs 200 m apart, 300 km/h)
with the whole catenary dynamic and with its moving window (2, 3), and prints for each
pantograph whole-line value -> window value (difference) of F_m, sigma, max, min, the
contact loss and the largest steady-arm uplift as it passes, in 660-770 m. Then the
leading pantograph alone, started where the train's leading one starts, against the
train's leading one (whole line both): what the trailing one's waves change.
"""
import argparse
from pathlib import Path

from pantoexu import initialise, load_case, simulate, statistics
from pantoexu.case import vary, with_pantograph_offsets

ROOT = Path(__file__).resolve().parents[2]


def pct(a, b):
    return 100 * (b - a) / abs(a)


def compare(label: str, a, b) -> tuple[str, float]:
    """A markdown row a -> b of two PantographSummary and the largest difference [%]."""
    keys = ("mean", "std", "max", "min")
    fa, fb = a.contact_force_N, b.contact_force_N
    cells = [f"{getattr(fa, k):.2f} → {getattr(fb, k):.2f} ({pct(getattr(fa, k), getattr(fb, k)):+.3f} %)"
             for k in keys]
    cells.append(f"{a.contact_loss_percent:.2f} → {b.contact_loss_percent:.2f}")
    ua = max(x.uplift_m for x in a.steady_arm_uplift_m)
    ub = max(x.uplift_m for x in b.steady_arm_uplift_m)
    cells.append(f"{1e3 * ua:.1f} → {1e3 * ub:.1f} ({pct(ua, ub):+.2f} %)")
    worst = max(abs(pct(getattr(fa, k), getattr(fb, k))) for k in keys)
    return f"| {label} | " + " | ".join(cells) + " |", worst


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--dt", type=float, default=None, help="another time step than the case's")
    p.add_argument("--quick", action="store_true")
    args = p.parse_args(argv)
    if args.quick:
        case = with_pantograph_offsets(load_case(ROOT / "tests" / "data" / "short_straight.toml"), [0, 40])
        spans = (1, 1)
    else:
        case, spans = load_case(ROOT / "cases" / "two_pantographs" / "straight_200m.toml"), (2, 3)
    if args.dt:
        case = vary(case, {"run.dt_s": args.dt})
    state = initialise(case)
    whole = simulate(state, dynamic_spans=None)
    window = simulate(state, dynamic_spans=spans)
    head = "| pantograph | F_m [N] | σ [N] | max [N] | min [N] | loss [%] | uplift as it passes [mm] |\n" + "|---" * 7 + "|"
    print(f"whole line -> window {spans}, {case.run.window_m[0]:g}-{case.run.window_m[1]:g} m "
          f"(wall {whole.wall_time_s:.0f} s -> {window.wall_time_s:.0f} s):\n{head}")
    worst = {}
    for k, (a, b) in enumerate(zip(statistics(whole).pantographs, statistics(window).pantographs)):
        text, worst[f"window {k}"] = compare(f"{k} (+{a.offset_m:g} m)", a, b)
        print(text)
    one = vary(load_case(ROOT / "tests" / "data" / "short_straight.toml") if args.quick else
               load_case(ROOT / "cases" / "curve_insertion" / "straight.toml"),
               {"run.start_m": float(whole.s[0])} | ({"run.dt_s": case.run.dt_s}))
    alone = simulate(initialise(one), dynamic_spans=None)
    print(f"\nthe leading pantograph alone (from {whole.s[0]:g} m) -> in the train (whole line both):\n{head}")
    text, worst["disturbed"] = compare("0 (leading)", statistics(alone).pantographs[0],
                                       statistics(whole).pantographs[0])
    print(text)
    return worst


if __name__ == "__main__":
    main()
