"""Scenarios: TOML files validated into frozen dataclasses, presets, dotted-key overrides.

    scenario = load_scenario("paper")                      # a preset
    scenario = load_scenario("my.toml", overrides={"ftsmc.k_1y": 3})

Every key is checked: unknown keys, wrong types, non-finite or out-of-range values raise a
ScenarioError whose one-line message names the key, the value and what is allowed.
"""
from __future__ import annotations

import dataclasses
import os
import sys
from dataclasses import dataclass
from importlib import resources
from typing import Any, Dict, List, Mapping, Optional

import tomli_w

from .params import (Altitude, Disturbances, Ftsmc, Initial, Model, Noise, Ntsmc, Plant,
                     Reference, Sim, Wind, Yaw, table)
from .schema import ScenarioError, rule_of

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["Scenario", "ScenarioError", "load_scenario", "preset_names", "parse_overrides",
           "scenario_to_toml"]


@dataclass(frozen=True)
class Scenario:
    """A complete, validated simulation setup."""
    name: str = "custom"
    description: str = ""
    plant: Plant = table(Plant)
    model: Model = table(Model)
    initial: Initial = table(Initial)
    reference: Reference = table(Reference)
    disturbance: Disturbances = table(Disturbances)
    wind: Wind = table(Wind)
    noise: Noise = table(Noise)
    altitude: Altitude = table(Altitude)
    yaw: Yaw = table(Yaw)
    ftsmc: Ftsmc = table(Ftsmc)
    ntsmc: Ntsmc = table(Ntsmc)
    sim: Sim = table(Sim)

    def replace(self, **changes: Any) -> "Scenario":
        return dataclasses.replace(self, **changes)


PRESET_PACKAGE = "quadsmc.scenarios"


def preset_names() -> List[str]:
    """The built-in presets, sorted."""
    files = resources.files(PRESET_PACKAGE).iterdir()
    return sorted(f.name[:-5] for f in files if f.name.endswith(".toml"))


def _read_toml(name_or_path: str) -> Dict[str, Any]:
    if os.path.exists(name_or_path) or name_or_path.endswith(".toml"):
        try:
            with open(name_or_path, "rb") as f:
                return tomllib.load(f)
        except FileNotFoundError:
            raise ScenarioError(f"scenario file {name_or_path!r} does not exist") from None
        except (OSError, tomllib.TOMLDecodeError) as exc:
            raise ScenarioError(f"scenario file {name_or_path!r}: {exc}") from None
    if name_or_path in preset_names():
        text = resources.files(PRESET_PACKAGE).joinpath(name_or_path + ".toml").read_text("utf-8")
        return tomllib.loads(text)
    raise ScenarioError(f"scenario {name_or_path!r} is neither a file nor a preset; presets: "
                        + ", ".join(preset_names()))


def _expand_inherit(raw: Dict[str, Any], seen: tuple = ()) -> Dict[str, Any]:
    """`base = "paper"` at the top of a file starts from that preset (or file)."""
    base = raw.pop("base", None)
    if base is None:
        return raw
    if not isinstance(base, str):
        raise ScenarioError(f"base = {base!r}: must be a preset name or a file path")
    if base in seen:
        raise ScenarioError(f"base = {base!r}: circular inheritance")
    merged = _expand_inherit(_read_toml(base), seen + (base,))
    _deep_update(merged, raw)
    return merged


def _deep_update(target: Dict[str, Any], source: Mapping[str, Any]) -> None:
    for key, value in source.items():
        if isinstance(value, dict) and isinstance(target.get(key), dict):
            _deep_update(target[key], value)
        else:
            target[key] = value


def _build(cls: type, raw: Any, prefix: str) -> Any:
    """Validate one table into the dataclass cls; nested tables recurse."""
    if not isinstance(raw, dict):
        raise ScenarioError(f"{prefix or 'scenario'} = {raw!r}: must be a table")
    raw = dict(raw)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    values: Dict[str, Any] = {}
    shorthands = getattr(cls, "SHORTHANDS", {})
    for short, options in shorthands.items():
        if short in raw:
            chosen = raw.pop(short)
            if chosen not in options:
                raise ScenarioError(f"{prefix}{short} = {chosen!r}: must be one of "
                                    + ", ".join(repr(v) for v in options))
            values.update(options[chosen])
    for key, value in raw.items():
        if key not in fields:
            allowed = list(fields) + list(shorthands)
            raise ScenarioError(f"{prefix}{key} = {value!r}: unknown key; allowed keys in "
                                f"[{prefix.rstrip('.') or 'top level'}]: " + ", ".join(allowed))
        field = fields[key]
        if "table" in field.metadata:
            values[key] = _build(field.metadata["table"], value, f"{prefix}{key}.")
        elif field.type in ("str", str) and "rule" not in field.metadata:
            if not isinstance(value, str):
                raise ScenarioError(f"{prefix}{key} = {value!r}: must be a string")
            values[key] = value
        else:
            values[key] = rule_of(field).check(prefix + key, value)
    return cls(**values)


def _check_cross_fields(sc: Scenario) -> None:
    """Rules that tie several keys together."""
    for loop in Ntsmc.LOOPS:
        p, q = getattr(sc.ntsmc, f"p_{loop}"), getattr(sc.ntsmc, f"q_{loop}")
        if not 1.0 < p / q <= 2.0:
            raise ScenarioError(
                f"ntsmc.p_{loop} / ntsmc.q_{loop} = {p!r}/{q!r}: must satisfy 1 < p/q <= 2 "
                "(Feng et al. need 1 < p/q < 2; 2 is the literal Table 1 value)")
    steps = sc.sim.duration * sc.sim.control_rate_hz * sc.sim.substeps
    if steps > Sim.MAX_STEPS:
        raise ScenarioError(f"sim.duration * sim.control_rate_hz * sim.substeps = {steps:.3g}: "
                            f"must be <= {Sim.MAX_STEPS:.0e} plant steps")
    plant_hz = sc.sim.control_rate_hz * sc.sim.substeps
    if sc.wind.turbulence.update_hz > plant_hz:
        raise ScenarioError(f"wind.turbulence.update_hz = {sc.wind.turbulence.update_hz!r}: "
                            f"must not exceed the plant rate {plant_hz:g} Hz")
    gust = sc.wind.gust
    if gust.duration > 0 and gust.t_start + gust.duration > sc.sim.duration:
        raise ScenarioError(f"wind.gust.duration = {gust.duration!r}: the gust (from t_start = "
                            f"{gust.t_start!r} s) must end within sim.duration = "
                            f"{sc.sim.duration!r} s")
    if round(sc.sim.duration * sc.sim.control_rate_hz) < 1:
        raise ScenarioError(f"sim.duration = {sc.sim.duration!r}: shorter than one control period")


def _table_class(parts: List[str]) -> Optional[type]:
    """The dataclass of the table at a dotted path, or None if there is no such table."""
    cls: Optional[type] = Scenario
    for part in parts:
        fields = {f.name: f for f in dataclasses.fields(cls)}
        if part not in fields or "table" not in fields[part].metadata:
            return None
        cls = fields[part].metadata["table"]
    return cls


def _set_dotted(raw: Dict[str, Any], key: str, value: Any) -> None:
    """One override. A shorthand key (`TABLE.variant = NAME`, `...intensity = "light"`) writes
    the keys it stands for over the table, so it replaces them in the scenario it is applied to."""
    parts = key.split(".")
    node = raw
    for part in parts[:-1]:
        child = node.setdefault(part, {})
        if not isinstance(child, dict):
            raise ScenarioError(f"--set {key}: {part!r} is a value, not a table")
        node = child
    options = getattr(_table_class(parts[:-1]), "SHORTHANDS", {}).get(parts[-1], {})
    if isinstance(value, str) and value in options:
        node.pop(parts[-1], None)
        node.update(options[value])
    else:
        node[parts[-1]] = value


def parse_overrides(items: List[str]) -> Dict[str, Any]:
    """`KEY=VALUE` strings to a dict; VALUE is read as a TOML value, else as a bare string."""
    out: Dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ScenarioError(f"--set {item!r}: expected KEY=VALUE, for example ftsmc.k_1y=3")
        text = text.strip()
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            if text.lower() in ("nan", "+nan", "-nan", "inf", "+inf", "-inf"):
                value = float(text)
            else:
                value = text
        out[key] = value
    return out


def load_scenario(name_or_path: "str | Scenario" = "paper",
                  overrides: Optional[Mapping[str, Any]] = None) -> Scenario:
    """A preset name, a TOML path, TOML text or a Scenario, with optional dotted-key
    overrides, validated."""
    if isinstance(name_or_path, Scenario):
        raw = scenario_to_dict(name_or_path)
    elif "\n" in name_or_path:  # TOML text, as scenario_to_toml writes it
        try:
            raw = _expand_inherit(tomllib.loads(name_or_path))
        except tomllib.TOMLDecodeError as exc:
            raise ScenarioError(f"scenario text: {exc}") from None
    else:
        own = _read_toml(name_or_path)
        named = "name" in own
        raw = _expand_inherit(own)
        if not named:  # a file is named after itself, not after the preset it starts from
            raw["name"] = os.path.splitext(os.path.basename(name_or_path))[0]
    for key, value in (overrides or {}).items():
        _set_dotted(raw, key, value)
    scenario = _resolve_model(_build(Scenario, raw, ""))
    _check_cross_fields(scenario)
    return scenario


def with_values(sc: Scenario, values: Mapping[str, Any]) -> Scenario:
    """The scenario with some dotted keys set, each validated by its own rule, then the rules
    that tie keys together: the same Scenario as load_scenario(sc, values), without rebuilding
    and re-checking every table (Monte Carlo builds thousands). Shorthand keys take the full
    path."""
    for key, value in values.items():
        parts = key.split(".")
        cls = _table_class(parts[:-1])
        fields = {f.name: f for f in dataclasses.fields(cls)} if cls else {}
        field = fields.get(parts[-1])
        if field is None or "rule" not in field.metadata:
            return load_scenario(sc, values)
        checked = rule_of(field).check(key, value)
        sc = _replace_path(sc, parts, checked)
    sc = _resolve_model(sc)
    _check_cross_fields(sc)
    return sc


def _replace_path(node: Any, parts: List[str], value: Any) -> Any:
    if len(parts) == 1:
        return dataclasses.replace(node, **{parts[0]: value})
    child = getattr(node, parts[0])
    return dataclasses.replace(node, **{parts[0]: _replace_path(child, parts[1:], value)})


def _resolve_model(sc: Scenario) -> Scenario:
    """model.m = 0 and model.g = 0 become the plant's values."""
    m = sc.model.m or sc.plant.m
    g = sc.model.g or sc.plant.g
    if (m, g) == (sc.model.m, sc.model.g):
        return sc
    return dataclasses.replace(sc, model=Model(m=m, g=g))


def scenario_to_dict(sc: Any) -> Dict[str, Any]:
    """The resolved scenario as nested plain dicts (TOML order: scalars first)."""
    scalars, tables = {}, {}
    for f in dataclasses.fields(sc):
        value = getattr(sc, f.name)
        if dataclasses.is_dataclass(value):
            tables[f.name] = scenario_to_dict(value)
        else:
            scalars[f.name] = list(value) if isinstance(value, tuple) else value
    return {**scalars, **tables}


def scenario_to_toml(sc: Scenario) -> str:
    """The resolved scenario as TOML that load_scenario reads back to an equal Scenario."""
    return tomli_w.dumps(scenario_to_dict(sc))
