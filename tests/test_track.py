"""Track reconstruction against exact geometry (method.md 2)."""
import math

import numpy as np
from scipy.special import fresnel

from pantoexu.case import Segment, TrackSpec, TrackTable
from pantoexu.track import Track


def test_circular_arc_closes_onto_exact_circle():
    R = 1000.0
    tr = Track.from_spec(TrackSpec(segments=(Segment("circular", 1000.0, R, 0.0),)))
    s = np.linspace(0, 1000, 2001)
    exact = np.stack([R * np.sin(s / R), R * (1 - np.cos(s / R)), 0 * s], axis=1)
    err = np.linalg.norm(tr.position(s) - exact, axis=1).max()
    assert err < 1e-6  # metres: far below the 1 mm the spec asks for


def test_right_curve_turns_right():
    tr = Track.from_spec(TrackSpec(segments=(Segment("circular", 100.0, -500.0, 0.0),)))
    assert tr.position(100.0)[1] < -9.0


def test_clothoid_matches_fresnel_closed_form():
    L, R = 200.0, 1000.0  # curvature rises linearly from 0 to 1/R over L
    tr = Track.from_spec(TrackSpec(segments=(Segment("clothoid", L, R, 0.0),)))
    A = math.sqrt(R * L)
    s = np.linspace(0, L, 101)
    S, C = fresnel(s / (A * math.sqrt(math.pi)))
    exact = np.stack([A * math.sqrt(math.pi) * C, A * math.sqrt(math.pi) * S, 0 * s], axis=1)
    assert np.abs(tr.position(s) - exact).max() < 1e-7
    # heading psi = s^2 / (2 A^2)
    assert np.allclose(tr.psi(s), s**2 / (2 * A * A), atol=1e-10)


def _curved_track():
    segs = (Segment("straight", 100.0), Segment("clothoid", 150.0, 800.0, 150.0),
            Segment("circular", 300.0, 800.0, 150.0), Segment("clothoid", 150.0, -2000.0, 60.0))
    return Track.from_spec(TrackSpec(segments=segs, profile_s_m=(0.0, 300.0, 700.0),
                                     profile_z_m=(0.0, 3.0, 1.0)))


def test_frame_is_orthonormal_and_right_handed():
    tr = _curved_track()
    A = tr.frame(np.linspace(0, tr.length_m, 777))
    eye = np.einsum("nji,njk->nik", A, A)
    assert np.abs(eye - np.eye(3)).max() < 1e-12
    assert np.allclose(np.linalg.det(A), 1.0, atol=1e-12)
    # xi is the derivative of the position
    s = np.linspace(1, tr.length_m - 1, 50)
    h = 1e-4
    d = (tr.position(s + h) - tr.position(s - h)) / (2 * h)
    assert np.abs(d - tr.frame(s)[:, :, 0]).max() < 1e-7


def test_cant_angle_is_the_given_one_and_leans_inwards():
    tr = _curved_track()
    s = 400.0  # middle of the left circular curve, 150 mm cant
    A = tr.frame(s)
    phi = math.asin(0.150 / 1.5)
    h = np.cross([0, 0, 1.0], A[:, 0])
    h /= np.linalg.norm(h)
    # the rotation about xi from the horizontal normal to eta is the cant angle
    assert math.isclose(A[:, 1] @ h, math.cos(phi), abs_tol=1e-9)
    assert A[:, 2] @ h > 0  # zeta leans towards the centre of a left curve
    # in the final right-hand transition the lean flips to the right
    A2 = tr.frame(tr.length_m - 1.0)
    h2 = np.cross([0, 0, 1.0], A2[:, 0])
    assert A2[:, 2] @ h2 < 0


def test_vertical_profile_is_followed():
    tr = _curved_track()
    assert abs(tr.position(300.0)[2] - 3.0) < 1e-3
    assert abs(tr.position(0.0)[2]) < 1e-12


def test_table_input_matches_segments():
    segs = (Segment("straight", 100.0), Segment("clothoid", 100.0, 1000.0, 100.0),
            Segment("circular", 100.0, 1000.0, 100.0))
    t1 = Track.from_spec(TrackSpec(segments=segs))
    table = TrackTable((0.0, 100.0, 200.0, 300.0), (0.0, 0.0, 1e-3, 1e-3), (0.0, 0.0, 100.0, 100.0),
                       (0.0, 0.0, 0.0, 0.0))
    t2 = Track.from_spec(TrackSpec(table=table))
    s = np.linspace(0, 300, 61)
    assert np.abs(t1.position(s) - t2.position(s)).max() < 1e-9
    assert np.abs(t1.frame(s) - t2.frame(s)).max() < 1e-9


def test_clothoid_without_radius_leads_back_to_straight():
    """The two-section line: left R 3000, a clothoid with no radius_m back to straight, right R 6000."""
    from pantoexu.case import load_case
    from conftest import ROOT

    tr = Track.from_spec(load_case(ROOT / "cases" / "two_sections" / "line.toml").track)
    k = tr.curvature(np.array([100.0, 300.0, 470.0, 520.0, 1000.0, 1700.0]))
    assert np.allclose(k, [0.0, 1 / 3000, 0.5 / 3000, 0.0, 0.0, -1 / 6000], atol=1e-12)
    assert np.allclose(tr.cant(np.array([300.0, 470.0, 600.0, 1700.0])), [120.0, 60.0, 0.0, 80.0])
