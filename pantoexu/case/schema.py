"""The case's schema: the typed, frozen dataclasses a case file is read into, the bounds
the reader holds them to, and CaseError.

Nothing here computes physics: a default that needs it (the registration tube's
stiffness) is named here and computed where the model is built.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any


# the largest compression of a pantograph stage under its static force [m]
MAX_STAGE_STROKE_M = 0.1
# the most stages a lumped pantograph model may have (two to four are usual: method.md 13)
MAX_STAGES = 5
MAX_STRIP_SPACING_M = 1.0  # between a head's two collector strips along the track [m]
# the least remaining section of a worn contact wire (it is renewed at 20-30 % wear)
MIN_REMAINING_AREA = 0.5
# the range of a steady arm's support stiffness per direction [N/m] (registration hardware)
MIN_SUPPORT_STIFFNESS, MAX_SUPPORT_STIFFNESS = 1e2, 1e9
# the largest damping of that support per direction [N s/m] and mass at its hinge [kg]
MAX_SUPPORT_DAMPING, MAX_REGISTRATION_MASS_KG = 1e5, 10.0
# a steady arm's support_stiffness_N_per_m that asks for the registration tube's estimate
# (catenary.registration, resolved where the model is built) and the one for a fixed hinge
TUBE, RIGID = "tube", "rigid"
# the directions the pantograph's base moves in relative to the track frame
DIRECTIONS = ("lateral", "vertical", "roll")
# the largest installation error a case may give [mm]
MAX_INSTALLATION_ERROR_MM = 100.0
# the least distance between two raised pantographs [m]: a head is ~0.5 m long along the track
MIN_PANTOGRAPH_SPACING_M = 1.0
# the span lengths a case may give [m] and why
MIN_SPAN_M, MAX_SPAN_M, SPAN_WHY = 5.0, 150.0, "real spans are 20-80 m"
# the least magnitude of a non-zero stagger [mm]: below it the value is metres by mistake
MIN_STAGGER_MM = 10.0
# the smallest time step a case may give [s] (1e-5 s: 1.5 million steps for a 22-span line)
MIN_DT_S = 1e-5
# EN 50119: the speed should not exceed 70 % of the contact wire's wave speed
WAVE_SPEED_WARNING_FRACTION = 0.7


# the turbulence spectra a case may name (pantoexu.turbulence implements them)
SPECTRA = ("kaimal", "von_karman")

class CaseError(ValueError):
    """A fault in a case file: file, field, value and what is allowed (one line; long
    values are shortened, numbers shown to six significant digits)."""

    def __init__(self, file: str, field_name: str, value: Any, allowed: str):
        self.file, self.field, self.value, self.allowed = file, field_name, value, allowed
        super().__init__(f"{file}: field '{field_name}' = {short(value)}: {allowed}")


def short(value: Any, limit: int = 60) -> str:
    """A value as a message shows it: numbers to six significant digits, strings and
    lists cut after `limit` characters or 8 entries.

    >>> short(1e300), short(10**301), short(0.1 + 0.2), len(short("x" * 100_000))
    ('1e+300', '1e+301', '0.3', 85)
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, int):
        return str(value) if abs(value) < 10**9 else format(value, ".6g")
    if isinstance(value, str):
        return repr(value) if len(value) <= limit else repr(value[:limit]) + f"... ({len(value)} characters)"
    if isinstance(value, (list, tuple)):
        items = [short(x, 20) for x in value[:8]] + (["..."] if len(value) > 8 else [])
        return "[" + ", ".join(items) + "]"
    if isinstance(value, dict):
        return "a table"
    return short(repr(value), limit)




@dataclass(frozen=True)
class Segment:
    """A track segment. Curvature and cant are the values at its end; a clothoid varies
    both linearly from the previous segment's end values. radius_m > 0 turns left."""

    kind: str  # "straight" | "clothoid" | "circular"
    length_m: float
    radius_m: float = math.inf  # signed; inf for straight
    cant_mm: float = 0.0


@dataclass(frozen=True)
class TrackTable:
    """Tabulated track: arc length s [m], curvature [1/m, left positive], cant [mm], elevation [m]."""

    s_m: tuple[float, ...]
    curvature_1pm: tuple[float, ...]
    cant_mm: tuple[float, ...]
    z_m: tuple[float, ...]


@dataclass(frozen=True)
class TrackSpec:
    segments: tuple[Segment, ...] = ()
    table: TrackTable | None = None
    profile_s_m: tuple[float, ...] = ()  # vertical profile stations (optional)
    profile_z_m: tuple[float, ...] = ()
    rail_distance_m: float = 1.5  # rail-centre distance e used for the cant angle

    @property
    def length_m(self) -> float:
        if self.table is not None:
            return self.table.s_m[-1] - self.table.s_m[0]
        return sum(seg.length_m for seg in self.segments)


@dataclass(frozen=True)
class Wire:
    """A tensioned wire: tension [N], linear mass [kg/m], axial and bending stiffness,
    torsional stiffness GJ [N m^2] (small, non-zero) and radius [m]."""

    tension_N: float
    mass_kg_per_m: float
    EA_N: float
    EI_Nm2: float
    GJ_Nm2: float
    radius_m: float


@dataclass(frozen=True)
class Droppers:
    """Droppers per span. positions_m are distances from the span's first pole for a span
    of reference_span_m, scaled with the chord for other spans. Pre-sag: parabola with
    presag_mid_m at mid-span; shape "end_droppers" is zero at the outermost droppers,
    "span" is zero at the supports."""

    positions_m: tuple[float, ...]
    reference_span_m: float
    presag_mid_m: float
    presag_shape: str
    mass_kg_per_m: float
    EA_N: float
    cw_clamp_kg: float
    mw_clamp_kg: float
    diameter_m: float = 0.005  # for the wind's drag on them (a 10 mm^2 bronze strand: ~4-5 mm)


@dataclass(frozen=True)
class SteadyArm:
    """The steady arm: a pre-stressed bar from the contact wire to its hinge [m, kg, N],
    and what holds the hinge (the registration tube on the cantilever).

    support_stiffness_N_per_m, support_damping_Ns_per_m: the support's spring and damper
    along the track, across it (horizontal) and vertically, in series with the arm [N/m,
    N s/m]; registration_mass_kg: the mass moving with the hinge besides half the arm
    (the tube's tip and the fitting). support_stiffness_N_per_m = "tube" (the default):
    the registration tube's estimate; None (the file's "rigid"): the hinge fixed in space,
    no damping or mass. A damping or mass of None is the default one, computed where the
    model is built (catenary.registration.support_of: 2 % of critical; the tube's mass)."""

    length_m: float
    mass_kg: float
    EA_N: float
    clamp_kg: float
    support_stiffness_N_per_m: tuple[float, float, float] | str | None = TUBE
    support_damping_Ns_per_m: tuple[float, float, float] | None = None
    registration_mass_kg: float | None = None


@dataclass(frozen=True)
class MessengerSupport:
    """The cantilever's hold on the messenger at each steady arm's pole: stiffness [N/m]
    and damping [N s/m] in every direction, but along the track (the line's horizontal
    direction there) along_track_N_per_m where given (a cantilever hinged at its mast
    swings along the track: ~0; a midpoint anchor then holds the section)."""

    stiffness_N_per_m: float
    damping_Ns_per_m: float
    along_track_N_per_m: float | None = None


@dataclass(frozen=True)
class SupportOverride:
    """A section's own contact-wire support at one pole, replacing the running design
    there: lateral position (mm along the track's left axis eta, as built, not "outside
    positive") and height above the running contact-wire height (m). Used in overlaps,
    where two sections' wires share poles side by side and the out-of-running one rises
    to its anchor."""

    pole: int
    lateral_mm: float
    raise_m: float


@dataclass(frozen=True)
class Section:
    """A tensioned section: wires anchored (pinned) at poles first_pole and last_pole.
    Two sections that share poles form an overlap; there each needs its own supports."""

    first_pole: int
    last_pole: int
    supports: tuple[SupportOverride, ...] = ()


@dataclass(frozen=True)
class StaggerRange:
    """Staggers (b1, b2) in mm, outside of the curve positive, from pole from_pole on.
    Even pole numbers carry b1, odd ones b2 (pole 0 carries b1). Where the outside
    changes side (a straight between curves of opposite hands) the parity shifts by one
    pole so that the zig-zag continues (layout._running_staggers)."""

    from_pole: int
    b1_mm: float
    b2_mm: float


@dataclass(frozen=True)
class Installation:
    """The line as built: deviations from the design [mm] (EN 50318's installation
    tolerances; pantoexu sweep --tolerance samples them). Empty: none.

    dropper_length_errors_mm: per dropper, in statics.json's order: each dropper is cut
    this much longer than its computed unstressed length. stagger_errors_mm: per steady
    arm, in statics.json's "poles" order: its hinge (the registration) mounted this far
    off along the track's horizontal left normal. height_errors_mm: per steady arm: its
    cantilever mounted this much higher (the messenger's support and the arm's hinge
    together). Where the wires then sit is what the statics find."""

    dropper_length_errors_mm: tuple[float, ...] = ()
    stagger_errors_mm: tuple[float, ...] = ()
    height_errors_mm: tuple[float, ...] = ()


@dataclass(frozen=True)
class PointMass:
    """What a wire carries at s_m [m] (method.md 13): mass_kg [kg] on the contact or the
    messenger wire (`wire`), at its nearest node, or spread evenly over length_m [m] (a
    section insulator, a splice) whose bending stiffness EI_Nm2 [N m^2] replaces the
    wire's there where given."""

    s_m: float
    wire: str  # "contact" | "messenger"
    mass_kg: float
    length_m: float = 0.0
    EI_Nm2: float | None = None


@dataclass(frozen=True)
class Wear:
    """The contact wire worn over from_m..to_m [m] to remaining_area of its section: its
    mass and EA scale with the area, EI and GJ with its square (a round section); the
    tension stays (the balance weight sets it)."""

    from_m: float
    to_m: float
    remaining_area: float


@dataclass(frozen=True)
class HeightProfile:
    """A contact-wire height irregularity [mm] (+ up) tabulated at s_m [m], linear between
    and held beyond: added to the installation's errors at every dropper and steady arm."""

    s_m: tuple[float, ...]
    height_mm: tuple[float, ...]


@dataclass(frozen=True)
class HeightPSD:
    """A random contact-wire height irregularity: a stationary Gaussian profile h(s) [mm]
    along the track from its one-sided PSD psd_mm2_m [mm^2 per (cycle/m)] at
    spatial_frequency_per_m [1/m] (log-log between them, the band their first to last),
    as `harmonics` cosines drawn from `seed` (pantoexu.spectral); entered like a
    HeightProfile at every dropper and steady arm."""

    spatial_frequency_per_m: tuple[float, ...]
    psd_mm2_m: tuple[float, ...]
    harmonics: int = 200
    seed: int = 0


@dataclass(frozen=True)
class Stitch:
    """Stitch wires (Y-wires, method.md 13): at each support of `poles` (None: every pole
    with a steady arm) a wire of length_m [m] clamped to the messenger length_m / 2 either
    side of the support, tensioned to wire.tension_N, from which the droppers within it
    hang: at dropper_positions_m [m] from the support on each side, in place of the span's
    there (None: the span's own, catenary.droppers.positions_m)."""

    wire: Wire
    length_m: float
    poles: tuple[int, ...] | None = None
    dropper_positions_m: tuple[float, ...] | None = None


@dataclass(frozen=True)
class Tensioning:
    """How each tension section keeps its wires at their tension at its ends (method.md 13;
    None in CatenarySpec: fixed anchors): `device` "weight", a balance weight through a
    pulley of pulley_ratio r per wire (the weight r m g = the wire's tension, so its mass
    m = T / (r g); the inertia the wire sees along itself r^2 m), or "spring", a spring
    tensioner preloaded to the tension, of stiffness contact_wire_N_per_m and
    messenger_wire_N_per_m along the wire [N/m]; at the sections' `ends` "both", "first"
    or "last" (the other end anchored fixed)."""

    device: str
    ends: str = "both"
    pulley_ratio: float = 3.0
    contact_wire_N_per_m: float | None = None
    messenger_wire_N_per_m: float | None = None


@dataclass(frozen=True)
class MidpointAnchor:
    """A tension section's midpoint anchor (method.md 13) at each pole of `poles` (one per
    section at most, a pole with a steady arm): anchor ropes holding the messenger along
    the track there, and a tie holding the contact wire to the messenger along the track,
    each of stiffness_N_per_m [N/m]."""

    poles: tuple[int, ...]
    stiffness_N_per_m: float = 1.0e7


@dataclass(frozen=True)
class Anchoring:
    """The line's end spans as anchoring spans (method.md 13): at the line's end poles
    (`ends` "both", "first" or "last") the wires leave their running height at the last
    support (the next pole, with its steady arm) and rise to their anchors on the end mast,
    the contact wire's contact_wire_rise_m [m] above its running height (the messenger's
    the same: the system height kept), at lateral_mm [mm] along the track's left axis eta
    (None: the pole's stagger). The anchoring span's contact wire is designed to rise as a
    parabola, level at the last support, its droppers at the span's table positions."""

    contact_wire_rise_m: float
    lateral_mm: float | None = None
    ends: str = "both"


@dataclass(frozen=True)
class CatenarySpec:
    contact_wire: Wire
    messenger_wire: Wire
    droppers: Droppers
    steady_arm: SteadyArm
    messenger_support: MessengerSupport
    contact_wire_height_m: float
    encumbrance_m: float
    rayleigh_alpha_1ps: float
    rayleigh_beta_s: float
    start_s_m: float
    span_lengths_m: tuple[float, ...] | None  # explicit spans; None: from span_rule
    span_rule: str | None
    staggers: tuple[StaggerRange, ...]  # empty: from stagger_rule
    stagger_rule: str | None
    pole_side: str  # "outside" | "inside" | "left" | "right"
    sections: tuple[Section, ...]  # empty: one section over all poles
    elements_between_droppers: int
    installation: Installation = Installation()  # as-built deviations (default: none)
    # what the line carries (method.md 13): point masses, broken droppers (indices in
    # statics.json's order), worn contact wire, a height irregularity
    point_masses: tuple[PointMass, ...] = ()
    missing_droppers: tuple[int, ...] = ()
    wear: tuple[Wear, ...] = ()
    irregularity: HeightProfile | HeightPSD | None = None
    stitch: Stitch | None = None  # a stitched catenary's stitch wires (None: a simple one)
    tensioning: Tensioning | None = None  # balance weights or spring tensioners (None: fixed anchors)
    anchoring: Anchoring | None = None  # the line's end spans rising to their anchors (None: anchored at running height)
    midpoint_anchor: MidpointAnchor | None = None  # what holds a section along the track between its ends


@dataclass(frozen=True)
class PantographStage:
    """One stage of a lumped pantograph: its mass [kg] and the spring [N/m] and damper
    [N s/m] that join it to the stage below (the base for the first)."""

    mass_kg: float
    stiffness_N_per_m: float
    damping_Ns_per_m: float


@dataclass(frozen=True)
class HeadSpec:
    """A head whose collector strips sit on their own suspensions (method.md 13): `strips`
    (1 or 2) identical strips, each `strip` (its mass [kg], and the spring [N/m] and damper
    [N s/m] joining it to the head, the last stage), strip_spacing_m [m] apart along the
    track (0 for one). No pitch: each strip moves along the base normal only."""

    strips: int
    strip_spacing_m: float
    strip: PantographStage


@dataclass(frozen=True)
class PantographSpec:
    """A lumped-mass pantograph (method.md 7, 13): its stages from the base to the head
    (1 to MAX_STAGES; a case's m1_kg ... c3_Ns_per_m are the three-stage short form, and
    m1_kg ... c3_Ns_per_m read them back for a three-stage one). static_force_N is the
    force the pantograph presses against a rigid wire (the case's uplift)."""

    stages: tuple[PantographStage, ...]
    static_force_N: float
    strip_length_m: float
    roof_height_m: float
    # distance behind the leading pantograph along the track [m] (a train's [[pantographs]];
    # 0 for the leading one and for the one [pantograph] of a case)
    offset_m: float = 0.0
    # the aerodynamic uplift on the head a + b v^2 [N], v the run's speed in km/h (as the
    # TSI's mean-force curve is written), with the knuckle leading; with the knuckle
    # trailing its own pair where given (None: the same)
    aerodynamic_a_N: float = 0.0
    aerodynamic_b_N_per_kmh2: float = 0.0
    aerodynamic_trailing_a_N: float | None = None
    aerodynamic_trailing_b_N_per_kmh2: float | None = None
    # which way the pantograph runs: "leading" (knuckle first) or "trailing"
    knuckle: str = "leading"
    # [pantograph.head]: strips on their own suspensions; None: one strip fixed on the last stage
    head: HeadSpec | None = None

    def aerodynamic_N(self, speed_kmh: float) -> float:
        """The aerodynamic uplift on the head at speed_kmh [N], for the way it runs."""
        a, b = self.aerodynamic_a_N, self.aerodynamic_b_N_per_kmh2
        if self.knuckle == "trailing":
            a = self.aerodynamic_trailing_a_N if self.aerodynamic_trailing_a_N is not None else a
            b = self.aerodynamic_trailing_b_N_per_kmh2 if self.aerodynamic_trailing_b_N_per_kmh2 is not None else b
        return a + b * speed_kmh**2


def _short_form(kind: str, i: int) -> property:
    field_name = {"m": "mass_kg", "k": "stiffness_N_per_m", "c": "damping_Ns_per_m"}[kind]

    def get(self):
        if len(self.stages) != 3:
            raise AttributeError(f"a {len(self.stages)}-stage pantograph has no three-stage short form; "
                                 f"read stages[{i - 1}].{field_name}")
        return getattr(self.stages[i - 1], field_name)
    return property(get, doc=f"stages[{i - 1}].{field_name} of a three-stage pantograph")


SHORT_FORM = tuple(f"{kind}{i}_{unit}" for kind, unit in (("m", "kg"), ("k", "N_per_m"), ("c", "Ns_per_m"))
                   for i in (1, 2, 3))
for _name in SHORT_FORM:
    setattr(PantographSpec, _name, _short_form(_name[0], int(_name[1])))


@dataclass(frozen=True)
class ContactSpec:
    stiffness_N_per_m: float


@dataclass(frozen=True)
class RunSpec:
    speed_kmh: float
    dt_s: float
    window_m: tuple[float, float]
    filter_hz: float
    start_m: float | None  # pantograph start position [m]; None: 2 m past the first pole
    uplift_allowance_m: float
    windows: tuple[tuple[str, tuple[float, float]], ...] = ()  # further named analysis windows
    # (behind, ahead) [spans]: the monolithic model with the moving catenary window
    # (pantoexu.window); None: the whole catenary dynamic
    dynamic_spans: tuple[int, int] | None = None
    # at or above the contact wire's wave speed the model's results are not meaningful;
    # true runs such a case anyway (a study of the limit itself)
    allow_speed_above_wave_speed: bool = False


@dataclass(frozen=True)
class SineMotion:
    """One sine of the pantograph base's motion relative to the track frame (method.md 12),
    x(t) = amplitude sin(2 pi frequency_hz t + phase_rad): direction "vertical" (along the
    track normal zeta_t, amplitude [m]), "lateral" (along eta_t, [m]) or "roll" (about the
    track tangent xi_t through the rail level, [rad]). t is the train's time at its
    position s, (s - s_0) / v from the case's start position (passage.base_pose)."""

    direction: str
    amplitude: float
    frequency_hz: float
    phase_rad: float = 0.0


@dataclass(frozen=True)
class MotionTable:
    """The base's offsets from the track frame tabulated against axis "time" (the train's
    time [s]) or "track" (the pantograph's position s [m]) at x: lateral [m] along eta_t,
    vertical [m] along zeta_t, roll [rad] about xi_t (pantoexu.excitation)."""

    axis: str
    x: tuple[float, ...]
    lateral_m: tuple[float, ...]
    vertical_m: tuple[float, ...]
    roll_rad: tuple[float, ...]


@dataclass(frozen=True)
class MotionPSD:
    """A stationary random motion of the base in one direction from its one-sided PSD
    psd [m^2/Hz, for roll rad^2/Hz] at frequency_hz (log-log between them), as
    `harmonics` sines drawn from `seed` (pantoexu.excitation)."""

    direction: str
    frequency_hz: tuple[float, ...]
    psd: tuple[float, ...]
    harmonics: int = 200
    seed: int = 0


@dataclass(frozen=True)
class BaseExcitation:
    """The car body's motion under the pantograph: a sum of sines, a table and random
    motions from PSDs (none: the base follows the track exactly)."""

    sines: tuple[SineMotion, ...] = ()
    table: MotionTable | None = None
    psds: tuple[MotionPSD, ...] = ()

    @property
    def active(self) -> bool:
        return bool(self.sines or self.psds or self.table is not None)


@dataclass(frozen=True)
class WindSpec:
    """A crosswind (method.md 12): mean speed [m/s] (0: none), horizontal direction from
    the track's left normal [rad] (0: across the track towards its left; positive turns
    it towards the direction of travel), air density [kg/m^3], the drag coefficients of
    the wires and the droppers (0: no drag on the droppers), and the usable half-length
    of the strip [m] the blown-out contact wire must stay within (EN 50119's permissible
    lateral deviation). Turbulence: intensity sigma_u / U (0: steady wind only), the
    along-wind spectrum ("kaimal" or "von_karman") with its integral length scale [m],
    Davenport's coherence decay C (coh = exp(-C f dx / U)) and the field's seed."""

    mean_speed_m_per_s: float = 0.0
    direction_rad: float = 0.0
    air_density_kg_per_m3: float = 1.225
    cw_drag_coefficient: float = 1.0
    mw_drag_coefficient: float = 1.2
    usable_half_length_m: float = 0.4
    dropper_drag_coefficient: float = 0.0
    turbulence_intensity: float = 0.0
    spectrum: str = "kaimal"
    length_scale_m: float = 50.0
    coherence_decay: float = 8.0
    seed: int = 0


@dataclass(frozen=True)
class Case:
    name: str
    file: str
    description: str
    track: TrackSpec
    catenary: CatenarySpec
    # the raised pantographs, the leading one first (offset_m 0), then by increasing offset
    pantographs: tuple[PantographSpec, ...]
    contact: ContactSpec
    run: RunSpec
    base_excitation: BaseExcitation = BaseExcitation()
    wind: WindSpec = WindSpec()
    # the TOML document the case was read from (what `vary` changes and re-validates)
    data: dict | None = field(default=None, repr=False, compare=False)
    # what is allowed but questionable (the command line prints them): one line each
    warnings: tuple[str, ...] = field(default=(), compare=False)

    @property
    def pantograph(self) -> PantographSpec:
        """The leading pantograph (a one-pantograph case's only one)."""
        return self.pantographs[0]

    @property
    def max_offset_m(self) -> float:
        """How far the last pantograph runs behind the leading one [m] (0: one pantograph)."""
        return self.pantographs[-1].offset_m

    def together_offset_m(self, first_span_m: float | None = None) -> float:
        """The largest offset [m] of a pantograph that starts with the leading one: within
        the line's first span first_span_m [m] (default: the case's first span; a layout
        from design rules is not known here, and its trains are taken as entering) — a
        longer train's others enter the line one by one where the case starts
        (pantoexu.entering)."""
        if first_span_m is None:
            first_span_m = self.catenary.span_lengths_m[0] if self.catenary.span_lengths_m else 0.0
        return max(p.offset_m for p in self.pantographs if p.offset_m <= first_span_m + 1e-9)

    def with_uplift(self, static_force_N) -> "Case":
        """The case with the static force static_force_N [N] on every pantograph, or, a
        sequence, on each in order."""
        forces = [static_force_N] * len(self.pantographs) if not hasattr(static_force_N, "__len__") \
            else list(static_force_N)
        if len(forces) != len(self.pantographs):
            raise ValueError(f"{len(forces)} static forces for {len(self.pantographs)} pantographs")
        return replace(self, pantographs=tuple(replace(p, static_force_N=float(f))
                                               for p, f in zip(self.pantographs, forces)))
