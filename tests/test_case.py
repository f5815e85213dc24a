"""Case-file validation: every fault is exit code 2 and one line naming file and field."""
import pytest

from pantoexu.case import load_case
from pantoexu.cli import main
from conftest import CASES, STRAIGHT, edited_case

FAULTS = {
    "missing field": ([(r"^tension_N = 22000.0\n", "")], "catenary.contact_wire.tension_N"),
    "wrong type": ([(r"^speed_kmh = 300.0", 'speed_kmh = "fast"')], "run.speed_kmh"),
    "negative tension": ([(r"^tension_N = 16000.0", "tension_N = -16000.0")], "catenary.messenger_wire.tension_N"),
    "negative mass": ([(r"^m2_kg = 9.0", "m2_kg = -9.0")], "pantograph.m2_kg"),
    "zero span": ([(r"^n_spans = 22\nspan_m = 55.0", "span_lengths_m = [55.0, 0.0, 55.0]")], "catenary.span_lengths_m"),
    "stagger off the strip": ([(r"^stagger_mm = \[200.0, -200.0\]", "stagger_mm = [650.0, -200.0]")], "catenary.stagger_mm"),
    "window outside the line": ([(r"^window_m = \[660.0, 770.0\]", "window_m = [1100.0, 1300.0]")], "run.window_m"),
    "reversed window": ([(r"^window_m = \[660.0, 770.0\]", "window_m = [770.0, 660.0]")], "run.window_m"),
    "radius with no rule": ([(r"^stagger_mm = \[200.0, -200.0\]", 'stagger_rule = "B"'),
                             (r'^type = "straight"\nlength_m = 1210.0',
                              'type = "circular"\nlength_m = 1210.0\nradius_m = 800.0\ncant_mm = 150.0')],
                            "catenary.stagger_rule"),
    "unknown rule": ([(r"^stagger_mm = \[200.0, -200.0\]", 'stagger_rule = "Z"')], "catenary.stagger_rule"),
    "misspelt field": ([(r"^encumbrance_m = 1.2", "encumbrance_m = 1.2\nencumberance_m = 1.2")], "catenary.encumberance_m"),
    "unknown segment type": ([(r'^type = "straight"', 'type = "spiral"')], "track.segments[0].type"),
    "cant out of range": ([(r'^type = "straight"\nlength_m = 1210.0',
                            'type = "circular"\nlength_m = 1210.0\nradius_m = 4000.0\ncant_mm = 300.0')],
                          "track.segments[0].cant_mm"),
    "negative time step": ([(r"^dt_s = 0.001", "dt_s = -0.001")], "run.dt_s"),
    "bad presag shape": ([(r'^presag_shape = "end_droppers"', 'presag_shape = "cosine"')], "catenary.droppers.presag_shape"),
    "dropper outside the span": ([(r"^positions_m = \[4.5,", "positions_m = [-4.5,")], "catenary.droppers.positions_m"),
    "no elements between droppers": ([(r"^elements_between_droppers = 6", "elements_between_droppers = 0")],
                                     "catenary.elements_between_droppers"),
    "zero radius": ([(r'^type = "straight"\nlength_m = 1210.0', 'type = "circular"\nlength_m = 1210.0\nradius_m = 0.0')],
                    "track.segments[0].radius_m"),
    "chord leaves the strip on a tight curve": (
        [(r'^type = "straight"\nlength_m = 1210.0', 'type = "circular"\nlength_m = 1210.0\nradius_m = 400.0')],
        "catenary.stagger_mm"),
    "poles beyond the track": ([(r"^n_spans = 22", "n_spans = 30")], "catenary.span_lengths_m"),
    "section out of range": ([(r"^\[catenary.contact_wire\]", "[[catenary.sections]]\nfirst_pole = 0\nlast_pole = 40\n\n[catenary.contact_wire]")],
                             "catenary.sections"),
    "named window outside the line": ([(r"^uplift_allowance_m = 0.16", "uplift_allowance_m = 0.16\n[run.windows]\nfar = [1100.0, 1300.0]")],
                                      "run.windows.far"),
    "support override outside its section": (
        [(r"^\[catenary.contact_wire\]", "[[catenary.sections]]\nfirst_pole = 0\nlast_pole = 22\n"
          "[[catenary.sections.supports]]\npole = 23\nlateral_mm = 100.0\n\n[catenary.contact_wire]")],
        "catenary.sections[0].supports[0].pole"),
    "overlapping sections with coinciding wires": (
        [(r"^\[catenary.contact_wire\]", "[[catenary.sections]]\nfirst_pole = 0\nlast_pole = 12\n"
          "[[catenary.sections]]\nfirst_pole = 10\nlast_pole = 22\n\n[catenary.contact_wire]")],
        "catenary.sections[1].supports"),
    "fractional dynamic spans": ([(r"^uplift_allowance_m = 0.16", "uplift_allowance_m = 0.16\ndynamic_spans = [1.5, 3]")],
                                 "run.dynamic_spans"),
    "negative dynamic spans": ([(r"^uplift_allowance_m = 0.16", "uplift_allowance_m = 0.16\ndynamic_spans = [-1, 3]")],
                               "run.dynamic_spans"),
    "bad TOML": ([(r"^speed_kmh = 300.0", "speed_kmh = = 300")], "<syntax>"),
}


@pytest.mark.parametrize("fault", sorted(FAULTS))
def test_fault_is_one_line_exit_2(fault, tmp_path, capsys):
    edits, field = FAULTS[fault]
    path = edited_case(tmp_path, edits)
    rc = main(["check", str(path)])
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert "\n" not in err, err
    assert str(path) in err and f"'{field}'" in err, err
    assert "Traceback" not in err


def test_missing_file(tmp_path, capsys):
    assert main(["check", str(tmp_path / "nope.toml")]) == 2
    assert "file not found" in capsys.readouterr().err


def test_bundled_cases_are_valid():
    for path in sorted(CASES.glob("**/*.toml")):
        case = load_case(path)
        assert case.run.window_m[0] < case.run.window_m[1]


def test_check_describes_the_mesh(capsys):
    assert main(["check", str(STRAIGHT)]) == 0
    out = capsys.readouterr().out
    assert "spans 22" in out and "15852 DOFs" in out and "droppers   198" in out
