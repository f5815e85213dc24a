"""Cases changed by the dotted paths of their fields, validated as a case file would be."""
from __future__ import annotations

import copy
from typing import Any

from .reader import load_case, parse_case  # noqa: F401  (load_case: the docstring examples)
from dataclasses import replace

from .schema import Case, CaseError, HeadSpec, PantographStage
from .writer import document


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
    pantoexu.case.CaseError: tests/data/short_straight.toml: field 'run.speed_kmh' = -5: must be > 0; allowed: > 0 and <= 600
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


def with_strip_pair(case: Case, spacing_m: float) -> Case:
    """The case with each pantograph's last stage split into a head of two strips spacing_m
    [m] apart, each half that stage's mass, spring and damper (the bench's two-strip rows),
    validated.

    >>> case = with_strip_pair(load_case("tests/data/short_straight.toml"), 0.4)
    >>> head = case.pantograph.head
    >>> len(case.pantograph.stages), head.strips, head.strip_spacing_m, head.strip.mass_kg
    (2, 2, 0.4, 3.75)
    """
    def split(p):
        top = p.stages[-1]
        half = PantographStage(top.mass_kg / 2, top.stiffness_N_per_m / 2, top.damping_Ns_per_m / 2)
        return replace(p, stages=p.stages[:-1], head=HeadSpec(2, float(spacing_m), half))
    return check_case(replace(case, pantographs=tuple(split(p) for p in case.pantographs)))
