"""Reading what a line carries (method.md 13): [[catenary.point_masses]],
[catenary.defects], [[catenary.wear]], [catenary.irregularity], the stitch wires,
[catenary.stitch], the tensioning devices at the sections' ends, [catenary.tensioning], and
the line's anchoring spans, [catenary.anchoring], and the sections' midpoint anchors,
[catenary.midpoint_anchor]. Their positions are checked against the line built from the case
(check_line_parts, check_irregularity, check_stitch)."""
from __future__ import annotations

import numpy as np

from ..spectral import harmonics, sample
from .fields import Reader
from .schema import (MAX_INSTALLATION_ERROR_MM, MIN_REMAINING_AREA, CaseError, Case, HeightProfile, HeightPSD,
                     Anchoring, MidpointAnchor, PointMass, Stitch, Tensioning, Wear, Wire)


def read_point_masses(r: Reader) -> tuple[PointMass, ...]:
    out = []
    for t in r.tables("point_masses") if r.has("point_masses") else []:
        length = t.number("length_m", 0.0, min=0.0, max=20.0, why="section insulators are 1-3 m long")
        out.append(PointMass(
            s_m=t.number("s_m", min=0.0),
            wire=t.text("wire", choices=("contact", "messenger")),
            mass_kg=t.number("mass_kg", positive=True, max=500.0, why="section insulators weigh 5-60 kg"),
            length_m=length,
            EI_Nm2=t.number("EI_Nm2", None, positive=True, max=1e6, why="an insulator's bending stiffness"),
        ))
        if out[-1].EI_Nm2 is not None and length == 0.0:
            raise t.fail("EI_Nm2", out[-1].EI_Nm2, "a bending stiffness needs the part's length_m > 0")
        t.finish()
    return tuple(out)


def read_missing_droppers(r: Reader) -> tuple[int, ...]:
    """[catenary.defects] missing_droppers: indices in statics.json's order."""
    if not r.has("defects"):
        return ()
    d = r.sub("defects")
    v = d.numbers("missing_droppers", [], min_length=0)
    if any(int(x) != x or x < 0 for x in v):
        raise d.fail("missing_droppers", list(v), "dropper indices (whole numbers >= 0, statics.json's order)")
    d.finish()
    return tuple(sorted({int(x) for x in v}))


def read_wear(r: Reader) -> tuple[Wear, ...]:
    out = []
    for t in r.tables("wear") if r.has("wear") else []:
        a, b = t.number("from_m", min=0.0), t.number("to_m", min=0.0)
        if not b > a:
            raise t.fail("to_m", b, f"the worn stretch ends after it starts (from_m = {a:g} m)")
        out.append(Wear(a, b, t.number("remaining_area", min=MIN_REMAINING_AREA, max=1.0,
                                       why="the share of the new wire's section left; wires are renewed at "
                                           "20-30 % wear")))
        t.finish()
    return tuple(out)


def read_irregularity(r: Reader) -> HeightProfile | HeightPSD | None:
    """[catenary.irregularity]: a table (s_m, height_mm) or a PSD (spatial_frequency_per_m,
    psd_mm2_m, harmonics, seed), not both."""
    if not r.has("irregularity"):
        return None
    t = r.sub("irregularity")
    table, psd = t.has("s_m") or t.has("height_mm"), t.has("spatial_frequency_per_m") or t.has("psd_mm2_m")
    if table and psd:
        raise t.fail("psd_mm2_m", t.raw("psd_mm2_m", None), "either a table (s_m, height_mm) or a PSD "
                     "(spatial_frequency_per_m, psd_mm2_m), not both")
    out = _read_height_psd(t) if psd else _read_height_table(t)
    t.finish()
    return out


def _read_height_table(t: Reader) -> HeightProfile:
    s = t.numbers("s_m")
    h = t.numbers("height_mm", length=len(s))
    if any(b <= a for a, b in zip(s, s[1:])):
        raise t.fail("s_m", list(s), "positions increasing along the line")
    for x in h:
        if abs(x) > MAX_INSTALLATION_ERROR_MM:
            raise t.fail("height_mm", list(h), f"every entry within +-{MAX_INSTALLATION_ERROR_MM:g} mm, not {x:g}")
    return HeightProfile(tuple(s), tuple(h))


def _read_height_psd(t: Reader) -> HeightPSD:
    n = t.numbers("spatial_frequency_per_m", min_length=2)
    if n[0] <= 0 or any(b <= a for a, b in zip(n, n[1:])):
        raise t.fail("spatial_frequency_per_m", list(n), "positive and increasing strictly (cycles per metre)")
    S = t.numbers("psd_mm2_m", length=len(n))
    if any(not x > 0 for x in S):
        raise t.fail("psd_mm2_m", list(S), "positive (log-log interpolation)")
    return HeightPSD(n, S, int(t.number("harmonics", 200, min=10, max=5000, integer=True)),
                     int(t.number("seed", 0, min=0, max=2**32 - 1, integer=True)))


def check_line_parts(case: Case, first_pole_m: float, last_pole_m: float) -> None:
    """The parts must lie on the line."""
    cat = case.catenary
    for k, p in enumerate(cat.point_masses):
        if not (first_pole_m <= p.s_m - p.length_m / 2 and p.s_m + p.length_m / 2 <= last_pole_m):
            raise CaseError(case.file, f"catenary.point_masses.{k}.s_m", p.s_m,
                            f"on the line between its first and last poles, {first_pole_m:g}-{last_pole_m:g} m"
                            + (f" (the part is {p.length_m:g} m long)" if p.length_m else ""))
    for k, w in enumerate(cat.wear):
        if w.from_m < first_pole_m or w.to_m > last_pole_m:
            raise CaseError(case.file, f"catenary.wear.{k}.from_m", [w.from_m, w.to_m],
                            f"a stretch of the line, within {first_pole_m:g}-{last_pole_m:g} m")


def check_missing_droppers(case: Case, n_droppers: int) -> None:
    """The missing droppers must be the line's."""
    cat = case.catenary
    bad = [d for d in cat.missing_droppers if d >= n_droppers]
    if bad:
        raise CaseError(case.file, "catenary.defects.missing_droppers", list(cat.missing_droppers),
                        f"indices 0..{n_droppers - 1} (the line has {n_droppers} droppers, statics.json's order); "
                        f"{bad[0]} is not one")


def irregularity_mm(profile: HeightProfile | HeightPSD, s) -> np.ndarray:
    """The height irregularity h(s) [mm] (+ up) at track positions s [m]: the table linear
    between its points and held beyond, or the PSD's harmonics summed (spectral)."""
    if isinstance(profile, HeightProfile):
        return np.interp(s, profile.s_m, profile.height_mm)
    n = profile.spatial_frequency_per_m
    return sample(*harmonics((n[0], n[-1]), n, profile.psd_mm2_m, profile.harmonics, profile.seed), s)


def check_irregularity(case: Case, support_s_m: np.ndarray) -> None:
    """A PSD profile must be resolved where it acts, at the droppers and steady arms
    (support_s_m: their positions [m], increasing; shorter waves would alias), and stay
    within the installation errors' bound there."""
    prof = case.catenary.irregularity
    if not isinstance(prof, HeightPSD):
        return
    gap = float(np.max(np.diff(support_s_m)))
    if prof.spatial_frequency_per_m[-1] > 1.0 / (2.0 * gap):
        raise CaseError(case.file, "catenary.irregularity.spatial_frequency_per_m", list(prof.spatial_frequency_per_m),
                        f"a band ending at or below {1.0 / (2.0 * gap):.4g} cycles/m: the profile acts at the droppers "
                        f"and steady arms, up to {gap:.3g} m apart here, and shorter waves would alias")
    h = irregularity_mm(prof, support_s_m)
    worst = float(np.max(np.abs(h)))
    if worst > MAX_INSTALLATION_ERROR_MM:
        raise CaseError(case.file, "catenary.irregularity.psd_mm2_m", list(prof.psd_mm2_m),
                        f"a profile within +-{MAX_INSTALLATION_ERROR_MM:g} mm on the line; this one reaches "
                        f"{worst:.1f} mm at s = {float(support_s_m[np.argmax(np.abs(h))]):.1f} m")


def read_stitch(r: Reader) -> Stitch | None:
    """[catenary.stitch]: the stitch wire's length, tension, mass, stiffness, the supports
    that carry one (default: every steady arm's) and its droppers' places (default: the
    span's)."""
    if not r.has("stitch"):
        return None
    t = r.sub("stitch")
    wire = Wire(
        tension_N=t.number("tension_N", min=500.0, max=1e4, why="stitch wires are tensioned to 1.5-4 kN"),
        mass_kg_per_m=t.number("mass_kg_per_m", min=0.05, max=2.0, why="16-70 mm^2 bronze: 0.15-0.65 kg/m"),
        EA_N=t.number("EA_N", min=1e5, max=5e7, why="16-70 mm^2 bronze: 1.5e6-8e6 N"),
        EI_Nm2=t.number("EI_Nm2", 1.0, min=1e-3, max=1e3, why="a stranded stitch wire bends easily: 0.1-10 N m^2"),
        GJ_Nm2=t.number("GJ_Nm2", 1.0, min=1e-3, max=1e3, why="a stranded wire's torsional stiffness is small"),
        radius_m=t.number("radius_m", 0.004, min=0.002, max=0.02, why="stitch wire radii are 3-6 mm"),
    )
    length = t.number("length_m", min=4.0, max=40.0, why="stitch wires are 12-22 m long")
    poles = t.numbers("poles", None, min_length=1)
    if poles is not None and any(int(p) != p or p < 1 for p in poles):
        raise t.fail("poles", list(poles), "pole numbers (whole numbers >= 1: the supports with a steady arm)")
    at = t.numbers("dropper_positions_m", None)
    if at is not None and not all(0.0 < x < length / 2 for x in at):
        raise t.fail("dropper_positions_m", list(at), f"distances from the support within the stitch wire, "
                                                      f"each > 0 and < length_m / 2 = {length / 2:g} m")
    t.finish()
    return Stitch(wire, length, tuple(sorted({int(p) for p in poles})) if poles is not None else None,
                  tuple(sorted(set(at))) if at is not None else None)


def check_stitch(case: Case, pole_s_m: np.ndarray, arm_poles: set[int], dropper_offsets_m: np.ndarray) -> None:
    """A stitch wire must fit between its support's neighbours, carry a dropper on each
    side and hang from supports with a steady arm; dropper_offsets_m: each dropper's
    distance from its nearest pole [m] (any side)."""
    st = case.catenary.stitch
    if st is None:
        return
    shortest = float(np.min(np.diff(pole_s_m)))
    if st.length_m >= shortest:
        raise CaseError(case.file, "catenary.stitch.length_m", st.length_m,
                        f"shorter than the shortest span, {shortest:g} m (half of it either side of its support)")
    nearest = float(np.min(dropper_offsets_m))
    if st.length_m / 2 <= nearest:
        raise CaseError(case.file, "catenary.stitch.length_m", st.length_m,
                        f"more than twice the distance from a support to its nearest dropper, 2 x {nearest:g} m: "
                        f"a shorter stitch wire carries no dropper")
    bad = [p for p in (st.poles or ()) if p not in arm_poles]
    if bad:
        raise CaseError(case.file, "catenary.stitch.poles", list(st.poles),
                        f"poles with a steady arm ({min(arm_poles)}..{max(arm_poles)}); {bad[0]} has none")


def read_tensioning(r: Reader) -> Tensioning | None:
    """[catenary.tensioning]: balance weights (pulley_ratio) or spring tensioners (each
    wire's stiffness) at the sections' ends."""
    if not r.has("tensioning"):
        return None
    t = r.sub("tensioning")
    device = t.text("device", choices=("weight", "spring"))
    ends = t.text("ends", "both", choices=("both", "first", "last"))
    ratio = t.number("pulley_ratio", 3.0, min=1.0, max=5.0, why="balance-weight pulleys are 1:1 to 1:5")
    springs = {}
    for key in ("contact_wire_N_per_m", "messenger_wire_N_per_m"):
        springs[key] = t.number(key, None, min=100.0, max=1e6, why="spring tensioners: 1-100 kN/m along the wire")
        if device == "spring" and springs[key] is None:
            raise t.fail(key, None, "a spring tensioner's stiffness along the wire [N/m] (device = \"spring\")")
        if device == "weight" and springs[key] is not None:
            raise t.fail(key, springs[key], "no stiffness with balance weights (device = \"weight\"); "
                                            "their mass follows from the tension and the pulley ratio")
    t.finish()
    return Tensioning(device, ends, ratio, springs["contact_wire_N_per_m"], springs["messenger_wire_N_per_m"])


def read_anchoring(r: Reader) -> Anchoring | None:
    """[catenary.anchoring]: the line's end spans rising to their anchors (schema.Anchoring)."""
    if not r.has("anchoring"):
        return None
    a = r.sub("anchoring")
    out = Anchoring(
        contact_wire_rise_m=a.number("contact_wire_rise_m", min=0.05, max=2.0,
                                     why="anchoring spans lift the contact wire 0.2-1 m to its anchor"),
        lateral_mm=a.number("lateral_mm", None, min=-2000.0, max=2000.0,
                            why="an anchor mast's wires lie within 2 m of the track's centre"),
        ends=a.text("ends", "both", choices=("both", "first", "last")))
    a.finish()
    return out


def read_midpoint_anchor(r: Reader) -> MidpointAnchor | None:
    """[catenary.midpoint_anchor]: poles (checked against the line: check_midpoint_anchor)."""
    if not r.has("midpoint_anchor"):
        return None
    m = r.sub("midpoint_anchor")
    poles = m.numbers("poles")
    if any(int(p) != p or p < 0 for p in poles):
        raise m.fail("poles", list(poles), "pole numbers (whole numbers >= 0), one per section at most")
    out = MidpointAnchor(tuple(int(p) for p in poles),
                         m.number("stiffness_N_per_m", 1.0e7, min=1e4, max=1e9,
                                  why="anchor ropes along the track: 1e5-1e8 N/m"))
    m.finish()
    return out


def check_midpoint_anchor(case: Case, arms: list[tuple[int, int]], n_sections: int) -> None:
    """A midpoint anchor at a pole with a steady arm of one section, one per section; and a
    section with balance weights at both ends on cantilevers that swing along the track
    (messenger_support.along_track_N_per_m = 0) needs one. arms: (pole, section) of each
    steady arm."""
    cat, m = case.catenary, case.catenary.midpoint_anchor
    arm_sections: dict[int, list[int]] = {}
    for pole, section in arms:
        arm_sections.setdefault(pole, []).append(section)
    for p in (m.poles if m else ()):
        if len(arm_sections.get(p, ())) != 1:
            why = "an overlap's pole (two sections' arms)" if p in arm_sections else "no steady arm"
            raise CaseError(case.file, "catenary.midpoint_anchor.poles", list(m.poles),
                            f"poles with one section's steady arm; {p} has {why}")
    held = [arm_sections[p][0] for p in (m.poles if m else ())]
    if len(set(held)) < len(held):
        raise CaseError(case.file, "catenary.midpoint_anchor.poles", list(m.poles), "one midpoint anchor per section")
    t = cat.tensioning
    floats = t is not None and t.device == "weight" and t.ends == "both" and cat.messenger_support.along_track_N_per_m == 0
    free = sorted(set(range(n_sections)) - set(held)) if floats else []
    if free:
        raise CaseError(case.file, "catenary.midpoint_anchor", None,
                        f"section {free[0]} has balance weights at both ends and cantilevers free along the track "
                        f"(messenger_support.along_track_N_per_m = 0): nothing holds it there; give it a midpoint "
                        f"anchor ([catenary.midpoint_anchor] poles)")
