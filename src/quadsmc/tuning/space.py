"""The search space of `quadsmc tune`: which gains of a controller are searched, over what bounds,
and how a point x of the optimiser's box becomes scenario keys.

A gain that must be positive (every SMC gain, slope and bound: the reaching condition of each
sliding surface needs it; docs/controllers.md) is searched on log10 of its bounds, so that a
factor of 2 costs the same everywhere. A chattering remedy is a choice (sgn, sat, tanh) searched as
an integer, as is another choice (the FTSMC's acceleration: nominal, measured, observer). `sta`
searches the disturbance bounds L and leaves k1 = 3.5 sqrt(L), k2 = 2 L to the
controller, which satisfy Levant's condition k2 > L, k1^2 >= 4 L (k2 + L) / (k2 - L) for every L
(params.Sta), so that every point of its box is a stable super-twisting design.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..schema import rule_of
from ..scenario import Scenario, ScenarioError, scenario_to_dict, with_values

AXIS_INDEX = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class Gain:
    """One searched dimension. `targets`: the scenario keys it sets (a tied pair such as both
    loops' switching, or components of a vector key, `key[i]`); `scale`: "log", "linear" or
    "choice"; `low`, `high` the bounds (log: of the value itself, > 0) or `choices`."""
    name: str
    targets: Tuple[str, ...]
    scale: str
    low: float = 0.0
    high: float = 0.0
    choices: Tuple[str, ...] = ()
    start: Any = None   # the scenario's value, given back exactly at its own coordinate

    def box(self) -> Tuple[float, float]:
        if self.scale == "choice":
            return 0.0, float(len(self.choices) - 1)
        if self.scale == "log":
            return math.log10(self.low), math.log10(self.high)
        return self.low, self.high

    def value(self, x: float) -> Any:
        """The gain's value at coordinate x of the box."""
        if self.scale == "choice":
            return self.choices[int(round(x))]
        if self.start is not None and math.isclose(x, self.coordinate(self.start),
                                                   rel_tol=1e-12, abs_tol=1e-12):
            return self.start   # the optimiser's x0 comes back through its [0, 1] scaling and
            # 10 ** log10(v) may differ from v in the last bits
        if self.scale == "log":
            return float(min(self.high, max(self.low, 10.0 ** x)))
        return float(x)

    def coordinate(self, value: Any) -> Optional[float]:
        """The box coordinate of a value, None when it is outside the bounds."""
        if self.scale == "choice":
            return float(self.choices.index(value)) if value in self.choices else None
        if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                not self.low <= value <= self.high:
            return None
        return math.log10(value) if self.scale == "log" else float(value)

    def text(self) -> str:
        if self.scale == "choice":
            return f"{self.name} in {{{', '.join(self.choices)}}}"
        return f"{self.name} in [{self.low:g}, {self.high:g}]" + \
            (" (log)" if self.scale == "log" else "")


def _log(low: float, high: float) -> Tuple[str, float, float]:
    return ("log", low, high)


SWITCH = ("choice",)
# Default searched gains per controller: name -> (scale, low, high), or "relative" bounds
# (a factor of the scenario's resolved value, for gains that are the vehicle's by default).
DEFAULT_GAINS: Dict[str, Dict[str, tuple]] = {
    "ftsmc": {"k": _log(0.2, 10.0), "beta": _log(0.1, 10.0), "k_1": _log(0.1, 50.0),
              "switching": SWITCH, "width": _log(0.01, 10.0), "acceleration": SWITCH,
              "observer_bandwidth": _log(2.0, 50.0)},
    "ntsmc": {"beta_xy": _log(0.1, 10.0), "beta_attitude": _log(1.0, 50.0),
              "eta_xy": _log(0.05, 10.0), "command_filter_omega": _log(2.0, 100.0),
              "switching": SWITCH, "width_xy": _log(0.01, 1.0),
              "width_attitude": _log(0.005, 0.5)},
    "sta": {"lambda_position": _log(0.5, 10.0), "L_position": _log(0.05, 10.0),
            "lambda_attitude": _log(2.0, 50.0), "L_attitude": _log(1.0, 500.0),
            "switching_position": SWITCH, "width_position": _log(0.005, 1.0),
            "switching_attitude": SWITCH, "width_attitude": _log(0.01, 2.0)},
    "se3": {"kp_position.xy": _log(1.0, 50.0), "kp_position.z": _log(2.0, 60.0),
            "kd_position.xy": _log(0.5, 20.0), "kd_position.z": _log(1.0, 30.0),
            "kp_attitude": ("relative", 0.25, 4.0), "kd_attitude": ("relative", 0.25, 4.0)},
    "pid": {"time_scale": ("relative", 0.5, 2.0), "position_p.xy": _log(0.3, 3.0),
            "velocity_p.xy": _log(0.5, 5.0), "velocity_i.xy": _log(0.05, 2.0),
            "velocity_d.xy": ("linear", 0.0, 1.0)},
}
# Tied keys: a name that sets several keys of the controller's table to one value (the x and y
# channels of a symmetric vehicle, roll and pitch, every loop's remedy).
TIED = {"ftsmc": {"k": ("k_x", "k_y"), "beta": ("beta_x", "beta_y"), "k_1": ("k_1x", "k_1y"),
                  "switching": ("switching_x", "switching_y"), "width": ("width_x", "width_y")},
        "ntsmc": {"beta_xy": ("beta_x", "beta_y"), "beta_attitude": ("beta_phi", "beta_theta"),
                  "eta_xy": ("eta_x", "eta_y"), "width_xy": ("width_x", "width_y"),
                  "width_attitude": ("width_phi", "width_theta"),
                  "switching": ("switching_x", "switching_y", "switching_phi",
                                "switching_theta")}}


def _resolve(base: Scenario, controller: str, name: str) -> Tuple[str, Tuple[str, ...]]:
    """(the gain's full name, the keys it sets). `k_x` is `CONTROLLER.k_x`; `yaw.k_psi` a key
    of another table; `kp_position.xy` the x and y components of a vector key; `switching` of
    ftsmc and ntsmc every loop's remedy."""
    tables = scenario_to_dict(base)
    first = name.split(".")[0]
    full = name if "." in name and first in tables and isinstance(tables[first], dict) \
        else f"{controller}.{name}"
    short = _short(controller, full)
    if short in TIED.get(controller, {}):
        return full, tuple(f"{controller}.{k}" for k in TIED[controller][short])
    head, _, last = full.rpartition(".")
    if last in ("x", "y", "z", "xy", "xyz") and head.count(".") >= 1:
        return full, tuple(f"{head}[{AXIS_INDEX[a]}]" for a in last)
    return full, (full,)


def _short(controller: str, full: str) -> str:
    return full[len(controller) + 1:] if full.startswith(controller + ".") else full


def _current(base: Scenario, target: str) -> Any:
    """The scenario's value of a key, or of `key[i]`."""
    key, _, index = target.partition("[")
    node: Any = scenario_to_dict(base)
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            raise ScenarioError(f"--params: {key} is not a key of the scenario (quadsmc show "
                                "SCENARIO lists them)")
        node = node[part]
    if index:
        if not isinstance(node, (list, tuple)):
            raise ScenarioError(f"--params: {key} is not a vector")
        return node[int(index[:-1])]
    return node


def parse_bounds(items: Sequence[str]) -> Dict[str, Tuple[str, ...]]:
    """--bound NAME=LOW,HIGH (or NAME=A,B,... for a choice, e.g. a remedy) as a dict."""
    out: Dict[str, Tuple[str, ...]] = {}
    for item in items:
        name, sep, text = item.partition("=")
        parts = tuple(p.strip() for p in text.split(","))
        if not sep or not name.strip() or not all(parts):
            raise ScenarioError(f"--bound {item!r}: expected NAME=LOW,HIGH (or "
                                "NAME=A,B,... for a choice), e.g. --bound k_x=0.5,5")
        out[name.strip()] = parts
    return out


def gains_for(base: Scenario, controller: str, names: Optional[Sequence[str]] = None,
              bounds: Optional[Dict[str, Tuple[str, ...]]] = None) -> List[Gain]:
    """The searched gains: the controller's defaults (DEFAULT_GAINS) or the named ones, with
    --bound overrides; every bound is checked against the key's own rule (a bad one is refused
    naming it)."""
    defaults = DEFAULT_GAINS[controller]
    names = list(names) if names else list(defaults)
    bounds = dict(bounds or {})
    if len(set(names)) != len(names):
        raise ScenarioError(f"--params {','.join(names)}: a gain is named twice")
    gains = []
    for name in names:
        full, targets = _resolve(base, controller, name)
        short = _short(controller, full)
        given = bounds.pop(name, None) or bounds.pop(full, None) or bounds.pop(short, None)
        current = _current(base, targets[0])
        gain = _gain(base, short, targets, current, defaults.get(short), given)
        start = current if gain.coordinate(current) is not None else None
        gains.append(dataclasses.replace(gain, start=start))
    if bounds:
        raise ScenarioError(f"--bound {next(iter(bounds))}: not one of the searched gains ("
                            + ", ".join(g.name for g in gains) + ")")
    return gains


def _choices(base: Scenario, key: str) -> Tuple[str, ...]:
    """The values a choice key accepts (its rule in params)."""
    table, _, name = key.rpartition(".")
    node: Any = base
    for part in table.split("."):
        node = getattr(node, part)
    field = {f.name: f for f in dataclasses.fields(node)}[name]
    return tuple(rule_of(field).choices)


def _gain(base: Scenario, name: str, targets: Tuple[str, ...], current: Any,
          default: Optional[tuple], given: Optional[Tuple[str, ...]]) -> Gain:
    if isinstance(current, str):
        allowed = _choices(base, targets[0])
        choices = given or allowed
        bad = [c for c in choices if c not in allowed]
        if bad or len(set(choices)) != len(choices) or len(choices) < 2:
            raise ScenarioError(f"--bound {name}={','.join(choices)}: must be two or more "
                                f"distinct values among {', '.join(allowed)}")
        return Gain(name, targets, "choice", choices=tuple(choices))
    if isinstance(current, bool) or not isinstance(current, (int, float)):
        raise ScenarioError(f"--params {name}: not a number or a chattering remedy")
    if given is not None:
        if len(given) != 2:
            raise ScenarioError(f"--bound {name}: expected two numbers LOW,HIGH")
        try:
            low, high = float(given[0]), float(given[1])
        except ValueError:
            raise ScenarioError(f"--bound {name}={','.join(given)}: LOW and HIGH must be "
                                "numbers") from None
        scale = default[0] if default and default[0] != "relative" else \
            ("log" if low > 0 else "linear")
        if scale == "log" and low <= 0:
            scale = "linear"
    elif default is None:
        raise ScenarioError(f"--params {name}: no default bounds for this gain; give them "
                            f"with --bound {name}=LOW,HIGH")
    elif default[0] == "relative":
        scale, low, high = "log", default[1] * current, default[2] * current
    else:
        scale, low, high = default
    if not (math.isfinite(low) and math.isfinite(high) and low < high):
        raise ScenarioError(f"--bound {name}: LOW {low:g} must be below HIGH {high:g}, both "
                            "finite")
    for value in (low, high):   # each bound must be a value the key accepts
        try:
            with_values(base, values_of(base, [Gain(name, targets, "linear", low, high)],
                                        [value]))
        except ScenarioError as exc:
            raise ScenarioError(f"--bound {name}: {value:g} is not a value the scenario "
                                f"accepts ({exc})") from None
    return Gain(name, targets, scale, low, high)


def values_of(base: Scenario, gains: Sequence[Gain], values: Sequence[Any]) -> Dict[str, Any]:
    """The scenario overrides (dotted keys) that set each gain to its value; vector components
    are set inside the scenario's vector."""
    out: Dict[str, Any] = {}
    for gain, value in zip(gains, values):
        for target in gain.targets:
            key, _, index = target.partition("[")
            if index:
                vector = list(out.get(key, _current(base, key)))
                vector[int(index[:-1])] = value
                out[key] = tuple(vector)
            else:
                out[key] = value
    return out


def decode(gains: Sequence[Gain], x: np.ndarray) -> List[Any]:
    return [g.value(float(v)) for g, v in zip(gains, x)]


def current_values(base: Scenario, gains: Sequence[Gain]) -> List[Any]:
    """Each gain's value in the scenario as given (the first of its keys)."""
    return [_current(base, g.targets[0]) for g in gains]


def start_point(base: Scenario, gains: Sequence[Gain]) -> Optional[np.ndarray]:
    """The scenario's own gains as a point of the box (the optimiser's x0), None when one of
    them is outside its bounds."""
    coords = [g.coordinate(v) for g, v in zip(gains, current_values(base, gains))]
    return None if any(c is None for c in coords) else np.array(coords, dtype=float)
