"""Static initialisation and release (method.md 5) on the curve-insertion tracks."""
import json
import math
from pathlib import Path

import numpy as np
import pytest

from pantoexu import initialise, load_case
from pantoexu.catenary.statics import solve_static
from pantoexu.cli import main
from conftest import CASES, STRAIGHT, edited_case

CURVES = CASES / "curve_insertion"


@pytest.fixture(scope="module")
def states():
    return {name: initialise(load_case(CURVES / f"{name}.toml"))
            for name in ("straight", "r6000", "r4000", "r4000_stagger_200_0")}


@pytest.mark.slow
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
    for p in st.arms:
        assert math.isclose(p.f_lat_N, hand, rel_tol=1e-3)
    # the CW zig-zags away from the pole at push-off poles and towards it at pull-off poles
    assert {p.config for p in st.arms} == {"pull-off", "push-off"}


def test_vertical_support_force_is_the_weight_share(states):
    """With pre-sag zero at the end droppers, each arm carries the CW between it and the
    neighbouring droppers' midpoints plus clamp and half the arm: about 66 N."""
    st = states["straight"]
    (p,) = st.poles[11]
    assert p.pole == 11 and p.s_m == st.layout.pole_s_m[11]  # state.poles[k] is the layout's pole k
    share = 1.35 * 9.81 * 4.5 + (0.2 + 0.5) * 9.81
    assert abs(p.f_z_N - share) < 8.0  # the rest: bending and dropper-load redistribution


def test_inner_side_pole_on_r4000_is_a_hard_spot(states):
    inner = [p for p in states["r4000"].arms if p.s_m > 500 and p.stagger_m > 0]
    assert inner and all(p.f_lat_N < 80 and p.angle_deg > 45 for p in inner)


def test_stagger_200_0_brings_curve_arms_to_20_deg(states):
    st = states["r4000_stagger_200_0"]
    # poles with both adjacent spans on the circular curve (which starts at pole 9, 495 m)
    curve = [p for p in st.arms if p.s_m > 495.0 + 1]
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


def test_statics_command_writes_json_and_png(tmp_path, capsys):
    assert main(["statics", str(STRAIGHT), "--out", str(tmp_path)]) == 0
    data = json.loads((tmp_path / "statics.json").read_text())
    assert set(data) == {"case", "poles", "droppers", "max_cw_deviation_m", "all_droppers_taut", "arm_checks",
                         "elasticity"}
    assert set(data["poles"][0]) == {"pole", "s_m", "stagger_m", "f_lat_N", "f_z_N", "angle_deg", "config",
                                     "f_lat_ok", "angle_ok"}
    assert [p["pole"] for p in data["poles"]] == list(range(1, 22))  # the end poles anchor the wires
    assert data["arm_checks"]["ok"] is True and "warning" not in capsys.readouterr().err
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
    n, arms = len(st0.l0_m), len(st0.arms)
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
    softens what holds the wire: the default registration tube lets the steady arm's node
    give more under a vertical load than a hinge fixed in space."""
    from pathlib import Path

    from pantoexu.case import CaseError, vary
    from pantoexu.catenary.assemble import HingeSupports, ground_bars, node_dofs

    e = np.array([[0.6, 0.0, 0.8]])
    EA, L, F, ks = 1e6, 1.2, 400.0, 2e5
    support = HingeSupports(np.eye(3)[None] * ks, np.zeros((1, 3, 3)), np.zeros(1))
    K, _, _ = ground_bars(np.array([0]), e, np.array([L]), EA, np.array([F]), 1.0, 6, support)
    k = K.toarray()[:3, :3]
    across = np.array([0.8, 0.0, -0.6])
    assert e[0] @ k @ e[0] == pytest.approx(1 / (L / EA + 1 / ks), rel=1e-12)
    assert across @ k @ across == pytest.approx(1 / (L / F + 1 / ks), rel=1e-12)
    assert np.allclose(k, k.T)

    case = load_case(Path(__file__).parent / "data" / "short_curve.toml")
    assert case.catenary.steady_arm.support_stiffness_N_per_m == "tube"  # the tube by default
    tube = initialise(case)
    rigid = initialise(vary(case, {"catenary.steady_arm.support_stiffness_N_per_m": "rigid"}))
    assert np.abs(tube.u - rigid.u).max() < 1e-9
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
    assert vertical_give(tube) > vertical_give(rigid) > 0
    with pytest.raises(CaseError, match="support_stiffness_N_per_m.*each within"):
        vary(case, {"catenary.steady_arm.support_stiffness_N_per_m": [1e7, 1e7, 0.0]})
    with pytest.raises(CaseError, match="support_stiffness_N_per_m.*rigid"):
        vary(case, {"catenary.steady_arm.support_stiffness_N_per_m": "soft"})
    with pytest.raises(CaseError, match="registration_mass_kg.*rigid support"):
        vary(case, {"catenary.steady_arm.support_stiffness_N_per_m": "rigid",
                    "catenary.steady_arm.registration_mass_kg": 2.0})
    with pytest.raises(CaseError, match="support_damping_Ns_per_m.*0-"):
        vary(case, {"catenary.steady_arm.support_damping_Ns_per_m": [1.0, -1.0, 1.0]})


def test_registration_tube_tip_against_a_cantilevered_beam():
    """The default support's closed forms against pantoexu's own beam element: a tube
    cantilevered over 1 m in 8 elements, clamped at one end. Hermite beams are exact at
    the nodes for a tip load, so the tip stiffness is 3EI/L^3 to round-off, and EA/L
    along the tube; the first bending frequency is within 2 % of the one-mass estimate
    sqrt(k_tip / m_tip) with Rayleigh's 33/140 of the tube's mass (which is 1.5 % high)."""
    import scipy.linalg

    from pantoexu.catenary.beam import beam_local
    from pantoexu.catenary.registration import DEFAULT_TUBE as tube

    assert tube.second_moment_m4() == pytest.approx(math.pi / 64 * (0.042**4 - 0.034**4), rel=1e-12)
    assert tube.second_moment_m4() == pytest.approx(8.715e-8, rel=1e-3)  # by hand, mm^4: 87 150
    n_el, L = 8, tube.length_m
    E, A, I = tube.youngs_modulus_Pa, tube.area_m2(), tube.second_moment_m4()
    rhoA = tube.density_kg_per_m3 * A
    le = np.full(n_el, L / n_el)
    KL, _, Ml = beam_local(le, np.full(n_el, E * A), np.full(n_el, E * I), np.full(n_el, E * I),
                           np.full(n_el, rhoA), np.full(n_el, rhoA * 1e-4), np.full(n_el, 1e-4))
    n = 6 * (n_el + 1)
    K, M = np.zeros((n, n)), np.zeros((n, n))
    for j in range(n_el):
        K[6 * j:6 * j + 12, 6 * j:6 * j + 12] += KL[j]
        M[6 * j:6 * j + 12, 6 * j:6 * j + 12] += Ml[j]
    free = np.arange(6, n)  # node 0 clamped
    flex = np.linalg.inv(K[np.ix_(free, free)])
    tip = n - 6 - 6  # the tip node's first DOF among the free ones
    k_along_track, k_axial, k_vertical = tube.stiffness_N_per_m()
    assert 1 / flex[tip + 2, tip + 2] == pytest.approx(k_vertical, rel=1e-9)
    assert 1 / flex[tip + 1, tip + 1] == pytest.approx(k_along_track, rel=1e-9)
    assert 1 / flex[tip, tip] == pytest.approx(k_axial, rel=1e-9)
    w2 = scipy.linalg.eigh(K[np.ix_(free, free)], M[np.ix_(free, free)], eigvals_only=True)
    bending = np.sqrt(w2.min())  # the two bending planes share the lowest frequency
    assert np.sqrt(k_vertical / tube.tip_mass_kg()) == pytest.approx(bending, rel=0.02)
    assert np.sqrt(k_vertical / tube.tip_mass_kg()) > bending


def test_hinge_mass_and_damping_condensed_onto_the_wire_node():
    """A wire node on a stiff arm (1e7 N/m) whose hinge has a mass m_h on a support k_s,
    c_s, along one line: the condensed one-DOF node has the exact two-DOF system's lower
    frequency to 1e-4 (the hinge's own mode is at sqrt(1e7 / m_h), far above), and the
    support's damper acts on the node with T^2 = (k_a / (k_a + k_s))^2."""
    from pantoexu.catenary.assemble import HingeSupports, ground_bars

    ka, ks, cs, m_arm, m_h, m_node = 1e7, 2e4, 10.0, 1.0, 0.6, 5.0
    e = np.array([[1.0, 0.0, 0.0]])
    support = HingeSupports(np.eye(3)[None] * ks, np.eye(3)[None] * cs, np.array([m_h]))
    K, M, C = ground_bars(np.array([0]), e, np.array([1.0]), ka, np.array([0.0]), m_arm, 6, support)
    k, m, c = K.toarray()[0, 0], M.toarray()[0, 0] + m_node, C.toarray()[0, 0]
    K2 = np.array([[ka, -ka], [-ka, ka + ks]])
    M2 = np.array([[m_node + m_arm / 3, m_arm / 6], [m_arm / 6, m_arm / 3 + m_h]])
    import scipy.linalg
    exact = np.sqrt(scipy.linalg.eigh(K2, M2, eigvals_only=True).min())
    assert np.sqrt(k / m) == pytest.approx(exact, rel=1e-4)
    assert k == pytest.approx(1 / (1 / ka + 1 / ks), rel=1e-12)
    assert c == pytest.approx(cs * (ka / (ka + ks)) ** 2, rel=1e-12)
    # a rigid support: the hinge fixed, the node carries a third of the arm, no damper
    K, M, C = ground_bars(np.array([0]), e, np.array([1.0]), ka, np.array([0.0]), m_arm, 6, None)
    assert M.toarray()[0, 0] == pytest.approx(m_arm / 3) and C.nnz == 0


def test_the_statics_state_their_design_checks(tmp_path, capsys):
    """method.md 5's rules per steady arm: on R = 4000 m (+200, -200) the inner-side arms on
    the curve turn steep (63.8 deg); statics.json marks them, names them in arm_checks, and
    `pantoexu statics` and `check` print one line per group of consecutive poles."""
    from pantoexu.constants import ARM_ANGLE_MAX_DEG, ARM_LATERAL_MIN_N

    r4000 = STRAIGHT.parent / "r4000.toml"
    assert main(["statics", str(r4000), "--out", str(tmp_path)]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    data = json.loads((tmp_path / "statics.json").read_text())
    steep = [p for p in data["poles"] if p["angle_deg"] > ARM_ANGLE_MAX_DEG]
    assert steep and all(not p["angle_ok"] for p in steep) and max(p["angle_deg"] for p in steep) > 60
    assert all(p["f_lat_ok"] == (p["f_lat_N"] >= ARM_LATERAL_MIN_N) for p in data["poles"])
    checks = data["arm_checks"]
    assert checks["ok"] is False and checks["angle_failing_poles"] == sorted(p["pole"] for p in steep)
    angle_lines = [line for line in err if "arm angle" in line]
    assert angle_lines == ["warning: steady arms at poles 9-21, every second (7 arms, 495-1155 m, stagger +200 mm): "
                           "arm angle up to 63.8 deg, above the 20 deg maximum (a hard spot) (method.md 5)"]
    assert [p["pole"] for p in steep] == list(range(9, 22, 2))
    assert main(["check", str(r4000)]) == 0
    out = capsys.readouterr()
    assert "do not all meet" in out.out and [line for line in out.err.splitlines() if "arm angle" in line] == angle_lines


def test_a_weak_lateral_force_is_reported_and_the_wind_blows_the_line_out(tmp_path, capsys):
    """A short case in a 25 m/s crosswind: arms whose lateral force falls below 80 N are
    named, and the statics say how far the line was blown out."""
    case = edited_case(tmp_path, [(r"^\[run\]", "[wind]\nmean_speed_m_per_s = 25.0\n\n[run]")],
                       base=Path(__file__).parent / "data" / "short_straight.toml")
    assert main(["statics", str(case), "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err
    data = json.loads((tmp_path / "o" / "statics.json").read_text())
    weak = [p["pole"] for p in data["poles"] if not p["f_lat_ok"]]
    assert weak == [1, 3] and data["arm_checks"]["f_lat_failing_poles"] == weak
    assert "steady arms at poles 1-3, every second (2 arms, 55-165 m, stagger +200 mm): lateral force down to 68 N" \
        in err
    assert "wind 25 m/s: the line was blown out statically, up to 81 mm at mid-span" in err
    assert "within the strip's usable 400 mm" in err
