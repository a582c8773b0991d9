"""Typed, documented, range-checked fields for the frozen parameter dataclasses.

Every scenario parameter is declared once with `param(...)`: its default, unit, meaning and the
values it may take. Validation (scenario.py) reads this metadata, so the rule for a key and the
message that names it live in one place.
"""
from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass
from typing import Any, Optional, Sequence

import numpy as np


class ScenarioError(ValueError):
    """A scenario value is invalid; the message names the key, the value and why."""


@dataclass(frozen=True)
class Rule:
    unit: str = ""
    doc: str = ""
    kind: str = "real"             # "real", "int", "bool", "choice", "vector" (3 reals), "list"
                                   # (min_len..max_len reals), "points" (lists of `width` reals)
                                   # or "text" (a string)
    low: Optional[float] = None
    high: Optional[float] = None
    low_open: bool = False         # low bound excluded
    high_open: bool = False
    choices: Sequence[str] = ()
    min_len: int = 0               # list, points: fewest entries
    max_len: int = 10_000          # list, points: most entries
    width: Sequence[int] = (3,)    # points: the allowed lengths of each point

    def describe(self) -> str:
        """The allowed values, in words, for error messages."""
        if self.kind == "choice":
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind == "bool":
            return "true or false"
        if self.kind == "text":
            return "a string"
        if self.kind == "points":
            widths = " or ".join(str(w) for w in self.width)
            return (f"a list of {self.min_len} to {self.max_len} points, each a list of {widths} "
                    "finite numbers")
        what = {"int": "an integer", "vector": "a list of 3 finite numbers, each",
                "list": f"a list of {self.min_len} to {self.max_len} finite numbers, each"}.get(
            self.kind, "a finite number")
        parts = []
        if self.low is not None:
            parts.append(("> " if self.low_open else ">= ") + _fmt(self.low))
        if self.high is not None:
            parts.append(("< " if self.high_open else "<= ") + _fmt(self.high))
        return what + (" " + " and ".join(parts) if parts else "")

    def check(self, key: str, value: Any) -> Any:
        """The value converted to its type, or a ScenarioError naming key and value."""
        if self.kind == "choice":
            if not isinstance(value, str) or value not in self.choices:
                raise ScenarioError(f"{key} = {value!r}: must be {self.describe()}")
            return str(value)
        if self.kind == "bool":
            if not isinstance(value, (bool, np.bool_)):
                raise ScenarioError(f"{key} = {value!r}: must be {self.describe()}")
            return bool(value)
        if self.kind == "text":
            if not isinstance(value, str):
                raise ScenarioError(f"{key} = {value!r}: must be {self.describe()}")
            return str(value)
        if isinstance(value, np.ndarray) and self.kind in ("vector", "list", "points"):
            value = value.tolist()
        if self.kind in ("vector", "list"):
            low, high = (3, 3) if self.kind == "vector" else (self.min_len, self.max_len)
            if not isinstance(value, (list, tuple)) or not low <= len(value) <= high:
                raise ScenarioError(f"{key} = {value!r}: must be {self.describe()}")
            scalar = dataclasses.replace(self, kind="real")
            return tuple(scalar.check_scalar(key, v, self) for v in value)
        if self.kind == "points":
            if (not isinstance(value, (list, tuple))
                    or not self.min_len <= len(value) <= self.max_len
                    or not all(isinstance(p, (list, tuple)) and len(p) in self.width
                               for p in value)):
                raise ScenarioError(f"{key} = {value!r}: must be {self.describe()}")
            scalar = dataclasses.replace(self, kind="real")
            return tuple(tuple(scalar.check_scalar(key, v, self) for v in p) for p in value)
        return self.check_scalar(key, value, self)

    def check_scalar(self, key: str, value: Any, shown: "Rule") -> Any:
        """One number against the bounds; `shown` describes the rule in the message. Any real
        number counts (Python's, NumPy's np.int64, np.float32, ...); booleans do not."""
        number = as_number(value)
        if number is None:
            raise ScenarioError(f"{key} = {value!r}: must be {shown.describe()}")
        value = number
        if self.kind == "int":
            if isinstance(value, float) and not value.is_integer():
                raise ScenarioError(f"{key} = {value!r}: must be {shown.describe()}")
            value = int(value)
        else:
            try:
                value = float(value)
            except OverflowError:  # an integer beyond the range of a double
                value = math.inf
            if not math.isfinite(value):
                raise ScenarioError(f"{key} = {value!r}: must be {shown.describe()}")
        if self.low is not None and (value < self.low or (self.low_open and value == self.low)):
            raise ScenarioError(f"{key} = {value!r}: must be {shown.describe()}")
        if self.high is not None and (value > self.high or (self.high_open and value == self.high)):
            raise ScenarioError(f"{key} = {value!r}: must be {shown.describe()}")
        return value


def as_number(value: Any) -> "int | float | None":
    """A real number as a Python int or float (NumPy scalars included), or None for anything
    else: booleans (Python's and NumPy's), strings, complex numbers, arrays."""
    if isinstance(value, (bool, np.bool_)):
        return None
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        return float(value)
    return None


WHOLE_TOLERANCE = 1e-9   # relative: how close a ratio must be to an integer to count as one


def whole_number(ratio: float) -> Optional[int]:
    """`ratio` as an int when it is a whole number (to WHOLE_TOLERANCE relative, which absorbs
    the rounding of decimal inputs such as 0.1 s at 30 Hz), else None."""
    if not math.isfinite(ratio):
        return None
    n = round(ratio)
    return int(n) if abs(ratio - n) <= WHOLE_TOLERANCE * max(1.0, abs(ratio)) else None


def nearest_whole(ratio: float, scale: float, unit: str, invert: bool = False) -> str:
    """The valid values on either side of a ratio that is not whole, in words: k * scale (or
    scale / k with invert) for the integers k >= 1 just below and above `ratio`."""
    ks = sorted({k for k in (math.floor(ratio), math.ceil(ratio)) if k >= 1}) or [1]
    values = [scale / k if invert else k * scale for k in ks]
    return " or ".join(f"{v:.12g} {unit}".rstrip() for v in sorted(values))


def _fmt(v: float) -> str:
    return repr(float(v)) if not float(v).is_integer() else str(int(v))


def param(default: Any, unit: str = "", doc: str = "", **rule: Any) -> Any:
    """A dataclass field with its validation rule in the metadata."""
    return dataclasses.field(default=default, metadata={"rule": Rule(unit=unit, doc=doc, **rule)})


def positive(default: float, unit: str = "", doc: str = "") -> Any:
    return param(default, unit, doc, low=0.0, low_open=True)


def nonnegative(default: float, unit: str = "", doc: str = "") -> Any:
    return param(default, unit, doc, low=0.0)


def finite(default: float, unit: str = "", doc: str = "") -> Any:
    return param(default, unit, doc)


def choice(default: str, choices: Sequence[str], doc: str = "") -> Any:
    return param(default, "", doc, kind="choice", choices=tuple(choices))


def flag(default: bool, doc: str = "") -> Any:
    return param(default, "", doc, kind="bool")


def vector(default: Sequence[float], unit: str = "", doc: str = "", **bounds: Any) -> Any:
    return param(tuple(default), unit, doc, kind="vector", **bounds)


def rule_of(field: dataclasses.Field) -> Rule:
    return field.metadata["rule"]


def real_list(default: Sequence[float], unit: str = "", doc: str = "", **rule: Any) -> Any:
    """A variable-length list of numbers (min_len, max_len and bounds in the rule)."""
    return param(tuple(default), unit, doc, kind="list", **rule)


def points(default: Sequence[Sequence[float]], unit: str = "", doc: str = "", **rule: Any) -> Any:
    """A list of points, each a list of `width` numbers."""
    return param(tuple(tuple(p) for p in default), unit, doc, kind="points", **rule)


def text(default: str, doc: str = "") -> Any:
    return param(default, "", doc, kind="text")
