"""pantoexu: 3D pantograph-catenary dynamic interaction on real railway track.

The flow is one-way: case file -> Track -> Layout -> Mesh -> StaticState -> dynamics
(Exudyn monolithic model or co-simulation reference) -> results -> report.

>>> import pantoexu                                                   # doctest: +SKIP
>>> case = pantoexu.load_case("cases/curve_insertion/straight.toml")  # doctest: +SKIP
>>> state = pantoexu.initialise(case)                                 # doctest: +SKIP
"""
from .case import Case, CaseError, load_case, vary
from .errors import Interrupted, SimulationError
from .model import initialise, statics_summary
from .results import statistics, write_run
from .simulate import simulate, tune_uplift

__all__ = ["Case", "CaseError", "SimulationError", "Interrupted", "load_case", "vary", "initialise", "statics_summary", "simulate", "tune_uplift",
           "statistics", "write_run"]
__version__ = "0.1.0"
