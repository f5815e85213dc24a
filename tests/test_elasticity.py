"""The line's static elasticity (catenary.elasticity): exact against the statics' own
active-set solve, the mid-span against l / (4 (T_cw + T_mw)), and statics.json."""
import json

import numpy as np
import pytest

from conftest import ROOT

SHORT = ROOT / "tests" / "data" / "short_straight.toml"


@pytest.fixture(scope="module")
def state():
    from pantoexu import initialise, load_case

    return initialise(load_case(SHORT))


def test_the_slack_droppers_compensation_is_the_statics_own_solve(state):
    """300 N pushes up enough to slacken the droppers beside the point: the compensated
    rise equals solve_static's with the load applied (its own active set, refactorised)."""
    from pantoexu.catenary.elasticity import ElasticityOptions, _points, _unit_loads, elasticity
    from pantoexu.catenary.statics import solve_static

    e = np.concatenate([sp.e_m_per_N for sp in elasticity(state, ElasticityOptions(force_N=300.0))])
    s, _ = _points(state.layout.pole_s_m, 1.0)
    loads = _unit_loads(state, s)
    drop, l0 = state.droppers, state.l0_m
    taut = np.ones(len(l0), bool)
    K, f = state.K - drop.stiffness(l0, taut), state.f0 - drop.load(l0, taut)
    slackened = 0
    for k in (59, 65, 74, 82, 109, 140):
        b = loads[:, k].toarray().ravel()
        sol = solve_static(K, f + 300.0 * b, state.fixed, drop, l0, state.taut)
        slackened += int((~sol.taut).sum())
        assert float(b @ (sol.u - state.u)) / 300.0 == pytest.approx(e[k], rel=1e-9)
    assert slackened > 0


def test_mid_span_against_the_closed_form(state):
    """Both wires pulled up together at mid-span: e = l / (4 (T_cw + T_mw)) = 0.362 mm/N for
    55 m and 22 + 16 kN; the model's inner spans give 0.369 mm/N 0.5 m from mid-span, 0.379 at the
    mid-span dropper (+2 %, +5 %: the wires' bending,
    the droppers' and supports' elasticity). Less at the supports, the line symmetric."""
    from pantoexu.catenary.elasticity import elasticity

    spans = elasticity(state)
    cat = state.case.catenary
    closed = 55.0 / (4 * (cat.contact_wire.tension_N + cat.messenger_wire.tension_N))
    for sp in spans[1:-1]:
        mid = float(sp.e_m_per_N[np.argmin(np.abs(sp.s_m - sp.s_m.mean()))])
        assert mid == pytest.approx(closed, rel=0.05)
        assert sp.e_m_per_N.min() < 0.6 * mid and 0.3 < sp.non_uniformity < 0.5
    assert np.allclose(spans[1].e_m_per_N, spans[2].e_m_per_N[::-1], rtol=1e-6)
    assert spans[0].e_m_per_N[0] == 0.0  # the line's end is pinned


def test_statics_writes_the_elasticity(tmp_path, capsys):
    from pantoexu.cli import main

    assert main(["statics", str(SHORT), "--out", str(tmp_path)]) == 0
    d = json.loads((tmp_path / "statics.json").read_text())
    sp = d["elasticity"][1]
    assert set(sp) >= {"span", "s_m", "e_mm_per_N", "non_uniformity", "e_max_mm_per_N", "e_min_mm_per_N"}
    assert len(sp["s_m"]) == len(sp["e_mm_per_N"]) == 56 and sp["s_m"][0] == 55.0
    assert (tmp_path / "elasticity.png").stat().st_size > 10_000
    assert "non-uniformity" in capsys.readouterr().out


def test_a_support_against_its_arm_and_the_wires_in_series(state):
    """At a steady arm: the arm (a bar of EA along its pull F, geometric stiffness F / L
    across it) in series with the registration tube's springs at its hinge, in parallel
    with the wires on either side: the contact wire a string T_cw / a to the first dropper
    a away, whose point the messenger holds as strings to its support (T_mw / a) and,
    with the contact wire, to the next support ((T_cw + T_mw) / (l - a)). For 4.5 m and
    55 m: 0.2035 mm/N (the arm 334 N/m, each side 2290 N/m); the model 0.1930-0.1939 mm/N
    (-5 %: the wires' bending near the
    clamp and the droppers' own stretch left out of the closed form)."""
    from pantoexu.catenary.elasticity import elasticity
    from pantoexu.catenary.registration import support_of

    cat = state.case.catenary
    T_cw, T_mw, arm = cat.contact_wire.tension_N, cat.messenger_wire.tension_N, cat.steady_arm
    l, a = 55.0, float(state.layout.dropper_s_m[0] - state.layout.pole_s_m[0])
    k_cw, k_hold = T_cw / a, T_mw / a + (T_cw + T_mw) / (l - a)
    k_side = k_cw * k_hold / (k_cw + k_hold)  # the contact wire in series with its first dropper's point
    spans = elasticity(state)
    for i, mesh_arm in enumerate(state.mesh.arms):
        node = mesh_arm.cw_node
        e = state.arm_hinge[i] - (state.mesh.xyz[node] + state.u[6 * node:6 * node + 3])
        e /= np.linalg.norm(e)
        F = float(state.arm_force_N[i])
        K_bar = arm.EA_N / arm.length_m * np.outer(e, e) + F / arm.length_m * (np.eye(3) - np.outer(e, e))
        # the tube's springs (along, across, vertical) in the track frame: on straight track the global axes
        C = np.linalg.inv(K_bar) + np.diag(1.0 / np.array(support_of(arm).stiffness_N_per_m))
        k_arm = 1.0 / C[2, 2]
        closed = 1.0 / (k_arm + 2 * k_side)
        model = float(spans[mesh_arm.pole].e_m_per_N[0])
        assert model == pytest.approx(closed, rel=0.08), (mesh_arm.pole, model, closed)
        assert model < closed  # what the closed form leaves out stiffens the support


def test_a_curved_lines_last_support_is_found():
    """On the R = 6000 m curve-insertion case the contact wire's last node, at the last
    pole, lies a hair before the track's normal plane there: the elasticity takes it (it
    stopped `pantoexu statics` and the approval dossier with "no contact wire above the
    track at s = 1210.0 m"); the pinned end's rise is zero."""
    from pantoexu import initialise, load_case
    from pantoexu.catenary.elasticity import elasticity

    spans = elasticity(initialise(load_case(ROOT / "cases" / "curve_insertion" / "r6000.toml")))
    assert spans[-1].s_m[-1] == pytest.approx(1210.0) and spans[-1].e_m_per_N[-1] == 0.0
    assert 0.3 < spans[10].non_uniformity < 0.5
