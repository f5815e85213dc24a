"""The approval criteria as data (pantoexu/rules/criteria.toml): per current system and
speed range, what each criterion judges, its limit, its clause and whether that was
verified here.

>>> table = criteria_for("AC", 300.0)
>>> [c.name for c in table][:3]
['mean force, upper', 'mean force, lower', 'standard deviation']
>>> round(table[0].limit_at(300.0, F_m=150.0, free_space_m=0.16), 1)
157.3
>>> table[0].judge(150.0, 157.3)
(7.300000000000011, True)
"""
from __future__ import annotations

import ast
import operator
import tomllib
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

TABLE = Path(__file__).resolve().parents[1] / "rules" / "criteria.toml"
QUANTITIES = ("mean", "std", "max", "stat_max", "stat_min", "contact_loss_percent", "uplift_2s0_m")
BOUNDS = ("max", "min", "above")
_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
        ast.Pow: operator.pow, ast.USub: operator.neg}
NAMES = ("v", "F_m", "free_space_m")


class CriteriaError(ValueError):
    """A criteria system the table does not have, or a table that does not read."""


@dataclass(frozen=True)
class Criterion:
    """One row of the table (the file's header says what each field means)."""

    name: str
    systems: tuple[str, ...]
    speeds_kmh: tuple[float, float]
    quantity: str
    bound: str
    limit: str
    source: str
    verified: bool
    note: str

    def limit_at(self, v: float, F_m: float, free_space_m: float) -> float:
        """The limit at speed v [km/h] for a mean force F_m [N] and a free space [m]."""
        return float(_evaluate(ast.parse(self.limit, mode="eval").body, {"v": v, "F_m": F_m,
                                                                          "free_space_m": free_space_m}))

    def judge(self, value: float, limit: float) -> tuple[float, bool]:
        """(margin, ok): the margin is positive on the safe side, in the value's unit."""
        margin = limit - value if self.bound == "max" else value - limit
        return margin, (margin > 0.0 if self.bound == "above" else margin >= 0.0)


def _evaluate(node, names: dict) -> float:
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
        return node.value
    if isinstance(node, ast.Name) and node.id in names:
        return names[node.id]
    if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
        return _OPS[type(node.op)](_evaluate(node.left, names), _evaluate(node.right, names))
    if isinstance(node, ast.UnaryOp) and type(node.op) in _OPS:
        return _OPS[type(node.op)](_evaluate(node.operand, names))
    raise CriteriaError(f"a limit may use numbers, {', '.join(NAMES)} and + - * / **; not {ast.dump(node)}")


@lru_cache(maxsize=1)
def criteria_table() -> tuple[Criterion, ...]:
    """Every row of the table, checked."""
    rows = tomllib.loads(TABLE.read_text()).get("criterion", [])
    out = []
    for k, r in enumerate(rows):
        c = Criterion(r["name"], tuple(r["systems"]), (float(r["speeds_kmh"][0]), float(r["speeds_kmh"][1])),
                      r["quantity"], r["bound"], str(r["limit"]), r["source"], bool(r["verified"]), r.get("note", ""))
        if c.quantity not in QUANTITIES or c.bound not in BOUNDS:
            raise CriteriaError(f"{TABLE}: criterion {k} ({c.name}): quantity one of {QUANTITIES}, bound of {BOUNDS}")
        c.limit_at(300.0, 150.0, 0.16)  # the expression reads
        out.append(c)
    return tuple(out)


def systems() -> tuple[str, ...]:
    """The current systems the table has rows for."""
    return tuple(sorted({s for c in criteria_table() for s in c.systems}))


def check_system(system: str) -> None:
    """CriteriaError (one line) for a current system the table has no rows for."""
    if system not in systems():
        raise CriteriaError(f"--system {system}: the criteria table has {', '.join(systems())} only "
                            f"(pantoexu/rules/criteria.toml; the DC limits could not be verified here)")


def criteria_for(system: str, speed_kmh: float) -> tuple[Criterion, ...]:
    """The criteria that apply to `system` at speed_kmh."""
    check_system(system)
    return tuple(c for c in criteria_table() if system in c.systems and c.speeds_kmh[0] <= speed_kmh < c.speeds_kmh[1])
