"""What one Exudyn residual of a catenary window costs, and how much of it is the catenary.

    python notes/scripts/residual_cost.py [CASE] [REPEATS]

Builds the monolithic model of the bench's 22-span window (2, 3) mid-line (CASE
straight or r4000, default r4000; pantoexu.bench.case_with_spans), then drives Exudyn's
solver object from Python: `ComputeODE2RHS` (the objects' and loads' forces) and
`ComputeNewtonResidual` (the whole Newmark residual), each the best of REPEATS x 300
calls [us]. For comparison it builds the same catenary alone as one GenericODE2 object
over Exudyn nodes of 1 and of monolithic.CAT_NODE_GROUP FE nodes, and over one node for
all, without loads; and the model with 72 and with window.WINDOW_DROPPER_SLOTS dropper
slots. The figures of notes/performance.md, round 13, come from it.
"""
import sys
import time

import exudyn as exu
import numpy as np
from exudyn.itemInterface import ObjectGenericODE2

from pantoexu import bench, initialise, load_case
from pantoexu import monolithic
from pantoexu.window import WINDOW_DROPPER_SLOTS, span_window

CASE = sys.argv[1] if len(sys.argv) > 1 else "r4000"
REPEATS = int(sys.argv[2]) if len(sys.argv) > 2 else 7


def best_us(f, calls=300):
    best = float("inf")
    for _ in range(REPEATS):
        t = time.perf_counter()
        for _ in range(calls):
            f()
        best = min(best, (time.perf_counter() - t) / calls)
    return 1e6 * best


def timed(mbs, settings):
    solver = exu.MainSolverImplicitSecondOrder()
    solver.InitializeSolver(mbs, settings)
    return (best_us(lambda: solver.ComputeODE2RHS(mbs)),
            best_us(lambda: solver.ComputeNewtonResidual(mbs, settings)))


def bare_catenary(cat, sizes, settings):
    """The catenary's GenericODE2 alone over Exudyn nodes of `sizes` coordinates."""
    mbs = exu.SystemContainer().AddSystem()
    n = cat.M.shape[0]
    nodes = [mbs.AddNode({"nodeType": "GenericODE2", "numberOfODE2Coordinates": c, "referenceCoordinates": [0.0] * c,
                          "initialCoordinates": [0.0] * c, "initialCoordinates_t": [0.0] * c}) for c in sizes]

    def jacobian(mbs, t, item, q, q_t, f, f_t):
        jac = exu.MatrixContainer()
        jac.Initialize(n, n, False)
        return jac

    mbs.AddObject(ObjectGenericODE2(nodeNumbers=nodes, massMatrix=monolithic._sparse(cat.M),
                                    stiffnessMatrix=monolithic._sparse(cat.K), dampingMatrix=monolithic._sparse(cat.C),
                                    forceVector=cat.f0.tolist(), jacobianUserFunction=jacobian))
    mbs.Assemble()
    return timed(mbs, settings)


def main():
    state = initialise(bench.case_with_spans(load_case(bench.CASES / f"{CASE}.toml"), 22, CASE == "r4000"))
    a, _ = bench._passage_middle(state, 300)
    k = int(state.layout.pole_s_m.searchsorted(a + 0.1)) - 1
    window = span_window(state, k, 2, 3)
    print(f"{CASE}: the bench's window (2, 3) in span {k}, best of {REPEATS} x 300 calls [us]")
    for slots in (72, WINDOW_DROPPER_SLOTS):
        model = monolithic.MonolithicModel(window, start_m=a + 1.0, end_m=a + 2.0, dropper_slots=slots)
        rhs, res = timed(model.mbs, model.settings)
        sd = model.mbs.systemData
        print(f"  model, {len(model.slot_loads):2d} dropper slots: {sd.NumberOfLoads()} loads, "
              f"{len(model.cat_nodes)} catenary nodes: ODE2RHS {rhs:6.1f}  residual {res:6.1f}")
    counts = np.bincount(model.cat.free // 6)
    counts = counts[counts > 0].tolist()  # free DOFs per FE node, in the model's order
    for group in (1, monolithic.CAT_NODE_GROUP, len(counts)):
        sizes = [sum(counts[i:i + group]) for i in range(0, len(counts), group)]
        rhs, res = bare_catenary(model.cat, sizes, model.settings)
        print(f"  catenary alone, {group:4d} FE nodes per Exudyn node ({len(sizes):4d} nodes): "
              f"ODE2RHS {rhs:6.1f}  residual {res:6.1f}")


if __name__ == "__main__":
    main()
