"""The steady crosswind: drag on the wires, the static blow-out, its outputs (pantoexu/wind.py)."""
import copy
import json

import numpy as np
import pytest

from conftest import ROOT, edited_case
from pantoexu import initialise, load_case, simulate, statics_summary
from pantoexu.case import document, parse_case
from pantoexu.cli import main

SHORT = ROOT / "tests" / "data" / "short_straight.toml"


def _windy(case, **wind):
    data = copy.deepcopy(document(case))
    data["wind"] = wind
    return parse_case(data, case.file)


@pytest.fixture(scope="module")
def states():
    base = load_case(SHORT)
    return initialise(base), initialise(_windy(base, mean_speed_m_per_s=25.0))


def _mid_span_blowout(still, windy, kind):
    """The mid-span (82.5 m) lateral displacement of wire `kind` relative to its supports."""
    mesh = still.mesh
    du = (windy.u - still.u).reshape(-1, 6)[:, 1]
    chain = next(c for c in mesh.chains if c.kind == kind)
    s = mesh.node_s_m[chain.nodes]
    at = [chain.nodes[np.argmin(abs(s - x))] for x in (82.5, 55.0, 110.0)]
    return du[at[0]] - 0.5 * (du[at[1]] + du[at[2]])


def test_each_wire_blows_out_as_a_string_under_its_own_drag(states):
    """Wind of 25 m/s across the straight span of 55 m: each wire's mid-span blow-out
    relative to its supports is q l^2 / (8 T) of its own drag and tension (contact wire
    78.96 mm, messenger 119.4 mm); the droppers, vertical pendulums, hardly tie them
    together, so neither moves by the tied pair's (q_cw + q_mw) l^2 / (8 (T_cw + T_mw)) =
    96.0 mm, which lies between them."""
    still, windy = states
    c, w = windy.case.catenary, windy.case.wind
    rho_u2 = 0.5 * w.air_density_kg_per_m3 * w.mean_speed_m_per_s ** 2
    q_cw = rho_u2 * w.cw_drag_coefficient * 2 * c.contact_wire.radius_m
    q_mw = rho_u2 * w.mw_drag_coefficient * 2 * c.messenger_wire.radius_m
    l = 55.0
    e_cw, e_mw = q_cw * l**2 / (8 * c.contact_wire.tension_N), q_mw * l**2 / (8 * c.messenger_wire.tension_N)
    tied = (q_cw + q_mw) * l**2 / (8 * (c.contact_wire.tension_N + c.messenger_wire.tension_N))
    from pantoexu.catenary.mesh import CW, MW
    cw, mw = _mid_span_blowout(still, windy, CW), _mid_span_blowout(still, windy, MW)
    assert cw == pytest.approx(e_cw, rel=0.02) and mw == pytest.approx(e_mw, rel=0.02)
    assert cw < tied < mw


def test_statics_reports_the_blowout_and_checks_the_strip(states, tmp_path):
    still, windy = states
    summary = statics_summary(windy)
    spans = summary["wind_blowout_m"]
    assert [b["span"] for b in spans] == [0, 1, 2, 3]
    assert all(0.07 < b["lateral_m"] < 0.09 for b in spans)  # the contact wire, towards the left
    assert summary["strip_check"] == {"usable_half_length_m": 0.4, "status": "ok"}
    assert 0.2 < summary["max_lateral_m"] < 0.21
    assert "wind_blowout_m" not in statics_summary(still)  # no wind: statics.json as it was
    # the steady arms hold the wire against the wind: their lateral forces change
    assert [p.f_lat_N for p in windy.arms] != pytest.approx([p.f_lat_N for p in still.arms], rel=0.1)
    path = edited_case(tmp_path, [(r"\Z", "\n[wind]\nmean_speed_m_per_s = 40.0\nusable_half_length_m = 0.25\n")],
                       base=SHORT)
    assert main(["statics", str(path), "--out", str(tmp_path / "st")]) == 0
    data = json.loads((tmp_path / "st" / "statics.json").read_text())
    assert data["strip_check"]["status"] == "exceeded" and data["max_lateral_m"] > 0.25


def test_a_run_in_the_wind_carries_the_blowout(states):
    """The dynamic run starts from the blown-out state and keeps the wind as its constant
    load: at mid-span the contact point on the strip sits ~80 mm further left."""
    still, windy = states
    a, b = 57.0, 108.0
    calm, blown = simulate(still, start_m=a, end_m=b), simulate(windy, start_m=a, end_m=b)
    mid = np.abs(calm.s - 82.5) < 1.0
    shift = blown.lateral[mid] - calm.lateral[mid]
    assert 0.07 < shift.mean() < 0.09
    assert abs(blown.force.mean() / calm.force.mean() - 1) < 0.05


@pytest.mark.parametrize("table, field", [
    ("mean_speed_m_per_s = -5.0", "wind.mean_speed_m_per_s"),
    ("mean_speed_m_per_s = nan", "wind.mean_speed_m_per_s"),
    ("mean_speed_m_per_s = 25.0\ncw_drag_coefficient = 0.0", "wind.cw_drag_coefficient"),
    ("turbulence_intensity = 0.15", "wind.turbulence_intensity"),
    ("mean_speed_m_per_s = 25.0\nturbulence_intensity = -0.1", "wind.turbulence_intensity"),
    ("mean_speed_m_per_s = 25.0\nturbulence_intensity = inf", "wind.turbulence_intensity"),
    ("mean_speed_m_per_s = 25.0\nturbulence_intensity = 0.1\nspectrum = \"gauss\"", "wind.spectrum"),
    ("mean_speed_m_per_s = 25.0\ndropper_drag_coefficient = -1.0", "wind.dropper_drag_coefficient"),
    ("mean_speed_m_per_s = 25.0\nusable_half_length_m = 0.9", "wind.usable_half_length_m"),
])
def test_bad_wind_is_one_line_exit_2(table, field, tmp_path, capsys):
    path = edited_case(tmp_path, [(r"\Z", f"\n[wind]\n{table}\n")], base=SHORT)
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and f"'{field}'" in err, err


def test_aerodynamic_damping_is_the_drag_linearised_in_the_wire_velocity(states):
    """Wind U across a horizontal wire: the drag's derivative in the wire's velocity is
    rho C_d d U per length along the wind (lateral) and half that across it (vertical),
    on each node's half of its two elements; nothing along the wire."""
    still, windy = states
    C = (windy.C - still.C).tocsr()
    mesh, w, cw = windy.mesh, windy.case.wind, windy.case.catenary.contact_wire
    chain = mesh.cw_chains()[0]
    k = len(chain.nodes) // 2
    node = chain.nodes[k]
    half = 0.5 * np.linalg.norm(mesh.xyz[chain.nodes[k + 1]] - mesh.xyz[chain.nodes[k - 1]])
    c_lat = w.air_density_kg_per_m3 * w.cw_drag_coefficient * 2 * cw.radius_m * w.mean_speed_m_per_s * half
    block = C[6 * node:6 * node + 3, 6 * node:6 * node + 3].toarray()
    assert block[1, 1] == pytest.approx(c_lat, rel=0.01)
    assert block[2, 2] == pytest.approx(0.5 * c_lat, rel=0.01)
    assert abs(block[0, 0]) < 0.01 * c_lat


def _turbulent(case, **more):
    return _windy(case, mean_speed_m_per_s=25.0, turbulence_intensity=0.15, **more)


def test_turbulent_drag_has_the_gusts_statistics():
    """The turbulent load scales each node's mean load by (1 + u/U)|1 + u/U| - 1 = 2u/U +
    (u/U)^2: its mean over time is I^2 of the mean load and its spread 2 I (1 + I^2 / 2)^0.5,
    over a field of 10 minutes; the same seed gives the same load, another seed another."""
    from pantoexu.options import TurbulenceOptions
    case = _turbulent(load_case(SHORT))
    st = initialise(case, TurbulenceOptions(min_duration_s=600.0))
    drag = st.turbulence
    factors = np.array([drag.factor(t) for t in np.arange(0.0, 600.0, 0.1)])
    I = 0.15
    assert factors.mean() == pytest.approx(I**2, abs=0.01)
    assert factors.std(axis=0).mean() == pytest.approx(2 * I * np.sqrt(1 + I**2 / 2), rel=0.1)
    f_mean = drag.f_mean
    assert np.allclose(drag.load(12.3), f_mean * np.repeat(drag.factor(12.3), 6))
    again = initialise(case).turbulence
    other = initialise(_turbulent(load_case(SHORT), seed=1)).turbulence
    assert np.array_equal(again.load(5.0), initialise(case).turbulence.load(5.0))
    assert not np.allclose(again.load(5.0), other.load(5.0))


@pytest.mark.slow
def test_both_solvers_carry_the_gusts_alike():
    """In turbulent wind (25 m/s, 15 %) the wire sways and the force changes against the
    steady wind's run: over these 0.6 s (gusts last ~L/U = 2 s) the contact point moves
    by ~2 mm and the force by ~5 N. The co-simulation reference carries the same gusts:
    its contact point within a tenth of the sway, its force as in calm air."""
    base = load_case(SHORT)
    steady, gusty = initialise(_windy(base, mean_speed_m_per_s=25.0)), initialise(_turbulent(base))
    a, b = 57.0, 108.0
    calm = simulate(steady, start_m=a, end_m=b)
    mono = simulate(gusty, start_m=a, end_m=b)
    ref = simulate(gusty, solver="cosim", start_m=a, end_m=b)
    sway = (mono.lateral - calm.lateral)[1:]  # the reference records no lateral at t = 0
    assert np.abs(sway).max() > 1e-3
    assert np.abs((ref.lateral - calm.lateral)[1:] - sway).max() < 0.1 * np.abs(sway).max()
    assert np.abs(mono.force - calm.force).max() > 2.0
    assert ref.force.mean() == pytest.approx(mono.force.mean(), rel=0.005)
    assert np.corrcoef(ref.force, mono.force)[0, 1] > 0.99


def test_a_wire_the_wind_blows_off_the_strip_ends_the_run_with_exit_3(tmp_path, capsys):
    """Without stagger the arms hold the contact wire only as pendulums: 30 m/s blows it
    far out at mid-span, past the strip's end (0.6 m from its centre). statics.json says
    the usable strip is exceeded; the run stops where the wire leaves the strip, exit 3,
    its error one line that says when and where."""
    path = edited_case(tmp_path, [(r"^stagger_mm = \[200.0, -200.0\]", "stagger_mm = [0.0, 0.0]"),
                                  (r"\Z", "\n[wind]\nmean_speed_m_per_s = 30.0\n")], base=SHORT)
    assert main(["statics", str(path), "--out", str(tmp_path / "st")]) == 0
    data = json.loads((tmp_path / "st" / "statics.json").read_text())
    assert data["strip_check"]["status"] == "exceeded" and data["max_lateral_m"] > 0.8
    capsys.readouterr()
    assert main(["run", str(path), "--out", str(tmp_path / "run")]) == 3
    err = capsys.readouterr().err.strip().splitlines()[-1]  # after the progress lines
    assert err.startswith("error: simulation failed: dewirement at t = ") and ", s = " in err, err


def test_drag_on_the_droppers_when_asked_for():
    """With dropper_drag_coefficient the wind loads each dropper too: its full length is
    normal to the horizontal wind, so its ends get 1/2 rho C_d d U^2 l / 2 each, across the
    track; without it (the default) the droppers carry no drag."""
    from pantoexu.wind import wind_loads
    base = load_case(SHORT)
    wires = _windy(base, mean_speed_m_per_s=25.0)
    both = _windy(base, mean_speed_m_per_s=25.0, dropper_drag_coefficient=1.1)
    st = initialise(wires)
    f0 = wind_loads(wires, st.mesh, st.track)
    f1 = wind_loads(both, st.mesh, st.track)
    dn = st.mesh.dropper_nodes
    length = np.linalg.norm(st.mesh.xyz[dn[:, 1]] - st.mesh.xyz[dn[:, 0]], axis=1)
    q = 0.5 * 1.225 * 1.1 * both.catenary.droppers.diameter_m * 25.0**2
    extra = np.zeros(st.mesh.n_dofs)
    np.add.at(extra, 6 * dn[:, 0] + 1, 0.5 * q * length)
    np.add.at(extra, 6 * dn[:, 1] + 1, 0.5 * q * length)
    assert np.allclose(f1 - f0, extra, rtol=1e-9, atol=1e-12)
    assert initialise(both).C.nnz >= st.C.nnz


@pytest.mark.slow
def test_the_moving_window_carries_the_gusts():
    """The moving window (1, 1) builds a model per pole, each with the same turbulent
    field at the train's time: its contact point sways against the steady wind as the
    whole line's does, within a tenth of the sway."""
    base = load_case(SHORT)
    steady, gusty = initialise(_windy(base, mean_speed_m_per_s=25.0)), initialise(_turbulent(base))
    a, b = 57.0, 160.0
    sway = {}
    for spans in (None, (1, 1)):
        calm = simulate(steady, start_m=a, end_m=b, dynamic_spans=spans)
        gust = simulate(gusty, start_m=a, end_m=b, dynamic_spans=spans)
        sway[spans] = gust.lateral - calm.lateral
    whole, window = sway[None], sway[(1, 1)]
    assert np.abs(whole).max() > 1e-3
    assert np.abs(window - whole).max() < 0.1 * np.abs(whole).max()
