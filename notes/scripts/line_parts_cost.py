"""What balance weights and point masses cost per step: the figure of notes/performance.md.

    python notes/scripts/line_parts_cost.py [--spans 22] [--steps 300] [--repeat 3]
    python notes/scripts/line_parts_cost.py --quick      # 5 spans, 40 steps (the tests)

The straight bench case (pantoexu.bench), whole line at 1.4 ms, plain and with balance
weights at both ends of both wires plus five 25 kg insulators on the contact wire, the
two measured alternately (300 steps mid-line each); prints the medians and the median of
the pairs' cost ratios.
"""
import argparse
import dataclasses

import numpy as np

from pantoexu.bench import CASES, case_with_spans, monolithic_steps_per_s
from pantoexu.case import PointMass, Tensioning, check_case, load_case
from pantoexu.model import initialise


def carrying(case):
    """The case with balance weights at both ends and five insulators along the line."""
    poles = case.catenary.start_s_m + np.cumsum((0.0,) + case.catenary.span_lengths_m)
    masses = tuple(PointMass(float(s), "contact", 25.0, 2.0, 3e4)
                   for s in np.linspace(poles[1], poles[-2], 7)[1:-1] + 27.5)
    return check_case(dataclasses.replace(case, catenary=dataclasses.replace(
        case.catenary, tensioning=Tensioning("weight"), point_masses=masses)))


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--spans", type=int, default=22)
    p.add_argument("--steps", type=int, default=300)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--quick", action="store_true")
    a = p.parse_args(argv)
    if a.quick:
        a.spans, a.steps, a.repeat = 5, 40, 1
    base = load_case(CASES / "straight.toml")
    base = dataclasses.replace(base, run=dataclasses.replace(base.run, dt_s=0.0014))
    plain = case_with_spans(base, a.spans, False)
    states = {"plain": initialise(plain), "weights and insulators": initialise(carrying(plain))}
    rates = {k: [] for k in states}
    for _ in range(a.repeat):
        for k, st in states.items():
            rates[k].append(monolithic_steps_per_s(st, a.steps)[0])
    ratios = [p / q for p, q in zip(rates["plain"], rates["weights and insulators"])]
    for k, r in rates.items():
        print(f"{k}: {np.median(r):.0f} steps/s ({' / '.join(f'{x:.0f}' for x in r)})")
    print(f"cost per step with them / without: {np.median(ratios):.3f} (pairs: {' / '.join(f'{x:.3f}' for x in ratios)})")
    return {"rates": rates, "ratio": float(np.median(ratios))}


if __name__ == "__main__":
    main()
