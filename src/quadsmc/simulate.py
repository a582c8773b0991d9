"""`simulate(scenario, controller)`: one run of the core, returned as NumPy arrays and dicts."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, Optional, Tuple

import numpy as np

from . import core
from ._core import ffi, lib
from .limits import check_memory
from .scenario import Scenario, ScenarioError, load_scenario
from .schema import as_number

AXES = ("x", "y", "z", "psi")
CONTROLS = ("u", "tau_theta", "tau_phi", "tau_psi")
AXIS_METRICS = ("iae", "ise", "itae", "rmse", "settling_time_2pct", "settling_time_5pct",
                "overshoot_pct", "final_error")
CONTROL_METRICS = ("effort", "total_variation", "sign_changes_per_s")
# The tracking block: 3-D and per-axis position errors, the wrapped yaw error, the saturated
# fraction of control ticks (docs/conventions.md).
TRACKING_METRICS = ("rms_position", "max_position", "rms_x", "rms_y", "rms_z", "max_x", "max_y",
                    "max_z", "rms_yaw", "max_yaw", "saturated_fraction")
SLIDING = {"ftsmc": ("s_x", "s_y", "s_psi"),
           "ntsmc": ("s_x", "s_y", "s_psi", "s_theta", "s_phi"),
           "se3": (), "pid": (),
           "sta": ("s_x", "s_y", "s_psi")}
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
        return {n: self.column(n) for n in SLIDING[self.controller]}

    @property
    def ok(self) -> bool:
        return self.failure is None


def _number(v: float) -> Optional[float]:
    v = float(v)
    return v if np.isfinite(v) else None


def metric_fields() -> Tuple[Tuple[str, Tuple[str, str]], ...]:
    """Every metric of metrics.json in its order, flattened (x.iae, ..., controls.u.effort, ...,
    tracking.rms_position, ...), with the field of the core's qs_run_metrics_result it is: the
    axes' and controls' their own, the tracking block's per-axis errors the axes' rmse and
    max_abs_error."""
    return _METRIC_FIELDS


def _tracking_field(name: str) -> Tuple[str, str]:
    axis = name[4:]
    if axis in ("x", "y", "z"):
        return (axis, "rmse" if name.startswith("rms_") else "max_abs_error")
    return ("tracking", name)


_METRIC_FIELDS = tuple(
    [(f"{a}.{k}", (a, k)) for a in AXES for k in AXIS_METRICS]
    + [(f"controls.{c}.{k}", (c, k)) for c in CONTROLS for k in CONTROL_METRICS]
    + [(f"tracking.{k}", _tracking_field(k)) for k in TRACKING_METRICS])
NEVER_SETTLED = ("settling_time_2pct", "settling_time_5pct")   # negative: never settled


def metrics_dict(summary, controller: str, scenario_name: str) -> Dict[str, Any]:
    """The metrics.json structure of one run (settling times are None when never settled, any
    value not finite is None)."""
    m = summary.metrics
    out: Dict[str, Any] = {"controller": controller, "scenario": scenario_name}
    for name, (block, key) in metric_fields():
        value = _number(getattr(getattr(m, block), key))
        if key in NEVER_SETTLED and value is not None and value < 0:
            value = None
        *parents, leaf = name.split(".")
        node = out
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = value
    return out


def metric_table(summaries, n: int) -> np.ndarray:
    """The metrics of summaries[0 .. n) (a qs_run_summary[]) as an (n, metrics) array in
    metric_fields' order: metrics_dict's values, None as NaN, read from the array's memory."""
    size = ffi.sizeof("qs_run_summary")
    memory = ffi.buffer(summaries, n * size)
    out = np.empty((n, len(_METRIC_FIELDS)))
    for j, (_, (block, key)) in enumerate(_METRIC_FIELDS):   # qs_real is double here
        offset = ffi.offsetof("qs_run_summary", "metrics", block, key)
        out[:, j] = np.ndarray((n,), np.float64, memory, offset, (size,))
        if key in NEVER_SETTLED:
            out[out[:, j] < 0, j] = np.nan
    out[~np.isfinite(out)] = np.nan
    return out


def _domain_exit(summary, scenario: Scenario) -> Optional[DomainExit]:
    if summary.status == 0:
        return None
    state = {n: float(summary.fail_state[i]) for i, n in enumerate(core.STATE_NAMES)}
    if scenario.plant.model == "rigid-body":
        state.update({f"w_{i + 1}": float(summary.fail_rotor_speed[i])
                      for i in range(len(scenario.vehicle.rotor_pos))})
    return DomainExit(core.STATUS_CAUSES.get(summary.status, f"status {summary.status}"),
                      float(summary.fail_time), state)


def flight_metrics(summary, controller: str, scenario: Scenario) -> Dict[str, Any]:
    """metrics.json of one flight: metrics_dict, then how the flight ended (docs/conventions.md):
    `status` ("ok" or "domain_exit"), `cause`, `time` and `state` of a domain exit (null when
    ok), `partial` and `flown_s` (the seconds flown); per axis `settled_2pct` and `settled_5pct`,
    whether the band was entered and then held for SETTLING_HOLD_S before the end. A flight that
    left the domain never settled: its settling times are null, its other metrics are over the
    span flown."""
    out = metrics_dict(summary, controller, scenario.name)
    failure = _domain_exit(summary, scenario)
    plant_step = 1 / scenario.sim.control_rate_hz / scenario.sim.substeps  # h of the core's loop
    flown = failure.time if failure is not None else float(summary.n_steps) * plant_step
    head = {"controller": controller, "scenario": scenario.name,
            "status": "ok" if failure is None else "domain_exit",
            "cause": None if failure is None else failure.cause,
            "time": None if failure is None else failure.time,
            "state": None if failure is None else {k: _number(v)
                                                   for k, v in failure.state.items()},
            "partial": failure is not None, "flown_s": flown}
    for axis in AXES:
        entry = out[axis]
        for pct in ("2pct", "5pct"):
            if failure is not None:
                entry[f"settling_time_{pct}"] = None
            entry[f"settled_{pct}"] = settled_and_held(entry[f"settling_time_{pct}"], flown)
    return {**head, **out}


def check_controller(controller: Any) -> str:
    if not isinstance(controller, str) or controller not in core.CONTROLLERS:
        raise ScenarioError(f"controller = {controller!r}: must be one of "
                            + ", ".join(repr(c) for c in core.CONTROLLERS))
    return str(controller)


def check_record_every(record_every: Any) -> int:
    value = as_number(record_every)
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if not isinstance(value, int) or value < 0:
        raise ScenarioError(f"record_every = {record_every!r}: must be an integer >= 0 (keep "
                            "every n-th plant step; 0: metrics only)")
    return value


def record_count(c_scenario, record_every: int) -> int:
    """How many records a flight keeps (the core's qs_record_count; 0 for metrics only)."""
    if record_every == 0:
        return 0
    return int(lib.qs_record_count(ffi.addressof(c_scenario.sim), record_every))


RECORD_REMEDY = ("record fewer steps (record_every = N keeps every N-th plant step; 0 keeps "
                 "metrics only, which are computed at every step either way) or fly a shorter "
                 "sim.duration")


def _prepare(scenario: Any, controller: Any, record_every: Any, remedy: str):
    """The validated request: (Scenario, controller, record_every, qs_scenario*, records)."""
    scenario = load_scenario(scenario)
    controller = check_controller(controller)
    record_every = check_record_every(record_every)
    c_scenario = core.to_c(scenario, controller)
    records = record_count(c_scenario, record_every)
    check_memory(records * lib.QS_NRECORD * ffi.sizeof("qs_real"),
                 f"keeping {records} records of {scenario.name!r}", remedy)
    return scenario, controller, record_every, c_scenario, records


def check_request(scenario: Any, controller: Any = "ftsmc", record_every: Any = 1,
                  remedy: str = RECORD_REMEDY) -> int:
    """What simulate() checks before it allocates anything, without flying: a ScenarioError
    naming the cause, or the number of records the flight will keep."""
    return _prepare(scenario, controller, record_every, remedy)[4]


def simulate(scenario: "Scenario | str" = "paper", controller: str = "ftsmc",
             record_every: int = 1, remedy: str = RECORD_REMEDY) -> Result:
    """Simulate one flight. `record_every` keeps every n-th plant step (0: metrics only; the
    metrics use every step either way). Whatever built `scenario` (a preset name, a path, TOML
    text, a Scenario from load_scenario or from Scenario.replace), it is validated here, and a
    flight whose records (qs_record_count x QS_NRECORD x 8 bytes) would take more than half the
    memory available is refused before anything is allocated: both raise a ScenarioError naming
    the cause (`remedy` says what to do about memory). A run that leaves the model's domain
    stops there; `Result.failure` says where and why."""
    scenario, controller, record_every, c_scenario, _ = _prepare(scenario, controller,
                                                                 record_every, remedy)
    records, summary = core.run(c_scenario, record_every)
    return Result(scenario=scenario, controller=controller, records=records,
                  metrics=flight_metrics(summary, controller, scenario),
                  failure=_domain_exit(summary, scenario))


__all__ = ["simulate", "check_request", "Result", "DomainExit", "flight_metrics",
           "settled_and_held", "SETTLING_HOLD_S"]
