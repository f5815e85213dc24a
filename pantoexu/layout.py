"""Catenary layout and nominal geometry (method.md 3, 6).

Poles, staggers, sections, support points of contact wire (CW) and messenger wire (MW),
design dropper points and nominal dropper lengths. All positions are global [m].
Staggers are stored along the track's eta axis (left positive); case files and rule
tables give them "outside of the curve positive".

Per pole the layout holds the running design (one wire at the design stagger and
height). Per section it holds that section's own supports: the running design, except at
the poles a case overrides (overlaps, where two sections share poles with their contact
wires side by side and the out-of-running one raised towards its anchor, and the line's
ends where they are anchoring spans, catenary.anchoring). Droppers
belong to one section and one span.

Example
-------
>>> from pantoexu.case import load_case
>>> from pantoexu.track import Track
>>> case = load_case("tests/data/short_straight.toml")
>>> lay = build_layout(case, Track.from_spec(case.track))
>>> lay.n_poles, lay.n_droppers
(5, 36)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .case import Case, CaseError, Section
from .constants import G
from .rules import RuleError, rule_row
from .track import Track



@dataclass(frozen=True)
class SectionLayout:
    """One tensioned section's supports at its poles first_pole..last_pole (n poles)."""

    first_pole: int
    last_pole: int
    stagger_m: np.ndarray  # (n,) CW lateral position along eta (left positive)
    raise_m: np.ndarray  # (n,) CW height above the running height (> 0: out of running)
    r_cw: np.ndarray  # (n, 3) CW support points
    r_mw: np.ndarray  # (n, 3) MW support points (vertically above r_cw)

    @property
    def poles(self) -> range:
        return range(self.first_pole, self.last_pole + 1)

    def at(self, pole: int) -> int:
        """Row of `pole` in this section's arrays."""
        return pole - self.first_pole


@dataclass(frozen=True)
class Layout:
    pole_s_m: np.ndarray  # (P,) arc length of the poles
    stagger_m: np.ndarray  # (P,) running-design CW stagger along eta (left positive)
    r_cw: np.ndarray  # (P, 3) running-design CW support points
    r_mw: np.ndarray  # (P, 3) running-design MW support points (vertically above r_cw)
    pole_dir: np.ndarray  # (P, 3) horizontal unit vector from the wire towards the pole
    dropper_section: np.ndarray  # (D,) section index
    dropper_span: np.ndarray  # (D,) span index (span k runs from pole k to pole k+1)
    dropper_t: np.ndarray  # (D,) fraction of the chord from the span's first pole
    dropper_s_m: np.ndarray  # (D,) track arc length of the dropper (approximate)
    d_cw: np.ndarray  # (D, 3) design CW dropper points
    d_mw: np.ndarray  # (D, 3) nominal MW dropper points
    presag_m: np.ndarray  # (D,)
    nominal_length_m: np.ndarray  # (D,) design distance between the wires
    sections: tuple[SectionLayout, ...]
    anchored_ends: tuple[bool, bool] = (False, False)  # the first / last span an anchoring span

    @property
    def running_poles(self) -> tuple[int, int]:
        """The first and last pole where the contact wire is at its running height: the
        line's end poles, or, at an end with an anchoring span, the last support before it."""
        return int(self.anchored_ends[0]), self.n_poles - 1 - int(self.anchored_ends[1])

    @property
    def n_poles(self) -> int:
        return len(self.pole_s_m)

    @property
    def n_spans(self) -> int:
        return len(self.pole_s_m) - 1

    @property
    def n_droppers(self) -> int:
        return len(self.dropper_span)

    def span_droppers(self, k: int, section: int | None = None) -> np.ndarray:
        """Droppers of span k (of one section, or of every section in an overlap)."""
        mask = self.dropper_span == k
        if section is not None:
            mask &= self.dropper_section == section
        return np.flatnonzero(mask)


def pole_positions(case: Case, track: Track) -> np.ndarray:
    """Arc lengths of the poles: explicit spans, or marched with the span rule."""
    design = case.catenary
    if design.span_lengths_m is not None:
        return design.start_s_m + np.concatenate([[0.0], np.cumsum(design.span_lengths_m)])
    end = track.length_m
    s, spans = design.start_s_m, []
    while s < end - 1e-6:
        try:
            radius = min(_radius(track, s), _radius(track, min(s + 1.0, end)))
            l = rule_row(design.span_rule, radius).span_max_m
            l = min(l, rule_row(design.span_rule, _radius(track, min(s + l, end))).span_max_m)
        except RuleError as e:
            raise CaseError(case.file, "catenary.span_rule", design.span_rule, f"at s = {s:.1f} m: {e}") from None
        spans.append(l)
        s += l
    spans = np.array(spans) * (end - design.start_s_m) / sum(spans)  # shrink to end on the track end
    return design.start_s_m + np.concatenate([[0.0], np.cumsum(spans)])


def _radius(track: Track, s: float) -> float:
    k = float(track.curvature(s))
    return np.inf if abs(k) < 1e-9 else 1.0 / abs(k)


def design_staggers(case: Case, track: Track, pole_s: np.ndarray, parity_shift=None) -> np.ndarray:
    """Design staggers [m], outside of the curve positive; even poles b1, odd poles b2
    (pole i + parity_shift[i] decides, see _running_staggers)."""
    design = case.catenary
    shift = np.zeros(len(pole_s), int) if parity_shift is None else np.asarray(parity_shift, int)
    b = np.empty(len(pole_s))
    for i, s in enumerate(pole_s):
        if design.stagger_rule is not None:
            try:
                row = rule_row(design.stagger_rule, _radius(track, s))
            except RuleError as e:
                raise CaseError(case.file, "catenary.stagger_rule", design.stagger_rule,
                                f"pole {i} at s = {s:.1f} m: {e}") from None
            pair = (row.b1_mm, row.b2_mm)
        else:
            rng = [st for st in design.staggers if st.from_pole <= i][-1]
            pair = (rng.b1_mm, rng.b2_mm)
        b[i] = pair[(i + shift[i]) % 2] / 1000.0
    return b


def _running_staggers(case: Case, track: Track, pole_s: np.ndarray) -> np.ndarray:
    """Design staggers along eta. "Outside of the curve" changes side where the line
    passes from a curve to one of the other hand (on the straight between them, at the
    pole nearest the midpoint); there the b1/b2 parity shifts by one pole, so that the
    zig-zag continues instead of two poles in a row taking the same side."""
    outside = track.outside_sign(pole_s)
    flips = np.concatenate([[0], np.cumsum(outside[1:] != outside[:-1])])
    parity_shifted = design_staggers(case, track, pole_s, parity_shift=flips)
    return -outside * parity_shifted


def _pole_directions(case: Case, track: Track, pole_s: np.ndarray) -> np.ndarray:
    A = track.frame(pole_s)
    h = np.cross(np.array([0.0, 0.0, 1.0]), A[:, :, 0])
    h /= np.linalg.norm(h, axis=1)[:, None]  # horizontal, left of travel
    outside = track.outside_sign(pole_s)  # +1: outside is the right-hand side
    side = {"outside": -outside, "inside": outside, "left": np.ones_like(outside),
            "right": -np.ones_like(outside)}[case.catenary.pole_side]
    return h * side[:, None]


def _presag(case: Case, t: np.ndarray) -> np.ndarray:
    """Parabolic pre-sag at chord fractions t (method.md 3)."""
    d = case.catenary.droppers
    if d.presag_shape == "span":
        a, b = 0.0, 1.0
    else:  # zero at the outermost droppers, presag_mid at mid-span
        a, b = d.positions_m[0] / d.reference_span_m, d.positions_m[-1] / d.reference_span_m
    x = (t - a) / (b - a)
    return np.clip(4.0 * d.presag_mid_m * x * (1.0 - x), 0.0, None)


def _span_geometry(case: Case, r_i: np.ndarray, r_j: np.ndarray, t: np.ndarray, lift_m: float | None = None):
    """Design CW points, MW points and nominal dropper lengths for one span. An anchoring
    span's (lift_m: its anchor's rise above the last support [m]) CW rises as the parabola
    lift_m tau^2 from the last support (tau = 0) to the anchor, level where it leaves the
    support (no kink there for the steady arm to take): lift_m t (1 - t) below the chord.

    The MW shape is that of a tensioned string (horizontal tension ~ T_mw) carrying its
    weight and the dropper loads; the dropper loads come from the CW held at its design
    heights (string with tension T_cw, own weight and clamps).
    """
    design = case.catenary
    cw, mw, dr = design.contact_wire, design.messenger_wire, design.droppers
    sag = _presag(case, t) if lift_m is None else _anchoring_sag(lift_m, t)
    d_cw = r_i[None, :] + t[:, None] * (r_j - r_i)[None, :] - sag[:, None] * np.array([0, 0, 1.0])
    l_h = float(np.hypot(*(r_j - r_i)[:2]))
    x = np.concatenate([[0.0], t * l_h, [l_h]])
    z_cw = np.concatenate([[r_i[2]], d_cw[:, 2], [r_j[2]]])
    dx = np.diff(x)
    slope = np.diff(z_cw) / dx
    # upward force each dropper must give the CW: its weight share minus what tension carries
    p = cw.mass_kg_per_m * G * 0.5 * (dx[:-1] + dx[1:]) + dr.cw_clamp_kg * G - cw.tension_N * (slope[1:] - slope[:-1])
    length = np.full(t.shape, design.encumbrance_m)
    for _ in range(3):  # dropper weight depends on its length
        q = p + dr.mass_kg_per_m * length * G + dr.mw_clamp_kg * G
        xi = t * l_h
        xx = xi[:, None]
        green = np.where(xx <= xi[None, :], xx * (l_h - xi[None, :]), xi[None, :] * (l_h - xx)) / l_h
        moment = mw.mass_kg_per_m * G * xi * (l_h - xi) / 2 + green @ q
        z_mw = (r_i[2] + design.encumbrance_m) + t * (r_j[2] - r_i[2]) - moment / mw.tension_N
        length = z_mw - d_cw[:, 2]
    d_mw = d_cw.copy()
    d_mw[:, 2] += length
    return d_cw, d_mw, sag, length


def _anchoring_sag(lift_m: float, t: np.ndarray) -> np.ndarray:
    """An anchoring span's contact wire below its chord [m] at chord fractions t: the
    parabola lift_m tau^2 from the last support, level there (_span_geometry)."""
    return lift_m * t * (1.0 - t)


def _stitched(case: Case, sec: SectionLayout, pole: int) -> bool:
    """Whether `pole` of section `sec` carries a stitch wire with droppers of its own
    (catenary.stitch.dropper_positions_m): a pole with the section's steady arm, listed."""
    st = case.catenary.stitch
    return st is not None and st.dropper_positions_m is not None and sec.first_pole < pole < sec.last_pole \
        and (st.poles is None or pole in st.poles)


def _span_t(case: Case, t_table: np.ndarray, span_m: float, first: bool, last: bool) -> np.ndarray:
    """A span's dropper places as chord fractions: the table's, but within half a stitch
    wire of a stitched pole at its first (`first`) or last end the stitch wire's own, its
    dropper_positions_m from that pole."""
    if not (first or last):
        return t_table
    st = case.catenary.stitch
    x, half, at = t_table * span_m, st.length_m / 2, np.asarray(st.dropper_positions_m)
    keep = (x >= half if first else True) & (x <= span_m - half if last else True)
    return np.concatenate([at] * first + [x[keep]] + [span_m - at[::-1]] * last) / span_m


def _check_strip(case: Case, track: Track, sec: SectionLayout, pole_s: np.ndarray, anchoring_spans=()) -> None:
    """A running contact wire must stay on the strip: lateral offset from the centreline
    along each chord. Chord points raised more than the strip could be pushed up
    (uplift allowance) are out of running and not checked; in an anchoring span the
    wire's rise is its parabola's (_span_geometry)."""
    half = case.pantograph.strip_length_m / 2
    t = np.linspace(0.0, 1.0, 21)
    for k in range(sec.first_pole, sec.last_pole):
        i = sec.at(k)
        pts = sec.r_cw[i][None] + t[:, None] * (sec.r_cw[i + 1] - sec.r_cw[i])[None]
        rise = sec.raise_m[i] + t * (sec.raise_m[i + 1] - sec.raise_m[i])
        if k in anchoring_spans:
            rise = rise - _anchoring_sag(abs(sec.raise_m[i + 1] - sec.raise_m[i]), t)
        s = pole_s[k] + t * (pole_s[k + 1] - pole_s[k])
        # pantograph centre at roof height follows the track frame; compare along eta
        A = track.frame(s)
        lat = np.einsum("ij,ij->i", pts - track.position(s), A[:, :, 1])
        lat[rise > case.run.uplift_allowance_m] = 0.0
        if np.max(np.abs(lat)) >= half:
            j = int(np.argmax(np.abs(lat)))
            field = "catenary.anchoring.lateral_mm" if k in anchoring_spans else "catenary.stagger_mm"
            raise CaseError(case.file, field, f"{lat[j] * 1000:.0f} mm in span {k}",
                            f"the contact wire must stay within +/-{half * 1000:g} mm of the strip centre")


def _support_points(case: Case, track: Track, pole_s: np.ndarray, lateral: np.ndarray,
                    raise_m: np.ndarray):
    """CW and MW support points at poles `pole_s` from lateral offsets (eta) and raises."""
    design = case.catenary
    pos, A = track.position(pole_s), track.frame(pole_s)
    local = np.stack([np.zeros_like(lateral), lateral, design.contact_wire_height_m + raise_m], 1)
    r_cw = pos + np.einsum("pij,pj->pi", A, local)
    return r_cw, r_cw + np.array([0.0, 0.0, design.encumbrance_m])


def _section_layouts(case: Case, track: Track, pole_s: np.ndarray, stagger: np.ndarray):
    design = case.catenary
    n = len(pole_s)
    specs = design.sections or (Section(0, n - 1),)
    if specs[-1].last_pole != n - 1 or min(s.first_pole for s in specs) != 0 \
            or max(s.last_pole for s in specs) > n - 1:
        raise CaseError(case.file, "catenary.sections", [(s.first_pole, s.last_pole) for s in specs],
                        f"sections must cover poles 0..{n - 1}")
    anchored = _anchored_ends(case, specs, n)
    out = []
    for spec in specs:
        idx = np.arange(spec.first_pole, spec.last_pole + 1)
        lat, rise = stagger[idx].copy(), np.zeros(len(idx))
        for o in spec.supports:
            lat[o.pole - spec.first_pole] = o.lateral_mm / 1000.0
            rise[o.pole - spec.first_pole] = o.raise_m
        for pole in (p for p, on in zip((0, n - 1), anchored) if on and p in idx):
            rise[pole - spec.first_pole] = design.anchoring.contact_wire_rise_m
            if design.anchoring.lateral_mm is not None:
                lat[pole - spec.first_pole] = design.anchoring.lateral_mm / 1000.0
        r_cw, r_mw = _support_points(case, track, pole_s[idx], lat, rise)
        out.append(SectionLayout(spec.first_pole, spec.last_pole, lat, rise, r_cw, r_mw))
    _check_overlaps(case, out)
    return tuple(out), anchored


def _anchored_ends(case: Case, specs, n_poles: int) -> tuple[bool, bool]:
    """Which of the line's ends (first, last) are anchoring spans; refuses an anchoring
    span where a section gives its own support at the end pole, or a line left without a
    running span."""
    a = case.catenary.anchoring
    if a is None:
        return False, False
    ends = (a.ends in ("both", "first"), a.ends in ("both", "last"))
    for pole, on in zip((0, n_poles - 1), ends):
        if on and any(o.pole == pole for spec in specs for o in spec.supports):
            raise CaseError(case.file, "catenary.anchoring.ends", a.ends,
                            f"pole {pole} has its own support in catenary.sections; anchor that end there, "
                            f"or leave it out of the anchoring spans (ends = \"first\" / \"last\")")
    if n_poles - 1 <= sum(ends):
        raise CaseError(case.file, "catenary.anchoring.ends", a.ends,
                        f"the line has {n_poles - 1} spans: anchoring spans need at least one running span between them")
    return ends


def _check_anchoring_lift(case: Case, pole_s: np.ndarray, anchored: tuple[bool, bool]) -> None:
    """An anchoring span's droppers must pull its contact wire up: the tension's lift of
    the parabola, 2 T_cw rise / l^2 per metre, below the wire's weight m g."""
    if not any(anchored):
        return
    cw, rise = case.catenary.contact_wire, case.catenary.anchoring.contact_wire_rise_m
    spans = np.diff(pole_s)[[k for k, on in ((0, anchored[0]), (-1, anchored[1])) if on]]
    limit = cw.mass_kg_per_m * G * float(spans.min()) ** 2 / (2.0 * cw.tension_N)
    if rise >= limit:
        raise CaseError(case.file, "catenary.anchoring.contact_wire_rise_m", rise,
                        f"below {limit:.3g} m on the {spans.min():g} m anchoring span: a higher rise would need its "
                        f"droppers to push the contact wire down (m g l^2 / (2 T_cw))")


def _check_overlaps(case: Case, sections) -> None:
    """Sections sharing a pole must hold their contact wires apart there."""
    for a in range(len(sections)):
        for b in range(a + 1, len(sections)):
            sa, sb = sections[a], sections[b]
            for p in range(max(sa.first_pole, sb.first_pole), min(sa.last_pole, sb.last_pole) + 1):
                gap = float(np.linalg.norm(sa.r_cw[sa.at(p)] - sb.r_cw[sb.at(p)]))
                if gap < 0.05:
                    raise CaseError(case.file, f"catenary.sections[{b}].supports", f"pole {p}",
                                    f"sections {a} and {b} share pole {p} but their contact wires are "
                                    f"{gap * 1000:.0f} mm apart there; give each its own support "
                                    "([[catenary.sections.supports]] pole, lateral_mm, raise_m) at least 50 mm apart")


def build_layout(case: Case, track: Track) -> Layout:
    """Poles, staggers, support points and droppers for `case` on `track`."""
    design = case.catenary
    pole_s = pole_positions(case, track)
    if pole_s[-1] > track.length_m + 1e-6:
        raise CaseError(case.file, "catenary.span_lengths_m", float(pole_s[-1]),
                        f"the last pole must lie on the track (length {track.length_m:g} m)")
    stagger = _running_staggers(case, track, pole_s)
    r_cw, r_mw = _support_points(case, track, pole_s, stagger, np.zeros_like(stagger))
    sections, anchored = _section_layouts(case, track, pole_s, stagger)
    _check_anchoring_lift(case, pole_s, anchored)
    anchoring_span = {0} if anchored[0] else set()
    anchoring_span |= {len(pole_s) - 2} if anchored[1] else set()

    t_table = np.asarray(design.droppers.positions_m) / design.droppers.reference_span_m
    secs, spans, ts, ss, dcw, dmw, sags, lens = [], [], [], [], [], [], [], []
    for si, sec in enumerate(sections):
        _check_strip(case, track, sec, pole_s, anchoring_span)
        for k in range(sec.first_pole, sec.last_pole):
            i = sec.at(k)
            lift = abs(sec.raise_m[i + 1] - sec.raise_m[i]) if k in anchoring_span else None
            t = _span_t(case, t_table, float(pole_s[k + 1] - pole_s[k]), _stitched(case, sec, k), _stitched(case, sec, k + 1))
            d_cw, d_mw, sag, length = _span_geometry(case, sec.r_cw[i], sec.r_cw[i + 1], t, lift)
            secs.append(np.full(len(t), si))
            spans.append(np.full(len(t), k))
            ts.append(t)
            ss.append(pole_s[k] + t * (pole_s[k + 1] - pole_s[k]))
            dcw.append(d_cw), dmw.append(d_mw), sags.append(sag), lens.append(length)
    lengths = np.concatenate(lens)
    if np.any(lengths <= 0.05):
        k = int(np.argmin(lengths))
        raise CaseError(case.file, "catenary.encumbrance_m", design.encumbrance_m,
                        f"dropper {k} would be {lengths[k]:.3g} m long: the messenger wire, tensioned to "
                        f"{design.messenger_wire.tension_N:g} N, sags below the contact wire; increase the "
                        f"encumbrance or the messenger's tension")
    return Layout(pole_s, stagger, r_cw, r_mw, _pole_directions(case, track, pole_s),
                  np.concatenate(secs), np.concatenate(spans), np.concatenate(ts), np.concatenate(ss),
                  np.vstack(dcw), np.vstack(dmw), np.concatenate(sags), lengths, sections, anchored)
