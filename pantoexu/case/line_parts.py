"""Reading what a line carries (method.md 13): [[catenary.point_masses]],
[catenary.defects], [[catenary.wear]] and [catenary.irregularity]. Their positions are
checked against the line built from the case (check_line_parts)."""
from __future__ import annotations

from .fields import Reader
from .schema import MAX_INSTALLATION_ERROR_MM, MIN_REMAINING_AREA, CaseError, Case, HeightProfile, PointMass, Wear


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


def read_irregularity(r: Reader) -> HeightProfile | None:
    if not r.has("irregularity"):
        return None
    t = r.sub("irregularity")
    s = t.numbers("s_m")
    h = t.numbers("height_mm", length=len(s))
    if any(b <= a for a, b in zip(s, s[1:])):
        raise t.fail("s_m", list(s), "positions increasing along the line")
    for x in h:
        if abs(x) > MAX_INSTALLATION_ERROR_MM:
            raise t.fail("height_mm", list(h), f"every entry within +-{MAX_INSTALLATION_ERROR_MM:g} mm, not {x:g}")
    t.finish()
    return HeightProfile(tuple(s), tuple(h))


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
