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
from typing import Any, Dict, List, Mapping, Optional

import tomli_w

from .params import (STA_BOUNDS, Altitude, Disturbances, Ftsmc, Initial, Mixer, Model, Noise,
                     Ntsmc, Pid, Plant, Reference, Se3, Sim, Sta, Vehicle, Wind, Yaw, table)
from .scenario_checks import check_cross_fields, reference_piecewise
from .scenario_files import parse_toml, preset_names, read_toml
from .schema import ScenarioError, rule_of
from .vehicles import px4_time_scale, vehicle_values

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["Scenario", "ScenarioError", "load_scenario", "preset_names", "parse_overrides",
           "reference_piecewise", "scenario_to_toml", "with_values"]


@dataclass(frozen=True)
class Scenario:
    """A complete, validated simulation setup."""
    name: str = "custom"
    description: str = ""
    plant: Plant = table(Plant)
    vehicle: Vehicle = table(Vehicle)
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
    se3: Se3 = table(Se3)
    pid: Pid = table(Pid)
    sta: Sta = table(Sta)
    mixer: Mixer = table(Mixer)
    sim: Sim = table(Sim)

    def replace(self, **changes: Any) -> "Scenario":
        return dataclasses.replace(self, **changes)


def _expand_inherit(raw: Dict[str, Any], seen: tuple = ()) -> Dict[str, Any]:
    """`base = "paper"` at the top of a file starts from that preset (or file)."""
    base = raw.pop("base", None)
    if base is None:
        return raw
    if not isinstance(base, str):
        raise ScenarioError(f"base = {base!r}: must be a preset name or a file path")
    if base in seen:
        raise ScenarioError(f"base = {base!r}: circular inheritance")
    merged = _expand_inherit(read_toml(base), seen + (base,))
    if "vehicle" in raw.get("plant", {}):   # another vehicle: the base's [vehicle] values go
        merged.pop("vehicle", None)
    _deep_update(merged, raw)
    return merged


def _inject_vehicle(raw: Dict[str, Any]) -> None:
    """[vehicle] starts from the preset plant.vehicle (default the Crazyflie); the keys a file or
    an override names replace its values."""
    plant = raw.get("plant", {})
    name = plant.get("vehicle", Plant.vehicle) if isinstance(plant, dict) else Plant.vehicle
    given = raw.get("vehicle", {})
    if not isinstance(name, str) or not isinstance(given, dict):
        return   # _build names the wrong value
    try:
        base = vehicle_values(name)
    except KeyError:
        return   # _build names the unknown vehicle
    base.update(given)
    raw["vehicle"] = base


def _deep_update(target: Dict[str, Any], source: Mapping[str, Any]) -> None:
    for key, value in source.items():
        if isinstance(value, dict) and isinstance(target.get(key), dict):
            _deep_update(target[key], value)
        else:
            target[key] = value


def _build(cls: type, raw: Any, prefix: str) -> Any:
    """Validate one table into the dataclass cls; nested tables recurse."""
    if not isinstance(raw, dict):
        raise ScenarioError(f"{prefix.rstrip('.') or 'scenario'} = {raw!r}: must be a table")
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
    if key == "plant.vehicle":   # another vehicle: all of [vehicle] comes from its preset
        raw.pop("vehicle", None)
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


# Keys that choose the vehicle, and the values resolved at load from the vehicle (0 in a table
# stands for them): a resolved Scenario flown on another vehicle derives them anew from it.
VEHICLE_KEYS = ("plant.model", "plant.vehicle")
DERIVED = {"model": ("m", "g", "Ixx", "Iyy", "Izz", "k_eta", "k_m"),
           "se3": ("kp_attitude", "kd_attitude"), "pid": ("time_scale",),
           "sta": ("L_position", "L_attitude")}


def _forget_derived(raw: Dict[str, Any]) -> None:
    """The values a resolved scenario derived from its vehicle, back to 0 (derive anew)."""
    for table_name, keys in DERIVED.items():
        for key in keys:
            raw.get(table_name, {}).pop(key, None)


def load_scenario(name_or_path: "str | Scenario" = "paper",
                  overrides: Optional[Mapping[str, Any]] = None) -> Scenario:
    """A preset name, a TOML path, TOML text or a Scenario, with optional dotted-key
    overrides, validated."""
    if isinstance(name_or_path, Scenario):
        raw = scenario_to_dict(name_or_path)
        if any(key in VEHICLE_KEYS for key in overrides or {}):
            _forget_derived(raw)
    elif not isinstance(name_or_path, str):
        raise ScenarioError(f"scenario {name_or_path!r}: must be a preset name, a TOML path, "
                            "TOML text or a Scenario")
    elif "\n" in name_or_path:  # TOML text, as scenario_to_toml writes it
        raw = _expand_inherit(parse_toml(name_or_path, "scenario text"))
    else:
        own = read_toml(name_or_path)
        named = "name" in own
        raw = _expand_inherit(own)
        if not named:  # a file is named after itself, not after the preset it starts from
            raw["name"] = os.path.splitext(os.path.basename(name_or_path))[0]
    for key, value in (overrides or {}).items():
        _set_dotted(raw, key, value)
    _inject_vehicle(raw)
    scenario = _resolve_sta(_resolve_model(_build(Scenario, raw, "")))
    check_cross_fields(scenario)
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
    sc = _resolve_sta(_resolve_model(sc))
    check_cross_fields(sc)
    return sc


def _replace_path(node: Any, parts: List[str], value: Any) -> Any:
    if len(parts) == 1:
        return dataclasses.replace(node, **{parts[0]: value})
    child = getattr(node, parts[0])
    return dataclasses.replace(node, **{parts[0]: _replace_path(child, parts[1:], value)})


def _resolve_model(sc: Scenario) -> Scenario:
    """The zeros of [model] become the plant's values (mass and gravity; on the rigid body also
    the inertia and rotor coefficients), the zeros of the SE(3) attitude gains the vehicle's
    (RotorPy's gains for it), and a zero pid.time_scale the vehicle's."""
    v = sc.vehicle
    rigid = sc.plant.model == "rigid-body"
    m = sc.model
    model = Model(m=m.m or (v.mass if rigid else sc.plant.m), g=m.g or sc.plant.g,
                  Ixx=m.Ixx or (v.Ixx if rigid else 0.0), Iyy=m.Iyy or (v.Iyy if rigid else 0.0),
                  Izz=m.Izz or (v.Izz if rigid else 0.0),
                  k_eta=m.k_eta or (v.k_eta if rigid else 0.0),
                  k_m=m.k_m or (v.k_m if rigid else 0.0))
    se3 = dataclasses.replace(sc.se3, kp_attitude=sc.se3.kp_attitude or v.kp_att,
                              kd_attitude=sc.se3.kd_attitude or v.kd_att)
    pid = _resolve_pid(sc.pid, model, v, rigid)
    if (model, se3, pid) == (sc.model, sc.se3, sc.pid):
        return sc
    return dataclasses.replace(sc, model=model, se3=se3, pid=pid)


def _resolve_pid(pid: Pid, model: Model, vehicle: Vehicle, rigid: bool) -> Pid:
    """pid.time_scale = 0 becomes the vehicle's, c = sqrt(alpha / alpha_x500) from the rotors of
    [vehicle] (vehicles.px4_time_scale), as the SE(3) attitude gains come from [vehicle] on
    either plant; on the rigid body with the model's inertia and rotor coefficients."""
    if pid.time_scale:
        return pid
    values = {"rotor_pos": vehicle.rotor_pos, "rotor_directions": vehicle.rotor_directions,
              "rotor_speed_max": vehicle.rotor_speed_max, "k_eta": vehicle.k_eta,
              "k_m": vehicle.k_m, "Ixx": vehicle.Ixx, "Iyy": vehicle.Iyy, "Izz": vehicle.Izz}
    if rigid:
        values.update(k_eta=model.k_eta, k_m=model.k_m, Ixx=model.Ixx, Iyy=model.Iyy,
                      Izz=model.Izz)
    return dataclasses.replace(pid, time_scale=px4_time_scale(values))


def _resolve_sta(sc: Scenario) -> Scenario:
    """The zeros of sta.L_position and sta.L_attitude: the plant's bounds (STA_BOUNDS, by vehicle
    on the rigid body). Gains left at 0 stay 0 and are derived from L where they are used
    (Sta.gains), so that a varied L carries its gains along."""
    bounds = STA_BOUNDS[sc.plant.vehicle if sc.plant.model == "rigid-body" else "paper"]
    values = {f"L_{loop}": getattr(sc.sta, f"L_{loop}") or bound
              for loop, bound in zip(Sta.LOOPS, bounds)}
    resolved = dataclasses.replace(sc.sta, **values)
    return sc if resolved == sc.sta else dataclasses.replace(sc, sta=resolved)


def _plain(value: Any) -> Any:
    return [_plain(v) for v in value] if isinstance(value, tuple) else value


def scenario_to_dict(sc: Any) -> Dict[str, Any]:
    """The resolved scenario as nested plain dicts (TOML order: scalars first)."""
    scalars, tables = {}, {}
    for f in dataclasses.fields(sc):
        value = getattr(sc, f.name)
        if dataclasses.is_dataclass(value):
            tables[f.name] = scenario_to_dict(value)
        else:
            scalars[f.name] = _plain(value)
    return {**scalars, **tables}


def scenario_to_toml(sc: Scenario) -> str:
    """The resolved scenario as TOML that load_scenario reads back to an equal Scenario."""
    return tomli_w.dumps(scenario_to_dict(sc))
