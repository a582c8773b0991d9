"""The gains `quadsmc compare` flies: the scenario's own (`--gains defaults`), the tuned gains
shipped in quadsmc/gains/VEHICLE.toml (`--gains tuned`, written by scripts/tune_all.py), or
the files VEHICLE.toml of a directory (`--gains DIR`, the same format).

A gains file:

    [tuning]                 # how they were tuned: one budget for every controller
    vehicle = "crazyflie"    # the plant they are for: crazyflie, hummingbird (rigid body), paper
    scenario = "crazyflie-circle"
    budget = 100             # evaluations per controller
    runs = 16                # training flights per evaluation
    seed = 1                 # quadsmc tune --seed: the training seeds derive from it
    ...
    [CONTROLLER.gains]       # the scenario keys quadsmc tune chose ("ftsmc.k_x" = 1.9, ...)
"""
from __future__ import annotations

import os
from importlib import resources
from typing import Any, Dict, List, Optional, Sequence, Tuple

from ..scenario import Scenario, ScenarioError, tomllib, with_values
from ..tuning.cost import TRAINING, flight_seeds

PACKAGE = "quadsmc.gains"


def vehicle_of(sc: Scenario) -> str:
    """The plant a scenario flies: its rigid-body vehicle, or "paper" (the paper's plant)."""
    return sc.plant.vehicle if sc.plant.model == "rigid-body" else "paper"


def _path(source: str, vehicle: str) -> Tuple[str, Optional[str]]:
    """(a readable name, the text or None when the file does not exist)."""
    if source == "tuned":
        entry = resources.files(PACKAGE) / f"{vehicle}.toml"
        name = f"quadsmc/gains/{vehicle}.toml"
        return name, entry.read_text(encoding="utf-8") if entry.is_file() else None
    path = os.path.join(source, f"{vehicle}.toml")
    try:
        with open(path, encoding="utf-8") as f:
            return path, f.read()
    except FileNotFoundError:
        return path, None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"--gains {source}: cannot read {path} ({exc})") from None


def check_source(source: str) -> None:
    if source in ("tuned", "defaults"):
        return
    if not os.path.isdir(source):
        raise ScenarioError(f"--gains {source!r}: must be tuned, defaults or a directory of "
                            "VEHICLE.toml gains files")


def load_gains(source: str, vehicle: str) -> Tuple[str, Dict[str, Any]]:
    name, text = _path(source, vehicle)
    if text is None:
        raise ScenarioError(f"--gains {source}: no tuned gains for the {vehicle} plant ({name} "
                            "is missing); use --gains defaults, or tune them (scripts/"
                            "tune_all.py)")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"--gains {source}: {name} is not TOML ({exc})") from None
    if not isinstance(data.get("tuning"), dict):
        raise ScenarioError(f"--gains {source}: {name} has no [tuning] table")
    return name, data


def apply_gains(sc: Scenario, source: str, controllers: Sequence[str]) -> Tuple[Scenario, Dict]:
    """The scenario with every controller's gains, and what was applied (per controller: the
    file, its keys and its training seeds). The controllers' keys must not overlap (ftsmc and
    ntsmc share [yaw] and [altitude]: a file that tunes those for both is refused)."""
    if source == "defaults":
        return sc, {c: {"source": "the scenario's", "gains": {}} for c in controllers}
    name, data = load_gains(source, vehicle_of(sc))
    tuning = data["tuning"]
    overrides: Dict[str, Any] = {}
    owner: Dict[str, str] = {}
    applied: Dict[str, Dict[str, Any]] = {}
    for c in controllers:
        table = data.get(c)
        if not isinstance(table, dict) or not isinstance(table.get("gains"), dict):
            raise ScenarioError(f"--gains {source}: {name} has no [{c}.gains] table")
        for key, value in table["gains"].items():
            if key in owner and overrides[key] != value:
                raise ScenarioError(f"--gains {source}: {name} sets {key} for both {owner[key]} "
                                    f"and {c}, which share it")
            owner[key] = c
            overrides[key] = tuple(value) if isinstance(value, list) else value
        applied[c] = {"source": name, "gains": dict(table["gains"]),
                      "training_seeds": _training_seeds(tuning, name)}
    try:
        return with_values(sc, overrides), applied
    except ScenarioError as exc:
        raise ScenarioError(f"--gains {source}: {name} does not fit {sc.name}: {exc}") from None


def _training_seeds(tuning: Dict[str, Any], name: str) -> List[int]:
    try:
        return flight_seeds(int(tuning["seed"]), TRAINING, int(tuning["runs"]))
    except (KeyError, TypeError, ValueError):
        raise ScenarioError(f"{name}: [tuning] must give the seed and runs of the tuning") \
            from None
