"""Case files: TOML in, typed and validated dataclasses out.

Every field is checked when the file is read. A fault raises :class:`CaseError`, whose
one-line message names the file, the field, the value found and what is allowed; the
command line turns it into exit code 2.

Example
-------
>>> from pantoexu.case import load_case
>>> case = load_case("tests/data/short_straight.toml")
>>> case.catenary.contact_wire.tension_N, case.run.speed_kmh
(22000.0, 300.0)
"""
from __future__ import annotations

import copy
import difflib
import math
import tomllib
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from .catenary.registration import default_support, support_damping
from .rules import rule_names
from .turbulence import SPECTRA


# the largest compression of a pantograph stage under its static force [m]
MAX_STAGE_STROKE_M = 0.1
# the range of a steady arm's support stiffness per direction [N/m] (registration hardware)
MIN_SUPPORT_STIFFNESS, MAX_SUPPORT_STIFFNESS = 1e2, 1e9
# the largest damping of that support per direction [N s/m] and mass at its hinge [kg]
MAX_SUPPORT_DAMPING, MAX_REGISTRATION_MASS_KG = 1e5, 10.0
# the default registration tube's stiffness [N/m], damping [N s/m] and mass [kg] (its estimate)
TUBE_STIFFNESS, TUBE_DAMPING, TUBE_MASS_KG = default_support()
# the directions the pantograph's base moves in relative to the track frame
DIRECTIONS = ("lateral", "vertical", "roll")
# the largest installation error a case may give [mm]
MAX_INSTALLATION_ERROR_MM = 100.0
# the least distance between two raised pantographs [m]: a head is ~0.5 m long along the track
MIN_PANTOGRAPH_SPACING_M = 1.0
# EN 50119: the speed should not exceed 70 % of the contact wire's wave speed
WAVE_SPEED_WARNING_FRACTION = 0.7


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


# ----------------------------------------------------------------------------- data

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
    (the tube's tip and the fitting). The default is the registration tube's estimate
    (catenary.registration.default_support); support_stiffness_N_per_m = None (the file's
    "rigid"): the hinge fixed in space, no damping or mass."""

    length_m: float
    mass_kg: float
    EA_N: float
    clamp_kg: float
    support_stiffness_N_per_m: tuple[float, float, float] | None = TUBE_STIFFNESS
    support_damping_Ns_per_m: tuple[float, float, float] = TUBE_DAMPING
    registration_mass_kg: float = TUBE_MASS_KG


@dataclass(frozen=True)
class MessengerSupport:
    stiffness_N_per_m: float
    damping_Ns_per_m: float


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


@dataclass(frozen=True)
class PantographSpec:
    """Three-stage lumped-mass pantograph (method.md 7). static_force_N is the force the
    pantograph presses against a rigid wire (the case's uplift)."""

    m1_kg: float
    m2_kg: float
    m3_kg: float
    k1_N_per_m: float
    k2_N_per_m: float
    k3_N_per_m: float
    c1_Ns_per_m: float
    c2_Ns_per_m: float
    c3_Ns_per_m: float
    static_force_N: float
    strip_length_m: float
    roof_height_m: float
    # distance behind the leading pantograph along the track [m] (a train's [[pantographs]];
    # 0 for the leading one and for the one [pantograph] of a case)
    offset_m: float = 0.0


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

    def with_uplift(self, static_force_N) -> "Case":
        """The case with the static force static_force_N [N] on every pantograph, or, a
        sequence, on each in order."""
        forces = [static_force_N] * len(self.pantographs) if not hasattr(static_force_N, "__len__") \
            else list(static_force_N)
        if len(forces) != len(self.pantographs):
            raise ValueError(f"{len(forces)} static forces for {len(self.pantographs)} pantographs")
        return replace(self, pantographs=tuple(replace(p, static_force_N=float(f))
                                               for p, f in zip(self.pantographs, forces)))


# ------------------------------------------------------------------------- reading

class _Reader:
    """Reads typed fields from a TOML table, remembering the dotted path for errors."""

    def __init__(self, file: str, table: Any, path: str = ""):
        self.file, self.path = file, path
        if not isinstance(table, dict):
            raise CaseError(file, path or "<root>", table, "expected a table")
        self.table = table
        self.used: set[str] = set()

    def _name(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def fail(self, key: str, value: Any, allowed: str) -> CaseError:
        return CaseError(self.file, self._name(key), value, allowed)

    def has(self, key: str) -> bool:
        return key in self.table

    def raw(self, key: str, default: Any = ...) -> Any:
        self.used.add(key)
        if key not in self.table:
            if default is ...:
                typo = _misspelling_of(key, set(self.table) - self.used)
                if typo is not None:
                    raise self.fail(typo, self.table[typo], f"unknown field; did you mean '{key}'?")
                raise self.fail(key, "<missing>", "this field is required")
            return default
        return self.table[key]

    def sub(self, key: str, default: Any = ...) -> "_Reader":
        return _Reader(self.file, self.raw(key, default), self._name(key))

    def number(self, key: str, default: Any = ..., *, min: float | None = None,
               max: float | None = None, positive: bool = False, integer: bool = False,
               why: str = "") -> float:
        """A number; `why` gives the reason for a plausibility bound (what real hardware has)."""
        v = self.raw(key, default)
        if v is None and default is None:
            return None
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.fail(key, v, "expected a number")
        if isinstance(v, float) and not math.isfinite(v):
            raise self.fail(key, v, "expected a finite number")
        if integer and int(v) != v:
            raise self.fail(key, v, "expected a whole number")
        reason = f" ({why})" if why else ""
        if positive and not v > 0:
            raise self.fail(key, v, "must be > 0" + reason)
        if min is not None and v < min:
            raise self.fail(key, v, f"must be >= {min:g}" + reason)
        if max is not None and v > max:
            raise self.fail(key, v, f"must be <= {max:g}" + reason)
        return int(v) if integer else float(v)

    def boolean(self, key: str, default: bool) -> bool:
        v = self.raw(key, default)
        if not isinstance(v, bool):
            raise self.fail(key, v, "expected true or false")
        return v

    def numbers(self, key: str, default: Any = ..., *, length: int | None = None,
                min_length: int = 1) -> tuple[float, ...]:
        v = self.raw(key, default)
        if v is None:
            return None
        if not isinstance(v, list) or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            raise self.fail(key, v, "expected a list of numbers")
        if not all(math.isfinite(x) for x in v):
            raise self.fail(key, v, "list entries must be finite")
        if length is not None and len(v) != length:
            raise self.fail(key, v, f"expected exactly {length} numbers")
        if len(v) < min_length:
            raise self.fail(key, v, f"expected at least {min_length} numbers")
        return tuple(float(x) for x in v)

    def text(self, key: str, default: Any = ..., *, choices: tuple[str, ...] | None = None) -> str:
        v = self.raw(key, default)
        if v is None:
            return None
        if not isinstance(v, str):
            raise self.fail(key, v, "expected a string")
        if choices is not None and v not in choices:
            raise self.fail(key, v, f"allowed: {', '.join(choices)}")
        return v

    def tables(self, key: str) -> list["_Reader"]:
        v = self.raw(key, [])
        if not isinstance(v, list):
            raise self.fail(key, v, "expected an array of tables ([[...]])")
        return [_Reader(self.file, t, f"{self._name(key)}.{i}") for i, t in enumerate(v)]  # the --vary path

    def finish(self) -> None:
        """Unknown keys are faults too: a misspelt field must not be silently ignored."""
        unknown = sorted(set(self.table) - self.used)
        if unknown:
            key = unknown[0]
            near = difflib.get_close_matches(key, sorted(self.used), n=1, cutoff=0.6)
            hint = f"; did you mean '{near[0]}'?" if near else f"; known here: {', '.join(sorted(self.used))}"
            raise self.fail(key, self.table[key], "unknown field" + hint)


def _misspelling_of(key: str, candidates: set[str]) -> str | None:
    """The one of `candidates` (keys of a table that nothing has read) that looks like a
    misspelling of the required `key`: the same but for case and separators, or a close
    match with the same digits (so that m2_kg is never taken for a misspelt m1_kg)."""
    def norm(k):
        return k.lower().replace("_", "").replace("-", "")

    for c in sorted(candidates):
        if norm(c) == norm(key):
            return c
    digits = [c for c in sorted(candidates) if [d for d in c if d.isdigit()] == [d for d in key if d.isdigit()]]
    near = difflib.get_close_matches(key, digits, n=1, cutoff=0.8)
    return near[0] if near else None


def _read_segment(r: _Reader) -> Segment:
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


def _read_track(r: _Reader) -> TrackSpec:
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


def _read_wire(r: _Reader) -> Wire:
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


def _read_droppers(r: _Reader) -> Droppers:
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


def _read_steady_arm(r: _Reader) -> SteadyArm:
    sa = SteadyArm(r.number("length_m", 1.0, min=0.2, max=5.0, why="steady arms are 0.5-2 m long"),
                   r.number("mass_kg", 1.0, min=0.0, max=20.0, why="steady arms weigh 0.3-3 kg"),
                   r.number("EA_N", 1e7, min=1e3, max=1e10, why="a steady arm and its support: 1e4-1e8 N"),
                   r.number("clamp_kg", 0.2, min=0.0, max=5.0, why="steady-arm clamps weigh 0.1-1 kg"),
                   *_read_support(r))
    r.finish()
    return sa


def _read_support(r: _Reader) -> tuple:
    """The hinge's support: stiffness [along, across, vertical] [N/m] or "rigid" (default:
    the registration tube's estimate), damping [N s/m] (default: 2 % of critical with the
    hinge's mass) and the registration mass [kg]."""
    if r.raw("support_stiffness_N_per_m", None) == "rigid":
        for key in ("support_damping_Ns_per_m", "registration_mass_kg"):
            if r.has(key):
                raise r.fail(key, r.raw(key), "a rigid support (support_stiffness_N_per_m = \"rigid\") has no "
                                              "damping or mass; give its stiffness to model them")
        return None, (0.0, 0.0, 0.0), 0.0
    if isinstance(r.raw("support_stiffness_N_per_m", None), str):
        raise r.fail("support_stiffness_N_per_m", r.raw("support_stiffness_N_per_m"),
                     "[along, across, vertical] in N/m, or \"rigid\" for a hinge fixed in space")
    k = r.numbers("support_stiffness_N_per_m", list(TUBE_STIFFNESS), length=3)
    for x in k:
        if not MIN_SUPPORT_STIFFNESS <= x <= MAX_SUPPORT_STIFFNESS:
            raise r.fail("support_stiffness_N_per_m", list(k),
                         f"each within {MIN_SUPPORT_STIFFNESS:g}-{MAX_SUPPORT_STIFFNESS:g} N/m, not {x:g} (a "
                         f"registration arm gives 1e3-1e5 N/m in bending, 1e6-1e8 N/m along itself), or "
                         f"\"rigid\" for a hinge fixed in space")
    m = r.number("registration_mass_kg", TUBE_MASS_KG, min=0.0, max=MAX_REGISTRATION_MASS_KG,
                 why="a registration tube's tip and its fitting: 0.2-3 kg")
    c = r.numbers("support_damping_Ns_per_m", None, length=3)
    if c is None:
        c = support_damping(k, m)
    for x in c:
        if not 0.0 <= x <= MAX_SUPPORT_DAMPING:
            raise r.fail("support_damping_Ns_per_m", list(c), f"each within 0-{MAX_SUPPORT_DAMPING:g} N s/m, "
                                                              f"not {x:g}")
    return tuple(k), tuple(c), m


def _read_messenger_support(r: _Reader) -> MessengerSupport:
    ms = MessengerSupport(r.number("stiffness_N_per_m", min=1e3, max=1e9, why="messenger supports: 1e4-1e7 N/m"),
                          r.number("damping_Ns_per_m", 0.0, min=0.0, max=1e5))
    r.finish()
    return ms


def _read_spans(r: _Reader) -> tuple[tuple[float, ...] | None, str | None]:
    """span_lengths_m, or n_spans with span_m, or span_rule: (spans, rule)."""
    spans = r.numbers("span_lengths_m", None)
    span_rule = r.text("span_rule", None)
    if spans is None and r.has("n_spans"):
        n = r.number("n_spans", integer=True, min=1)
        spans = (r.number("span_m", positive=True),) * n
    if spans is not None:
        for i, l in enumerate(spans):
            if not l > 0:
                raise r.fail("span_lengths_m", list(spans), f"span {i} is {l:g} m; every span must be > 0")
            if not 5.0 <= l <= 150.0:
                raise r.fail("span_lengths_m", list(spans), f"span {i} is {l:g} m; spans must lie in "
                                                            f"[5, 150] m (real spans are 20-80 m)")
        if span_rule is not None:
            raise r.fail("span_rule", span_rule, "give either span lengths or span_rule, not both")
    elif span_rule is None:
        raise r.fail("span_lengths_m", "<missing>", "give span_lengths_m, n_spans with span_m, or span_rule")
    elif span_rule not in rule_names():
        raise r.fail("span_rule", span_rule, f"allowed: {', '.join(rule_names())}")
    return spans, span_rule


def _read_staggers(r: _Reader) -> tuple[tuple[StaggerRange, ...], str | None]:
    """stagger_mm and stagger_ranges, or stagger_rule: (ranges by first pole, rule)."""
    stagger_rule = r.text("stagger_rule", None)
    staggers = []
    if r.has("stagger_mm"):
        b = r.numbers("stagger_mm", length=2)
        staggers.append(StaggerRange(0, b[0], b[1]))
    for t in r.tables("stagger_ranges"):
        b = t.numbers("stagger_mm", length=2)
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


def _read_sections(r: _Reader) -> tuple[Section, ...]:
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


def _read_catenary(r: _Reader, n_line_m: float) -> CatenarySpec:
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
    )
    r.finish()
    if spans is not None and spec.start_s_m + sum(spans) > n_line_m + 1e-6:
        raise CaseError(r.file, "catenary.span_lengths_m", f"sum {sum(spans):g} m from {spec.start_s_m:g} m",
                        f"the poles must lie on the track (length {n_line_m:g} m)")
    return spec


def _read_installation(r: _Reader) -> Installation:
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


def check_installation(case: Case, n_droppers: int, n_arms: int) -> None:
    """The installation lists must have one entry per dropper / steady arm (or none)."""
    inst = case.catenary.installation
    for key, values, n, what in (("dropper_length_errors_mm", inst.dropper_length_errors_mm, n_droppers, "droppers"),
                                 ("stagger_errors_mm", inst.stagger_errors_mm, n_arms, "steady arms"),
                                 ("height_errors_mm", inst.height_errors_mm, n_arms, "steady arms")):
        if values and len(values) != n:
            raise CaseError(case.file, f"catenary.installation.{key}", f"{len(values)} values",
                            f"one per {what[:-1]}: the line has {n} {what}")


def _read_pantographs(r: _Reader) -> tuple[PantographSpec, ...]:
    """[pantograph] (one) or [[pantographs]] (a train's, each with offset_m), not both."""
    if r.has("pantograph") and r.has("pantographs"):
        raise r.fail("pantographs", "an array of tables", "give either [pantograph] (one pantograph) or "
                                                           "[[pantographs]] (several, with offset_m), not both")
    if not r.has("pantographs"):
        return (_read_pantograph(r.sub("pantograph")),)
    tables = r.tables("pantographs")
    if not tables:
        raise r.fail("pantographs", [], "at least one pantograph")
    specs = []
    for k, t in enumerate(tables):
        offset = t.number("offset_m", min=0.0, max=5000.0, why="a train is at most a few hundred metres long")
        if k == 0 and offset != 0.0:
            raise t.fail("offset_m", offset, "the leading pantograph's offset is 0 (the others' are measured from it)")
        if k > 0 and offset < specs[-1].offset_m + MIN_PANTOGRAPH_SPACING_M:
            raise t.fail("offset_m", offset, f"offsets increase along the train by at least "
                                             f"{MIN_PANTOGRAPH_SPACING_M:g} m (the last was {specs[-1].offset_m:g} m; "
                                             f"closer heads would overlap)")
        specs.append(replace(_read_pantograph(t), offset_m=offset))
    return tuple(specs)


def _read_pantograph(r: _Reader) -> PantographSpec:
    mass = dict(min=0.1, max=200.0, why="the masses of a lumped pantograph model are 1-30 kg")
    stage = dict(min=10.0, max=1e7, why="the stage springs of a lumped pantograph model: 1e2-1e6 N/m")
    damper = dict(min=0.0, max=1e4, why="the stage dampers of a lumped pantograph model: 0-500 N s/m")
    p = PantographSpec(
        m1_kg=r.number("m1_kg", **mass), m2_kg=r.number("m2_kg", **mass), m3_kg=r.number("m3_kg", **mass),
        k1_N_per_m=r.number("k1_N_per_m", min=0.0, max=1e5, why="the frame's spring: 0-1e4 N/m"),
        k2_N_per_m=r.number("k2_N_per_m", **stage), k3_N_per_m=r.number("k3_N_per_m", **stage),
        c1_Ns_per_m=r.number("c1_Ns_per_m", **damper), c2_Ns_per_m=r.number("c2_Ns_per_m", **damper),
        c3_Ns_per_m=r.number("c3_Ns_per_m", **damper),
        static_force_N=r.number("static_force_N", min=10.0, max=500.0,
                                why="pantographs press on the wire with 50-250 N"),
        strip_length_m=r.number("strip_length_m", 1.2, min=0.2, max=3.0, why="strips are 0.8-1.6 m long"),
        roof_height_m=r.number("roof_height_m", min=0.5, max=8.0, why="the pantograph's base above the rails"),
    )
    for k in ("k2_N_per_m", "k3_N_per_m"):
        stroke = p.static_force_N / getattr(p, k)
        if stroke > MAX_STAGE_STROKE_M:
            raise r.fail("static_force_N", p.static_force_N,
                         f"compresses {k} = {getattr(p, k):g} N/m by {stroke:.3g} m; a pantograph's stages "
                         f"hold the static force within {MAX_STAGE_STROKE_M:g} m")
    r.finish()
    return p


def _read_run(r: _Reader, line_m: float) -> RunSpec:
    window = r.numbers("window_m", length=2)
    if not window[1] > window[0]:
        raise r.fail("window_m", list(window), "the window must be [start, end] with end > start")
    run = RunSpec(
        speed_kmh=r.number("speed_kmh", positive=True, max=600.0),
        dt_s=r.number("dt_s", positive=True, max=0.01),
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


def _read_base_excitation(r: _Reader, run: RunSpec) -> BaseExcitation:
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


def _read_motion_table(t: _Reader) -> MotionTable:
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


def _read_motion_psd(t: _Reader, reach: float, why: str) -> MotionPSD:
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


def _read_wind(r: _Reader, strip_half_m: float) -> WindSpec:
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


def _read_dynamic_spans(r: _Reader) -> tuple[int, int] | None:
    """[run] dynamic_spans = [behind, ahead]: whole spans >= 0 (absent: the whole line)."""
    v = r.numbers("dynamic_spans", None, length=2)
    if v is None:
        return None
    if any(int(x) != x or x < 0 for x in v):
        raise r.fail("dynamic_spans", list(v), "[behind, ahead]: whole numbers of spans >= 0")
    return int(v[0]), int(v[1])


def _read_windows(r: _Reader) -> tuple[tuple[str, tuple[float, float]], ...]:
    """[run.windows] name = [start, end]: further windows reported in windows.json."""
    out = []
    for name in r.table:
        w = r.numbers(name, length=2)
        if not w[1] > w[0]:
            raise r.fail(name, list(w), "the window must be [start, end] with end > start")
        out.append((name, (w[0], w[1])))
    r.finish()
    return tuple(out)


def _check_consistency(case: Case) -> tuple[str, ...]:
    """Faults that involve more than one field; returns the warnings."""
    f, cat, run = case.file, case.catenary, case.run
    if cat.span_lengths_m is not None:
        end = cat.start_s_m + sum(cat.span_lengths_m)
        n_poles = len(cat.span_lengths_m) + 1
        for field_name, w in [("run.window_m", run.window_m)] + [(f"run.windows.{n}", w) for n, w in run.windows]:
            if not (cat.start_s_m <= w[0] and w[1] <= end):
                raise CaseError(f, field_name, list(w),
                                f"the window must lie inside the catenary [{cat.start_s_m:g}, {end:g}] m")
        for sec in cat.sections:
            if sec.last_pole > n_poles - 1:
                raise CaseError(f, "catenary.sections", [sec.first_pole, sec.last_pole],
                                f"poles are numbered 0..{n_poles - 1}")
        for st in cat.staggers:
            if st.from_pole > n_poles - 1:
                raise CaseError(f, "catenary.stagger_ranges.from_pole", st.from_pole,
                                f"poles are numbered 0..{n_poles - 1}")
    half = min(p.strip_length_m for p in case.pantographs) / 2
    for st in cat.staggers:
        for b in (st.b1_mm, st.b2_mm):
            if abs(b) / 1000 >= half:
                raise CaseError(f, "catenary.stagger_mm", [st.b1_mm, st.b2_mm],
                                f"|stagger| must stay below half the strip length ({half * 1000:g} mm)")
    if run.start_m is not None and run.start_m >= run.window_m[0]:
        raise CaseError(f, "run.start_m", run.start_m, "the pantograph must start before the window")
    if cat.span_lengths_m is not None:
        check_start(case, cat.start_s_m, cat.start_s_m + sum(cat.span_lengths_m))
    secs = sorted(cat.sections, key=lambda sec: sec.first_pole)
    for a, b in zip(secs, secs[1:]):
        if b.first_pole > a.last_pole:
            raise CaseError(f, "catenary.sections", [b.first_pole, b.last_pole],
                            f"sections leave a gap after pole {a.last_pole}")
    return _check_wave_speed(case) + _check_motion_table(case)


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


def check_start(case: Case, first_pole_m: float, last_pole_m: float) -> None:
    """run.start_m must put the pantograph on the wire: past the first pole, before the last.
    With several pantographs the last one starts there and the leading one offset_m ahead,
    which must still be on the wire; and the last one must pass the whole window before the
    leading one reaches the passage's end (2 m before the last pole)."""
    start = case.run.start_m
    if start is not None and not first_pole_m < start < last_pole_m - 2.0:
        raise CaseError(case.file, "run.start_m", start, f"the pantograph must start on the catenary, after its "
                                                         f"first pole at {first_pole_m:g} m and before the window")
    if len(case.pantographs) == 1:
        return
    k, last = len(case.pantographs) - 1, case.max_offset_m
    start = start if start is not None else first_pole_m + 2.0
    end = last_pole_m - 2.0
    if start + last >= end:
        raise CaseError(case.file, f"pantographs.{k}.offset_m", last,
                        f"the last pantograph starts at {start:g} m, so the leading one would start at "
                        f"{start + last:g} m, past the passage's end at {end:g} m")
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


def parse_case(data: dict, file: str = "<case>") -> Case:
    """Turn a parsed TOML document into a validated :class:`Case`."""
    r = _Reader(file, data)
    name = r.text("name", Path(file).stem)
    if not 0 < len(name) <= 200:
        raise r.fail("name", name, f"a case's name has 1-200 characters, not {len(name)}")
    description = r.text("description", "")
    track = _read_track(r.sub("track"))
    catenary = _read_catenary(r.sub("catenary"), track.length_m)
    case = Case(name, file, description, track, catenary, _read_pantographs(r),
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
    return replace(case, warnings=_check_consistency(case))


def read_case_data(path: str | Path) -> dict:
    """The parsed TOML document of a case file, not yet validated (see parse_case)."""
    file = str(path)
    try:
        text = Path(path).read_bytes().decode("utf-8")
        return tomllib.loads(text)
    except FileNotFoundError:
        raise CaseError(file, "<file>", file, "file not found") from None
    except IsADirectoryError:
        raise CaseError(file, "<file>", file, "is a folder; give a case file (.toml)") from None
    except UnicodeDecodeError as e:
        raise CaseError(file, "<file>", f"byte 0x{e.object[e.start]:02x} at offset {e.start}",
                        "a case file is TOML text in UTF-8 (save it as UTF-8)") from None
    except OSError as e:
        raise CaseError(file, "<file>", file, f"cannot be read: {e.strerror or e}") from None
    except tomllib.TOMLDecodeError as e:
        raise CaseError(file, "<syntax>", str(e), "valid TOML") from None


def set_field(data: dict, path: str, value: Any, file: str) -> None:
    """Set the field at dotted `path` of a case's TOML document (tables are made where
    missing; an index into an array of tables must exist). The value itself is checked
    by parse_case afterwards."""
    keys = path.split(".")
    if not all(keys):
        raise CaseError(file, path, value, "a field's dotted path, e.g. run.speed_kmh")
    node: Any = data
    for depth, key in enumerate(keys[:-1]):
        where = ".".join(keys[:depth + 1])
        if isinstance(node, list):
            if not key.isdigit() or int(key) >= len(node):
                n = len(node)
                raise CaseError(file, path, value, f"'{where}': {'.'.join(keys[:depth])} has {n} table"
                                                   f"{'' if n == 1 else 's'}; an index 0..{n - 1}")
            node = node[int(key)]
        else:
            node = node.setdefault(key, {})
        if not isinstance(node, (dict, list)):
            raise CaseError(file, path, value, f"'{where}' is a value, not a table")
    if not isinstance(node, dict):
        raise CaseError(file, path, value, f"'{path}' is a table of an array: give one of its fields"
                        if keys[-1].isdigit() else f"'{'.'.join(keys[:-1])}' is an array of tables: give an index")
    node[keys[-1]] = value


def _steady_arm_data(arm: SteadyArm) -> dict:
    d = {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(arm).items()}
    if arm.support_stiffness_N_per_m is None:
        d.update(support_stiffness_N_per_m="rigid")
        del d["support_damping_Ns_per_m"], d["registration_mass_kg"]
    return d


def case_data(case: Case) -> dict:
    """The TOML document of a Case, such that parse_case(case_data(case)) == case: a case
    built or changed in code, written as a case file (output.toml_text) or re-checked.

    >>> case = load_case("tests/data/short_straight.toml")
    >>> parse_case(case_data(case), case.file) == case
    True
    """
    cat, run = case.catenary, case.run
    c = {"contact_wire": asdict(cat.contact_wire), "messenger_wire": asdict(cat.messenger_wire),
         "droppers": _lists(asdict(cat.droppers)),
         "steady_arm": _steady_arm_data(cat.steady_arm),
         "messenger_support": asdict(cat.messenger_support)}
    c.update({k: getattr(cat, k) for k in ("contact_wire_height_m", "encumbrance_m", "rayleigh_alpha_1ps",
                                           "rayleigh_beta_s", "start_s_m", "pole_side", "elements_between_droppers")})
    if cat.span_lengths_m is not None:
        c["span_lengths_m"] = list(cat.span_lengths_m)
    else:
        c["span_rule"] = cat.span_rule
    if cat.stagger_rule is not None:
        c["stagger_rule"] = cat.stagger_rule
    else:
        c["stagger_mm"] = [cat.staggers[0].b1_mm, cat.staggers[0].b2_mm]
        c["stagger_ranges"] = [{"from_pole": st.from_pole, "stagger_mm": [st.b1_mm, st.b2_mm]}
                               for st in cat.staggers[1:]]
    c["sections"] = [{"first_pole": sec.first_pole, "last_pole": sec.last_pole,
                      "supports": [asdict(o) for o in sec.supports]} for sec in cat.sections]
    if cat.installation != Installation():
        c["installation"] = _lists(asdict(cat.installation))
    r = {"speed_kmh": run.speed_kmh, "dt_s": run.dt_s, "window_m": list(run.window_m), "filter_hz": run.filter_hz,
         "uplift_allowance_m": run.uplift_allowance_m, "windows": {n: list(w) for n, w in run.windows},
         "allow_speed_above_wave_speed": run.allow_speed_above_wave_speed}
    if run.start_m is not None:
        r["start_m"] = run.start_m
    if run.dynamic_spans is not None:
        r["dynamic_spans"] = list(run.dynamic_spans)
    d = {"name": case.name, "description": case.description, "track": _track_data(case.track), "catenary": c}
    if len(case.pantographs) == 1:
        d["pantograph"] = {k: v for k, v in asdict(case.pantograph).items() if k != "offset_m"}
    else:
        d["pantographs"] = [asdict(p) for p in case.pantographs]
    d |= {"contact": asdict(case.contact), "run": r}
    if case.wind != WindSpec():
        w = asdict(case.wind)
        w["direction_deg"] = math.degrees(w.pop("direction_rad"))
        d["wind"] = w
    if case.base_excitation.active:
        d["base_excitation"] = _base_excitation_data(case.base_excitation)
    return d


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


def check_case(case: Case) -> Case:
    """The case validated as a case file would be: a Case read from a file as it is, one
    built or changed in code (dataclasses.replace) checked field by field (CaseError)."""
    data = document(case)
    return case if data is case.data else parse_case(data, case.file)


def vary(case: Case, overrides: dict[str, Any]) -> Case:
    """The case with fields changed by their dotted paths in the case file, validated as
    the file would be (CaseError, one line, names the field).

    >>> case = load_case("tests/data/short_straight.toml")
    >>> vary(case, {"run.speed_kmh": 250, "catenary.droppers.EA_N": 1e5}).run.speed_kmh
    250.0
    >>> vary(case, {"run.speed_kmh": -5})
    Traceback (most recent call last):
    ...
    pantoexu.case.CaseError: tests/data/short_straight.toml: field 'run.speed_kmh' = -5: must be > 0
    """
    data = copy.deepcopy(document(case))
    for path, value in overrides.items():
        set_field(data, path, value, case.file)
    return parse_case(data, case.file)


def with_pantograph_offsets(case: Case, offsets_m) -> Case:
    """A one-pantograph case with copies of its pantograph at offsets_m [m] behind the
    leading one (the first 0), validated as [[pantographs]] would be.

    >>> case = load_case("tests/data/short_straight.toml")
    >>> [p.offset_m for p in with_pantograph_offsets(case, [0, 40]).pantographs]
    [0.0, 40.0]
    """
    return parse_case(train_data(document(case), offsets_m, case.file), case.file)


def train_data(data: dict, offsets_m, file: str) -> dict:
    """A copy of a one-pantograph case's TOML document with its [pantograph] made a train's
    [[pantographs]] at offsets_m [m] (not validated: parse_case does that)."""
    if "pantograph" not in data or "pantographs" in data:
        raise CaseError(file, "pantographs", "an array of tables",
                        "pantograph offsets are for a case with one [pantograph]; change offset_m in its "
                        "[[pantographs]] instead")
    data = copy.deepcopy(data)
    one = data.pop("pantograph")
    data["pantographs"] = [dict(one, offset_m=o) for o in offsets_m]
    return data


def load_case(path: str | Path) -> Case:
    """Read and validate a TOML case file."""
    return parse_case(read_case_data(path), str(path))
