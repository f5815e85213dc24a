"""pantoexu design: the closed forms against the statics, the layout designed along a
track, its case, the rule it implies, and bad input."""
import math

import numpy as np
import pytest

from conftest import ROOT

CASES = ROOT / "cases" / "curve_insertion"


def test_the_closed_form_pull_is_the_statics_lateral_force():
    """On R = 4000 m with 55 m spans: (+200, -200) pulls the inside arm by 17.5 N (the
    statics: 15.7 N, curve_insertion table), (+200, 0) by 142.6 N (143.4 N)."""
    from pantoexu import load_case
    from pantoexu.design.rule import LineData, pull_N

    line = LineData.of(load_case(CASES / "r4000.toml"), wind_m_per_s=0.0)
    k = 1 / 4000
    assert abs(pull_N(line, 0.2, -0.2, 0.2, 55.0, 55.0, k)) == pytest.approx(15.7, abs=2.5)
    assert abs(pull_N(line, 0.2, 0.0, 0.2, 55.0, 55.0, k)) == pytest.approx(143.4, abs=2.5)


@pytest.fixture(scope="module")
def r4000_design(tmp_path_factory):
    from pantoexu.cli import main

    out = tmp_path_factory.mktemp("design") / "r4000"
    assert main(["design", str(CASES / "r4000.toml"), "--out", str(out)]) == 0
    return out


@pytest.mark.slow
def test_the_r4000_design_passes_the_statics_and_its_run(r4000_design):
    """The designed R = 4000 m line: no (+200, -200) with 55 m spans, every arm meets the
    statics' rules, and its run at 300 km/h meets sigma <= 0.3 F_m and F_max <= 350 N;
    layout.toml is a case pantoexu check and run take as it is."""
    from pantoexu import initialise, load_case
    from pantoexu.catenary.design_checks import arm_checks
    from pantoexu.cli import main

    case = load_case(r4000_design / "layout.toml")
    spans = np.array(case.catenary.span_lengths_m)
    b = [st.b1_mm for st in case.catenary.staggers]
    pairs = {(b[i], b[i + 1]) for i in range(len(b) - 1)}
    assert not ((spans == 55.0).any() and ((200.0, -200.0) in pairs or (-200.0, 200.0) in pairs))
    assert all(a["f_lat_ok"] and a["angle_ok"] for a in arm_checks(initialise(case)))
    assert main(["check", str(r4000_design / "layout.toml")]) == 0
    md = (r4000_design / "design.md").read_text()
    assert "| pole |" in md and "| candidate |" in md and (r4000_design / "design.png").exists()
    import json
    runs = sorted((r4000_design / "runs").glob("layout*/summary.json"))
    s = json.loads(runs[0].read_text())["contact_force_N"]
    assert s["std"] <= 0.3 * s["mean"] and s["max"] <= 350.0


def test_on_straight_track_the_benchmark_stagger_at_the_wind_limit(tmp_path):
    """Straight, staggers within 200 mm, 40 m/s: the alternating +-200 mm of the benchmark,
    spans up to the wind's blow-out limit (70 m for 0.4 m; evened out to 68 m)."""
    from pantoexu import load_case
    from pantoexu.cli import main
    from pantoexu.design.rule import DesignLimits, LineData, rule_for_radius

    case = load_case(CASES / "straight.toml")
    row = rule_for_radius(LineData.of(case, 40.0), math.inf, DesignLimits(max_span_m=80.0, max_stagger_m=0.2))[0]
    assert (row.span_m, row.b1_m, row.b2_m, row.binding) == (70.0, 0.2, -0.2, "wind")
    assert main(["design", str(CASES / "straight.toml"), "--out", str(tmp_path), "--max-stagger", "0.2",
                 "--max-span", "80", "--wind-speed", "40", "--static-only"]) == 0
    out = load_case(tmp_path / "layout.toml")
    b = [st.b1_mm for st in out.catenary.staggers]
    assert set(b) == {200.0, -200.0} and all(x != y for x, y in zip(b, b[1:]))
    assert 60.0 <= max(out.catenary.span_lengths_m) <= 70.0


def test_the_rule_beside_the_published_tables(capsys):
    """--rule: one row per radius with the published tables beside it; small radii take
    both staggers outside, straight track alternates."""
    from pantoexu.cli import main

    assert main(["design", "--rule", "--radii", "1000", "4000", "inf", "--catenary", str(CASES / "straight.toml")]) == 0
    out = capsys.readouterr().out
    rows = [r for r in out.splitlines() if r.startswith("| 1000") or r.startswith("| ∞") or r.startswith("| 4000")]
    assert len(rows) == 3 and "+300 | +300" in rows[0] and "+300 | -300" in rows[2]


@pytest.mark.parametrize("args, says", [
    (["--min-span", "70", "--max-span", "60"], "the shortest span must be shorter"),
    (["--max-stagger", "0.05", "--min-sweep", "0.2"], "twice --max-stagger"),
    (["--max-stagger", "0.05", "--min-sweep", "0.05", "--max-span", "30", "--static-only"],
     "no layout meets the criteria at s ="),
])
def test_bad_design_input_is_one_line_exit_2(tmp_path, capsys, args, says):
    from pantoexu.cli import main

    assert main(["design", str(CASES / "r4000.toml"), "--out", str(tmp_path)] + args) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and says in err, err


def test_the_search_takes_the_longest_spans_the_limits_let_it():
    """The 1.21 km R = 4000 m line with spans up to 65 m: 20 poles, the least any layout
    can have (1210 / 65 = 18.6 spans); up to 55 m: 24, one more than the least (the walk
    is greedy: its spans even out at 53 m, where 22 spans of 55 m would do)."""
    from pantoexu import load_case
    from pantoexu.design import DesignLimits, LineData, candidates
    from pantoexu.track import Track

    case = load_case(CASES / "r4000.toml")
    track, line = Track.from_spec(case.track), LineData.of(case, 0.0)
    assert len(candidates(case, track, line, DesignLimits(), 3)[0].pole_s_m) == 20
    assert len(candidates(case, track, line, DesignLimits(max_span_m=55.0), 1)[0].pole_s_m) <= 23 + 1
