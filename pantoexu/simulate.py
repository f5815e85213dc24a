"""Run a passage with either solver and tune the uplift (the dynamic layer's front door).

Example
-------
>>> import pantoexu
>>> state = pantoexu.initialise(pantoexu.load_case("tests/data/short_straight.toml"))
>>> mono = pantoexu.simulate(state, start_m=57.0, end_m=60.0)
>>> ref = pantoexu.simulate(state, "cosim", start_m=57.0, end_m=60.0)
>>> bool(abs(mono.force.mean() / ref.force.mean() - 1) < 0.01), mono.solver, ref.solver
(True, 'exudyn', 'cosim')
"""
from __future__ import annotations

import sys

import numpy as np

from . import interrupt
from .catenary.statics import StaticState
from .errors import SimulationError
from .options import ModelOptions, WindowOptions
from .passage import Run, solver_inputs

SOLVERS = ("exudyn", "cosim")


def simulate(state: StaticState, solver: str = "exudyn", dt_s: float | None = None,
             uplift_N: float | None = None, start_m: float | None = None, end_m: float | None = None,
             progress: bool = False, snapshot_every_s: float = 0.0,
             dynamic_spans: tuple[int, int] | None | str = "case", options: ModelOptions | None = None,
             window_options: WindowOptions | None = None, on_build=None) -> Run:
    """Simulate the passage with the monolithic Exudyn model or the co-simulation reference.

    uplift_N: the static force [N] of every pantograph instead of the case's, or a sequence of
    one per pantograph (a train's, the leading one first).
    snapshot_every_s > 0 keeps the deformed catenary that often (Run.snapshots, for images).
    dynamic_spans (behind, ahead): the monolithic model with only those spans around the
    pantograph dynamic (pantoexu.window); None: the whole catenary; "case": the case's
    [run] dynamic_spans for the Exudyn solver (the reference always runs the whole line).

    options: the monolithic model's numerical policy (pantoexu.options.ModelOptions; with
    the window, every window's model's unless window_options says otherwise);
    window_options: the moving window's (pantoexu.options.WindowOptions).
    on_build(model): called on every monolithic model the run builds (one for the whole
    line, one per window, one per stretch between a long train's entries: pantoexu.entering),
    before it is assembled: add your own sensors and loads to
    model.mbs there (monolithic.MonolithicModel). Not for the co-simulation reference.

    Raises SimulationError if the run fails, errors.Interrupted (a KeyboardInterrupt) if
    SIGINT, or SIGTERM where a handler is installed, stops it (pantoexu.interrupt).
    """
    if window_options is None:
        window_options = WindowOptions() if options is None else WindowOptions(model=options)
    with interrupt.deferred():
        return _simulate(state, solver, dt_s, uplift_N, start_m, end_m, progress, snapshot_every_s, dynamic_spans,
                         options, window_options, on_build)


def _simulate(state, solver, dt_s, uplift_N, start_m, end_m, progress, snapshot_every_s, dynamic_spans,
              options, window_options, on_build) -> Run:
    if isinstance(dynamic_spans, str):
        if dynamic_spans != "case":
            raise ValueError(f"dynamic_spans {dynamic_spans!r}; allowed: (behind, ahead), None or 'case'")
        dynamic_spans = state.case.run.dynamic_spans if solver == "exudyn" else None
    if dynamic_spans is not None:
        if solver != "exudyn":
            raise ValueError(f"dynamic_spans {tuple(dynamic_spans)}: the moving window is for the solver "
                             f"'exudyn' only (the co-simulation reference always runs the whole line), not {solver!r}")
        if snapshot_every_s > 0:
            raise ValueError(f"snapshot_every_s = {snapshot_every_s:g} with dynamic_spans {tuple(dynamic_spans)}: "
                             f"snapshots need the whole catenary; allowed: 0, or dynamic_spans=None to keep them")
        from .window import simulate_windowed

        return simulate_windowed(state, *dynamic_spans, dt_s=dt_s, uplift_N=uplift_N, start_m=start_m,
                                 end_m=end_m, progress=progress, options=window_options, on_build=on_build)
    if solver == "exudyn" and solver_inputs(state, dt_s, uplift_N, start_m, end_m)[1].enters:
        from .window import simulate_entering
        return simulate_entering(state, dt_s, uplift_N, start_m, end_m, progress, snapshot_every_s, options, on_build)
    if solver == "exudyn":
        from .monolithic import MonolithicModel

        model = MonolithicModel(state, dt_s, uplift_N, start_m, end_m, progress,
                                snapshot_every_s=snapshot_every_s, options=options, on_build=on_build)
        return model.simulate()
    if solver == "cosim":
        from .cosim import CoSimulation

        return CoSimulation(state, dt_s, uplift_N, start_m, end_m, progress, snapshot_every_s).simulate()
    raise ValueError(f"solver {solver!r}; allowed: {', '.join(SOLVERS)}")


def tune_uplift(state: StaticState, mean_force_N: float, solver: str = "exudyn", tol_N: float = 0.5,
                dt_s: float | None = None, max_runs: int = 6, progress: bool = False,
                all_pantographs: bool = False) -> tuple:
    """Static uplift F0 whose run gives mean contact force `mean_force_N` in the window.

    Secant iteration on F0 (the mean force is close to linear in F0). Each run starts
    where a full run starts and stops two spans after the window (for a train: after the
    last pantograph has passed it): the window's forces do not depend on what comes later
    (causality; the zero-phase filter's end effect dies out within a span). Returns F0
    and the statistics of the last run.

    A train's leading pantograph is tuned alone (the others keep the case's static force);
    all_pantographs: each pantograph's F0 for its own mean force (a secant per pantograph:
    each mean depends on the others' F0 only through the waves they leave), returned as a
    list, the leading one first.
    """
    from .results import statistics

    poles = state.layout.pole_s_m
    end_m = min(state.case.run.window_m[1] + state.case.max_offset_m + 2.0 * float(np.median(np.diff(poles))),
                poles[state.layout.running_poles[1]] - 2.0)
    F = np.array([p.static_force_N for p in state.case.pantographs])
    tuned = slice(None) if all_pantographs else slice(0, 1)
    history = []
    for k in range(max_runs):
        stats = statistics(simulate(state, solver, dt_s, F.tolist(), end_m=end_m))
        means = np.array([p.contact_force_N.mean for p in stats.pantographs])
        history.append((F.copy(), means))
        if progress:
            print(f"  tune run {k + 1}: uplift " + ", ".join(f"{f:.3f}" for f in F[tuned]) + " N -> mean "
                  + ", ".join(f"{m:.3f}" for m in means[tuned]) + " N", file=sys.stderr)
        if np.all(np.abs(means[tuned] - mean_force_N) <= tol_N):
            return (F.tolist() if all_pantographs else float(F[0])), stats
        slope = np.ones(len(F))
        if len(history) >= 2:
            (a, fa), (b, fb) = history[-2], history[-1]
            moved = b != a
            slope[moved] = (fb[moved] - fa[moved]) / (b[moved] - a[moved])
        F[tuned] = F[tuned] + (mean_force_N - means[tuned]) / slope[tuned]
    tried = ", ".join(f"{f[0]:.2f} N -> {m[0]:.2f} N" for f, m in history)
    raise SimulationError(f"uplift tuning did not reach a mean force of {mean_force_N:g} +/- {tol_N:g} N in "
                          f"{max_runs} runs (leading pantograph's uplift -> mean: {tried})")
