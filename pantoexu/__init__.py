"""pantoexu: 3D pantograph-catenary dynamic interaction on real railway track.

The flow is one-way: case file -> Track -> Layout -> Mesh -> StaticState -> dynamics
(Exudyn monolithic model or co-simulation reference) -> results -> report.

>>> import pantoexu
>>> case = pantoexu.vary(pantoexu.load_case("tests/data/short_straight.toml"), {"run.speed_kmh": 250})
>>> state = pantoexu.initialise(case)
>>> run = pantoexu.simulate(state, start_m=57.0, end_m=62.0)
>>> summary = pantoexu.statistics(run, (58.0, 61.0))
>>> bool(100.0 < summary.contact_force_N.mean < 250.0), summary.limits.fmax_ok
(True, True)
>>> list(pantoexu.time_series(run))[:3]
['t_s', 's_m', 'force_raw_N']
"""
from .case import Case, CaseError, load_case, vary
from .errors import Interrupted, SimulationError
from .model import initialise, statics_summary
from .results import statistics, time_series, write_run
from .summary import Summary
from .simulate import simulate, tune_uplift

__all__ = ["Case", "CaseError", "SimulationError", "Interrupted", "load_case", "vary", "initialise", "statics_summary", "simulate", "tune_uplift",
           "statistics", "time_series", "write_run", "Summary"]
__version__ = "0.1.0"
