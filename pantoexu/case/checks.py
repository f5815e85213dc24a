"""The checks of a case that involve more than one field (and the line built from it)."""
from __future__ import annotations

import math

from .schema import WAVE_SPEED_WARNING_FRACTION, Case, CaseError


def check_installation(case: Case, n_droppers: int, n_arms: int) -> None:
    """The installation lists must have one entry per dropper / steady arm (or none)."""
    inst = case.catenary.installation
    for key, values, n, what in (("dropper_length_errors_mm", inst.dropper_length_errors_mm, n_droppers, "droppers"),
                                 ("stagger_errors_mm", inst.stagger_errors_mm, n_arms, "steady arms"),
                                 ("height_errors_mm", inst.height_errors_mm, n_arms, "steady arms")):
        if values and len(values) != n:
            raise CaseError(case.file, f"catenary.installation.{key}", f"{len(values)} values",
                            f"one per {what[:-1]}: the line has {n} {what}")


def check_consistency(case: Case) -> tuple[str, ...]:
    """Faults that involve more than one field; returns the warnings."""
    f, design, run = case.file, case.catenary, case.run
    if design.span_lengths_m is not None:
        end = design.start_s_m + sum(design.span_lengths_m)
        n_poles = len(design.span_lengths_m) + 1
        for field_name, w in [("run.window_m", run.window_m)] + [(f"run.windows.{n}", w) for n, w in run.windows]:
            if not (design.start_s_m <= w[0] and w[1] <= end):
                raise CaseError(f, field_name, list(w),
                                f"the window must lie inside the catenary [{design.start_s_m:g}, {end:g}] m")
        for sec in design.sections:
            if sec.last_pole > n_poles - 1:
                raise CaseError(f, "catenary.sections", [sec.first_pole, sec.last_pole],
                                f"poles are numbered 0..{n_poles - 1}")
        for st in design.staggers:
            if st.from_pole > n_poles - 1:
                raise CaseError(f, "catenary.stagger_ranges.from_pole", st.from_pole,
                                f"poles are numbered 0..{n_poles - 1}")
    half = min(p.strip_length_m for p in case.pantographs) / 2
    for st in design.staggers:
        for b in (st.b1_mm, st.b2_mm):
            if abs(b) / 1000 >= half:
                raise CaseError(f, "catenary.stagger_mm", [st.b1_mm, st.b2_mm],
                                f"|stagger| must stay below half the strip length ({half * 1000:g} mm)")
    if run.start_m is not None and run.start_m >= run.window_m[0]:
        raise CaseError(f, "run.start_m", run.start_m, "the pantograph must start before the window")
    if design.span_lengths_m is not None:
        check_start(case, design.start_s_m, design.start_s_m + sum(design.span_lengths_m))
    secs = sorted(design.sections, key=lambda sec: sec.first_pole)
    for a, b in zip(secs, secs[1:]):
        if b.first_pole > a.last_pole:
            raise CaseError(f, "catenary.sections", [b.first_pole, b.last_pole],
                            f"sections leave a gap after pole {a.last_pole}")
    return _check_wave_speed(case) + _check_start_transient(case) + _check_motion_table(case)


def _check_start_transient(case: Case) -> tuple[str, ...]:
    """A pantograph that starts far from the line's first anchor: the waves its start sends
    back, reflected there, overtake it at (c + v) / (c - v) times its distance from the
    anchor; past the window's start its statistics carry that transient (notes/dynamics.md,
    start independence): a warning, naming the latest start that keeps it out."""
    c, v = wave_speed_mps(case), case.run.speed_kmh / 3.6
    if v >= c:
        return ()
    anchor, first = case.catenary.start_s_m, case.run.window_m[0]
    start = case.run.start_m if case.run.start_m is not None else None
    ratio = (c + v) / (c - v)
    latest = anchor + (first - anchor) / ratio
    out = []
    for k, p in enumerate(case.pantographs):
        # where it starts: with the leading one, or entering the line where the case starts
        s = (start if start is not None else _first_running_pole_m(case) + 2.0) \
            + max(case.together_offset_m() - p.offset_m, 0.0)
        if s > latest:
            who = ("the pantograph" if len(case.pantographs) == 1 else "the leading pantograph" if k == 0 else
                   f"pantograph {k} ({p.offset_m:g} m behind the leading one)")
            out.append(f"{case.file}: run.start_m: {who} starts at {s:g} m; the waves its start sends back, reflected "
                       f"at the anchor at {anchor:g} m, overtake it near {anchor + (s - anchor) * ratio:.0f} m "
                       f"((c + v) / (c - v) = {ratio:.2f} times its distance), past the window's start at {first:g} m: "
                       f"its statistics there carry the start's transient (a start before {latest:.0f} m, or a window "
                       f"from {anchor + (s - anchor) * ratio:.0f} m, keeps it out)")
    return tuple(out)


def _first_running_pole_m(case: Case) -> float:
    """The first pole in running [m]: the line's first, or past an anchoring span (known
    here with explicit spans; from a span rule, the line's first pole)."""
    design, a = case.catenary, case.catenary.anchoring
    anchored = a is not None and a.ends in ("both", "first") and design.span_lengths_m is not None
    return design.start_s_m + (design.span_lengths_m[0] if anchored else 0.0)


def _check_motion_table(case: Case) -> tuple[str, ...]:
    """A base-motion table that does not cover the line holds its end values: a warning."""
    tb = case.base_excitation.table
    if tb is None:
        return ()
    end = case.track.length_m if tb.axis == "track" else case.track.length_m / (case.run.speed_kmh / 3.6)
    unit = "m" if tb.axis == "track" else "s"
    if tb.x[0] > 0.0 or tb.x[-1] < end:
        return (f"{case.file}: base_excitation.table covers {tb.x[0]:g}-{tb.x[-1]:g} {unit} of 0-{end:g} {unit}; "
                f"beyond it the base holds the table's end values",)
    return ()


def check_start(case: Case, first_pole_m: float, last_pole_m: float, first_span_m: float | None = None) -> None:
    """run.start_m must put the pantograph on the wire in running: past the first pole in
    running (the line's first, or the last support before an anchoring span), before the last.
    With several pantographs the last one within a span of the leading one starts there and
    the leading one offset_m ahead, which must still be on the wire (the others enter the
    line there later: pantoexu.entering; first_span_m: the layout's first span, default
    the case's); and the last one must pass the whole window before the leading one
    reaches the passage's end (2 m before the last pole)."""
    start = case.run.start_m
    if start is not None and not first_pole_m < start < last_pole_m - 2.0:
        raise CaseError(case.file, "run.start_m", start, f"the pantograph must start on the catenary, after its "
                                                         f"first pole in running at {first_pole_m:g} m and before the window")
    if len(case.pantographs) == 1:
        return
    k, last = len(case.pantographs) - 1, case.max_offset_m
    start = start if start is not None else first_pole_m + 2.0
    end = last_pole_m - 2.0
    together = case.together_offset_m(first_span_m)
    if start + together >= end:
        j = max(i for i, p in enumerate(case.pantographs) if p.offset_m == together)
        raise CaseError(case.file, f"pantographs.{j}.offset_m", together,
                        f"pantograph {j} starts at {start:g} m, so the leading one would start at "
                        f"{start + together:g} m, past the passage's end at {end:g} m")
    if case.run.window_m[1] > end - last:
        raise CaseError(case.file, f"pantographs.{k}.offset_m", last,
                        f"the run ends when the leading pantograph reaches {end:g} m; the last one is then at "
                        f"{end - last:g} m and has not passed the window's end at {case.run.window_m[1]:g} m "
                        f"(at most {end - case.run.window_m[1]:g} m)")


def wave_speed_mps(case: Case) -> float:
    """The contact wire's transverse wave speed c = sqrt(T / rho) [m/s]."""
    cw = case.catenary.contact_wire
    return math.sqrt(cw.tension_N / cw.mass_kg_per_m)


def _check_wave_speed(case: Case) -> tuple[str, ...]:
    """At or above the wave speed the wire cannot carry the pantograph's wave ahead of it:
    an error unless the case asks for it; above 70 % (EN 50119) a warning."""
    c, v = wave_speed_mps(case), case.run.speed_kmh / 3.6
    what = (f"{case.run.speed_kmh:g} km/h is {100 * v / c:.0f} % of the contact wire's wave speed "
            f"sqrt(T/rho) = {3.6 * c:.0f} km/h")
    if v >= c and not case.run.allow_speed_above_wave_speed:
        raise CaseError(case.file, "run.speed_kmh", case.run.speed_kmh,
                        f"{what}; at or above it the results are not meaningful (set "
                        f"run.allow_speed_above_wave_speed = true to run it anyway)")
    if v > WAVE_SPEED_WARNING_FRACTION * c:
        return (f"{case.file}: run.speed_kmh: {what}; EN 50119 asks for at most "
                f"{100 * WAVE_SPEED_WARNING_FRACTION:.0f} %",)
    return ()
