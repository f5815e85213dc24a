"""Span and stagger design-rule tables (method.md section 6), bundled as data.

Example
-------
>>> from pantoexu.rules import rule_row
>>> rule_row("B", 4500.0).span_max_m
63.0
>>> rule_row("C", float("inf")).b2_mm
-300.0
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources


class RuleError(ValueError):
    """A radius or rule name that the tables do not cover."""


@dataclass(frozen=True)
class RuleRow:
    """One row of a design-rule table. Staggers in mm, outside of the curve positive."""

    radius_m: float  # math.inf for straight track
    span_max_m: float
    b1_mm: float
    b2_mm: float


@lru_cache(maxsize=None)
def rule_tables() -> dict[str, tuple[RuleRow, ...]]:
    """All bundled tables by name, rows sorted from straight (inf) to the smallest radius."""
    text = resources.files(__package__).joinpath("tables.toml").read_text()
    tables = {}
    for name, t in tomllib.loads(text).items():
        rows = [RuleRow(math.inf if r == 0 else float(r), float(l), float(b1), float(b2))
                for r, l, b1, b2 in zip(t["radius_m"], t["span_max_m"], t["b1_mm"], t["b2_mm"])]
        tables[name] = tuple(sorted(rows, key=lambda row: -row.radius_m))
    return tables


def rule_names() -> list[str]:
    return sorted(rule_tables())


def rule_row(name: str, radius_m: float) -> RuleRow:
    """The row of table `name` that applies at |radius| `radius_m` (inf for straight track).

    A row applies from its own radius up to the next larger tabulated one, so a radius
    between two rows takes the tighter (smaller-radius) rule. Radii below the smallest
    tabulated one raise RuleError.
    """
    if name not in rule_tables():
        raise RuleError(f"no rule table {name!r}; allowed: {', '.join(rule_names())}")
    r = abs(radius_m)
    for row in rule_tables()[name]:
        if r >= row.radius_m:
            return row
    smallest = rule_tables()[name][-1].radius_m
    raise RuleError(f"radius {r:g} m is below the smallest radius of rule {name} ({smallest:g} m)")
