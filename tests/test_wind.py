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
    assert [p.f_lat_N for p in windy.poles] != pytest.approx([p.f_lat_N for p in still.poles], rel=0.1)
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
    ("mean_speed_m_per_s = 25.0\nturbulence_intensity = 0.15", "wind.turbulence_intensity"),
    ("mean_speed_m_per_s = 25.0\nusable_half_length_m = 0.9", "wind.usable_half_length_m"),
])
def test_bad_wind_is_one_line_exit_2(table, field, tmp_path, capsys):
    path = edited_case(tmp_path, [(r"\Z", f"\n[wind]\n{table}\n")], base=SHORT)
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and f"'{field}'" in err, err
