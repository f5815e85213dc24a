"""Poles, staggers, support points and design dropper points (method.md 3, 6)."""
import math

import numpy as np
import pytest

from pantoexu.case import load_case
from pantoexu.layout import build_layout
from pantoexu.rules import RuleError, rule_row
from pantoexu.track import Track
from conftest import CASES, STRAIGHT, edited_case


def _layout(path):
    case = load_case(path)
    tr = Track.from_spec(case.track)
    return case, tr, build_layout(case, tr)


def test_straight_layout_poles_staggers_heights():
    case, tr, lay = _layout(STRAIGHT)
    assert np.allclose(lay.pole_s_m, np.arange(23) * 55.0)
    # outside positive; on a line with no curve "outside" is the right (-eta): b1 = +200 -> -0.2
    assert np.allclose(lay.stagger_m[0::2], -0.2) and np.allclose(lay.stagger_m[1::2], 0.2)
    assert np.allclose(lay.r_cw[:, 2], 5.3) and np.allclose(lay.r_mw[:, 2], 6.5)
    assert np.allclose(lay.r_cw[:, 1], lay.stagger_m)
    # pre-sag: 55 mm at mid-span, zero at the end droppers
    span0 = lay.span_droppers(0)
    assert np.allclose(lay.presag_m[span0][[0, 4, 8]], [0.0, 0.055, 0.0])
    assert np.allclose(lay.d_cw[span0][:, 2], 5.3 - lay.presag_m[span0])
    assert np.all(lay.nominal_length_m > 0.5)


def test_chord_midspan_offset_on_a_curve_is_l2_over_8R(tmp_path):
    R, l = 2000.0, 55.0
    path = edited_case(tmp_path, [
        (r'^type = "straight"\nlength_m = 1210.0', f'type = "circular"\nlength_m = 1210.0\nradius_m = {R}'),
        (r"^stagger_mm = \[200.0, -200.0\]", "stagger_mm = [0.0, 0.0]")])
    case, tr, lay = _layout(path)
    k = 7
    mid = 0.5 * (lay.r_cw[k] + lay.r_cw[k + 1])
    s_mid = 0.5 * (lay.pole_s_m[k] + lay.pole_s_m[k + 1])
    A = tr.frame(s_mid)
    offset = (mid - tr.position(s_mid)) @ A[:, 1]  # towards the centre (left) of the curve
    exact = R * (1 - math.cos(l / (2 * R)))
    assert math.isclose(offset, exact, rel_tol=1e-6)
    assert math.isclose(exact, l**2 / (8 * R), rel_tol=1e-3)


def test_curve_staggers_flip_with_the_outside():
    case, tr, lay = _layout(CASES / "curve_insertion" / "r4000.toml")
    # left curve: outside is the right; pole 13 (715 m, odd, b2 = -200 mm) is on the inner side
    assert math.isclose(lay.stagger_m[13], 0.2) and math.isclose(lay.stagger_m[12], -0.2)
    # with cant the outside support is higher (running surface tilted)
    assert lay.r_cw[12, 2] > lay.r_cw[13, 2]


def test_rule_rows_and_rule_based_poles(tmp_path):
    assert rule_row("B", 4500).span_max_m == 63 and rule_row("B", 4500).b2_mm == 0
    assert rule_row("A", math.inf).b1_mm == 400
    with pytest.raises(RuleError):
        rule_row("C", 900)
    path = edited_case(tmp_path, [(r"^n_spans = 22\nspan_m = 55.0", 'span_rule = "B"'),
                                  (r"^stagger_mm = \[200.0, -200.0\]", 'stagger_rule = "B"')])
    case, tr, lay = _layout(path)
    spans = np.diff(lay.pole_s_m)
    assert math.isclose(lay.pole_s_m[-1], 1210.0) and spans.max() <= 63.0 + 1e-9
    assert len(spans) == math.ceil(1210 / 63)
    assert np.allclose(np.abs(lay.stagger_m), 0.2)


def test_zigzag_continues_between_curves_of_opposite_hands():
    """Between a left and a right curve 'outside' changes side; the stagger parity
    shifts there so that no two poles in a row take the same side."""
    from conftest import ROOT

    case = load_case(ROOT / "cases" / "two_sections" / "line.toml")
    tr = Track.from_spec(case.track)
    lay = build_layout(case, tr)
    outside = tr.outside_sign(lay.pole_s_m)
    assert (outside[1:] != outside[:-1]).sum() == 1  # one change of side, on the straight
    assert np.all(np.sign(lay.stagger_m[1:]) != np.sign(lay.stagger_m[:-1]))
