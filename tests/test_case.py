"""Case-file validation: every fault is exit code 2 and one line naming file and field."""
import pytest

from pantoexu.case import load_case
from pantoexu.cli import main
from conftest import STRAIGHT, case_files, edited_case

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
    "unknown segment type": ([(r'^type = "straight"', 'type = "spiral"')], "track.segments.0.type"),
    "cant out of range": ([(r'^type = "straight"\nlength_m = 1210.0',
                            'type = "circular"\nlength_m = 1210.0\nradius_m = 4000.0\ncant_mm = 300.0')],
                          "track.segments.0.cant_mm"),
    "negative time step": ([(r"^dt_s = 0.001", "dt_s = -0.001")], "run.dt_s"),
    "bad presag shape": ([(r'^presag_shape = "end_droppers"', 'presag_shape = "cosine"')], "catenary.droppers.presag_shape"),
    "dropper outside the span": ([(r"^positions_m = \[4.5,", "positions_m = [-4.5,")], "catenary.droppers.positions_m"),
    "no elements between droppers": ([(r"^elements_between_droppers = 6", "elements_between_droppers = 0")],
                                     "catenary.elements_between_droppers"),
    "zero radius": ([(r'^type = "straight"\nlength_m = 1210.0', 'type = "circular"\nlength_m = 1210.0\nradius_m = 0.0')],
                    "track.segments.0.radius_m"),
    "chord leaves the strip on a tight curve": (
        [(r'^type = "straight"\nlength_m = 1210.0', 'type = "circular"\nlength_m = 1210.0\nradius_m = 400.0')],
        "catenary.stagger_mm"),
    "poles beyond the track": ([(r"^n_spans = 22", "n_spans = 30")], "catenary.span_lengths_m"),
    "sections with a gap": ([(r"^\[catenary.contact_wire\]", "[[catenary.sections]]\nfirst_pole = 0\nlast_pole = 8\n\n"
                              "[[catenary.sections]]\nfirst_pole = 10\nlast_pole = 22\n\n[catenary.contact_wire]")],
                            "catenary.sections"),
    "section out of range": ([(r"^\[catenary.contact_wire\]", "[[catenary.sections]]\nfirst_pole = 0\nlast_pole = 40\n\n[catenary.contact_wire]")],
                             "catenary.sections"),
    "named window outside the line": ([(r"^uplift_allowance_m = 0.16", "uplift_allowance_m = 0.16\n[run.windows]\nfar = [1100.0, 1300.0]")],
                                      "run.windows.far"),
    "support override outside its section": (
        [(r"^\[catenary.contact_wire\]", "[[catenary.sections]]\nfirst_pole = 0\nlast_pole = 22\n"
          "[[catenary.sections.supports]]\npole = 23\nlateral_mm = 100.0\n\n[catenary.contact_wire]")],
        "catenary.sections.0.supports.0.pole"),
    "overlapping sections with coinciding wires": (
        [(r"^\[catenary.contact_wire\]", "[[catenary.sections]]\nfirst_pole = 0\nlast_pole = 12\n"
          "[[catenary.sections]]\nfirst_pole = 10\nlast_pole = 22\n\n[catenary.contact_wire]")],
        "catenary.sections[1].supports"),
    "fractional dynamic spans": ([(r"^uplift_allowance_m = 0.16", "uplift_allowance_m = 0.16\ndynamic_spans = [1.5, 3]")],
                                 "run.dynamic_spans"),
    "negative dynamic spans": ([(r"^uplift_allowance_m = 0.16", "uplift_allowance_m = 0.16\ndynamic_spans = [-1, 3]")],
                               "run.dynamic_spans"),
    "bad TOML": ([(r"^speed_kmh = 300.0", "speed_kmh = = 300")], "<syntax>"),
    # plausibility: what no real catenary or pantograph has
    "tension of 100 N": ([(r"^tension_N = 22000.0", "tension_N = 100.0")], "catenary.contact_wire.tension_N"),
    "tension of 1e300 N written out": ([(r"^tension_N = 22000.0", "tension_N = 1" + "0" * 300)],
                                       "catenary.contact_wire.tension_N"),
    "tension not a number": ([(r"^tension_N = 16000.0", "tension_N = nan")], "catenary.messenger_wire.tension_N"),
    "EI of 1e-300": ([(r"^EI_Nm2 = 195.0", "EI_Nm2 = 1e-300")], "catenary.contact_wire.EI_Nm2"),
    "wire EA far too low": ([(r"^EA_N = 1.5e7", "EA_N = 1.0e3")], "catenary.contact_wire.EA_N"),
    "wire of 50 kg/m": ([(r"^mass_kg_per_m = 1.07", "mass_kg_per_m = 50.0")], "catenary.messenger_wire.mass_kg_per_m"),
    "dropper EA of 1 N": ([(r"^EA_N = 2.0e5", "EA_N = 1.0")], "catenary.droppers.EA_N"),
    "steady arm 50 m long": ([(r"^length_m = 1.0", "length_m = 50.0")], "catenary.steady_arm.length_m"),
    "messenger support of 1 N/m": ([(r"^stiffness_N_per_m = 5.0e5", "stiffness_N_per_m = 1.0")],
                                   "catenary.messenger_support.stiffness_N_per_m"),
    "Rayleigh beta of 1 s": ([(r"^rayleigh_beta_s = 0.0001", "rayleigh_beta_s = 1.0")], "catenary.rayleigh_beta_s"),
    "a span of 500 m": ([(r"^n_spans = 22\nspan_m = 55.0", "span_lengths_m = [55.0, 500.0]")], "catenary.span_lengths_m"),
    "pantograph mass of 10 t": ([(r"^m1_kg = 6.0", "m1_kg = 1.0e4")], "pantograph.m1_kg"),
    "stage spring of 1e9 N/m": ([(r"^k2_N_per_m = 15500.0", "k2_N_per_m = 1.0e9")], "pantograph.k2_N_per_m"),
    "static force of 1e7 N": ([(r"^static_force_N = 162.32", "static_force_N = 1.0e7")], "pantograph.static_force_N"),
    "static force beyond the head's stroke": ([(r"^k3_N_per_m = 7000.0", "k3_N_per_m = 1000.0")],
                                              "pantograph.static_force_N"),
    "contact stiffness of 1e15 N/m": ([(r"^stiffness_N_per_m = 2.0e5", "stiffness_N_per_m = 1.0e15")],
                                      "contact.stiffness_N_per_m"),
    "speed above the wave speed": ([(r"^speed_kmh = 300.0", "speed_kmh = 500.0")], "run.speed_kmh"),
    "infinite speed": ([(r"^speed_kmh = 300.0", "speed_kmh = inf")], "run.speed_kmh"),
    "time step of 50 ms": ([(r"^dt_s = 0.001", "dt_s = 0.05")], "run.dt_s"),
    "filter above the step's Nyquist frequency": ([(r"^filter_hz = 20.0", "filter_hz = 600.0")], "run.filter_hz"),
    "start far before the line": ([(r"^uplift_allowance_m = 0.16", "uplift_allowance_m = 0.16\nstart_m = -1000.0")],
                                  "run.start_m"),
    "uplift allowance of 5 m": ([(r"^uplift_allowance_m = 0.16", "uplift_allowance_m = 5.0")], "run.uplift_allowance_m"),
    "wave-speed switch not a boolean": ([(r"^uplift_allowance_m = 0.16",
                                          'uplift_allowance_m = 0.16\nallow_speed_above_wave_speed = "yes"')],
                                        "run.allow_speed_above_wave_speed"),
    # messages: the misspelt key named as unknown, long values cut
    "misspelt required key": ([(r"^tension_N = 22000.0", "tension_n = 22000.0")], "catenary.contact_wire.tension_n"),
    "misspelt table": ([(r"^\[catenary.steady_arm\]", "[catenary.steadyarm]")], "catenary.steadyarm"),
    "a 200 000-character name": ([(r'^name = "curve_insertion_straight"', 'name = "' + "a" * 200_000 + '"')], "name"),
    "a 200 000-character speed": ([(r"^speed_kmh = 300.0", 'speed_kmh = "' + "9" * 200_000 + '"')], "run.speed_kmh"),
    "speed in m/s in place of km/h": ([(r"^speed_kmh = 300.0", "speed_m_per_s = 83.3")], "run.speed_kmh"),
    "a span of 2 m": ([(r"^span_m = 55.0", "span_m = 2.0")], "catenary.span_m"),
    "a negative span": ([(r"^span_m = 55.0", "span_m = -55.0")], "catenary.span_m"),
    "stagger in metres": ([(r"^stagger_mm = \[200.0, -200.0\]", "stagger_mm = [0.2, -0.2]")], "catenary.stagger_mm"),
    "time step of 0.1 us": ([(r"^dt_s = 0.001", "dt_s = 1e-7")], "run.dt_s"),
    "aerodynamic uplift of 1 kN": ([(r"^roof_height_m = 4.05", "roof_height_m = 4.05\naerodynamic_a_N = 1000.0")],
                                   "pantograph.aerodynamic_a_N"),
    "aerodynamic slope of 1 N/(km/h)^2": ([(r"^roof_height_m = 4.05",
                                            "roof_height_m = 4.05\naerodynamic_b_N_per_kmh2 = 1.0")],
                                          "pantograph.aerodynamic_b_N_per_kmh2"),
}
# what else the one line must say
SAYS = {
    "misspelt required key": "did you mean 'tension_N'?",
    "misspelt table": "did you mean 'steady_arm'?",
    "tension of 1e300 N written out": "1e+300: must be <= 60000",
    "speed above the wave speed": "wave speed sqrt(T/rho) = 460 km/h",
    "filter above the step's Nyquist frequency": "Nyquist frequency 500 Hz",
    "static force beyond the head's stroke": "k3_N_per_m = 1000",
    "speed in m/s in place of km/h": "this field is required; the table has 'speed_m_per_s': is it meant for "
                                     "'speed_kmh'?",
    "bad TOML": "'<syntax>' = 'line 76, column 13': not valid TOML: Invalid value",  # speed_kmh's line
    "a span of 2 m": "must be >= 5; allowed: 5-150 (real spans are 20-80 m)",
    "a negative span": "must be > 0; allowed: 5-150",
    "stagger in metres": "0.2 mm looks like metres: write 200",
    "time step of 0.1 us": "must be >= 1e-05; allowed: 1e-05-0.01",
    "tension of 100 N": "must be >= 2000; allowed: 2000-60000",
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
    assert len(err) < 400 + len(str(path)), err[:1000]
    assert SAYS.get(fault, "") in err, err


def test_at_least_40_malformed_case_files_are_tried():
    assert len(FAULTS) >= 40


def test_speed_above_70_percent_of_the_wave_speed_warns(tmp_path, capsys):
    path = edited_case(tmp_path, [(r"^speed_kmh = 300.0", "speed_kmh = 350.0")])
    assert main(["check", str(path)]) == 0
    err = capsys.readouterr().err.strip()
    assert err.startswith("warning:") and "76 % of the contact wire's wave speed" in err and "\n" not in err


def test_speed_above_the_wave_speed_runs_when_the_case_asks_for_it(tmp_path):
    path = edited_case(tmp_path, [(r"^speed_kmh = 300.0", "speed_kmh = 500.0"),
                                  (r"^uplift_allowance_m = 0.16",
                                   "uplift_allowance_m = 0.16\nallow_speed_above_wave_speed = true")])
    case = load_case(path)
    assert case.run.allow_speed_above_wave_speed and "109 %" in case.warnings[0]


def test_missing_file(tmp_path, capsys):
    assert main(["check", str(tmp_path / "nope.toml")]) == 2
    assert "file not found" in capsys.readouterr().err


def test_bundled_cases_are_valid():
    for path in case_files():
        case = load_case(path)
        assert case.run.window_m[0] < case.run.window_m[1]


def test_check_describes_the_mesh(capsys):
    assert main(["check", str(STRAIGHT)]) == 0
    out = capsys.readouterr().out
    assert "spans 22" in out and "15852 DOFs" in out and "droppers   198" in out


def test_an_empty_file_is_called_empty(tmp_path, capsys):
    for text in ("", "# only a comment\n"):
        path = tmp_path / "empty.toml"
        path.write_text(text)
        assert main(["check", str(path)]) == 2
        err = capsys.readouterr().err.strip()
        assert "\n" not in err and "the file is empty" in err and "[track]" in err, err
