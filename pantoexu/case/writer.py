"""A Case written back as its TOML document (what `vary` changes and case.toml keeps)."""
from __future__ import annotations

import math
from dataclasses import asdict
from typing import Any

from .reader import load_case, parse_case  # noqa: F401  (load_case: the docstring examples)
from .schema import RIGID, SHORT_FORM, BaseExcitation, PantographSpec, Case, Installation, SteadyArm, TrackSpec, WindSpec


def _pantograph_data(p: PantographSpec) -> dict:
    """A pantograph's table: a three-stage one in the short form m1_kg ... c3_Ns_per_m (as
    case files give it), others as [[stages]]."""
    d = asdict(p)
    stages = d.pop("stages")
    for key, default in (("aerodynamic_a_N", 0.0), ("aerodynamic_b_N_per_kmh2", 0.0), ("aerodynamic_trailing_a_N", None),
                         ("aerodynamic_trailing_b_N_per_kmh2", None), ("knuckle", "leading")):
        if d[key] == default:  # the default is not written
            del d[key]
    head = d.pop("head")
    if head is not None:
        d["head"] = {"strips": head["strips"], "strip_spacing_m": head["strip_spacing_m"], **head["strip"]}
    if len(p.stages) == 3:
        return {key: getattr(p, key) for key in SHORT_FORM} | d
    return {"stages": list(stages)} | d


def _steady_arm_data(arm: SteadyArm) -> dict:
    d = {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(arm).items()}
    if arm.support_stiffness_N_per_m is None:
        d.update(support_stiffness_N_per_m=RIGID)
        del d["support_damping_Ns_per_m"], d["registration_mass_kg"]
    return {k: v for k, v in d.items() if v is not None}  # None: the default, computed in the model


def case_data(case: Case) -> dict:
    """The TOML document of a Case, such that parse_case(case_data(case)) == case: a case
    built or changed in code, written as a case file (output.toml_text) or re-checked.

    >>> case = load_case("tests/data/short_straight.toml")
    >>> parse_case(case_data(case), case.file) == case
    True
    """
    design, run = case.catenary, case.run
    c = {"contact_wire": asdict(design.contact_wire), "messenger_wire": asdict(design.messenger_wire),
         "droppers": _lists(asdict(design.droppers)),
         "steady_arm": _steady_arm_data(design.steady_arm),
         "messenger_support": {k: v for k, v in asdict(design.messenger_support).items() if v is not None}}
    c.update({k: getattr(design, k) for k in ("contact_wire_height_m", "encumbrance_m", "rayleigh_alpha_1ps",
                                           "rayleigh_beta_s", "start_s_m", "pole_side", "elements_between_droppers")})
    if design.span_lengths_m is not None:
        c["span_lengths_m"] = list(design.span_lengths_m)
    else:
        c["span_rule"] = design.span_rule
    if design.stagger_rule is not None:
        c["stagger_rule"] = design.stagger_rule
    else:
        c["stagger_mm"] = [design.staggers[0].b1_mm, design.staggers[0].b2_mm]
        c["stagger_ranges"] = [{"from_pole": st.from_pole, "stagger_mm": [st.b1_mm, st.b2_mm]}
                               for st in design.staggers[1:]]
    c["sections"] = [{"first_pole": sec.first_pole, "last_pole": sec.last_pole,
                      "supports": [asdict(o) for o in sec.supports]} for sec in design.sections]
    c.update(_line_parts_data(design))
    r = {"speed_kmh": run.speed_kmh, "dt_s": run.dt_s, "window_m": list(run.window_m), "filter_hz": run.filter_hz,
         "uplift_allowance_m": run.uplift_allowance_m, "windows": {n: list(w) for n, w in run.windows},
         "allow_speed_above_wave_speed": run.allow_speed_above_wave_speed}
    if run.start_m is not None:
        r["start_m"] = run.start_m
    if run.dynamic_spans is not None:
        r["dynamic_spans"] = list(run.dynamic_spans)
    d = {"name": case.name, "description": case.description, "track": _track_data(case.track), "catenary": c}
    if len(case.pantographs) == 1:
        d["pantograph"] = {k: v for k, v in _pantograph_data(case.pantograph).items() if k != "offset_m"}
    else:
        d["pantographs"] = [_pantograph_data(p) for p in case.pantographs]
    d |= {"contact": asdict(case.contact), "run": r}
    if case.wind != WindSpec():
        w = asdict(case.wind)
        w["direction_deg"] = math.degrees(w.pop("direction_rad"))
        d["wind"] = w
    if case.base_excitation.active:
        d["base_excitation"] = _base_excitation_data(case.base_excitation)
    return d


def _line_parts_data(design) -> dict:
    """The catenary's optional tables: as built, what the line carries, its stitch wires
    , tensioning devices and anchoring spans (only those the case has)."""
    c = {}
    if design.installation != Installation():
        c["installation"] = _lists(asdict(design.installation))
    if design.point_masses:
        c["point_masses"] = [{k: v for k, v in asdict(p).items() if v is not None} for p in design.point_masses]
    if design.missing_droppers:
        c["defects"] = {"missing_droppers": list(design.missing_droppers)}
    if design.wear:
        c["wear"] = [asdict(w) for w in design.wear]
    if design.irregularity is not None:
        c["irregularity"] = _lists(asdict(design.irregularity))
    if design.tensioning is not None:
        c["tensioning"] = {k: v for k, v in asdict(design.tensioning).items() if v is not None}
    if design.midpoint_anchor is not None:
        m = design.midpoint_anchor
        c["midpoint_anchor"] = {"poles": list(m.poles), "stiffness_N_per_m": m.stiffness_N_per_m}
    if design.anchoring is not None:
        c["anchoring"] = {k: v for k, v in asdict(design.anchoring).items() if v is not None}
    if design.stitch is not None:
        st = design.stitch
        c["stitch"] = asdict(st.wire) | {"length_m": st.length_m} | ({"poles": list(st.poles)} if st.poles else {}) \
            | ({"dropper_positions_m": list(st.dropper_positions_m)} if st.dropper_positions_m else {})
    return c


def _base_excitation_data(exc: BaseExcitation) -> dict:
    d: dict[str, Any] = {"sine": [
        {"direction": m.direction, "frequency_hz": m.frequency_hz, "phase_deg": math.degrees(m.phase_rad)}
        | ({"amplitude_deg": math.degrees(m.amplitude)} if m.direction == "roll" else {"amplitude_m": m.amplitude})
        for m in exc.sines]}
    if exc.table is not None:
        tb = exc.table
        d["table"] = {"time_s" if tb.axis == "time" else "s_m": list(tb.x), "lateral_m": list(tb.lateral_m),
                      "vertical_m": list(tb.vertical_m), "roll_deg": [math.degrees(y) for y in tb.roll_rad]}
    d["psd"] = [{"direction": p.direction, "frequency_hz": list(p.frequency_hz),
                 ("psd_deg2_per_hz" if p.direction == "roll" else "psd_m2_per_hz"):
                     [x / math.radians(1.0) ** 2 for x in p.psd] if p.direction == "roll" else list(p.psd),
                 "harmonics": p.harmonics, "seed": p.seed} for p in exc.psds]
    return d


def _lists(d: dict) -> dict:
    return {k: list(v) if isinstance(v, tuple) else v for k, v in d.items()}


def _track_data(t: TrackSpec) -> dict:
    d: dict[str, Any] = {"rail_distance_m": t.rail_distance_m}
    if t.table is not None:
        d["table"] = _lists(asdict(t.table))
    else:
        d["segments"] = [{"type": seg.kind, "length_m": seg.length_m}
                         | ({"radius_m": seg.radius_m, "cant_mm": seg.cant_mm} if seg.kind != "straight" else {})
                         for seg in t.segments]
        for seg, sd in zip(t.segments, d["segments"]):
            if seg.kind == "clothoid" and math.isinf(seg.radius_m):
                del sd["radius_m"]  # leads back to straight track
    if t.profile_s_m:
        d["profile"] = {"s_m": list(t.profile_s_m), "z_m": list(t.profile_z_m)}
    return d


def document(case: Case) -> dict:
    """The case's TOML document: the one it was read from, unless it was changed in code
    since (dataclasses.replace), then its own (case_data)."""
    if case.data is not None and parse_case(case.data, case.file) == case:
        return case.data
    return case_data(case)
