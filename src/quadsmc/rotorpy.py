"""quadsmc's controllers inside RotorPy: a RotorPy controller object that runs any quadsmc
controller through the C core.

    from rotorpy.vehicles.crazyflie_params import quad_params
    from quadsmc.rotorpy import QuadsmcController
    controller = QuadsmcController(quad_params, controller="ftsmc")
    # use it wherever RotorPy takes a controller, e.g. Environment(..., controller=controller)
    # with Multirotor(quad_params, control_abstraction="cmd_motor_speeds")

`update(t, state, flat_output)` takes RotorPy's state (x, v, q as (i, j, k, w), w) and flat
outputs and returns RotorPy's control dictionary: `cmd_motor_speeds` (through quadsmc's mixer,
`mixer.saturation` of the scenario), `cmd_motor_thrusts`, `cmd_thrust` and `cmd_moment` (for
`cmd_ctbm`), and `cmd_q`, which RotorPy's post-processing reads: quadsmc's controllers command a
thrust and a moment, not an attitude, so it holds the measured attitude. The gains and every
other controller setting come from a quadsmc scenario (default: the paper's Table 1 gains with the
SE(3) defaults), and the vehicle model from the RotorPy parameter dictionary. RotorPy is an
optional dependency: `pip install "quadsmc[rotorpy]"`.
"""
from __future__ import annotations

from typing import Any, Dict, Mapping, Optional

import numpy as np

from . import core
from ._core import ffi, lib
from .scenario import Scenario, ScenarioError, load_scenario

# RotorPy's quad_params keys that quadsmc's [vehicle] takes as they are.
_SCALAR_KEYS = ("mass", "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz", "c_Dx", "c_Dy", "c_Dz",
                "k_eta", "k_m", "k_d", "k_z", "k_h", "k_flap", "tau_m", "rotor_speed_min",
                "rotor_speed_max", "kp_att", "kd_att")


def vehicle_overrides(quad_params: Mapping[str, Any]) -> Dict[str, Any]:
    """A RotorPy parameter dictionary as quadsmc `vehicle.*` overrides."""
    out: Dict[str, Any] = {}
    for key in _SCALAR_KEYS:
        if key in quad_params:
            out[f"vehicle.{key}"] = float(quad_params[key])
    if "rotor_pos" in quad_params:
        rotors = quad_params["rotor_pos"]
        positions = [rotors[k] for k in rotors] if isinstance(rotors, Mapping) else list(rotors)
        out["vehicle.rotor_pos"] = [[float(c) for c in p] for p in positions]
    if "rotor_directions" in quad_params:
        out["vehicle.rotor_directions"] = [float(d) for d in quad_params["rotor_directions"]]
    missing = [k for k in ("mass", "Ixx", "Iyy", "Izz", "k_eta", "k_m", "rotor_pos",
                           "rotor_directions", "tau_m", "rotor_speed_max")
               if k not in quad_params]
    if missing:
        raise ScenarioError("quad_params: missing " + ", ".join(missing)
                            + " (a RotorPy vehicle parameter dictionary is expected)")
    return out


class QuadsmcController:
    """A RotorPy controller running the quadsmc controller `controller` (ftsmc, ntsmc, se3, ...)
    on the vehicle described by `quad_params`. `scenario` (a preset name, a TOML path or a
    Scenario) supplies the gains and settings, `overrides` dotted keys on top (as `--set`).
    `rate_hz` is the rate RotorPy calls update at: the controllers that integrate (the NTSMC's
    command filter) take their step from the times they are called at, and this rate for the
    first call."""

    def __init__(self, quad_params: Mapping[str, Any], controller: str = "se3",
                 scenario: "str | Scenario" = "paper-nominal",
                 overrides: Optional[Mapping[str, Any]] = None, rate_hz: float = 100.0) -> None:
        if controller not in core.CONTROLLERS:
            raise ScenarioError(f"controller {controller!r}: must be one of "
                                + ", ".join(core.CONTROLLERS))
        if not (np.isfinite(rate_hz) and rate_hz > 0):
            raise ScenarioError(f"rate_hz = {rate_hz!r}: must be a rate in Hz > 0")
        # the controller is designed for the RotorPy vehicle: what the scenario derives from its
        # vehicle (the model, the vehicle-dependent gains) resolves anew from this one
        base = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
        keys = {"plant.model": "rigid-body", **vehicle_overrides(quad_params), "plant.g": 9.81,
                **dict(overrides or {})}
        self.scenario = load_scenario(base, keys)
        if controller == "ftsmc" and self.scenario.ftsmc.acceleration == "measured":
            raise ScenarioError('ftsmc.acceleration = "measured": needs the accelerometer\'s '
                                "specific force, which RotorPy's controller state does not carry; "
                                'use "observer" (or "nominal") here')
        self.controller = controller
        self.n_rotors = len(self.scenario.vehicle.rotor_pos)
        self._c = core.to_c(self.scenario, controller)   # owns the params, mixer and reference
        self._params = ffi.addressof(self._c.controller)
        self._vehicle = ffi.addressof(self._c.vehicle)
        self._memory = ffi.new("qs_controller_memory *")
        lib.qs_controller_reset(self._memory)
        self._state = ffi.new("qs_real[]", lib.QS_RB_MAX_STATE)
        self._measurement = ffi.new("qs_measurement *")
        self._setpoint = ffi.new("qs_setpoint *")
        self._command = ffi.new("qs_command *")
        self._moment = ffi.new("qs_real[3]")
        self._speeds = ffi.new("qs_real[8]")
        self._dt = 1.0 / rate_hz
        self._t_last: Optional[float] = None

    def _fill_setpoint(self, flat: Mapping[str, Any]) -> None:
        sp = self._setpoint
        zero = np.zeros(3)
        sp.position = [float(v) for v in flat["x"]]
        sp.velocity = [float(v) for v in flat.get("x_dot", zero)]
        sp.acceleration = [float(v) for v in flat.get("x_ddot", zero)]
        sp.jerk = [float(v) for v in flat.get("x_dddot", zero)]
        sp.snap = [float(v) for v in flat.get("x_ddddot", zero)]
        sp.yaw = float(flat.get("yaw", 0.0))
        sp.yaw_rate = float(flat.get("yaw_dot", 0.0))
        sp.yaw_acceleration = float(flat.get("yaw_ddot", 0.0))

    def update(self, t: float, state: Mapping[str, Any], flat_output: Mapping[str, Any]
               ) -> Dict[str, Any]:
        """RotorPy's controller interface: the control dictionary for the state at time t."""
        s = self._state
        s[0:3] = [float(v) for v in state["x"]]
        s[3:6] = [float(v) for v in state["v"]]
        q = np.asarray(state["q"], dtype=float)
        s[6:10] = (q / np.linalg.norm(q)).tolist()
        s[10:13] = [float(v) for v in state["w"]]
        speeds = state.get("rotor_speeds", np.zeros(self.n_rotors))
        s[13:13 + self.n_rotors] = [float(v) for v in speeds]
        lib.qs_rigid_body_measure(self._vehicle, s, self._measurement)
        self._fill_setpoint(flat_output)
        dt = self._dt if self._t_last is None or t <= self._t_last else t - self._t_last
        self._t_last = float(t)
        status = lib.qs_controller_update(self._params, self._memory, float(t), dt,
                                          self._measurement, self._setpoint, self._command,
                                          ffi.NULL)
        if status != lib.QS_OK:
            raise RuntimeError(f"quadsmc {self.controller} at t = {t:.6g} s: "
                               + core.STATUS_CAUSES.get(status, f"status {status}"))
        lib.qs_command_to_rotor_speeds(self._params, self._measurement, self._command,
                                       self._moment, self._speeds)
        motor_speeds = np.array(ffi.unpack(self._speeds, self.n_rotors))
        k_eta = self.scenario.model.k_eta
        return {"cmd_motor_speeds": motor_speeds,
                "cmd_motor_thrusts": k_eta * motor_speeds ** 2,
                "cmd_thrust": float(self._command.thrust),
                "cmd_moment": np.array(ffi.unpack(self._moment, 3)),
                "cmd_q": q / np.linalg.norm(q)}


__all__ = ["QuadsmcController", "vehicle_overrides"]
