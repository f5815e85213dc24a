"""Reading typed fields from a TOML table, with the dotted path kept for messages."""
from __future__ import annotations

import difflib
import math
from typing import Any

from .schema import CaseError


class Reader:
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
                typo = misspelling_of(key, set(self.table) - self.used)
                if typo is not None:
                    raise self.fail(typo, self.table[typo], f"unknown field; did you mean '{key}'?")
                raise self.fail(key, "<missing>", "this field is required" + self._unknown_like(key))
            return default
        return self.table[key]

    def _unknown_like(self, key: str) -> str:
        """For a missing required key: the keys of the table nothing has read yet that name
        the same quantity (the same first word), as a question (speed_m_per_s for speed_kmh)."""
        word = key.split("_")[0]
        like = sorted(k for k in set(self.table) - self.used if k.split("_")[0] == word)
        if not like:
            return ""
        return f"; the table has {', '.join(repr(k) for k in like)}: is it meant for '{key}'? (a field's name " \
               f"gives its unit)"

    def sub(self, key: str, default: Any = ...) -> "Reader":
        return Reader(self.file, self.raw(key, default), self._name(key))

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
        allowed = f"; allowed: {allowed_range(min, max, positive)}" if (min is not None or max is not None) else ""
        if positive and not v > 0:
            raise self.fail(key, v, "must be > 0" + allowed + reason)
        if min is not None and v < min:
            raise self.fail(key, v, f"must be >= {min:g}" + allowed + reason)
        if max is not None and v > max:
            raise self.fail(key, v, f"must be <= {max:g}" + allowed + reason)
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

    def tables(self, key: str) -> list["Reader"]:
        v = self.raw(key, [])
        if not isinstance(v, list):
            raise self.fail(key, v, "expected an array of tables ([[...]])")
        return [Reader(self.file, t, f"{self._name(key)}.{i}") for i, t in enumerate(v)]  # the --vary path

    def finish(self) -> None:
        """Unknown keys are faults too: a misspelt field must not be silently ignored."""
        unknown = sorted(set(self.table) - self.used)
        if unknown:
            key = unknown[0]
            near = difflib.get_close_matches(key, sorted(self.used), n=1, cutoff=0.6)
            hint = f"; did you mean '{near[0]}'?" if near else f"; known here: {', '.join(sorted(self.used))}"
            raise self.fail(key, self.table[key], "unknown field" + hint)


def misspelling_of(key: str, candidates: set[str]) -> str | None:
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


def allowed_range(min: float | None, max: float | None, positive: bool = False) -> str:
    """The range a bounded number may take, as a message gives it.

    >>> allowed_range(None, 600.0, True), allowed_range(5.0, 150.0), allowed_range(0.0, None)
    ('> 0 and <= 600', '5-150', '>= 0')
    """
    if min is not None and max is not None and not (positive and min <= 0):
        return f"{min:g}-{max:g}"
    low = "> 0" if positive and (min is None or min <= 0) else (f">= {min:g}" if min is not None else "")
    high = f"<= {max:g}" if max is not None else ""
    return " and ".join(x for x in (low, high) if x)
