"""The step solve of the loads set from the Newton iterate (pantoexu/step_compliance.py)."""
import dataclasses

import numpy as np
import pytest
from scipy.sparse.linalg import splu

from pantoexu import initialise, load_case, step_compliance
from pantoexu.catenary.frames import model_catenary, nodal_frames
from pantoexu.constants import NEWMARK_BETA, NEWMARK_GAMMA
from pantoexu.monolithic import MonolithicModel
from pantoexu.options import DropperOptions, ModelOptions, NewtonOptions, StepSolveOptions
from pantoexu.pantographs import model_of
from pantoexu.passage import plan_passage
from conftest import ROOT

SHORT = ROOT / "tests" / "data" / "short_straight.toml"


@pytest.fixture(scope="module")
def state():
    return initialise(load_case(SHORT))


def _compliance(state, options=StepSolveOptions()):
    pant = model_of(state.case.pantograph)
    cat = model_catenary(state, nodal_frames(state.mesh))
    return step_compliance.StepCompliance(cat, pant, state.case.run.dt_s, NEWMARK_BETA, NEWMARK_GAMMA,
                                          options=options)


@pytest.mark.parametrize("reach_m", [StepSolveOptions().reach_m, 3.0])
def test_local_influences_equal_the_whole_catenarys(state, reach_m):
    """An element's compliances W^T S^-1 W and a dropper's response, solved on a patch,
    equal those of the whole catenary's S; a first reach far too short (3 m, patches
    shared within 1 m) grows until the response at the patch edge is negligible, for
    each kind of load, and the result is the same."""
    options = StepSolveOptions(reach_m=reach_m, margin_m=1.0 if reach_m < 10 else StepSolveOptions().margin_m)
    sc = _compliance(state, options)
    lu = splu(sc.S.tocsc())
    wire = plan_passage(state).wires[0]
    zeta = np.array([0.0, 0.0, 1.0])
    e = len(wire.L) // 2
    el = sc.element(0, wire, e, zeta)
    if reach_m < 10:
        assert sc.reach["element"] > 10.0  # it had to grow
    keep = el.dofs >= 0
    W = np.zeros((sc.n, 6))
    W[el.dofs[keep]] = el.W[keep]
    Y = lu.solve(W)
    G = W.T @ Y
    tol = options.tol  # the patch's promise: the response is cut where below it
    assert np.abs(el.influence.own - G).max() < tol * np.abs(G).max()
    probe = np.arange(0, sc.n, 7)
    for col in range(6):
        x = np.eye(6)[col]
        assert np.abs(el.influence.values(x, probe) - Y[probe, col]).max() < tol * np.abs(Y).max()
    d = len(state.mesh.dropper_nodes) // 2
    dofs = 6 * state.mesh.dropper_nodes[d] + 2
    infl = sc.dropper(d, dofs)
    e_d = np.zeros(sc.n)
    e_d[sc.pos[dofs]] = [-1.0, 1.0]
    x_d = lu.solve(e_d)
    assert np.abs(infl.values(np.ones(1), probe) - x_d[probe]).max() < tol * np.abs(x_d).max()
    if reach_m < 10:
        assert sc.reach["dropper"] > 10.0  # each kind of load grows its own patches


def test_projections_are_the_whole_residual_seen_by_the_response(state):
    """y^T r of the first iteration's prediction: the projection of an element's and of a
    (condensed) dropper's influence equals the response on the whole catenary times the
    whole residual f0 - K q - C v - M a, for any state."""
    sc = _compliance(state)
    wire = plan_passage(state).wires[0]
    el = sc.element(0, wire, len(wire.L) // 2, np.array([0.0, 0.0, 1.0]))
    d = len(state.mesh.dropper_nodes) // 2
    drop = sc.dropper(d, 6 * state.mesh.dropper_nodes[d] + 2)
    assert drop.G is not None and el.influence.G is None  # droppers condensed, elements not
    rng = np.random.default_rng(1)
    qva = rng.normal(size=3 * sc.n) * np.repeat([1e-2, 1e-1, 1.0], sc.n)
    cat = model_catenary(state, nodal_frames(state.mesh))
    r = sc.f0 - cat.K @ qva[:sc.n] - cat.C @ qva[sc.n:2 * sc.n] - cat.M @ qva[2 * sc.n:]
    for infl, x in ((el.influence, rng.normal(size=6)), (drop, np.ones(1))):
        y = np.zeros(sc.n)
        y[infl.rows] = infl.X @ x
        assert infl.project(x, (qva[:sc.n], qva[sc.n:2 * sc.n], qva[2 * sc.n:])) == pytest.approx(y @ r, rel=1e-10, abs=1e-12 * np.abs(y).sum() * np.abs(r).max())


def test_step_solve_converges_in_one_newton_solve_to_the_plain_iterations_state(state):
    """With the loads predicted from the predictor's own Newton step and solved together,
    almost every step needs one solve (two residuals) where the plain fixed-point iteration
    needs three or more; both converge to the same states. The uplift is raised so that
    droppers next to the contact slacken (the coupled case)."""
    case = dataclasses.replace(state.case, pantographs=(dataclasses.replace(state.case.pantograph, static_force_N=250.0),))
    st = initialise(case)
    runs, calls = {}, {}
    for solve in (True, False):
        m = MonolithicModel(st, start_m=95.0, end_m=125.0, options=ModelOptions(newton=NewtonOptions(contact_solve=solve)))
        runs[solve] = m.simulate()
        calls[solve] = m.residual_calls / (len(runs[solve].t) - 1)
    assert runs[True].info["max_slack_droppers"] >= 2
    assert calls[True] < 2.3 and calls[False] > 3.0, calls
    F = runs[False].force
    assert np.abs(runs[True].force - F).max() < 1e-3 * F.max()


def test_refused_predictions_repeat_the_step_to_the_same_state(state):
    """A step's convergence check keeps the loads predicted in its first iteration only
    when they match the converged state's (NewtonOptions.predicted_load_tol_N). With the
    tolerance below zero every predicted step is refused and repeated with the loads
    re-solved in every iteration: the same forces, more residuals; with the default
    nearly none is refused."""
    default_tol = NewtonOptions().predicted_load_tol_N
    runs, models = {}, {}
    for tol in (default_tol, -1.0):
        options = ModelOptions(newton=NewtonOptions(predicted_load_tol_N=tol))
        m = MonolithicModel(state, start_m=95.0, end_m=110.0, options=options)
        runs[tol], models[tol] = m.simulate(), m
    strict, default = models[-1.0], models[default_tol]
    steps = len(runs[-1.0].t) - 1
    assert strict.predictions_refused >= 0.9 * steps
    assert default.predictions_refused <= 0.05 * steps
    assert strict.residual_calls > default.residual_calls + 0.9 * steps
    assert np.abs(runs[-1.0].force - runs[default_tol].force).max() < 2e-3


def test_coupled_loads_solve_the_penalty_contacts_and_droppers_consistently():
    """The compiled active-set solve (_coupled_loads) gives loads and a slack set that
    satisfy the step's linear model: active contacts F = -K gap(F) > 0, inactive ones
    gap >= 0 and F = 0; slack droppers carry their force as their load (z = f_q + k_e
    C (z - z_a)), taut ones none; a dropper slack at the start stays slack while its
    force is at most tol, a taut one turns slack only below -tol. Checked on random
    compliances against every contact and dropper set enumerated with numpy."""
    import itertools

    rng = np.random.default_rng(3)
    K, tol = 5e4, 1e-3
    m, p = 2, 3
    turned = 0
    for trial in range(40):
        B = rng.normal(size=(m + p, m + p)) * 1e-3
        C = B @ B.T + 1e-6 * np.eye(m + p)  # compliances: symmetric positive definite [m/N]
        slack0 = rng.random(p) < 0.5
        z_a = np.concatenate([rng.uniform(0, 200, m), np.where(slack0, rng.normal(0, 20, p), 0.0)])
        gap_q = rng.normal(0, 2e-3, m)
        k_e = rng.uniform(1e3, 1e4, p)
        f_q = rng.normal(0, 20, p)
        applied = z_a[m:]
        z, slack = step_compliance._coupled_loads(C, z_a, gap_q, f_q, applied, k_e, m, K, slack0, tol)
        turned += int((slack != slack0).sum())

        def consistent(zz, sl):
            dz = zz - z_a
            gap = gap_q + C[:m] @ dz
            force = f_q + k_e * (C[m:] @ dz)
            ok = all((zz[j] > 0 and abs(zz[j] + K * gap[j]) < 1e-6 * max(1.0, zz[j])) or
                     (abs(zz[j]) < 1e-9 and gap[j] >= 0) for j in range(m))
            for i in range(p):
                if sl[i]:
                    ok &= bool(abs(zz[m + i] - force[i]) < 1e-9 * max(1.0, abs(force[i])))
                    ok &= bool(force[i] <= tol if slack0[i] else force[i] < -tol)
                else:
                    ok &= bool(abs(zz[m + i]) < 1e-9 and (force[i] > tol if slack0[i] else force[i] >= -tol))
            return ok

        assert consistent(z, slack), (trial, z, slack)
        found = []
        for active in itertools.product([False, True], repeat=m):
            for sl in itertools.product([False, True], repeat=p):
                A = np.zeros((m + p, m + p))
                rhs = np.zeros(m + p)
                for j in range(m):
                    if active[j]:
                        A[j] = C[j]
                        A[j, j] += 1 / K
                        rhs[j] = -gap_q[j] - z_a[j] / K
                    else:
                        A[j, j] = 1.0
                        rhs[j] = -z_a[j]
                for i in range(p):
                    if sl[i]:
                        A[m + i] = -k_e[i] * C[m + i]
                        A[m + i, m + i] += 1.0
                        rhs[m + i] = f_q[i] - applied[i]
                    else:
                        A[m + i, m + i] = 1.0
                        rhs[m + i] = -z_a[m + i]
                zz = z_a + np.linalg.solve(A, rhs)
                if consistent(zz, np.array(sl)):
                    found.append((zz, sl))
        assert any(np.allclose(z, zz, rtol=1e-9, atol=1e-9) and tuple(slack) == sl for zz, sl in found)
    assert turned > 5  # the random cases do change the slack set


def test_small_solve_matches_lapack():
    rng = np.random.default_rng(4)
    for n in (1, 2, 5, 9):
        A = rng.normal(size=(n, n)) + n * np.eye(n)
        b = rng.normal(size=n)
        assert np.allclose(step_compliance._small_solve(A, b), np.linalg.solve(A, b), rtol=1e-12, atol=1e-12)
    A = np.array([[1e-12, 1.0], [1.0, 1.0]])  # needs a row swap
    assert np.allclose(step_compliance._small_solve(A, np.array([1.0, 2.0])), np.linalg.solve(A, [1.0, 2.0]))


def test_kcm_rows_and_kept_rows():
    import scipy.sparse as sp

    rng = np.random.default_rng(5)
    K, C, M = (sp.random(40, 40, density=0.1, format="csr", random_state=s) for s in (6, 7, 8))
    rows = np.array([0, 3, 4, 17, 39])
    args = [a for A in (K, C, M) for a in (A.indptr, A.indices, A.data)]
    ip, ix, dx = step_compliance._kcm_rows(*args, rows)
    KCM = sp.hstack([K, C, M]).tocsr()[rows]
    got = sp.csr_matrix((dx, ix, ip), shape=(5, 120))
    assert (got != KCM).nnz == 0 and np.array_equal(ix, KCM.indices)  # hstack's order, row by row
    X = rng.normal(size=(6, 2)) * np.array([1, 1e-14, 1, 1e-13, 1e-15, 1])[:, None]
    edge = np.array([False, False, False, True, True, True])
    keep, at_edge = step_compliance._kept_rows(X, edge, 1e-11)
    assert keep.tolist() == [True, False, True, False, False, True] and at_edge
    keep, at_edge = step_compliance._kept_rows(X[:5], edge[:5], 1e-11)
    assert not at_edge


def test_slack_set_predicted_in_the_step_solve(state):
    """The step solve predicts which taut droppers near the pantograph slacken (and which
    slack ones tighten), so that the post-Newton check rarely has to repeat a step for a
    changed slack set; the converged states are the same as with the check alone."""
    case = dataclasses.replace(state.case, pantographs=(dataclasses.replace(state.case.pantograph, static_force_N=250.0),))
    st = initialise(case)
    default = DropperOptions().candidate_N
    runs, calls = {}, {}
    for cand in (default, -np.inf):
        m = MonolithicModel(st, start_m=95.0, end_m=125.0, options=ModelOptions(droppers=DropperOptions(candidate_N=cand)))
        runs[cand] = m.simulate()
        calls[cand] = m.residual_calls / (len(runs[cand].t) - 1)
    predicted, checked = calls[default], calls[-np.inf]
    assert runs[-np.inf].info["max_slack_droppers"] >= 2
    assert predicted < 2.02 and checked > predicted + 0.04, calls
    assert np.abs(runs[-np.inf].force - runs[default].force).max() < 1e-3
