"""The pantograph base moving relative to the track frame (method.md 12): [base_excitation]."""
import dataclasses
import math

import numpy as np
import pytest

from conftest import ROOT, edited_case
from pantoexu import initialise, load_case, simulate
from pantoexu.case import BaseExcitation, SineMotion
from pantoexu.monolithic import MonolithicModel
from pantoexu.pantograph import PantographModel
from pantoexu.passage import base_offset, base_pose, case_start_m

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
    pant = PantographModel.from_spec(state.case.pantograph)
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


def test_a_vertical_bounce_against_a_rigid_wire_gives_the_three_mass_models_force(state):
    """The base moving 20 mm up and down at 1 Hz (and, in a second run, 2 Hz), the wire
    held rigid: the contact force's component at that frequency is the three-mass model's
    base transmissibility F_c/z_b times the amplitude, within 1 % and 1 degree."""
    pant = PantographModel.from_spec(state.case.pantograph)
    K = state.case.contact.stiffness_N_per_m
    slow = dataclasses.replace(state.case, run=dataclasses.replace(state.case.run, speed_kmh=0.0036))
    for f in (1.0, 2.0):
        st = _excited(dataclasses.replace(state, case=slow), SineMotion("vertical", 0.02, f))
        m = MonolithicModel(st, dt_s=2e-3, start_m=100.0, end_m=100.0 + 8.0 * 0.001, rigid_wire=True)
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
