"""What a tension section's hardware and point masses cost per step: the figure of
notes/performance.md.

    python notes/scripts/line_parts_cost.py [--spans 22] [--steps 300] [--repeat 3]
    python notes/scripts/line_parts_cost.py --quick      # 5 spans, 40 steps (the tests)

The straight bench case (pantoexu.bench), whole line at 1.4 ms, plain and as a tension
section as built (anchoring spans at both ends, balance weights at both ends of both
wires, cantilevers free along the track and a midpoint anchor) carrying five 25 kg
insulators on the contact wire, the two measured alternately (300 steps mid-line each);
prints the medians and the median of the pairs' cost ratios.
"""
import argparse
import dataclasses

import numpy as np

from pantoexu.bench import CASES, case_with_spans, monolithic_steps_per_s
from pantoexu.case import Anchoring, MidpointAnchor, PointMass, Tensioning, check_case, load_case
from pantoexu.model import initialise


def carrying(case):
    """The case as a tension section as built (anchoring spans, balance weights, hinged
    cantilevers, a midpoint anchor) with five insulators along the line."""
    cat = case.catenary
    poles = cat.start_s_m + np.cumsum((0.0,) + cat.span_lengths_m)
    masses = tuple(PointMass(float(s), "contact", 25.0, 2.0, 3e4)
                   for s in np.linspace(poles[1], poles[-2], 7)[1:-1] + 27.5)
    hinged = dataclasses.replace(cat.messenger_support, along_track_N_per_m=0.0)
    return check_case(dataclasses.replace(case, catenary=dataclasses.replace(
        cat, tensioning=Tensioning("weight"), point_masses=masses, anchoring=Anchoring(0.5),
        messenger_support=hinged, midpoint_anchor=MidpointAnchor((len(poles) // 2,)))))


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
    states = {"plain": initialise(plain), "section hardware and insulators": initialise(carrying(plain))}
    rates = {k: [] for k in states}
    for _ in range(a.repeat):
        for k, st in states.items():
            rates[k].append(monolithic_steps_per_s(st, a.steps)[0])
    ratios = [p / q for p, q in zip(rates["plain"], rates["section hardware and insulators"])]
    for k, r in rates.items():
        print(f"{k}: {np.median(r):.0f} steps/s ({' / '.join(f'{x:.0f}' for x in r)})")
    print(f"cost per step with them / without: {np.median(ratios):.3f} (pairs: {' / '.join(f'{x:.3f}' for x in ratios)})")
    return {"rates": rates, "ratio": float(np.median(ratios))}


if __name__ == "__main__":
    main()
