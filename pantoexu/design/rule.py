"""The closed forms a layout is designed with, and the design rule they imply.

In plan the contact wire runs straight from registration to registration. With staggers
b (outside of the curve positive) at consecutive poles, spans l and the track's
curvature k = 1/R, the wire's pull on the steady arm at pole i, towards the inside, is

    f_in = T_cw [ (b_i - b_{i-1}) / l_{i-1} + (b_i - b_{i+1}) / l_i + k (l_{i-1} + l_i) / 2 ]

(it matches the statics within a few newtons: R = 4000 m, 55 m, (+200, -200): 17.5 N
against the statics' 15.7 N at the inside pole; (+200, 0): 142.6 against 143.4 N). At
mid-span the wire is (b_i + b_{i+1}) / 2 - k l^2 / 8 from the track's centreline, and the
wind blows it out by e = (q_cw + q_mw) l^2 / (8 (T_cw + T_mw)) (method.md 12), either way (the wind's
load on the registrations is left to the statics of the designed line, which apply the
case's wind);
across a span it sweeps the strip over max - min of that path.

The arm's angle from horizontal is atan(f_z / |f_in|), f_z the weight the registration
carries (the contact wire out to the first droppers, the clamp, half the arm): 66 N on the
straight benchmark line as the statics find it, 48 N at a canted curve's inside pole
(where the closed form is conservative); the statics check the designed line.

A rule (method.md 6's tables) is, per radius, the longest span and the stagger pair
(b1 at one pole, b2 at the next, b1 >= b2) that meet at both poles |f_in| >=
ARM_LATERAL_MIN_N and the angle <= ARM_ANGLE_MAX_DEG (with the design's margin), the wire
within the strip's usable half-length at mid-span under the design wind and at the
registrations, a sweep of at least min_sweep_m (the strip wears evenly), |b| <= the
stagger limit; the pair with the largest margin in the arms' pull first.

>>> from pantoexu.case import load_case
>>> line = LineData.of(load_case("cases/curve_insertion/straight.toml"), wind_m_per_s=0.0)
>>> round(pull_N(line, 0.2, -0.2, 0.2, 55.0, 55.0, 1 / 4000), 1), round(pull_N(line, -0.2, 0.2, -0.2, 55.0, 55.0, 1 / 4000), 1)
(-17.5, 622.5)
>>> best = rule_for_radius(line, 4000.0, DesignLimits(max_span_m=65.0, max_stagger_m=0.3))[0]
>>> best.span_m, best.b1_m, best.b2_m, best.binding
(65.0, 0.3, 0.15, 'max span')
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..constants import ARM_ANGLE_MAX_DEG, ARM_LATERAL_MIN_N, G


@dataclass(frozen=True)
class DesignLimits:
    """What a design must meet and may use: spans [m] from min_span_m to max_span_m in
    span_step_m, staggers within +-max_stagger_m in stagger_step_m [m], the wire sweeping
    at least min_sweep_m across each span; the arms' rules (at least f_lat_min_N, at most
    angle_max_deg: the statics check the angle), the closed forms asked for
    pull_margin_N more; the strip's usable half-length [m]."""

    @property
    def pull_N(self) -> float:
        """The least pull the closed forms accept [N]."""
        return self.f_lat_min_N + self.pull_margin_N

    max_span_m: float = 65.0
    min_span_m: float = 27.0
    span_step_m: float = 1.0
    max_stagger_m: float = 0.3
    stagger_step_m: float = 0.05
    min_sweep_m: float = 0.2
    f_lat_min_N: float = ARM_LATERAL_MIN_N
    pull_margin_N: float = 20.0  # asked above f_lat_min_N: the closed form is a few newtons off the statics
    angle_max_deg: float = ARM_ANGLE_MAX_DEG
    usable_half_length_m: float = 0.4


@dataclass(frozen=True)
class LineData:
    """The catenary's data the closed forms read: tensions [N], the contact wire's mass
    [kg/m], the weight a registration carries [N] for a span of ref_span_m (its nearest
    droppers first_dropper_m from the support) and the wind's drag on both wires [N/m]."""

    T_cw: float
    T_mw: float
    cw_kg_per_m: float
    first_dropper_m: float
    ref_span_m: float
    registration_N: float
    drag_N_per_m: float

    @classmethod
    def of(cls, case, wind_m_per_s: float | None = None) -> "LineData":
        c, w = case.catenary, case.wind
        U = w.mean_speed_m_per_s if wind_m_per_s is None else wind_m_per_s
        pressure = 0.5 * w.air_density_kg_per_m3 * U * U
        q_cw = pressure * w.cw_drag_coefficient * 2 * c.contact_wire.radius_m
        q = q_cw + pressure * w.mw_drag_coefficient * 2 * c.messenger_wire.radius_m
        first = min(c.droppers.positions_m)
        return cls(c.contact_wire.tension_N, c.messenger_wire.tension_N, c.contact_wire.mass_kg_per_m, first,
                   c.droppers.reference_span_m, (c.steady_arm.clamp_kg + 0.5 * c.steady_arm.mass_kg) * G, q)

    def arm_weight_N(self, l_prev: float, l_next: float) -> float:
        """f_z: the contact wire out to the first dropper on each side, clamp and half the arm."""
        a = self.first_dropper_m / self.ref_span_m
        return self.cw_kg_per_m * G * a * (l_prev + l_next) / 2 + self.registration_N


def pull_N(line: LineData, b_prev, b, b_next, l_prev, l_next, k) -> float:
    """f_in [N]: the wire's pull on the arm towards the inside of the curve (module docstring)."""
    return line.T_cw * ((b - b_prev) / l_prev + (b - b_next) / l_next + k * (l_prev + l_next) / 2)


def least_pull_N(line: LineData, limits: DesignLimits, l_prev, l_next):
    """The least pull an arm between spans l_prev, l_next may have [N]: f_lat_min_N, or
    what keeps its angle within angle_max_deg for the weight on the registration,
    whichever is more, plus the design's margin (arrays or numbers)."""
    angle = line.arm_weight_N(l_prev, l_next) / math.tan(math.radians(limits.angle_max_deg))
    return np.maximum(limits.f_lat_min_N, angle) + limits.pull_margin_N


def arm_ok(line: LineData, limits: DesignLimits, f_in: float, l_prev: float, l_next: float) -> tuple[bool, float]:
    """Whether an arm pulled by f_in [N] meets both rules with the design's margin, and its
    margin [N] over that least pull."""
    margin = abs(f_in) - float(least_pull_N(line, limits, l_prev, l_next))
    return margin >= 0.0, margin


def mid_span_m(line: LineData, b, b_next, l, k) -> tuple[float, float]:
    """The wire's farthest lateral positions at mid-span [m] (outside +), the wind blowing
    either way."""
    y = (b + b_next) / 2 - k * l * l / 8
    e = line.drag_N_per_m * l * l / (8 * (line.T_cw + line.T_mw))
    return y - e, y + e


def sweep_m(b, b_next, l, k) -> float:
    """How far the calm wire travels across the strip within the span [m]: its path
    (b + (b_next - b) x / l - k x (l - x) / 2) from its highest to its lowest."""
    x = np.linspace(0.0, l, 41)
    y = b + (b_next - b) * x / l - k * x * (l - x) / 2
    return float(y.max() - y.min())


@dataclass(frozen=True)
class RuleRow:
    radius_m: float
    span_m: float
    b1_m: float
    b2_m: float
    margin_N: float  # the smaller arm margin of the two poles
    binding: str  # what stops a longer span


def staggers(limits: DesignLimits) -> np.ndarray:
    n = int(round(limits.max_stagger_m / limits.stagger_step_m))
    return np.round(np.arange(-n, n + 1) * limits.stagger_step_m, 6)


def pair_ok(line: LineData, limits: DesignLimits, l: float, k: float, b1: float, b2: float) -> tuple[bool, float, str]:
    """A periodic layout (b1, b2, b1, ...) of spans l on curvature k: ok, margin [N], what fails."""
    lo, hi = mid_span_m(line, b1, b2, l, k)
    if max(abs(lo), abs(hi)) > limits.usable_half_length_m:
        return False, -math.inf, "wind" if line.drag_N_per_m > 0 else "mid-span"
    if sweep_m(b1, b2, l, k) < limits.min_sweep_m - 1e-9:
        return False, -math.inf, "sweep"
    ok1, m1 = arm_ok(line, limits, pull_N(line, b2, b1, b2, l, l, k), l, l)
    ok2, m2 = arm_ok(line, limits, pull_N(line, b1, b2, b1, l, l, k), l, l)
    return ok1 and ok2, min(m1, m2), "steady arm"


def rule_for_radius(line: LineData, radius_m: float, limits: DesignLimits) -> list[RuleRow]:
    """The feasible stagger pairs at the longest feasible span on a long curve of this
    radius (inf: straight), best margin first; empty if none meets the criteria."""
    k = 0.0 if math.isinf(radius_m) else 1.0 / radius_m
    b = staggers(limits)
    for l in np.arange(limits.max_span_m, limits.min_span_m - 1e-9, -limits.span_step_m):
        rows = []
        why = "max span"
        for b1 in b:
            for b2 in b[b <= b1]:
                ok, margin, fails = pair_ok(line, limits, float(l), k, float(b1), float(b2))
                if ok:
                    rows.append(RuleRow(radius_m, float(l), float(b1), float(b2), margin, why))
        if rows:
            if l < limits.max_span_m:
                rows = [RuleRow(r.radius_m, r.span_m, r.b1_m, r.b2_m, r.margin_N, _binding(line, limits, l + limits.span_step_m, k))
                        for r in rows]
            return sorted(rows, key=lambda r: (-r.margin_N, -r.b1_m))
    return []


def _binding(line, limits, l, k) -> str:
    """What fails for every pair at the next longer span."""
    reasons = {pair_ok(line, limits, l, k, float(b1), float(b2))[2] for b1 in staggers(limits)
               for b2 in staggers(limits) if b2 <= b1}
    for why in ("wind", "mid-span", "sweep"):
        if reasons == {why}:
            return why
    return "steady arm" if "steady arm" in reasons else " and ".join(sorted(reasons))
