"""Reading a case's pantographs: [pantograph] (one) or [[pantographs]] (a train's), each
with its stages in the three-stage short form or as [[stages]], or `from` a pantograph's
own file (the catalogue in cases/pantographs/), the case's fields replacing the file's."""
from __future__ import annotations

import copy
from dataclasses import replace
from pathlib import Path

from .fields import Reader
from .files import read_toml
from .schema import (MAX_STAGE_STROKE_M, MAX_STAGES, MAX_STRIP_SPACING_M, MIN_PANTOGRAPH_SPACING_M, SHORT_FORM, CaseError,
                     HeadSpec, PantographSpec, PantographStage)


def read_pantographs(r: Reader) -> tuple[PantographSpec, ...]:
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


_MASS = dict(min=0.1, max=200.0, why="the masses of a lumped pantograph model are 1-30 kg")
_FRAME = dict(min=0.0, max=1e5, why="the frame's spring: 0-1e4 N/m")
_STAGE = dict(min=10.0, max=1e7, why="the stage springs of a lumped pantograph model: 1e2-1e6 N/m")
_AERO_A = dict(min=-100.0, max=200.0, why="a pantograph's aerodynamic uplift is tens of newtons at speed")
_AERO_B = dict(min=-0.01, max=0.01, why="the TSI's mean-force curve rises by 0.00097 N/(km/h)^2")
_DAMPER = dict(min=0.0, max=1e4, why="the stage dampers of a lumped pantograph model: 0-500 N s/m")


def _read_pantograph(r: Reader) -> PantographSpec:
    stages, springs = _read_stages(r)
    p = PantographSpec(
        stages=stages,
        static_force_N=r.number("static_force_N", min=10.0, max=500.0,
                                why="pantographs press on the wire with 50-250 N"),
        strip_length_m=r.number("strip_length_m", 1.2, min=0.2, max=3.0, why="strips are 0.8-1.6 m long"),
        roof_height_m=r.number("roof_height_m", min=0.5, max=8.0, why="the pantograph's base above the rails"),
        aerodynamic_a_N=r.number("aerodynamic_a_N", 0.0, **_AERO_A),
        aerodynamic_b_N_per_kmh2=r.number("aerodynamic_b_N_per_kmh2", 0.0, **_AERO_B),
        aerodynamic_trailing_a_N=r.number("aerodynamic_trailing_a_N", None, **_AERO_A),
        aerodynamic_trailing_b_N_per_kmh2=r.number("aerodynamic_trailing_b_N_per_kmh2", None, **_AERO_B),
        knuckle=r.text("knuckle", "leading", choices=("leading", "trailing")),
        head=_read_head(r.sub("head")) if r.has("head") else None,
    )
    for name, stage in list(zip(springs, stages))[1:]:  # the frame's spring (the first) carries none of it
        stroke = p.static_force_N / stage.stiffness_N_per_m
        if stroke > MAX_STAGE_STROKE_M:
            raise r.fail("static_force_N", p.static_force_N,
                         f"compresses {name} = {stage.stiffness_N_per_m:g} N/m by {stroke:.3g} m; a pantograph's "
                         f"stages hold the static force within {MAX_STAGE_STROKE_M:g} m")
    r.finish()
    return p


def _read_head(r: Reader) -> HeadSpec:
    """[pantograph.head]: strips (1 or 2) on their own suspensions, strip_spacing_m apart
    along the track, each strip's mass_kg, stiffness_N_per_m and damping_Ns_per_m."""
    strips = r.number("strips", integer=True, min=1, max=2, why="a head carries one or two collector strips")
    spacing = r.number("strip_spacing_m", 0.0 if strips == 1 else ..., min=0.0, max=MAX_STRIP_SPACING_M,
                       why="a head's two strips are a few decimetres apart")
    if strips == 1 and spacing != 0.0:
        raise r.fail("strip_spacing_m", spacing, "0 for a head with one strip (strips = 1)")
    strip = PantographStage(r.number("mass_kg", **_MASS), r.number("stiffness_N_per_m", **_STAGE),
                            r.number("damping_Ns_per_m", **_DAMPER))
    r.finish()
    return HeadSpec(strips, spacing, strip)


def _read_stages(r: Reader) -> tuple[tuple[PantographStage, ...], list[str]]:
    """The stages from the base to the head: [[pantograph.stages]] (mass_kg,
    stiffness_N_per_m, damping_Ns_per_m; 1 to MAX_STAGES) or the three-stage short form
    m1_kg ... c3_Ns_per_m, not both; and the names of their springs as the file gives them."""
    if not r.has("stages"):
        m = [r.number(f"m{i}_kg", **_MASS) for i in (1, 2, 3)]
        k = [r.number("k1_N_per_m", **_FRAME)] + [r.number(f"k{i}_N_per_m", **_STAGE) for i in (2, 3)]
        c = [r.number(f"c{i}_Ns_per_m", **_DAMPER) for i in (1, 2, 3)]
        return tuple(PantographStage(*x) for x in zip(m, k, c)), ["k1_N_per_m", "k2_N_per_m", "k3_N_per_m"]
    given = [key for key in SHORT_FORM if r.has(key)]
    if given:
        raise r.fail(given[0], r.raw(given[0]), "give the stages either as m1_kg ... c3_Ns_per_m (three stages) "
                                                "or as [[pantograph.stages]], not both")
    tables = r.tables("stages")
    if not 1 <= len(tables) <= MAX_STAGES:
        raise r.fail("stages", f"{len(tables)} stages", f"1-{MAX_STAGES} stages from the base to the head "
                                                        f"(lumped models have two to four)")
    stages = []
    for i, t in enumerate(tables):
        stages.append(PantographStage(t.number("mass_kg", **_MASS),
                                      t.number("stiffness_N_per_m", **(_FRAME if i == 0 else _STAGE)),
                                      t.number("damping_Ns_per_m", **_DAMPER)))
        t.finish()
    return tuple(stages), [f"stages.{i}.stiffness_N_per_m" for i in range(len(stages))]


def include_pantographs(data: dict, folder: Path, file: str) -> dict:
    """The document with each pantograph's `from = "FILE.toml"` (relative to the case's
    folder) replaced by that file's [pantograph] fields, the case's own fields kept over
    them: a self-contained document (what case.toml of a run holds)."""
    tables = [data.get("pantograph")] + list(data.get("pantographs") or [])
    if not any(isinstance(t, dict) and "from" in t for t in tables):
        return data
    data = copy.deepcopy(data)
    where = [("pantograph", data["pantograph"])] if isinstance(data.get("pantograph"), dict) else []
    where += [(f"pantographs.{k}", t) for k, t in enumerate(data.get("pantographs") or []) if isinstance(t, dict)]
    for name, table in where:
        if "from" not in table:
            continue
        source = table.pop("from")
        if not isinstance(source, str):
            raise CaseError(file, f"{name}.from", source, "a pantograph file's path, relative to the case file")
        path = folder / source
        if not path.is_file():
            raise CaseError(file, f"{name}.from", source, f"no such file ({path}; paths are relative to the case file)")
        included = read_toml(path).get("pantograph")
        if not isinstance(included, dict):
            raise CaseError(str(path), "pantograph", "<missing>", "a pantograph file holds one [pantograph] table")
        own = dict(table)
        table.clear()
        table.update({**included, **own})
    return data
