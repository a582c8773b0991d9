"""`simulate(scenario, controller)`: one run of the core, returned as NumPy arrays and dicts."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, Optional

import numpy as np

from . import core
from .scenario import Scenario, load_scenario

AXES = ("x", "y", "z", "psi")
CONTROLS = ("u", "tau_theta", "tau_phi", "tau_psi")
AXIS_METRICS = ("iae", "ise", "itae", "rmse", "settling_time_2pct", "settling_time_5pct",
                "overshoot_pct", "final_error")
CONTROL_METRICS = ("effort", "total_variation", "sign_changes_per_s")
SETTLING_HOLD_S = 1.0  # s: a settling time counts only when the band was then held this long


def settled_and_held(settling_time: Optional[float], t_end: float,
                     hold: float = SETTLING_HOLD_S) -> bool:
    """Whether an axis settled for good: its settling time (the standard definition: the first
    sample after the last one outside the band; None when never) is at least `hold` seconds before
    the end of the flight t_end, so the band was held that long (docs/conventions.md)."""
    return settling_time is not None and settling_time <= t_end - hold


@dataclass(frozen=True)
class DomainExit:
    """Where and why a run left the model's domain."""
    cause: str
    time: float
    state: Dict[str, float]

    def message(self) -> str:
        state = ", ".join(f"{k}={v:.6g}" for k, v in self.state.items())
        return f"left the model's domain at t = {self.time:.6g} s: {self.cause}; state: {state}"


@dataclass(frozen=True)
class Result:
    """One simulated flight. Arrays share the first axis (samples); `columns` names the columns
    of `records` (t, states, inputs, sliding variables and other controller diagnostics)."""
    scenario: Scenario
    controller: str
    records: np.ndarray
    metrics: Dict[str, Any]
    failure: Optional[DomainExit] = None
    columns: tuple = field(default=core.RECORD_COLUMNS)

    def column(self, name: str) -> np.ndarray:
        return self.records[:, self.columns.index(name)]

    @property
    def t(self) -> np.ndarray:
        return self.records[:, 0]

    @property
    def states(self) -> np.ndarray:
        return self.records[:, 1:13]

    @property
    def inputs(self) -> np.ndarray:
        return self.records[:, 13:17]

    @property
    def sliding(self) -> Dict[str, np.ndarray]:
        """The sliding variables the controller used (FTSMC: s_x, s_y, s_psi; NTSMC adds the
        inner-loop surfaces s_theta, s_phi)."""
        names = ("s_x", "s_y", "s_psi") + (("s_theta", "s_phi") if self.controller == "ntsmc"
                                           else ())
        return {n: self.column(n) for n in names}

    @property
    def ok(self) -> bool:
        return self.failure is None


def _number(v: float) -> Optional[float]:
    v = float(v)
    return v if np.isfinite(v) else None


def metrics_dict(summary, controller: str, scenario_name: str) -> Dict[str, Any]:
    """The metrics.json structure of one run (settling times are None when never settled)."""
    m = summary.metrics
    out: Dict[str, Any] = {"controller": controller, "scenario": scenario_name}
    for axis in AXES:
        a = getattr(m, axis)
        entry = {k: _number(getattr(a, k)) for k in AXIS_METRICS}
        for k in ("settling_time_2pct", "settling_time_5pct"):
            if entry[k] is not None and entry[k] < 0:
                entry[k] = None
        out[axis] = entry
    out["controls"] = {c: {k: _number(getattr(getattr(m, c), k)) for k in CONTROL_METRICS}
                       for c in CONTROLS}
    return out


def _domain_exit(summary) -> Optional[DomainExit]:
    if summary.status == 0:
        return None
    state = {n: float(summary.fail_state[i]) for i, n in enumerate(core.STATE_NAMES)}
    return DomainExit(core.STATUS_CAUSES.get(summary.status, f"status {summary.status}"),
                      float(summary.fail_time), state)


def simulate(scenario: "Scenario | str" = "paper", controller: str = "ftsmc",
             record_every: int = 1) -> Result:
    """Simulate one flight. `record_every` keeps every n-th plant step (0: metrics only).
    A run that leaves the model's domain stops there; `Result.failure` says where and why."""
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    c_scenario = core.to_c(scenario, controller)
    records, summary = core.run(c_scenario, record_every)
    return Result(scenario=scenario, controller=controller, records=records,
                  metrics=metrics_dict(summary, controller, scenario.name),
                  failure=_domain_exit(summary))


__all__ = ["simulate", "Result", "DomainExit"]
