"""The two-section line (method.md 11.2) through the Python API.

    python cases/two_sections/study.py [--quick] [--out DIR]

1. loads the line and prints its overlap (which section holds which wire where),
2. runs the whole line with the monolithic model, keeping snapshots,
3. prints the statistics of the straight, the R = 6000 m and the overlap windows and
   how the contact force shares between the two contact wires in the overlap,
4. changes a parameter in code: the out-of-running wires raised 0.25 m instead of
   0.40 m at their end poles, run only up to the end of the overlap,
5. writes a figure of both wires' contact forces through the overlap and (with --out)
   an image of the pantograph in the overlap's middle span.

--quick runs 900-1220 m only (the overlap with a 100 m run-in; a few minutes; its
statistics differ from the full run's by the shorter run-in, notes/dynamics.md). A full
run is 10-15 min on a 2-core machine.
"""
import dataclasses
import sys
from pathlib import Path

import numpy as np

import pantoexu

HERE = Path(__file__).resolve().parent


def describe_overlap(state):
    for i, sec in enumerate(state.layout.sections):
        cells = [f"pole {p}: {1000 * sec.stagger_m[sec.at(p)]:+.0f} mm"
                 + (f" raised {sec.raise_m[sec.at(p)]:.2f} m" if sec.raise_m[sec.at(p)] > 0 else "")
                 for p in range(17, 21) if sec.first_pole <= p <= sec.last_pole]
        print(f"section {i} (poles {sec.first_pole}-{sec.last_pole}): " + "; ".join(cells))


def window_line(name, stats):
    cf = stats.contact_force_N
    print(f"  {name:9s} {stats.window_m[0]:6.0f}-{stats.window_m[1]:<6.0f} F_m {cf.mean:6.1f} N  "
          f"sigma {cf.std:5.1f} N  max {cf.max:6.1f} N  min {cf.min:6.1f} N  "
          f"loss {stats.contact_loss_percent:5.2f} %")


def overlap_share(run, window):
    w = (run.s >= window[0]) & (run.s <= window[1])
    both = w & (run.wire_force[:, 0] > 0) & (run.wire_force[:, 1] > 0)
    print(f"  overlap: both wires in contact over {np.ptp(run.s[both]) if both.any() else 0:.1f} m "
          f"({run.s[both].min() if both.any() else np.nan:.1f}-{run.s[both].max() if both.any() else np.nan:.1f} m); "
          f"wire 0 carries {run.wire_force[w, 0].sum() / run.force[w].sum() * 100:.0f} % of the impulse")


def plot_overlap(run, window, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(10, 4))
    for i in range(run.wire_force.shape[1]):
        ax.plot(run.s, run.wire_force[:, i], lw=0.8, label=f"contact wire of section {i}")
    ax.plot(run.s, pantoexu.results.filtered_force(run), "k", lw=1.2, label="total, filtered 0-20 Hz")
    ax.axvspan(*window, color="0.9", zorder=0, label="overlap window")
    ax.axhline(350, color="r", ls="--", lw=0.8, label="F_max limit 350 N")
    ax.set_xlim(window[0] - 60, window[1] + 60)
    ax.set_xlabel("track position s [m]")
    ax.set_ylabel("contact force [N]")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def lower_raise(case, raise_m):
    """The same line with both out-of-running ends raised `raise_m` instead."""
    sections = tuple(dataclasses.replace(sec, supports=tuple(
        dataclasses.replace(o, raise_m=raise_m) if o.raise_m > 0 else o for o in sec.supports))
        for sec in case.catenary.sections)
    return dataclasses.replace(case, catenary=dataclasses.replace(case.catenary, sections=sections))


def run_study(quick: bool, out: Path | None):
    case = pantoexu.load_case(HERE / "line.toml")
    windows = dict(case.run.windows)
    overlap = windows["overlap"]
    state = pantoexu.initialise(case)
    describe_overlap(state)
    extent = dict(start_m=900.0, end_m=1220.0) if quick else {}
    run = pantoexu.simulate(state, snapshot_every_s=0.1, **extent)
    print(f"line [{'900-1220 m' if quick else 'whole line'}], uplift {run.uplift_force_N:.2f} N, "
          f"{run.t[-1]:.1f} s simulated in {run.wall_time_s:.0f} s")
    if run.s[0] <= case.run.window_m[0]:
        window_line("straight", pantoexu.statistics(run))
    for name, w in case.run.windows:
        if run.s[0] <= w[0] and w[1] <= run.s[-1]:
            window_line(name, pantoexu.statistics(run, w))
    overlap_share(run, overlap)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        plot_overlap(run, overlap, out / "overlap_forces.png")
        from pantoexu.render import frames_from_snapshots, render_frame

        frames = frames_from_snapshots(run.snapshots, run.t, run.force)
        mid = min(frames, key=lambda f: abs(f.s_m - 0.5 * sum(overlap)))
        render_frame(state, mid, out / "overlap.png")
        print(f"wrote {out}/overlap_forces.png and {out}/overlap.png")
    # a variant made in code: lower the out-of-running wires
    low = pantoexu.initialise(lower_raise(case, 0.25))
    run_low = pantoexu.simulate(low, start_m=900.0 if quick else None, end_m=overlap[1] + 60.0)
    print("out-of-running ends raised 0.25 m instead of 0.40 m:")
    window_line("overlap", pantoexu.statistics(run_low, overlap))
    overlap_share(run_low, overlap)


def main(argv=None):
    args = sys.argv[1:] if argv is None else argv
    out = Path(args[args.index("--out") + 1]) if "--out" in args else None
    run_study("--quick" in args, out)


if __name__ == "__main__":
    main()
