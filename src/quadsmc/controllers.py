"""The controllers quadsmc flies, by the names the CLI, scenarios and Monte Carlo take (the core's
dispatch is native/src/flight/controller.c; quadsmc.core maps each name to its kind)."""
from __future__ import annotations

CONTROLLER_NAMES = ("ftsmc", "ntsmc", "se3", "pid", "sta")
CONTROLLER_LABELS = {"ftsmc": "FTSMC", "ntsmc": "NTSMC", "se3": "SE(3)",
                     "pid": "PID (PX4)", "sta": "super-twisting"}
