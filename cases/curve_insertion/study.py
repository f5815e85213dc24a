"""The curve-insertion study (method.md 11.1) through the Python API.

    python cases/curve_insertion/study.py [--quick]

1. loads the four tracks, 2. prints the steady-arm support of the window's middle pole
from the static initialisation, 3. runs each track with the monolithic model, 4. prints
the window statistics, and 5. shows how to change a parameter in code: the inner-side
stagger of the R = 4000 m curve moved to the track centre, built from the case object
instead of a second file. --quick runs only the window (from 440 m) instead of the
whole line (about 1 minute per track instead of 5; the statistics then differ by a few
per cent, notes/dynamics.md).
"""
import dataclasses
import sys
from pathlib import Path

import pantoexu
from pantoexu.case import StaggerRange

HERE = Path(__file__).resolve().parent
TRACKS = ["straight", "r6000", "r4000", "r4000_stagger_200_0"]


def report(name, state, run):
    s = pantoexu.statistics(run)
    cf = s.contact_force_N
    pole = next(p for p in state.arms if abs(p.s_m - 715.0) < 1.0)
    print(f"{name:28s} F_m {cf.mean:6.1f} N  sigma {cf.std:5.1f} N  max {cf.max:6.1f} N  "
          f"loss {s.contact_loss_percent:5.2f} %  | arm at 715 m: {pole.f_lat_N:6.1f} N, {pole.angle_deg:4.1f} deg")


def run_study(quick: bool):
    extent = dict(start_m=440.0, end_m=800.0) if quick else {}
    for name in TRACKS:
        case = pantoexu.load_case(HERE / f"{name}.toml")
        state = pantoexu.initialise(case)
        report(name, state, pantoexu.simulate(state, **extent))
    # a variant made in code: (+200, 0) from pole 9 on, as in r4000_stagger_200_0.toml
    base = pantoexu.load_case(HERE / "r4000.toml")
    stagger = base.catenary.staggers + (StaggerRange(from_pole=9, b1_mm=200.0, b2_mm=0.0),)
    variant = dataclasses.replace(base, catenary=dataclasses.replace(base.catenary, staggers=stagger))
    state = pantoexu.initialise(variant)
    report("r4000 (+200, 0) built in code", state, pantoexu.simulate(state, **extent))


def main(argv=None):
    run_study("--quick" in (sys.argv[1:] if argv is None else argv))


if __name__ == "__main__":
    main()
