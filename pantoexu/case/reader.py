"""Case files: TOML in, typed and validated dataclasses out (pantoexu.case.schema).

Every field is checked when the file is read; the checks that involve several fields
run last (pantoexu.case.checks).
"""
from __future__ import annotations

import copy
import math
from dataclasses import replace
from pathlib import Path

from ..rules import rule_names
from .checks import check_consistency
from .fields import Reader
from .files import read_toml
from .line_parts import (read_anchoring, read_irregularity, read_midpoint_anchor, read_missing_droppers, read_point_masses, read_stitch, read_tensioning,
                         read_wear)
from .pantograph import include_pantographs, read_pantographs
from .schema import (DIRECTIONS, MAX_INSTALLATION_ERROR_MM, MAX_REGISTRATION_MASS_KG, MAX_SPAN_M, MAX_SUPPORT_DAMPING,
                     MAX_SUPPORT_STIFFNESS, MIN_DT_S, MIN_SPAN_M, MIN_STAGGER_MM, MIN_SUPPORT_STIFFNESS, RIGID,
                     SPAN_WHY, SPECTRA, TUBE, BaseExcitation, Case, CaseError, CatenarySpec, ContactSpec, Droppers,
                     Installation, MessengerSupport, MotionPSD, MotionTable, RunSpec, Section, Segment, SineMotion,
                     StaggerRange, SteadyArm, SupportOverride, TrackSpec, TrackTable, Wire, WindSpec)


def _read_segment(r: Reader) -> Segment:
    kind = r.text("type", choices=("straight", "clothoid", "circular"))
    length = r.number("length_m", positive=True)
    if kind == "straight":
        seg = Segment(kind, length)
    else:
        # a clothoid without radius_m leads back to straight track
        radius = math.inf if kind == "clothoid" and not r.has("radius_m") else r.number("radius_m")
        if radius == 0:
            raise r.fail("radius_m", radius, "must be non-zero (positive: left curve, negative: right)")
        if kind == "circular" and abs(radius) < 50:
            raise r.fail("radius_m", radius, "|radius| must be >= 50 m")
        seg = Segment(kind, length, radius, r.number("cant_mm", 0.0, min=0.0, max=200.0))
    r.finish()
    return seg


def _read_track(r: Reader) -> TrackSpec:
    rail = r.number("rail_distance_m", 1.5, positive=True)
    segments: tuple[Segment, ...] = ()
    table = None
    if r.has("table"):
        t = r.sub("table")
        s = t.numbers("s_m", min_length=2)
        n = len(s)
        if any(b <= a for a, b in zip(s, s[1:])):
            raise t.fail("s_m", list(s), "must be strictly increasing")
        table = TrackTable(s, t.numbers("curvature_1pm", length=n), t.numbers("cant_mm", length=n),
                           t.numbers("z_m", [0.0] * n, length=n))
        if any(c < 0 or c > 200 for c in table.cant_mm):
            raise t.fail("cant_mm", list(table.cant_mm), "cant must lie in [0, 200] mm")
        t.finish()
        if r.has("segments"):
            raise r.fail("segments", "...", "give either track.segments or track.table, not both")
    else:
        segments = tuple(_read_segment(s) for s in r.tables("segments"))
        if not segments:
            raise r.fail("segments", [], "at least one segment is required (or a track.table)")
    ps, pz = (), ()
    if r.has("profile"):
        p = r.sub("profile")
        ps = p.numbers("s_m", min_length=2)
        pz = p.numbers("z_m", length=len(ps))
        if any(b <= a for a, b in zip(ps, ps[1:])):
            raise p.fail("s_m", list(ps), "must be strictly increasing")
        p.finish()
    r.finish()
    return TrackSpec(segments, table, ps, pz, rail)


def _read_wire(r: Reader) -> Wire:
    w = Wire(
        tension_N=r.number("tension_N", min=2e3, max=6e4, why="contact and messenger wires are tensioned to 5-40 kN"),
        mass_kg_per_m=r.number("mass_kg_per_m", min=0.2, max=5.0, why="railway contact and messenger wires weigh 0.4-2 kg/m"),
        EA_N=r.number("EA_N", min=1e6, max=1e8, why="50-200 mm^2 of copper or bronze: 3e6-3e7 N"),
        EI_Nm2=r.number("EI_Nm2", min=1.0, max=1e4, why="contact and messenger wires: 10-1000 N m^2"),
        GJ_Nm2=r.number("GJ_Nm2", 10.0, min=1e-3, max=1e4, why="a wire's torsional stiffness is small, 1-1000 N m^2"),
        radius_m=r.number("radius_m", 0.006, min=0.002, max=0.05, why="wire radii are 4-10 mm"),
    )
    r.finish()
    return w


def _read_droppers(r: Reader) -> Droppers:
    ref = r.number("reference_span_m", positive=True)
    pos = r.numbers("positions_m", min_length=1)
    if any(b <= a for a, b in zip(pos, pos[1:])) or pos[0] <= 0 or pos[-1] >= ref:
        raise r.fail("positions_m", list(pos), f"must increase strictly inside (0, {ref:g}) m")
    d = Droppers(
        positions_m=pos, reference_span_m=ref,
        presag_mid_m=r.number("presag_mid_m", 0.0, min=0.0, max=0.5),
        presag_shape=r.text("presag_shape", "end_droppers", choices=("end_droppers", "span")),
        mass_kg_per_m=r.number("mass_kg_per_m", min=0.01, max=2.0, why="droppers weigh 0.05-0.5 kg/m"),
        EA_N=r.number("EA_N", min=1e3, max=1e8, why="dropper wires of 10-25 mm^2: 1e5-3e6 N"),
        cw_clamp_kg=r.number("cw_clamp_kg", 0.0, min=0.0, max=5.0, why="dropper clamps weigh 0.1-1 kg"),
        mw_clamp_kg=r.number("mw_clamp_kg", 0.0, min=0.0, max=5.0, why="dropper clamps weigh 0.1-1 kg"),
        diameter_m=r.number("diameter_m", 0.005, min=0.001, max=0.03, why="dropper wires: 3-10 mm"),
    )
    r.finish()
    return d


def _read_steady_arm(r: Reader) -> SteadyArm:
    sa = SteadyArm(r.number("length_m", 1.0, min=0.2, max=5.0, why="steady arms are 0.5-2 m long"),
                   r.number("mass_kg", 1.0, min=0.0, max=20.0, why="steady arms weigh 0.3-3 kg"),
                   r.number("EA_N", 1e7, min=1e3, max=1e10, why="a steady arm and its support: 1e4-1e8 N"),
                   r.number("clamp_kg", 0.2, min=0.0, max=5.0, why="steady-arm clamps weigh 0.1-1 kg"),
                   *_read_support(r))
    r.finish()
    return sa


def _read_support(r: Reader) -> tuple:
    """The hinge's support: stiffness [along, across, vertical] [N/m], "tube" (the default:
    the registration tube's estimate) or "rigid"; damping [N s/m] and the registration mass
    [kg], None where not given (their defaults are computed where the model is built:
    catenary.registration.support_of)."""
    k = r.raw("support_stiffness_N_per_m", TUBE)
    if k == RIGID:
        for key in ("support_damping_Ns_per_m", "registration_mass_kg"):
            if r.has(key):
                raise r.fail(key, r.raw(key), "a rigid support (support_stiffness_N_per_m = \"rigid\") has no "
                                              "damping or mass; give its stiffness to model them")
        return None, (0.0, 0.0, 0.0), 0.0
    if isinstance(k, str) and k != TUBE:
        raise r.fail("support_stiffness_N_per_m", k, "[along, across, vertical] in N/m, \"tube\" for the "
                                                     "registration tube's estimate, or \"rigid\" for a hinge "
                                                     "fixed in space")
    if k != TUBE:
        k = r.numbers("support_stiffness_N_per_m", length=3)
        for x in k:
            if not MIN_SUPPORT_STIFFNESS <= x <= MAX_SUPPORT_STIFFNESS:
                raise r.fail("support_stiffness_N_per_m", list(k),
                             f"each within {MIN_SUPPORT_STIFFNESS:g}-{MAX_SUPPORT_STIFFNESS:g} N/m, not {x:g} (a "
                             f"registration arm gives 1e3-1e5 N/m in bending, 1e6-1e8 N/m along itself), or "
                             f"\"rigid\" for a hinge fixed in space")
    m = r.number("registration_mass_kg", None, min=0.0, max=MAX_REGISTRATION_MASS_KG,
                 why="a registration tube's tip and its fitting: 0.2-3 kg")
    c = r.numbers("support_damping_Ns_per_m", None, length=3)
    for x in c or ():
        if not 0.0 <= x <= MAX_SUPPORT_DAMPING:
            raise r.fail("support_damping_Ns_per_m", list(c), f"each within 0-{MAX_SUPPORT_DAMPING:g} N s/m, "
                                                              f"not {x:g}")
    return k, c, m


def _read_messenger_support(r: Reader) -> MessengerSupport:
    ms = MessengerSupport(r.number("stiffness_N_per_m", min=1e3, max=1e9, why="messenger supports: 1e4-1e7 N/m"),
                          r.number("damping_Ns_per_m", 0.0, min=0.0, max=1e5),
                          r.number("along_track_N_per_m", None, min=0.0, max=1e9,
                                   why="a cantilever along the track: 0 (hinged) to 1e7 N/m"))
    r.finish()
    return ms


def _read_spans(r: Reader) -> tuple[tuple[float, ...] | None, str | None]:
    """span_lengths_m, or n_spans with span_m, or span_rule: (spans, rule)."""
    spans = r.numbers("span_lengths_m", None)
    span_rule = r.text("span_rule", None)
    if spans is None and r.has("n_spans"):
        n = r.number("n_spans", integer=True, min=1, max=500, why="a tension section has ~20-30 spans")
        spans = (r.number("span_m", positive=True, min=MIN_SPAN_M, max=MAX_SPAN_M, why=SPAN_WHY),) * n
    if spans is not None:
        for i, l in enumerate(spans):
            if not l > 0:
                raise r.fail("span_lengths_m", list(spans), f"span {i} is {l:g} m; every span must be > 0")
            if not MIN_SPAN_M <= l <= MAX_SPAN_M:
                raise r.fail("span_lengths_m", list(spans), f"span {i} is {l:g} m; spans must lie in "
                                                            f"[{MIN_SPAN_M:g}, {MAX_SPAN_M:g}] m ({SPAN_WHY})")
        if span_rule is not None:
            raise r.fail("span_rule", span_rule, "give either span lengths or span_rule, not both")
    elif span_rule is None:
        raise r.fail("span_lengths_m", "<missing>", "give span_lengths_m, n_spans with span_m, or span_rule")
    elif span_rule not in rule_names():
        raise r.fail("span_rule", span_rule, f"allowed: {', '.join(rule_names())}")
    return spans, span_rule


def _read_staggers(r: Reader) -> tuple[tuple[StaggerRange, ...], str | None]:
    """stagger_mm and stagger_ranges, or stagger_rule: (ranges by first pole, rule)."""
    stagger_rule = r.text("stagger_rule", None)
    staggers = []
    if r.has("stagger_mm"):
        b = _stagger_pair(r)
        staggers.append(StaggerRange(0, b[0], b[1]))
    for t in r.tables("stagger_ranges"):
        b = _stagger_pair(t)
        staggers.append(StaggerRange(t.number("from_pole", integer=True, min=0), b[0], b[1]))
        t.finish()
    staggers.sort(key=lambda st: st.from_pole)
    if staggers and stagger_rule is not None:
        raise r.fail("stagger_rule", stagger_rule, "give either stagger_mm / stagger_ranges or stagger_rule")
    if not staggers and stagger_rule is None:
        raise r.fail("stagger_mm", "<missing>", "give stagger_mm [b1, b2] or stagger_rule")
    if staggers and staggers[0].from_pole != 0:
        raise r.fail("stagger_ranges", staggers[0].from_pole, "the first stagger range must start at pole 0")
    if stagger_rule is not None and stagger_rule not in rule_names():
        raise r.fail("stagger_rule", stagger_rule, f"allowed: {', '.join(rule_names())}")
    return tuple(staggers), stagger_rule


def _stagger_pair(r: Reader) -> tuple[float, float]:
    """stagger_mm = [b1, b2] in mm: a non-zero stagger under MIN_STAGGER_MM is taken for
    metres given by mistake."""
    b = r.numbers("stagger_mm", length=2)
    for x in b:
        if x != 0.0 and abs(x) < MIN_STAGGER_MM:
            raise r.fail("stagger_mm", list(b), f"staggers are in millimetres (100-400 mm in practice); "
                                                f"{x:g} mm looks like metres: write {1000 * x:g} (0 for none; "
                                                f"a non-zero stagger is at least {MIN_STAGGER_MM:g} mm)")
    return b[0], b[1]


def _read_sections(r: Reader) -> tuple[Section, ...]:
    sections = []
    for t in r.tables("sections"):
        first, last = t.number("first_pole", integer=True, min=0), t.number("last_pole", integer=True, min=1)
        if last <= first:
            raise t.fail("last_pole", last, "must be greater than first_pole")
        supports = []
        for u in t.tables("supports"):
            pole = u.number("pole", integer=True, min=first, max=last)
            if any(o.pole == pole for o in supports):
                raise u.fail("pole", pole, "one support override per pole")
            supports.append(SupportOverride(pole, u.number("lateral_mm", min=-2000.0, max=2000.0),
                                            u.number("raise_m", 0.0, min=0.0, max=2.0)))
            u.finish()
        sections.append(Section(first, last, tuple(sorted(supports, key=lambda o: o.pole))))
        t.finish()
    return tuple(sections)


def _read_catenary(r: Reader, n_line_m: float) -> CatenarySpec:
    cw = _read_wire(r.sub("contact_wire"))
    mw = _read_wire(r.sub("messenger_wire"))
    drop = _read_droppers(r.sub("droppers"))
    sa = _read_steady_arm(r.sub("steady_arm"))
    ms = _read_messenger_support(r.sub("messenger_support"))
    spans, span_rule = _read_spans(r)
    staggers, stagger_rule = _read_staggers(r)
    sections = _read_sections(r)
    spec = CatenarySpec(
        contact_wire=cw, messenger_wire=mw, droppers=drop, steady_arm=sa, messenger_support=ms,
        contact_wire_height_m=r.number("contact_wire_height_m", min=3.0, max=8.0),
        encumbrance_m=r.number("encumbrance_m", min=0.3, max=4.0),
        rayleigh_alpha_1ps=r.number("rayleigh_alpha_1ps", 0.0, min=0.0, max=10.0,
                                    why="catenaries: about 0.01-0.1 1/s"),
        rayleigh_beta_s=r.number("rayleigh_beta_s", 0.0, min=0.0, max=0.01, why="catenaries: about 1e-5-1e-3 s"),
        start_s_m=r.number("start_s_m", 0.0, min=0.0),
        span_lengths_m=spans, span_rule=span_rule,
        staggers=staggers, stagger_rule=stagger_rule,
        pole_side=r.text("pole_side", "outside", choices=("outside", "inside", "left", "right")),
        sections=sections,
        elements_between_droppers=r.number("elements_between_droppers", 6, integer=True, min=1, max=50),
        installation=_read_installation(r.sub("installation", {})),
        point_masses=read_point_masses(r),
        missing_droppers=read_missing_droppers(r),
        wear=read_wear(r),
        irregularity=read_irregularity(r),
        stitch=read_stitch(r),
        tensioning=read_tensioning(r),
        anchoring=read_anchoring(r),
        midpoint_anchor=read_midpoint_anchor(r),
    )
    r.finish()
    if spans is not None and spec.start_s_m + sum(spans) > n_line_m + 1e-6:
        raise CaseError(r.file, "catenary.span_lengths_m", f"sum {sum(spans):g} m from {spec.start_s_m:g} m",
                        f"the poles must lie on the track (length {n_line_m:g} m)")
    return spec


def _read_installation(r: Reader) -> Installation:
    """[catenary.installation]: as-built deviations [mm], each list within +-100 mm (their
    lengths are checked against the line's droppers and steady arms: check_installation)."""
    def errors(key):
        v = r.numbers(key, [], min_length=0)
        for x in v:
            if abs(x) > MAX_INSTALLATION_ERROR_MM:
                raise r.fail(key, list(v), f"every entry within +-{MAX_INSTALLATION_ERROR_MM:g} mm (installation "
                                           f"errors are millimetres), not {x:g}")
        return v
    inst = Installation(errors("dropper_length_errors_mm"), errors("stagger_errors_mm"), errors("height_errors_mm"))
    r.finish()
    return inst


def _read_run(r: Reader, line_m: float) -> RunSpec:
    window = r.numbers("window_m", length=2)
    if not window[1] > window[0]:
        raise r.fail("window_m", list(window), "the window must be [start, end] with end > start")
    run = RunSpec(
        speed_kmh=r.number("speed_kmh", positive=True, max=600.0),
        dt_s=r.number("dt_s", positive=True, min=MIN_DT_S, max=0.01,
                      why="1-1.4 ms is converged (notes/performance.md); far smaller steps only cost time, "
                          "larger ones miss the 20 Hz band"),
        window_m=(window[0], window[1]),
        filter_hz=r.number("filter_hz", 20.0, positive=True),
        start_m=r.number("start_m", None),
        uplift_allowance_m=r.number("uplift_allowance_m", 0.16, positive=True, max=1.0),
        windows=_read_windows(r.sub("windows", {})),
        dynamic_spans=_read_dynamic_spans(r),
        allow_speed_above_wave_speed=r.boolean("allow_speed_above_wave_speed", False),
    )
    nyquist = 0.5 / run.dt_s
    if not run.filter_hz < nyquist:
        raise r.fail("filter_hz", run.filter_hz, f"must be below the Nyquist frequency {nyquist:.4g} Hz of the "
                                                 f"time step dt_s = {run.dt_s:g} s")
    r.finish()
    return run


def _read_base_excitation(r: Reader, run: RunSpec) -> BaseExcitation:
    """[base_excitation]: [[base_excitation.sine]] entries (direction, amplitude_m or
    amplitude_deg for roll, frequency_hz, phase_deg), a [base_excitation.table] and
    [[base_excitation.psd]] entries."""
    reach = min(run.filter_hz, 0.05 / run.dt_s)
    why = f"at most the filter's {run.filter_hz:g} Hz and 20 steps per period at dt_s = {run.dt_s:g} s"
    sines = []
    for t in r.tables("sine"):
        d = t.text("direction", choices=DIRECTIONS)
        if d == "roll":
            amp = math.radians(t.number("amplitude_deg", min=-10.0, max=10.0, why="car bodies roll by a few degrees"))
        else:
            amp = t.number("amplitude_m", min=-0.2, max=0.2, why="car bodies move by tens of millimetres")
        f = t.number("frequency_hz", positive=True, max=reach, why=why)
        sines.append(SineMotion(d, amp, f, math.radians(t.number("phase_deg", 0.0))))
        t.finish()
    table = _read_motion_table(r.sub("table")) if r.has("table") else None
    psds = tuple(_read_motion_psd(t, reach, why) for t in r.tables("psd"))
    r.finish()
    return BaseExcitation(tuple(sines), table, psds)


def _read_motion_table(t: Reader) -> MotionTable:
    """[base_excitation.table]: time_s or s_m, and lateral_m, vertical_m, roll_deg (any of
    them, each as long, at least one)."""
    if t.has("time_s") == t.has("s_m"):
        raise t.fail("time_s", t.raw("time_s", None), "give the table's axis: time_s (the train's time) or s_m "
                                                      "(along the track), one of them")
    key = "time_s" if t.has("time_s") else "s_m"
    x = t.numbers(key, min_length=4)
    if any(b <= a for a, b in zip(x, x[1:])):
        raise t.fail(key, list(x), "must increase strictly (at least 4 points for the spline)")
    cols = {}
    for name, bound, why in (("lateral_m", 0.2, "car bodies move by tens of millimetres"),
                             ("vertical_m", 0.2, "car bodies move by tens of millimetres"),
                             ("roll_deg", 10.0, "car bodies roll by a few degrees")):
        v = t.numbers(name, None)
        if v is None:
            continue
        if len(v) != len(x):
            raise t.fail(name, f"{len(v)} values", f"one per {key} entry: {len(x)}")
        if max(abs(y) for y in v) > bound:
            raise t.fail(name, max(v, key=abs), f"within +-{bound:g} ({why})")
        cols[name] = v
    if not cols:
        raise t.fail("vertical_m", None, "the table needs lateral_m, vertical_m or roll_deg")
    t.finish()
    zero = (0.0,) * len(x)
    return MotionTable("time" if key == "time_s" else "track", tuple(x), cols.get("lateral_m", zero),
                       cols.get("vertical_m", zero), tuple(math.radians(y) for y in cols.get("roll_deg", zero)))


def _read_motion_psd(t: Reader, reach: float, why: str) -> MotionPSD:
    """[[base_excitation.psd]]: direction, frequency_hz, psd_m2_per_hz (psd_deg2_per_hz for
    roll), harmonics, seed."""
    d = t.text("direction", choices=DIRECTIONS)
    f = t.numbers("frequency_hz", min_length=2)
    if f[0] <= 0 or any(b <= a for a, b in zip(f, f[1:])):
        raise t.fail("frequency_hz", list(f), "positive and increasing strictly")
    if f[-1] > reach:
        raise t.fail("frequency_hz", list(f), f"its band must end below {reach:g} Hz ({why})")
    key = "psd_deg2_per_hz" if d == "roll" else "psd_m2_per_hz"
    S = t.numbers(key, length=len(f))
    if any(not x > 0 for x in S):
        raise t.fail(key, list(S), "positive (log-log interpolation)")
    if d == "roll":
        S = tuple(x * math.radians(1.0) ** 2 for x in S)
    psd = MotionPSD(d, tuple(f), tuple(S), int(t.number("harmonics", 200, min=10, max=5000, integer=True)),
                    int(t.number("seed", 0, min=0, max=2**32 - 1, integer=True)))
    t.finish()
    return psd


def _read_wind(r: Reader, strip_half_m: float) -> WindSpec:
    """[wind]: the crosswind (defaults in WindSpec; the drag coefficients are the usual
    design values for a grooved contact wire, 1.0, and a stranded messenger, 1.2, within
    the 0.8-1.3 of round conductors: uncertain by about 20 %; none on the droppers unless
    given). The turbulence's length scale defaults to EN 1991-1-4's L(z) = 300 (z/200)^a
    at z = 6 m over open terrain (z0 = 0.05 m, a = 0.52): ~50 m."""
    w = WindSpec(
        mean_speed_m_per_s=r.number("mean_speed_m_per_s", 0.0, min=0.0, max=60.0,
                                    why="design winds on overhead lines are up to ~40 m/s"),
        direction_rad=math.radians(r.number("direction_deg", 0.0, min=-180.0, max=180.0)),
        air_density_kg_per_m3=r.number("air_density_kg_per_m3", 1.225, min=0.9, max=1.5,
                                       why="air at ground level: 1.1-1.3 kg/m^3"),
        cw_drag_coefficient=r.number("cw_drag_coefficient", 1.0, min=0.3, max=2.5, why="round wires: 0.8-1.3"),
        mw_drag_coefficient=r.number("mw_drag_coefficient", 1.2, min=0.3, max=2.5, why="round wires: 0.8-1.3"),
        usable_half_length_m=r.number("usable_half_length_m", min(0.4, strip_half_m), positive=True,
                                      max=strip_half_m, why=f"at most half the strip, {strip_half_m:g} m"),
        dropper_drag_coefficient=r.number("dropper_drag_coefficient", 0.0, min=0.0, max=2.5,
                                          why="round wires: 0.8-1.3; 0 for no drag on the droppers"),
        turbulence_intensity=r.number("turbulence_intensity", 0.0, min=0.0, max=0.5,
                                      why="open terrain near the ground: 0.1-0.3"),
        spectrum=r.text("spectrum", "kaimal", choices=SPECTRA),
        length_scale_m=r.number("length_scale_m", 50.0, min=5.0, max=500.0,
                                why="EN 1991-1-4: 300 (z/200)^alpha, ~50 m at the wires' height"),
        coherence_decay=r.number("coherence_decay", 8.0, min=1.0, max=30.0, why="Davenport's C: 7-10"),
        seed=int(r.number("seed", 0, min=0, max=2**32 - 1, integer=True)),
    )
    if w.turbulence_intensity > 0 and w.mean_speed_m_per_s == 0:
        raise r.fail("turbulence_intensity", w.turbulence_intensity,
                     "turbulence needs a mean wind: give mean_speed_m_per_s > 0")
    r.finish()
    return w


def _read_dynamic_spans(r: Reader) -> tuple[int, int] | None:
    """[run] dynamic_spans = [behind, ahead]: whole spans >= 0 (absent: the whole line)."""
    v = r.numbers("dynamic_spans", None, length=2)
    if v is None:
        return None
    if any(int(x) != x or x < 0 for x in v):
        raise r.fail("dynamic_spans", list(v), "[behind, ahead]: whole numbers of spans >= 0")
    return int(v[0]), int(v[1])


def _read_windows(r: Reader) -> tuple[tuple[str, tuple[float, float]], ...]:
    """[run.windows] name = [start, end]: further windows reported in windows.json."""
    out = []
    for name in r.table:
        w = r.numbers(name, length=2)
        if not w[1] > w[0]:
            raise r.fail(name, list(w), "the window must be [start, end] with end > start")
        out.append((name, (w[0], w[1])))
    r.finish()
    return tuple(out)


def parse_case(data: dict, file: str = "<case>") -> Case:
    """Turn a parsed TOML document into a validated :class:`Case` (a pantograph's `from`
    taken relative to the file's folder)."""
    data = include_pantographs(data, Path(file).parent, file)
    r = Reader(file, data)
    name = r.text("name", Path(file).stem)
    if not 0 < len(name) <= 200:
        raise r.fail("name", name, f"a case's name has 1-200 characters, not {len(name)}")
    description = r.text("description", "")
    track = _read_track(r.sub("track"))
    catenary = _read_catenary(r.sub("catenary"), track.length_m)
    case = Case(name, file, description, track, catenary, read_pantographs(r),
                ContactSpec(0.0), _read_run(r.sub("run"), track.length_m))
    case = replace(case, base_excitation=_read_base_excitation(r.sub("base_excitation", {}), case.run),
                   wind=_read_wind(r.sub("wind", {}), min(p.strip_length_m for p in case.pantographs) / 2))
    c = r.sub("contact")
    case = replace(case, contact=ContactSpec(c.number("stiffness_N_per_m", 2e5, min=1e4, max=2e6,
                                                      why="the strip-wire penalty stiffness: 50-200 kN/m "
                                                          "in EN 50318 practice")))
    c.finish()
    r.finish()
    case = replace(case, data=copy.deepcopy(data))
    return replace(case, warnings=check_consistency(case))


def read_case_data(path: str | Path) -> dict:
    """The parsed TOML document of a case file, not yet validated (see parse_case), its
    pantographs' `from` files merged in (pantograph.include_pantographs)."""
    return include_pantographs(read_toml(path), Path(path).parent, str(path))


def load_case(path: str | Path) -> Case:
    """Read and validate a TOML case file."""
    data = read_case_data(path)
    if not data:
        raise CaseError(str(path), "<file>", "an empty document", "the file is empty (or holds only comments); a "
                                                                  "case has at least [track], [catenary], "
                                                                  "[pantograph] and [run]")
    return parse_case(data, str(path))
