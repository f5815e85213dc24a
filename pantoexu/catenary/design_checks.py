"""The static design checks of the steady arms (method.md 5) and the wind's blow-out, as
statics.json and the command line report them.

Each steady arm is checked against the design rules from practice (constants
ARM_LATERAL_MIN_N, ARM_ANGLE_MAX_DEG: Kiessling et al.): the wire's horizontal lateral
force on the arm at least 80 N, so that the arm stays in tension with a margin against
gusts and the pantograph's uplift; the arm at most 20 degrees from horizontal, steeper
arms being a hard spot. The warnings group consecutive poles that break one rule.

>>> from pantoexu import initialise, load_case
>>> checks = arm_checks(initialise(load_case("tests/data/short_curve.toml")))
>>> sorted(checks[0])
['angle_deg', 'angle_ok', 'f_lat_N', 'f_lat_ok', 'pole', 's_m', 'section', 'stagger_m']
"""
from __future__ import annotations

from ..constants import ARM_ANGLE_MAX_DEG, ARM_LATERAL_MIN_N


def arm_checks(state) -> list[dict]:
    """Per steady arm (state.arms' order): its pole, section, position [m], lateral force
    [N] and angle [deg] with whether each meets its rule."""
    return [{"pole": a.pole, "section": site.section, "s_m": a.s_m, "stagger_m": a.stagger_m, "f_lat_N": a.f_lat_N,
             "f_lat_ok": a.f_lat_N >= ARM_LATERAL_MIN_N, "angle_deg": a.angle_deg,
             "angle_ok": a.angle_deg <= ARM_ANGLE_MAX_DEG}
            for a, site in zip(state.arms, state.mesh.arms)]


def checks_summary(checks: list[dict]) -> dict:
    """statics.json's "arm_checks": the rules, the poles breaking each, and whether all
    arms pass."""
    return {"f_lat_min_N": ARM_LATERAL_MIN_N, "angle_max_deg": ARM_ANGLE_MAX_DEG,
            "f_lat_failing_poles": sorted({c["pole"] for c in checks if not c["f_lat_ok"]}),
            "angle_failing_poles": sorted({c["pole"] for c in checks if not c["angle_ok"]}),
            "ok": all(c["f_lat_ok"] and c["angle_ok"] for c in checks),
            "source": "Kiessling et al., Contact Lines for Electric Railways (method.md 5)"}


def warnings(checks: list[dict]) -> list[str]:
    """One line per group of poles that break one rule: poles of one section and one
    stagger, each at most two from the last (a zig-zag's every second pole is a group)."""
    lines = []
    for key, ok in (("f_lat_N", "f_lat_ok"), ("angle_deg", "angle_ok")):
        for group in _groups([c for c in checks if not c[ok]]):
            if key == "f_lat_N":
                rule = (f"lateral force down to {min(c[key] for c in group):.0f} N, below the "
                        f"{ARM_LATERAL_MIN_N:g} N minimum")
            else:
                rule = (f"arm angle up to {max(c[key] for c in group):.1f} deg, above the {ARM_ANGLE_MAX_DEG:g} deg "
                        f"maximum (a hard spot)")
            lines.append(f"warning: {_where(group)}: {rule} (method.md 5)")
    return lines


def _where(group: list[dict]) -> str:
    """The poles of a group, e.g. 'steady arms at poles 11-21, every second (6 arms, 605-1155 m,
    stagger -200 mm)'."""
    a, b = group[0], group[-1]
    if len(group) == 1:
        return f"steady arm at pole {a['pole']} ({a['s_m']:.0f} m, stagger {1000 * a['stagger_m']:+.0f} mm)"
    every = ", every second" if b["pole"] - a["pole"] == 2 * (len(group) - 1) else ""
    return (f"steady arms at poles {a['pole']}-{b['pole']}{every} ({len(group)} arms, {a['s_m']:.0f}-{b['s_m']:.0f} m, "
            f"stagger {1000 * a['stagger_m']:+.0f} mm)")


def wind_line(state) -> str | None:
    """With wind: how far the line was blown out, and the contact wire against the strip."""
    w = state.case.wind
    if w.mean_speed_m_per_s <= 0 or not state.wind_blowout_m:
        return None
    span, s_m, e = max(state.wind_blowout_m, key=lambda b: abs(b[2]))
    half = w.usable_half_length_m
    verdict = "within" if state.max_lateral_m <= half else "BEYOND"
    return (f"wind {w.mean_speed_m_per_s:g} m/s: the line was blown out statically, up to {1000 * abs(e):.0f} mm at "
            f"mid-span (span {span}, {s_m:.0f} m); the contact wire reaches {1000 * state.max_lateral_m:.0f} mm "
            f"from the track's centre, {verdict} the strip's usable {1000 * half:.0f} mm")


def _groups(failing: list[dict]) -> list[list[dict]]:
    """Runs of failing poles of one section and one stagger, each within two poles of the last."""
    out: list[list[dict]] = []
    for c in sorted(failing, key=lambda c: (c["section"], c["pole"])):
        run = next((g for g in out if g[-1]["section"] == c["section"] and g[-1]["stagger_m"] == c["stagger_m"]
                    and c["pole"] - g[-1]["pole"] <= 2), None)
        if run is not None:
            run.append(c)
        else:
            out.append([c])
    return out
