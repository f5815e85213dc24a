"""The pantograph base moving relative to the track frame (method.md 12): [base_excitation]."""
import dataclasses
import math

import numpy as np
import pytest

from conftest import ROOT, edited_case
from pantoexu import initialise, load_case, simulate
from pantoexu.case import BaseExcitation, SineMotion
from pantoexu.monolithic import MonolithicModel, RunStart
from pantoexu.pantographs import model_of
from pantoexu.excitation import base_offset
from pantoexu.passage import base_pose, case_start_m

SHORT = ROOT / "tests" / "data" / "short_straight.toml"
SINE = """
[base_excitation]
[[base_excitation.sine]]
direction = "vertical"
amplitude_m = 0.02
frequency_hz = 1.0
"""


def _excited(state, *sines):
    case = dataclasses.replace(state.case, base_excitation=BaseExcitation(tuple(sines)))
    return dataclasses.replace(state, case=case)


def _excitation_time(state, s):
    """The excitation's time at track positions s: the train's, from the case's start."""
    return (np.asarray(s) - case_start_m(state)) / (state.case.run.speed_kmh / 3.6)


def _amplitude(t, x, f):
    """Complex amplitude of x's component at f [Hz] (least squares with a constant)."""
    basis = np.column_stack([np.ones_like(t), np.sin(2 * np.pi * f * t), np.cos(2 * np.pi * f * t)])
    coef = np.linalg.lstsq(basis, x, rcond=None)[0]
    return coef[1] + 1j * coef[2]


@pytest.fixture(scope="module")
def state():
    return initialise(load_case(SHORT))


def test_the_case_file_reads_the_sines_and_refuses_what_no_car_body_does(tmp_path):
    path = edited_case(tmp_path, [(r"\Z", SINE)], base=SHORT)
    case = load_case(path)
    assert case.base_excitation.sines == (SineMotion("vertical", 0.02, 1.0, 0.0),)
    from pantoexu.case import case_data, parse_case
    assert parse_case(case_data(case), case.file) == case
    from pantoexu.cli import main
    for old, new, field in (("frequency_hz = 1.0", "frequency_hz = 30.0", "frequency_hz"),
                            ("amplitude_m = 0.02", "amplitude_m = 0.5", "amplitude_m"),
                            ("amplitude_m = 0.02", "amplitude_m = nan", "amplitude_m"),
                            ('direction = "vertical"', 'direction = "yaw"', "direction"),
                            ('direction = "vertical"', 'direction = "roll"', "amplitude_deg")):
        bad = edited_case(tmp_path, [(r"\Z", SINE.replace(old, new))], base=SHORT, name="bad.toml")
        assert main(["check", str(bad)]) == 2, (old, new)


def test_the_base_pose_moves_by_the_sines_in_the_track_frame(state):
    pant = model_of(state.case.pantograph)
    st = _excited(state, SineMotion("vertical", 0.02, 1.0), SineMotion("lateral", 0.01, 0.5, 0.3),
                  SineMotion("roll", math.radians(1.0), 2.0))
    s = np.array([2.0, 30.0, 61.0])
    r_t, A_t = base_pose(state, pant, s)
    r, A = base_pose(st, pant, s)
    y, z, phi = base_offset(st.case.base_excitation, _excitation_time(st, s))
    for i in range(len(s)):
        rel = A_t[i].T @ (r[i] - (r_t[i] - pant.roof_height_m * A_t[i][:, 2]))  # from the rail level, track axes
        c, si = math.cos(phi[i]), math.sin(phi[i])
        expected = np.array([0.0, c * y[i] - si * (pant.roof_height_m + z[i]), si * y[i] + c * (pant.roof_height_m + z[i])])
        assert np.allclose(rel, expected, atol=1e-12)
        assert np.allclose(A_t[i].T @ A[i], [[1, 0, 0], [0, c, -si], [0, si, c]], atol=1e-12)
    assert z[0] == 0.0 and phi[0] == 0.0 and y[0] == pytest.approx(0.01 * math.sin(0.3))  # at the start: the phases


@pytest.mark.slow
def test_a_vertical_bounce_against_a_rigid_wire_gives_the_three_mass_models_force(state):
    """The base moving 20 mm up and down at 1 Hz (and, in a second run, 2 Hz), the wire
    held rigid: the contact force's component at that frequency is the three-mass model's
    base transmissibility F_c/z_b times the amplitude, within 1 % and 1 degree."""
    pant = model_of(state.case.pantograph)
    K = state.case.contact.stiffness_N_per_m
    slow = dataclasses.replace(state.case, run=dataclasses.replace(state.case.run, speed_kmh=0.0036))
    for f in (1.0, 2.0):
        st = _excited(dataclasses.replace(state, case=slow), SineMotion("vertical", 0.02, f))
        m = MonolithicModel(st, dt_s=2e-3, start_m=100.0, end_m=100.0 + 8.0 * 0.001, start=RunStart.rigid_wire())
        run = m.simulate()
        keep = run.t > 3.0
        z_b = base_offset(st.case.base_excitation, _excitation_time(st, run.s))[1]
        measured = _amplitude(run.t[keep], run.force[keep], f) / _amplitude(run.t[keep], z_b[keep], f)
        H = pant.base_transmissibility(f, K)[0]
        assert abs(abs(measured) / abs(H) - 1) < 0.01, (f, measured, H)
        assert abs(np.angle(measured / H)) < math.radians(1.0), (f, measured, H)
        assert run.force[keep].min() > 0.0  # in contact where measured: a linear response


def test_a_lateral_sway_moves_the_contact_point_along_the_strip(state):
    """A 20 mm lateral sway at 2 Hz moves the contact point on the strip by the sway,
    opposite (the strip moves under the wire), on top of the unexcited run's sweep."""
    a, b = 57.0, 107.0
    sway = SineMotion("lateral", 0.02, 2.0)
    plain = simulate(state, start_m=a, end_m=b)
    swayed = simulate(_excited(state, sway), start_m=a, end_m=b)
    y, _, _ = base_offset(BaseExcitation((sway,)), _excitation_time(state, swayed.s))
    assert np.abs(swayed.lateral - plain.lateral + y).max() < 1.5e-3
    assert np.ptp(y) > 0.035  # a whole period


@pytest.mark.slow
def test_both_solvers_agree_with_a_bouncing_base(state):
    """A 20 mm bounce at 2 Hz on the short straight case: the monolithic model and the
    co-simulation reference agree within the agreement tests' tolerances, and the bounce
    changes the force (so the test can tell)."""
    st = _excited(state, SineMotion("vertical", 0.02, 2.0, 0.5))
    a, b = 57.0, 110.0
    mono, ref = simulate(st, start_m=a, end_m=b), simulate(st, "cosim", start_m=a, end_m=b)
    plain = simulate(state, start_m=a, end_m=b)
    assert abs(mono.force.mean() / ref.force.mean() - 1) < 0.005
    assert abs(mono.force.std() / ref.force.std() - 1) < 0.02
    assert abs(mono.force.max() / ref.force.max() - 1) < 0.03
    assert np.corrcoef(mono.force, ref.force)[0, 1] > 0.99
    assert np.abs(mono.force - plain.force).max() > 5.0


def test_a_table_sampled_from_a_sine_moves_the_base_as_the_sine(state):
    """A vertical table in time (every 0.02 s) and a lateral table along the track (every
    0.5 m) sampled from sines give the sines' offsets through their splines to 1e-4 of
    the amplitude, and a run on the table gives the sine's contact force within 0.05 N."""
    from pantoexu.case import MotionTable
    v = state.case.run.speed_kmh / 3.6
    t = np.arange(-0.1, 2.0, 0.02)
    s = np.arange(0.0, 225.0, 0.5)
    vertical = MotionTable("time", tuple(t), (0.0,) * len(t), tuple(0.02 * np.sin(2 * np.pi * 1.5 * t)),
                           (0.0,) * len(t))
    lateral = MotionTable("track", tuple(s), tuple(0.01 * np.sin(2 * np.pi * s / 40.0)), (0.0,) * len(s),
                          (0.0,) * len(s))
    tt = np.linspace(0.0, 1.8, 377)
    assert np.abs(base_offset(BaseExcitation(table=vertical), tt)[1] - 0.02 * np.sin(2 * np.pi * 1.5 * tt)).max() < 2e-6
    ss = np.linspace(3.0, 220.0, 311)
    assert np.abs(base_offset(BaseExcitation(table=lateral), ss * 0, ss)[0]
                  - 0.01 * np.sin(2 * np.pi * ss / 40.0)).max() < 1e-6
    a, b = 57.0, 75.0
    st_sine = _excited(state, SineMotion("vertical", 0.02, 1.5))
    case = dataclasses.replace(state.case, base_excitation=BaseExcitation(table=vertical))
    st_table = dataclasses.replace(state, case=case)
    assert (b - a) / v < 1.8
    sine, table = simulate(st_sine, start_m=a, end_m=b), simulate(st_table, start_m=a, end_m=b)
    assert np.abs(sine.force - table.force).max() < 0.05
    assert np.abs(sine.force - simulate(state, start_m=a, end_m=b).force).max() > 5.0


def test_a_psd_makes_a_process_of_that_spectrum(state):
    """A flat vertical PSD of 1e-4 m^2/Hz over 0.5-2 Hz as 200 harmonics: the process's
    variance is the PSD's integral, 1.5e-4 m^2, to 1e-9 (the midpoint rule of a flat
    PSD), its time average over 20 min is that within 5 %, its Welch spectrum is flat at
    1e-4 within 25 % in the band and 1 % of it outside; the seed reproduces it."""
    import scipy.signal

    from pantoexu.case import MotionPSD
    from pantoexu.excitation import psd_sines
    psd = MotionPSD("vertical", (0.5, 2.0), (1e-4, 1e-4), 200, seed=7)
    sines = psd_sines(psd)
    assert sum(m.amplitude**2 / 2 for m in sines) == pytest.approx(1.5e-4, rel=1e-9)
    exc = BaseExcitation(psds=(psd,))
    fs = 20.0
    t = np.arange(0.0, 1200.0, 1 / fs)
    z = base_offset(exc, t)[1]
    assert z.var() == pytest.approx(1.5e-4, rel=0.05)
    f, S = scipy.signal.welch(z, fs=fs, nperseg=256)  # bins of 0.08 Hz: ~10 harmonics each
    band = (f > 0.7) & (f < 1.8)
    assert np.abs(S[band] / 1e-4 - 1).max() < 0.25
    assert S[(f > 3.0)].max() < 1e-6
    assert np.array_equal(base_offset(exc, t[:50])[1], base_offset(BaseExcitation(psds=(psd,)), t[:50])[1])
    other = BaseExcitation(psds=(dataclasses.replace(psd, seed=8),))
    assert not np.allclose(base_offset(other, t[:50])[1], z[:50])


@pytest.mark.parametrize("table, field", [
    ("[base_excitation.table]\ntime_s = [0.0, 1.0, 2.0, 3.0]\ns_m = [0.0, 1.0, 2.0, 3.0]\nvertical_m = [0, 0, 0, 0]",
     "base_excitation.table.time_s"),
    ("[base_excitation.table]\ntime_s = [0.0, 2.0, 1.0, 3.0]\nvertical_m = [0, 0, 0, 0]",
     "base_excitation.table.time_s"),
    ("[base_excitation.table]\ntime_s = [0.0, 1.0, 2.0, 3.0]\nvertical_m = [0, 0, 0]",
     "base_excitation.table.vertical_m"),
    ("[base_excitation.table]\ntime_s = [0.0, 1.0, 2.0, 3.0]\nvertical_m = [0, 0.5, 0, 0]",
     "base_excitation.table.vertical_m"),
    ("[base_excitation.table]\ntime_s = [0.0, 1.0, 2.0, 3.0]", "base_excitation.table.vertical_m"),
    ('[[base_excitation.psd]]\ndirection = "vertical"\nfrequency_hz = [0.5, 40.0]\npsd_m2_per_hz = [1e-4, 1e-4]',
     "base_excitation.psd.0.frequency_hz"),
    ('[[base_excitation.psd]]\ndirection = "vertical"\nfrequency_hz = [0.5, 2.0]\npsd_m2_per_hz = [1e-4, -1.0]',
     "base_excitation.psd.0.psd_m2_per_hz"),
    ('[[base_excitation.psd]]\ndirection = "roll"\nfrequency_hz = [0.5, 2.0]\npsd_m2_per_hz = [1e-4, 1e-4]',
     "base_excitation.psd.0.psd_m2_per_hz"),  # "did you mean 'psd_deg2_per_hz'?"
])
def test_bad_tables_and_psds_are_one_line_exit_2(table, field, tmp_path, capsys):
    from pantoexu.cli import main
    path = edited_case(tmp_path, [(r"\Z", f"\n{table}\n")], base=SHORT)
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and f"'{field}'" in err, err


def test_a_table_and_a_psd_in_a_case_file_round_trip(tmp_path):
    from pantoexu.case import case_data, parse_case
    text = ("[base_excitation.table]\ns_m = [0.0, 50.0, 100.0, 150.0]\nlateral_m = [0.0, 0.01, 0.0, -0.01]\n"
            '[[base_excitation.psd]]\ndirection = "vertical"\nfrequency_hz = [0.5, 2.0]\npsd_m2_per_hz = [1e-4, 1e-5]\n')
    case = load_case(edited_case(tmp_path, [(r"\Z", "\n" + text)], base=SHORT))
    assert case.base_excitation.table.axis == "track" and len(case.base_excitation.psds) == 1
    assert parse_case(case_data(case), case.file) == case
    assert any("base_excitation.table covers 0-150 m" in w for w in case.warnings)
