"""`--vary KEY=DIST`: which scenario key, drawn from which distribution.

DIST is `uniform(a,b)`, `normal(mu,sigma)`, `choice(a,b,...)` or a constant. Each key draws its N
values from its own stream (seed S and the key's position), so a value depends on the seed, the
key's position and the run index only: never on chunking, threads or where a chunk runs.
"""
from __future__ import annotations

import dataclasses
import re
import sys
from dataclasses import dataclass
from typing import Any, Sequence, Tuple

import numpy as np

from ..scenario import ScenarioError, _table_class

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

_CALL = re.compile(r"^\s*(uniform|normal|choice)\s*\((.*)\)\s*$", re.S)
RESERVED = {"sim.seed": "the run seeds come from --seed"}


@dataclass(frozen=True)
class Vary:
    """One --vary: key, distribution name ('uniform', 'normal', 'choice', 'constant') and args."""
    key: str
    dist: str
    args: Tuple[Any, ...]

    def text(self) -> str:
        if self.dist == "constant":
            return f"{self.key}={self.args[0]!r}"
        return f"{self.key}={self.dist}({','.join(repr(a) for a in self.args)})"

    def draw(self, seed: int, position: int, n: int) -> np.ndarray:
        """The n values of this key: its own stream of seed, keyed by its position."""
        rng = np.random.default_rng([seed, 1, position])
        if self.dist == "uniform":
            return rng.uniform(self.args[0], self.args[1], n)
        if self.dist == "normal":
            return rng.normal(self.args[0], self.args[1], n)
        if self.dist == "choice":
            picks = rng.integers(0, len(self.args), n)
            return np.array(self.args, dtype=object)[picks]
        return np.array([self.args[0]] * n, dtype=object)


def _value(text: str) -> Any:
    text = text.strip()
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def _check_key(key: str, item: str) -> None:
    if key in RESERVED:
        raise ScenarioError(f"--vary {item!r}: {key} cannot be varied: {RESERVED[key]}")
    parts = key.split(".")
    cls = _table_class(parts[:-1])
    if cls is None or not key:
        raise ScenarioError(f"--vary {item!r}: {key!r} is not a scenario key (see `quadsmc "
                            "show SCENARIO` for the dotted keys)")
    names = {f.name: f for f in dataclasses.fields(cls)}
    shorthands = getattr(cls, "SHORTHANDS", {})
    field = names.get(parts[-1])
    if field is None and parts[-1] not in shorthands:
        raise ScenarioError(f"--vary {item!r}: {key!r} is not a scenario key; keys of "
                            f"[{'.'.join(parts[:-1]) or 'top level'}]: "
                            + ", ".join(list(names) + list(shorthands)))
    if field is not None and "table" in field.metadata:
        raise ScenarioError(f"--vary {item!r}: {key!r} is a table, not a value")


def _numbers(item: str, dist: str, args: Sequence[Any], count: int) -> Tuple[float, ...]:
    if len(args) != count or not all(isinstance(a, (int, float)) and not isinstance(a, bool)
                                     and np.isfinite(a) for a in args):
        raise ScenarioError(f"--vary {item!r}: {dist} takes {count} finite numbers")
    return tuple(float(a) for a in args)


def parse_vary(item: str) -> Vary:
    """One `KEY=DIST`; a ScenarioError names the key or the distribution when it is wrong."""
    key, sep, dist_text = item.partition("=")
    key = key.strip()
    if not sep or not key or not dist_text.strip():
        raise ScenarioError(f"--vary {item!r}: expected KEY=DIST, for example "
                            "plant.m=uniform(0.8,1.2)")
    _check_key(key, item)
    match = _CALL.match(dist_text)
    if not match:
        if re.match(r"^\s*[A-Za-z_]+\s*\(", dist_text):
            raise ScenarioError(f"--vary {item!r}: unknown distribution; use uniform(a,b), "
                                "normal(mu,sigma), choice(a,b,...) or a constant")
        return Vary(key, "constant", (_value(dist_text),))
    dist, inner = match.group(1), match.group(2)
    args = tuple(_value(a) for a in inner.split(",")) if inner.strip() else ()
    if dist == "uniform":
        a, b = _numbers(item, dist, args, 2)
        if not a < b:
            raise ScenarioError(f"--vary {item!r}: uniform(a,b) needs a < b")
        return Vary(key, dist, (a, b))
    if dist == "normal":
        mu, sigma = _numbers(item, dist, args, 2)
        if sigma <= 0:
            raise ScenarioError(f"--vary {item!r}: normal(mu,sigma) needs sigma > 0")
        return Vary(key, dist, (mu, sigma))
    if not args:
        raise ScenarioError(f"--vary {item!r}: choice needs at least one value")
    return Vary(key, "choice", args)


def parse_varies(items: Sequence[str]) -> Tuple[Vary, ...]:
    varies = tuple(parse_vary(i) for i in items)
    keys = [v.key for v in varies]
    for k in keys:
        if keys.count(k) > 1:
            raise ScenarioError(f"--vary {k}: given more than once")
    return varies

