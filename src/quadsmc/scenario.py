"""Scenarios: TOML files validated into frozen dataclasses, presets, dotted-key overrides.

    scenario = load_scenario("paper")                      # a preset
    scenario = load_scenario("my.toml", overrides={"ftsmc.k_1y": 3})

Every key is checked: unknown keys, wrong types, non-finite or out-of-range values raise a
ScenarioError whose one-line message names the key, the value and what is allowed.
"""
from __future__ import annotations

import dataclasses
import functools
import os
import stat
import sys
from dataclasses import dataclass
from importlib import resources
from typing import Any, Dict, List, Mapping, Optional

import numpy as np
import tomli_w

from .params import (STA_BOUNDS, Altitude, Disturbances, Ftsmc, Initial, Mixer, Model, Noise,
                     Ntsmc, Pid, Plant, Reference, Se3, Sim, Sta, Vehicle, Wind, Yaw, table)
from .schema import ScenarioError, nearest_whole, rule_of, whole_number
from .vehicles import px4_time_scale, vehicle_values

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


PRESET_PACKAGE = "quadsmc.scenarios"


def preset_names() -> List[str]:
    """The built-in presets, sorted."""
    files = resources.files(PRESET_PACKAGE).iterdir()
    return sorted(f.name[:-5] for f in files if f.name.endswith(".toml"))


MAX_SCENARIO_BYTES = 1 << 20   # a scenario is a few kB of TOML; anything larger is not one


def _is_scenario_file(name_or_path: str) -> bool:
    """Whether a scenario argument names a file: a path that exists (a directory only when no
    preset has that name, so that an output folder called `paper` does not hide the preset) or
    one that ends in .toml."""
    if name_or_path.endswith(".toml"):
        return True
    if not os.path.lexists(name_or_path):
        return False
    return not (os.path.isdir(name_or_path) and name_or_path in preset_names())


def _file_kind(mode: int) -> str:
    for test, what in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISSOCK, "a socket"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device")):
        if test(mode):
            return what
    return "not a regular file"


def _decode_toml_text(data: bytes, where: str) -> str:
    """The bytes of a scenario file as text: UTF-8 (a leading byte-order mark is dropped), or a
    ScenarioError saying what the bytes are instead."""
    if data.startswith((b"\xff\xfe", b"\xfe\xff")) or _looks_utf16(data):
        raise ScenarioError(f"{where}: is UTF-16 text; TOML must be UTF-8 (save it as UTF-8)")
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    nul = data.find(b"\x00")
    if nul >= 0:
        raise ScenarioError(f"{where}: holds binary data (a NUL byte at offset {nul}), "
                            "not TOML text")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        raise ScenarioError(f"{where}: is not UTF-8 text (byte 0x{data[exc.start]:02x} on "
                            f"line {line}); TOML must be UTF-8") from None


def _looks_utf16(data: bytes) -> bool:
    """UTF-16 without a byte-order mark: ASCII text with a NUL beside every character."""
    half = len(data) // 2
    return half >= 2 and len(data) % 2 == 0 and any(
        data[k::2].count(0) == half and data[1 - k::2].count(0) == 0 for k in (0, 1))


def _parse_toml(text: str, where: str) -> Dict[str, Any]:
    """TOML text to a dict; an empty file, or one that sets no value, is refused: it would
    silently fly the defaults."""
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{where}: {exc}") from None
    if not _has_values(raw):
        raise ScenarioError(f"{where}: {'is empty' if not text.strip() else 'sets no value'}; "
                            'a scenario file sets at least one key (e.g. base = "paper")')
    return raw


def _has_values(raw: Mapping[str, Any]) -> bool:
    return any(not isinstance(v, dict) or _has_values(v) for v in raw.values())


def _read_file(path: str) -> str:
    """A scenario file's text. Everything that is not a readable UTF-8 file of at most
    MAX_SCENARIO_BYTES is a ScenarioError naming the file and what it is instead; nothing that
    could block (a FIFO, a device) is opened."""
    where = f"scenario file {path!r}"
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise ScenarioError(f"{where} does not exist") from None
    except OSError as exc:
        raise ScenarioError(f"{where}: cannot be read: {exc.strerror or exc}") from None
    if not stat.S_ISREG(info.st_mode):
        raise ScenarioError(f"{where}: is {_file_kind(info.st_mode)}, not a TOML file")
    if info.st_size > MAX_SCENARIO_BYTES:
        raise ScenarioError(f"{where}: is {info.st_size} bytes; a scenario file is at most "
                            f"{MAX_SCENARIO_BYTES} bytes of TOML text")
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_SCENARIO_BYTES + 1)
    except OSError as exc:
        raise ScenarioError(f"{where}: cannot be read: {exc.strerror or exc}") from None
    if len(data) > MAX_SCENARIO_BYTES:  # grew, or a file whose size stat does not tell
        raise ScenarioError(f"{where}: is over {MAX_SCENARIO_BYTES} bytes; a scenario file is "
                            f"at most {MAX_SCENARIO_BYTES} bytes of TOML text")
    return _decode_toml_text(data, where)


def _read_toml(name_or_path: str) -> Dict[str, Any]:
    if _is_scenario_file(name_or_path):
        return _parse_toml(_read_file(name_or_path), f"scenario file {name_or_path!r}")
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


def _check_cross_fields(sc: Scenario) -> None:
    """Rules that tie several keys together."""
    for loop in Ntsmc.LOOPS:
        p, q = getattr(sc.ntsmc, f"p_{loop}"), getattr(sc.ntsmc, f"q_{loop}")
        if not 1.0 < p / q <= 2.0:
            raise ScenarioError(
                f"ntsmc.p_{loop} / ntsmc.q_{loop} = {p!r}/{q!r}: must satisfy 1 < p/q <= 2 "
                "(Feng et al. need 1 < p/q < 2; 2 is the literal Table 1 value)")
    if sc.ntsmc.boundary_layer > 0 and (sc.ntsmc.switching_y, sc.ntsmc.switching_x) != ("sgn",
                                                                                  "sgn"):
        raise ScenarioError(
            f"ntsmc.boundary_layer = {sc.ntsmc.boundary_layer!r}: it is the old name of "
            "ntsmc.switching_y = ntsmc.switching_x = \"sat\" with that width, and "
            f"ntsmc.switching_y, ntsmc.switching_x = {sc.ntsmc.switching_y!r}, "
            f"{sc.ntsmc.switching_x!r} set them too; set one or the other (boundary_layer = 0)")
    _check_periods(sc)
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
    _check_vehicle(sc)
    _check_reference(sc)
    _check_pid(sc)
    _check_sta(sc)


def _check_periods(sc: Scenario) -> None:
    """What the loop flies in whole steps must be asked for in whole steps: the duration is a
    whole number of control periods, and the turbulence period a whole number of plant steps.
    Anything else would silently fly a rounded value."""
    rate, duration = sc.sim.control_rate_hz, sc.sim.duration
    ticks = duration * rate
    if whole_number(ticks) is None:
        raise ScenarioError(
            f"sim.duration = {duration!r}: not a whole number of control periods (1/"
            f"sim.control_rate_hz = {1 / rate:.6g} s; it is {ticks:.6g} periods); nearest valid "
            f"durations: {nearest_whole(ticks, 1 / rate, 's')}")
    turbulence = sc.wind.turbulence
    plant_hz = rate * sc.sim.substeps
    if turbulence.enabled and 0 < turbulence.update_hz <= plant_hz:
        ratio = plant_hz / turbulence.update_hz
        if whole_number(ratio) is None:
            raise ScenarioError(
                f"wind.turbulence.update_hz = {turbulence.update_hz!r}: its period is not a "
                f"whole number of plant steps (plant rate {plant_hz:g} Hz = "
                f"sim.control_rate_hz * sim.substeps, {ratio:.6g} steps); nearest valid rates: "
                f"{nearest_whole(ratio, plant_hz, 'Hz', invert=True)} (0 = every plant step)")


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
        raw = _expand_inherit(_parse_toml(name_or_path, "scenario text"))
    else:
        own = _read_toml(name_or_path)
        named = "name" in own
        raw = _expand_inherit(own)
        if not named:  # a file is named after itself, not after the preset it starts from
            raw["name"] = os.path.splitext(os.path.basename(name_or_path))[0]
    for key, value in (overrides or {}).items():
        _set_dotted(raw, key, value)
    _inject_vehicle(raw)
    scenario = _resolve_sta(_resolve_model(_build(Scenario, raw, "")))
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
    sc = _resolve_sta(_resolve_model(sc))
    _check_cross_fields(sc)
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


def _check_sta(sc: Scenario) -> None:
    """Levant's sufficient condition for the super-twisting algorithm on s_dot = u + d with
    |d_dot| <= L (Levant 1993, 1998): k2 > L and k1^2 >= 4 L (k2 + L) / (k2 - L), per loop."""
    for loop in Sta.LOOPS:
        (k1, k2), L = sc.sta.gains(loop), getattr(sc.sta, f"L_{loop}")
        named = {name: f"sta.{name}_{loop} = {value!r}"
                 + (" (0: derived from L)" if not getattr(sc.sta, f"{name}_{loop}") else "")
                 for name, value in (("k1", k1), ("k2", k2))}
        if not k2 > L:
            raise ScenarioError(f"{named['k2']}: Levant's condition needs k2 > L = {L!r} "
                                f"(sta.L_{loop})")
        need = 4 * L * (k2 + L) / (k2 - L)
        if k1 * k1 < need * (1 - 1e-12):
            raise ScenarioError(f"{named['k1']}: Levant's condition needs k1^2 >= "
                                f"4 L (k2 + L)/(k2 - L) = {need:.6g} with {named['k2']}, "
                                f"sta.L_{loop} = {L!r}")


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


def _check_vehicle(sc: Scenario) -> None:
    """The rigid body's rules that tie keys together (checked whatever the plant, so that a
    scenario switched to the rigid body later is sound)."""
    v = sc.vehicle
    n = len(v.rotor_pos)
    if len(v.rotor_directions) != n:
        raise ScenarioError(f"vehicle.rotor_directions = {list(v.rotor_directions)!r}: must have "
                            f"one entry per rotor of vehicle.rotor_pos ({n})")
    if any(d not in (-1.0, 1.0) for d in v.rotor_directions):
        raise ScenarioError(f"vehicle.rotor_directions = {list(v.rotor_directions)!r}: each "
                            "must be +1 or -1")
    if not v.rotor_speed_max > v.rotor_speed_min:
        raise ScenarioError(f"vehicle.rotor_speed_max = {v.rotor_speed_max!r}: must exceed "
                            f"vehicle.rotor_speed_min = {v.rotor_speed_min!r}")
    inertia = np.array([[v.Ixx, v.Ixy, v.Ixz], [v.Ixy, v.Iyy, v.Iyz], [v.Ixz, v.Iyz, v.Izz]])
    if np.linalg.eigvalsh(inertia).min() <= 0:
        raise ScenarioError("vehicle.Ixx .. vehicle.Iyz: the inertia matrix must be positive "
                            "definite")
    ratio = v.k_m / v.k_eta
    allocation = np.array([[1.0] * n, [r[1] for r in v.rotor_pos], [-r[0] for r in v.rotor_pos],
                           [d * ratio for d in v.rotor_directions]])
    if np.linalg.matrix_rank(allocation) < 4:
        raise ScenarioError("vehicle.rotor_pos, vehicle.rotor_directions: the rotors cannot "
                            "produce every thrust and moment (the allocation matrix has rank "
                            f"{np.linalg.matrix_rank(allocation)} < 4)")
    speeds = sc.initial.rotor_speeds
    if speeds and (len(speeds) != n
                   or any(not v.rotor_speed_min <= w <= v.rotor_speed_max for w in speeds)):
        raise ScenarioError(f"initial.rotor_speeds = {list(speeds)!r}: must be empty (hover) or "
                            f"{n} speeds within [vehicle.rotor_speed_min, "
                            "vehicle.rotor_speed_max]")


def _check_pid(sc: Scenario) -> None:
    """On the rigid body the PID's thrust ceiling, pid.thrust_max times the rotors' full thrust,
    must hold the vehicle up (then it also lies above the floor pid.thrust_min m g, as
    thrust_min < 1)."""
    if sc.plant.model != "rigid-body":
        return
    v, m, pid = sc.vehicle, sc.model, sc.pid
    ceiling = pid.thrust_max * len(v.rotor_pos) * m.k_eta * v.rotor_speed_max ** 2
    weight = m.m * m.g
    if not ceiling > weight:
        raise ScenarioError(f"pid.thrust_max = {pid.thrust_max!r}: the thrust ceiling "
                            f"{ceiling:.6g} N (of the rotors' full thrust) does not exceed the "
                            f"weight m g = {weight:.6g} N; the vehicle could not hover")


def _check_reference(sc: Scenario) -> None:
    """A polynomial or file reference is built here once, so that its errors are load errors."""
    ref = sc.reference
    if ref.kind == "polynomial":
        widths = {len(p) for p in ref.waypoints}
        if len(widths) > 1:
            raise ScenarioError("reference.waypoints: every waypoint must have the same length "
                                "(3: x, y, z; 4: x, y, z, psi)")
        if ref.segment_times and len(ref.segment_times) != len(ref.waypoints) - 1:
            raise ScenarioError(f"reference.segment_times: must have {len(ref.waypoints) - 1} "
                                f"entries (one per segment), got {len(ref.segment_times)}")
    if ref.kind == "file" and not ref.file:
        raise ScenarioError('reference.file = "": must name a CSV of t,x,y,z[,psi] when '
                            'reference.kind = "file"')
    if ref.kind in ("polynomial", "file"):
        reference_piecewise(ref)


@functools.lru_cache(maxsize=256)
def reference_piecewise(ref: Reference):
    """The piecewise polynomial of a polynomial or file reference (cached: Monte Carlo builds the
    same one for every run)."""
    from .trajectory import fit_file, minimum_snap
    try:
        if ref.kind == "polynomial":
            points = np.array(ref.waypoints, dtype=float)
            yaw = points[:, 3] if points.shape[1] == 4 else ref.psi_d
            return minimum_snap(points[:, :3], segment_times=ref.segment_times or None,
                                speed=None if ref.segment_times else ref.speed, yaw=yaw)
        return fit_file(ref.file, smoothing=ref.smoothing)
    except ScenarioError as exc:
        raise ScenarioError(f"reference.{exc}") from None
