"""Static initialisation and release (method.md 5) on the curve-insertion tracks."""
import json
import math

import numpy as np
import pytest

from pantoexu import initialise, load_case
from pantoexu.catenary.statics import solve_static
from pantoexu.cli import main
from conftest import CASES, STRAIGHT

CURVES = CASES / "curve_insertion"


@pytest.fixture(scope="module")
def states():
    return {name: initialise(load_case(CURVES / f"{name}.toml"))
            for name in ("straight", "r6000", "r4000", "r4000_stagger_200_0")}


@pytest.mark.parametrize("name", ["straight", "r6000", "r4000", "r4000_stagger_200_0"])
def test_released_wire_on_design_and_droppers_taut(states, name):
    st = states[name]
    assert st.cw_deviation_m < 1e-3
    assert st.taut.all()
    # the released state is an equilibrium of the released, all-taut linear system
    r = st.K @ st.u - st.f0
    assert np.abs(r[st.free]).max() < 1e-6 * np.abs(st.f0).max()


def test_straight_lateral_force_equals_hand_value(states):
    st = states["straight"]
    T, b, l = 22000.0, 0.2, 55.0
    hand = 2 * T * math.sin(math.atan(2 * b / l))  # zig-zag kink of the CW at each pole
    for p in st.poles:
        assert math.isclose(p.f_lat_N, hand, rel_tol=1e-3)
    # the CW zig-zags away from the pole at push-off poles and towards it at pull-off poles
    assert {p.config for p in st.poles} == {"pull-off", "push-off"}


def test_vertical_support_force_is_the_weight_share(states):
    """With pre-sag zero at the end droppers, each arm carries the CW between it and the
    neighbouring droppers' midpoints plus clamp and half the arm: about 66 N."""
    st = states["straight"]
    p = st.poles[10]
    share = 1.35 * 9.81 * 4.5 + (0.2 + 0.5) * 9.81
    assert abs(p.f_z_N - share) < 8.0  # the rest: bending and dropper-load redistribution


def test_inner_side_pole_on_r4000_is_a_hard_spot(states):
    inner = [p for p in states["r4000"].poles if p.s_m > 500 and p.stagger_m > 0]
    assert inner and all(p.f_lat_N < 80 and p.angle_deg > 45 for p in inner)


def test_stagger_200_0_brings_curve_arms_to_20_deg(states):
    st = states["r4000_stagger_200_0"]
    # poles with both adjacent spans on the circular curve (which starts at pole 9, 495 m)
    curve = [p for p in st.poles if p.s_m > 495.0 + 1]
    assert len(curve) == 12 and max(p.angle_deg for p in curve) <= 20.0
    assert min(p.f_lat_N for p in curve) >= 80.0


def test_droppers_slacken_under_an_upward_load(states):
    st = states["straight"]
    # push the CW up at mid-span of span 10 with 600 N: droppers nearby go slack
    node = st.mesh.dropper_nodes[st.layout.span_droppers(10)[4], 0]
    f = st.f0 + st.droppers.B.T @ st.droppers.N0(st.l0_m)  # remove the droppers' pre-tension
    f[6 * node + 2] += 600.0
    K_no_drop = st.K - st.droppers.stiffness(st.l0_m, np.ones(len(st.l0_m), bool))
    sol = solve_static(K_no_drop, f, st.fixed, st.droppers, st.l0_m)
    assert 1 <= (~sol.taut).sum() <= 9
    N = st.droppers.axial_force(sol.u, st.l0_m)
    assert np.all(N[sol.taut] > 0) and np.all(N[~sol.taut] <= 0)


def test_statics_command_writes_json_and_png(tmp_path):
    assert main(["statics", str(STRAIGHT), "--out", str(tmp_path)]) == 0
    data = json.loads((tmp_path / "statics.json").read_text())
    assert set(data) == {"case", "poles", "droppers", "max_cw_deviation_m", "all_droppers_taut"}
    assert set(data["poles"][0]) == {"s_m", "stagger_m", "f_lat_N", "f_z_N", "angle_deg", "config"}
    assert set(data["droppers"][0]) == {"span", "s_m", "length_m"}
    assert len(data["droppers"]) == 198 and data["all_droppers_taut"] is True
    assert (tmp_path / "statics.png").stat().st_size > 10000
    assert not list(tmp_path.glob(".*part"))


def test_pruning_drops_only_round_off(states):
    """prune removes the rotation round-off entries (> 10 % of them) and nothing that
    matters: the products with a displacement field agree to 1e-11."""
    from pantoexu.catenary.assemble import assemble_wires, prune

    st = states["r4000"]
    K = assemble_wires(st.case, st.mesh).K.tocsr()
    P = prune(K)
    assert P.nnz < 0.9 * K.nnz
    for u in (st.u, np.random.default_rng(0).standard_normal(K.shape[0])):
        assert np.abs(P @ u - K @ u).max() < 1e-11 * np.abs(K @ u).max()
    assert np.array_equal(P.diagonal(), K.diagonal())


def test_installation_errors_move_the_line_as_built():
    """A dropper cut 5 mm long lets its ends part by 5 mm (less its own small change of
    stretch); a registration 10 mm off moves the contact wire there ~10 mm sideways (the
    arm is stiff along itself, the wire soft sideways); a cantilever 10 mm higher lifts
    the messenger's support by ~10 mm and the contact wire there by most of it."""
    from pathlib import Path

    import numpy as np

    from pantoexu import initialise, load_case
    from pantoexu.case import vary

    case = load_case(Path(__file__).parent / "data" / "short_straight.toml")
    st0 = initialise(case)
    n, arms = len(st0.l0_m), len(st0.poles)
    err = [0.0] * n
    err[13] = 5.0
    st = initialise(vary(case, {"catenary.installation.dropper_length_errors_mm": err}))
    cw, mw = st.mesh.dropper_nodes[13]
    du = st.u - st0.u
    assert st.l0_m[13] - st0.l0_m[13] == pytest.approx(0.005, abs=1e-12)
    assert du[6 * mw + 2] - du[6 * cw + 2] == pytest.approx(0.005, rel=0.02)
    assert du[6 * cw + 2] < -0.001 and du[6 * mw + 2] > 0.001  # both wires give
    lateral = [0.0] * arms
    lateral[1] = 10.0
    up = [0.0] * arms
    up[1] = 10.0
    st = initialise(vary(case, {"catenary.installation.stagger_errors_mm": lateral}))
    arm = st.mesh.arms[1]
    eta = st.track.frame(st.layout.pole_s_m[arm.pole])[:, 1]
    assert (st.u - st0.u)[6 * arm.cw_node:6 * arm.cw_node + 3] @ eta == pytest.approx(0.010, rel=0.02)
    st = initialise(vary(case, {"catenary.installation.height_errors_mm": up}))
    du = st.u - st0.u
    assert du[6 * arm.mw_node + 2] == pytest.approx(0.010, rel=0.01)
    assert 0.006 < du[6 * arm.cw_node + 2] < 0.010
    assert np.abs(du[6 * st.mesh.arms[0].cw_node + 2]) < 0.002  # the next pole hardly moves


def test_a_compliant_steady_arm_support_is_in_series_with_the_arm():
    """Along the arm a bar EA/L and an isotropic support k_s make (L/EA + 1/k_s)^-1; across
    it the pendulum F/L and k_s make (L/F + 1/k_s)^-1 (closed forms). In the line the
    support leaves the static state as it is (the release balances the same forces) and
    softens what holds the wire: with a vertically soft support the steady arm's node
    gives more under a vertical load."""
    from pathlib import Path

    import numpy as np

    from pantoexu import initialise, load_case
    from pantoexu.case import CaseError, vary
    from pantoexu.catenary.assemble import ground_bars, node_dofs

    e = np.array([[0.6, 0.0, 0.8]])
    EA, L, F, ks = 1e6, 1.2, 400.0, 2e5
    K, _ = ground_bars(np.array([0]), e, np.array([L]), EA, np.array([F]), 1.0, 6, np.eye(3)[None] * ks)
    k = K.toarray()[:3, :3]
    across = np.array([0.8, 0.0, -0.6])
    assert e[0] @ k @ e[0] == pytest.approx(1 / (L / EA + 1 / ks), rel=1e-12)
    assert across @ k @ across == pytest.approx(1 / (L / F + 1 / ks), rel=1e-12)
    assert np.allclose(k, k.T)

    case = load_case(Path(__file__).parent / "data" / "short_curve.toml")
    rigid = initialise(case)
    soft = initialise(vary(case, {"catenary.steady_arm.support_stiffness_N_per_m": [1e7, 1e7, 1e4]}))
    assert np.abs(soft.u - rigid.u).max() < 1e-9
    node = rigid.mesh.arms[1].cw_node
    z = node_dofs(np.array([node]), [2])[0, 0]

    def vertical_give(st):
        from scipy.sparse.linalg import spsolve
        free = np.flatnonzero(~st.fixed)
        f = np.zeros(st.mesh.n_dofs)
        f[z] = 1.0
        u = np.zeros(st.mesh.n_dofs)
        u[free] = spsolve(st.K[free][:, free].tocsc(), f[free])
        return u[z]
    assert vertical_give(soft) > vertical_give(rigid) > 0
    with pytest.raises(CaseError, match="support_stiffness_N_per_m.*each within"):
        vary(case, {"catenary.steady_arm.support_stiffness_N_per_m": [1e7, 1e7, 0.0]})
    with pytest.raises(CaseError, match="not modelled yet"):
        vary(case, {"catenary.steady_arm.registration_mass_kg": 2.0})
