"""Where a monolithic step's time goes in Exudyn, and what the bench's remaining avenues buy:
the figures of notes/performance.md (the floor).

    python notes/scripts/step_profile.py [--case r4000] [--spans 22] [--steps 600]
    python notes/scripts/step_profile.py --quick      # 5 spans, 60 steps (the tests)

1. The model's step with Exudyn's own timers (show.computationTime): the share of the
   back-substitution, the residuals, the Python hooks.
2. The catenary alone in Exudyn (its GenericODE2 with the model's M, K, C, no pantograph,
   no hooks), the same solver settings: in the model's DOF order, in the order along the
   line the floor uses, and with newton.residualMode = 1; alternated, twice each.
"""
import argparse
import dataclasses
import time

import exudyn as exu
import numpy as np
from exudyn.utilities import ObjectGenericODE2

from pantoexu.bench import CASES, _passage_middle, case_with_spans
from pantoexu.case import load_case
from pantoexu.catenary.frames import model_catenary, nodal_frames
from pantoexu.dynamics.catenary import sparse_container
from pantoexu.dynamics.settings import solver_settings
from pantoexu.model import initialise
from pantoexu.monolithic import MonolithicModel
from pantoexu.options import NewtonOptions
from pantoexu.reference_loops import along_line_order


def model_timers(state, steps: int) -> float:
    """The model's ms per step over `steps` steps mid-line; Exudyn prints its timers'
    shares (show.computationTime) as it ends."""
    a, b = _passage_middle(state, steps)
    model = MonolithicModel(state, start_m=a, end_m=b)
    model.settings.show.computationTime = True
    model.settings.timeIntegration.verboseMode = 1
    run = model.simulate()
    return 1e3 * run.wall_time_s / (len(run.t) - 1)


def bare_catenary_ms(state, steps: int, order: np.ndarray, residual_mode: int = 0, group: int = 4) -> float:
    """ms per step of the catenary alone in Exudyn, its DOFs in `order`."""
    line = model_catenary(state, nodal_frames(state.mesh))
    n = len(line.free)
    M, K, C = (A[order][:, order].tocsr() for A in (line.M, line.K, line.C))
    u0 = line.u[line.free][order]
    mbs = exu.SystemContainer().AddSystem()
    nodes = []
    for s in range(0, n, 6 * group):
        c = min(6 * group, n - s)
        nodes.append(mbs.AddNode({"nodeType": "GenericODE2", "numberOfODE2Coordinates": c,
                                  "referenceCoordinates": [0.0] * c, "initialCoordinates": u0[s:s + c].tolist(),
                                  "initialCoordinates_t": [0.0] * c}))

    def jacobian(mbs, t, i, q, q_t, f, f_t):
        jac = exu.MatrixContainer()
        jac.Initialize(n, n, False)
        return jac
    mbs.AddObject(ObjectGenericODE2(nodeNumbers=nodes, massMatrix=sparse_container(M), stiffnessMatrix=sparse_container(K),
                                    dampingMatrix=sparse_container(C), forceVector=line.f0[order].tolist(),
                                    jacobianUserFunction=jacobian))
    mbs.Assemble()
    passage = dataclasses.make_dataclass("P", [("n_steps", int), ("duration_s", float)])(steps, steps * state.case.run.dt_s)
    settings = solver_settings(passage, NewtonOptions(), False)
    settings.timeIntegration.newton.residualMode = residual_mode
    t0 = time.perf_counter()
    mbs.SolveDynamic(settings, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    return 1e3 * (time.perf_counter() - t0) / steps


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--case", default="r4000", choices=("straight", "r4000"))
    p.add_argument("--spans", type=int, default=22)
    p.add_argument("--steps", type=int, default=600)
    p.add_argument("--dt", type=float, default=0.0014)
    p.add_argument("--quick", action="store_true")
    a = p.parse_args(argv)
    if a.quick:
        a.spans, a.steps = 5, 60
    base = load_case(CASES / f"{a.case}.toml")
    base = dataclasses.replace(base, run=dataclasses.replace(base.run, dt_s=a.dt))
    state = initialise(case_with_spans(base, a.spans, a.case == "r4000"))
    found = {"model_ms": model_timers(state, a.steps)}
    print(f"model: {found['model_ms']:.3f} ms per step", flush=True)
    line = model_catenary(state, nodal_frames(state.mesh))
    natural, along = np.arange(len(line.free)), along_line_order(state, line.free)
    rows = {"model's order": [], "along the line": [], "residualMode 1": []}
    for _ in range(2):
        rows["model's order"].append(bare_catenary_ms(state, a.steps, natural))
        rows["along the line"].append(bare_catenary_ms(state, a.steps, along))
        rows["residualMode 1"].append(bare_catenary_ms(state, a.steps, natural, residual_mode=1))
    print("| the catenary alone in Exudyn | ms per step (two runs) |\n|---|---|")
    for name, ms in rows.items():
        print(f"| {name} | {' / '.join(f'{x:.3f}' for x in ms)} |")
    found["bare"] = rows
    return found


if __name__ == "__main__":
    main()
