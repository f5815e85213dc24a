"""The worked approval studies: the four curve-insertion tracks judged at 250-320 km/h
with one and two raised pantographs (200 m apart, the TSI's spacing), the moving window
at the converged 1.4 ms (notes/performance.md).

    python cases/approval/study.py [--out out/approval] [--speeds 250:320:35] [--quick]

Runs `pantoexu approve` for each track into OUT/<track>/ (verdict.json, report.html;
resumes where it stopped) and prints each verdict and its cost. --quick: one speed, one
pantograph, the short test case (for the tests).
"""
import argparse
import json
import sys
import time
from pathlib import Path

from pantoexu.cli import main as pantoexu

HERE = Path(__file__).resolve().parent
TRACKS = ["straight", "r6000", "r4000", "r4000_stagger_200_0"]


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="out/approval")
    p.add_argument("--speeds", default="250:320:35")
    p.add_argument("--quick", action="store_true")
    a = p.parse_args(argv)
    if a.quick:
        cases = {"short": HERE.parents[1] / "tests" / "data" / "short_straight.toml"}
        extra = ["--speeds", "300", "--whole-line"]
    else:
        cases = {t: HERE / f"{t}.toml" for t in TRACKS}
        extra = ["--speeds", a.speeds, "--pantographs", "1", "2", "--dt", "0.0014", "--dynamic-spans", "2", "3"]
    found = {}
    for name, case in cases.items():
        out = Path(a.out) / name
        t0 = time.perf_counter()
        code = pantoexu(["approve", str(case), "--out", str(out)] + extra)
        v = json.loads((out / "verdict.json").read_text())
        found[name] = v | {"exit": code, "study_wall_s": time.perf_counter() - t0}
        print(f"{name}: {v['answer']} ({v['jobs']} runs, {time.perf_counter() - t0:.0f} s)", file=sys.stderr)
    return found


if __name__ == "__main__":
    main()
