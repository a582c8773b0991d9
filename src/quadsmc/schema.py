"""Typed, documented, range-checked fields for the frozen parameter dataclasses.

Every scenario parameter is declared once with `param(...)`: its default, unit, meaning and the
values it may take. Validation (scenario.py) reads this metadata, so the rule for a key and the
message that names it live in one place.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Optional, Sequence


class ScenarioError(ValueError):
    """A scenario value is invalid; the message names the key, the value and why."""


@dataclass(frozen=True)
class Rule:
    unit: str = ""
    doc: str = ""
    kind: str = "real"             # "real", "int", "bool", "choice" or "vector" (3 reals)
    low: Optional[float] = None
    high: Optional[float] = None
    low_open: bool = False         # low bound excluded
    high_open: bool = False
    choices: Sequence[str] = ()

    def describe(self) -> str:
        """The allowed values, in words, for error messages."""
        if self.kind == "choice":
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind == "bool":
            return "true or false"
        what = {"int": "an integer", "vector": "a list of 3 finite numbers, each"}.get(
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
            return value
        if self.kind == "bool":
            if not isinstance(value, bool):
                raise ScenarioError(f"{key} = {value!r}: must be {self.describe()}")
            return value
        if self.kind == "vector":
            if not isinstance(value, (list, tuple)) or len(value) != 3:
                raise ScenarioError(f"{key} = {value!r}: must be {self.describe()}")
            scalar = dataclasses.replace(self, kind="real")
            return tuple(scalar.check_scalar(key, v, self) for v in value)
        return self.check_scalar(key, value, self)

    def check_scalar(self, key: str, value: Any, shown: "Rule") -> Any:
        """One number against the bounds; `shown` describes the rule in the message."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ScenarioError(f"{key} = {value!r}: must be {shown.describe()}")
        if self.kind == "int":
            if isinstance(value, float) and not value.is_integer():
                raise ScenarioError(f"{key} = {value!r}: must be {shown.describe()}")
            value = int(value)
        else:
            value = float(value)
            if not math.isfinite(value):
                raise ScenarioError(f"{key} = {value!r}: must be {shown.describe()}")
        if self.low is not None and (value < self.low or (self.low_open and value == self.low)):
            raise ScenarioError(f"{key} = {value!r}: must be {shown.describe()}")
        if self.high is not None and (value > self.high or (self.high_open and value == self.high)):
            raise ScenarioError(f"{key} = {value!r}: must be {shown.describe()}")
        return value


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
