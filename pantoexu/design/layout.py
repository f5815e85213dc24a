"""A layout designed along a track: poles and staggers chosen pole by pole with the closed
forms of pantoexu.design.rule, checked by the statics of the line they make.

Frame: positions s along the track [m]; staggers y across it, left (eta) positive, and
the track's curvature k left positive, so that S-curves need no change of sign. The
wire's pull on the arm at pole i, to the left, is

    f = T_cw [ (y_{i-1} - y_i) / l_{i-1} + (y_{i+1} - y_i) / l_i + k_i (l_{i-1} + l_i) / 2 ]

and its path across a span y(x) = y_a + (y_b - y_a) x / l + k x (l - x) / 2.

The walk: from the line's first pole (an anchor, no arm), each next pole as far as the
span limits allow such that the pole before it meets the arms' rules (with pull_margin_N
to spare, for the closed form's few newtons against the statics; the wind's load on the
registrations is the statics' to judge), the span keeps the
wire within the strip's usable half-length (the design wind either way) and sweeps it
by min_sweep_m, the line can end at the track's end (a last span of 0 or >= min_span_m),
and the next pole can still be met by some span and stagger (one pole of lookahead). The
stagger at each pole is the feasible one with the largest margin in the pull at the pole
before it. `candidates` repeats the walk with smaller stagger limits for the layouts to
rank.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, replace

import numpy as np

from ..case import Case, case_data, parse_case
from .rule import DesignLimits, LineData, least_pull_N


class DesignError(ValueError):
    """No layout meets the criteria (one line: which criterion, where, what could pass)."""


@dataclass(frozen=True)
class Candidate:
    """A designed layout: pole positions [m] along the track, staggers [m] (left +), the
    closed form's pull at each pole [N] (0 at the anchors) and its least margin [N]."""

    limits: DesignLimits
    pole_s_m: np.ndarray
    stagger_m: np.ndarray
    pull_N: np.ndarray
    margin_N: float
    bound_by: tuple[str, ...] = ()  # per span: what kept it from being longer

    @property
    def spans_m(self) -> np.ndarray:
        return np.diff(self.pole_s_m)


def _path_ok(line: LineData, limits: DesignLimits, ya, yb, l, k):
    """Whether spans of length l (arrays) from stagger ya to yb on curvature k keep the wire
    within the usable half-length (wind either way) and sweep it by min_sweep_m."""
    x = np.linspace(0.0, 1.0, 11)
    path = ya[..., None] + (yb - ya)[..., None] * x + (k * l * l / 2)[..., None] * x * (1 - x)
    e = line.drag_N_per_m * l * l / (8 * (line.T_cw + line.T_mw))
    mid = (ya + yb) / 2 + k * l * l / 8
    within = (np.abs(path).max(axis=-1) <= limits.usable_half_length_m) & (np.abs(mid) + e <= limits.usable_half_length_m)
    return within & (path.max(axis=-1) - path.min(axis=-1) >= limits.min_sweep_m - 1e-9)


def _pull(line, y_prev, y, y_next, l_prev, l_next, k):
    return line.T_cw * ((y_prev - y) / l_prev + (y_next - y) / l_next + k * (l_prev + l_next) / 2)


def walk(case: Case, track, line: LineData, limits: DesignLimits, start_m: float, end_m: float) -> Candidate:
    """The layout the walk finds (module docstring); DesignError where none can go on."""
    spans = np.arange(limits.max_span_m, limits.min_span_m - 1e-9, -limits.span_step_m)
    n = int(round(limits.max_stagger_m / limits.stagger_step_m))
    ys = np.round(np.arange(-n, n + 1) * limits.stagger_step_m, 6)
    L2, Y2 = np.meshgrid(spans, ys, indexing="ij")

    def k_at(s):
        return float(track.curvature(min(max(s, 0.0), track.length_m)))

    poles, stag, pulls, bound = [start_m], [float(ys[-1])], [0.0], []
    l_prev = None
    while poles[-1] < end_m - 1e-6:
        s = poles[-1]
        best, why, last_why = None, "the span limit", "the span limit"
        for l in spans:
            rest = end_m - s - l
            if rest < -1e-9 or 0 < rest < limits.min_span_m - 1e-9:
                last_why = "the line's end"
                continue
            k_span = k_at(s + l / 2)
            ok = _path_ok(line, limits, np.full(len(ys), stag[-1]), ys, np.full(len(ys), l), np.full(len(ys), k_span))
            why = "the wire's path (wind, strip, sweep)" if not ok.any() else "the arm at the pole"
            for j in np.flatnonzero(ok):
                y_next = float(ys[j])
                f = _pull(line, stag[-2], stag[-1], y_next, l_prev, l, k_at(s)) if l_prev is not None else 0.0
                margin = abs(f) - float(least_pull_N(line, limits, l_prev, l)) if l_prev is not None else np.inf
                if margin < 0:
                    continue
                why = "the next pole's arm"
                ahead = _next_margin(line, limits, s + l, l, stag[-1], y_next, end_m, L2, Y2, k_at)
                score = min(margin, ahead)  # the pole now and the best the next can do
                if ahead >= 0 and (best is None or score > best[0]):
                    best = (score, float(l), y_next, f)
            if best is not None:
                break
            last_why = why
        if best is None:
            raise DesignError(_why_not(line, limits, s, k_at(s)))
        _, l, y_next, f = best
        bound.append("the span limit" if l >= spans[0] - 1e-9 else last_why)
        pulls[-1] = f
        poles.append(min(s + l, end_m))
        stag.append(y_next)
        pulls.append(0.0)
        l_prev = l
    pulls, poles = np.array(pulls), np.array(poles)
    spans = np.diff(poles)
    need = least_pull_N(line, limits, spans[:-1], spans[1:]) - limits.pull_margin_N
    return Candidate(limits, poles, np.array(stag), pulls,
                     float((np.abs(pulls[1:-1]) - need).min()) if len(spans) > 1 else np.inf, tuple(bound))


def _next_margin(line, limits, s, l, y, y_next, end_m, L2, Y2, k_at) -> float:
    """The best margin [N] the pole at s (reached by a span l from stagger y, its own
    y_next) can have with some following span and stagger that keeps the wire's path
    and lets the line end: inf at the line's end, negative if none can."""
    if s >= end_m - 1e-6:
        return np.inf
    rest = end_m - s - L2
    fits = (rest > -1e-9) & ((rest < 1e-9) | (rest >= limits.min_span_m - 1e-9))
    k2 = np.array([k_at(x) for x in s + L2[:, 0] / 2])[:, None] * np.ones_like(L2)
    path = _path_ok(line, limits, np.full(L2.shape, y_next), Y2, L2, k2)
    margin = np.abs(_pull(line, y, y_next, Y2, l, L2, k_at(s))) - least_pull_N(line, limits, l, L2)
    ok = fits & path
    return float(margin[ok].max()) if ok.any() else -np.inf


def _why_not(line: LineData, limits: DesignLimits, s: float, k: float) -> str:
    """DesignError's line: where, what the criteria are, and what the periodic rule
    (design.rule) admits nearby: the smallest radius at this wind, the largest wind at
    this radius."""
    from .rule import rule_for_radius

    radius = "straight track" if abs(k) < 1e-9 else f"R = {1 / abs(k):.0f} m"
    hint = []
    if abs(k) > 1e-9:
        lo, hi = 0.0, abs(k)  # curvatures: lo admits a layout (straight, if anything does), hi does not
        if rule_for_radius(line, np.inf, limits):
            for _ in range(30):
                mid = (lo + hi) / 2
                lo, hi = (mid, hi) if rule_for_radius(line, 1 / mid, limits) else (lo, mid)
            hint.append(f"R >= {1 / lo:.0f} m could pass at this wind")
    if line.drag_N_per_m > 0:
        w_lo, w_hi = 0.0, 1.0  # shares of the design wind's drag
        here = np.inf if abs(k) < 1e-9 else 1 / abs(k)
        if rule_for_radius(replace(line, drag_N_per_m=0.0), here, limits):
            for _ in range(30):
                mid = (w_lo + w_hi) / 2
                ok = rule_for_radius(replace(line, drag_N_per_m=mid * line.drag_N_per_m), here, limits)
                w_lo, w_hi = (mid, w_hi) if ok else (w_lo, mid)
            hint.append(f"a wind of <= {np.sqrt(w_lo) * 100:.0f} % of the design wind could pass here")
    return (f"no layout meets the criteria at s = {s:.0f} m ({radius}): no span of {limits.min_span_m:g}-"
            f"{limits.max_span_m:g} m and stagger within +-{limits.max_stagger_m:g} m gives the arm there "
            f">= {limits.f_lat_min_N:g} N within {limits.angle_max_deg:g} deg (and a {limits.pull_margin_N:g} N margin) "
            f"with the wire within +-{limits.usable_half_length_m:g} m and a sweep of >= {limits.min_sweep_m:g} m"
            + (f" ({'; '.join(hint)})" if hint else " (a larger --max-stagger or --max-span could pass)"))


def candidates(case: Case, track, line: LineData, limits: DesignLimits, k: int) -> list[Candidate]:
    """Up to k distinct layouts: the walk with the stagger limit lowered step by step."""
    start, end = case.catenary.start_s_m, track.length_m
    out, seen = [], set()
    error = None
    b = limits.max_stagger_m
    while len(out) < k and b >= limits.min_sweep_m / 2 - 1e-9:
        try:
            c = _even(case, track, line, replace(limits, max_stagger_m=round(b, 6)), start, end)
        except DesignError as e:
            error = error or e
            b -= limits.stagger_step_m
            continue
        key = (tuple(np.round(c.pole_s_m, 3)), tuple(np.round(c.stagger_m, 3)))
        if key not in seen:
            seen.add(key)
            out.append(c)
        b -= limits.stagger_step_m
    if not out:
        raise error
    return sorted(out, key=lambda c: (len(c.pole_s_m), -c.margin_N))


def _even(case, track, line, limits, start, end) -> Candidate:
    """The walk, then again with the longest span cut to the mean span it found (rounded
    up to the span step): the same number of poles with spans as even as the limits let
    them be, instead of a short last one."""
    first = walk(case, track, line, limits, start, end)
    n = len(first.pole_s_m) - 1
    step = limits.span_step_m
    even = min(limits.max_span_m, step * np.ceil((end - start) / n / step - 1e-9))
    try:
        second = walk(case, track, line, replace(limits, max_span_m=float(even)), start, end)
    except DesignError:
        return first
    return second if len(second.pole_s_m) == len(first.pole_s_m) else first


def layout_case(case: Case, track, c: Candidate) -> Case:
    """The case with the candidate's poles and staggers (a complete case: span_lengths_m,
    stagger_mm and a stagger range at every pole, outside of the curve positive)."""
    data = copy.deepcopy(case_data(case))
    cat = data["catenary"]
    for key in ("n_spans", "span_m", "span_rule", "stagger_rule", "stagger_ranges", "sections"):
        cat.pop(key, None)
    cat["span_lengths_m"] = [round(float(x), 6) for x in c.spans_m]
    outside = track.outside_sign(np.clip(c.pole_s_m, 0.0, track.length_m))
    b_mm = [round(float(-o * y * 1000.0), 3) for o, y in zip(outside, c.stagger_m)]
    cat["stagger_ranges"] = [{"from_pole": i, "stagger_mm": [b, b]} for i, b in enumerate(b_mm) if i > 0]
    cat["stagger_mm"] = [b_mm[0], b_mm[0]]
    cat["start_s_m"] = float(c.pole_s_m[0])
    return parse_case(data, case.file)
