"""The bridge to the C core: a validated Scenario becomes a qs_scenario struct, and records come
back as NumPy arrays without copies. Python computes nothing here that the core computes."""
from __future__ import annotations

from typing import Tuple

import numpy as np

from ._core import ffi, lib
from .params import Disturbances, Ntsmc, Turbulence, Wind
from .scenario import Scenario, ScenarioError

STANDARDS = {"mil-f-8785c": lib.QS_MIL_F_8785C, "mil-hdbk-1797": lib.QS_MIL_HDBK_1797}

CONTROLLERS = {"ftsmc": lib.QS_CONTROLLER_FTSMC, "ntsmc": lib.QS_CONTROLLER_NTSMC}

STATE_NAMES = ("x", "y", "z", "theta", "phi", "psi",
               "x_dot", "y_dot", "z_dot", "theta_dot", "phi_dot", "psi_dot")
INPUT_NAMES = ("u", "tau_theta", "tau_phi", "tau_psi")
DIAG_NAMES = ("s_x", "s_y", "s_psi", "s_theta", "s_phi", "e_x", "e_y", "theta_d", "phi_d",
              "r", "r_dot", "r_ddot")
WIND_NAMES = ("wind_x", "wind_y", "wind_z")
RECORD_COLUMNS = ("t",) + STATE_NAMES + INPUT_NAMES + DIAG_NAMES + WIND_NAMES
assert len(RECORD_COLUMNS) == lib.QS_NRECORD

STATUS_CAUSES = {
    lib.QS_DOMAIN_TILT: "|theta| or |phi| reached pi/2",
    lib.QS_DOMAIN_THRUST: "g + r reached 0 (eq. 2 has no positive thrust)",
    lib.QS_DOMAIN_NONFINITE: "a state or an input is not finite",
}

_DISTURBANCE_MODELS = {"unknown": lib.QS_DISTURBANCE_UNKNOWN,
                       "feedforward": lib.QS_DISTURBANCE_FEEDFORWARD,
                       "printed": lib.QS_DISTURBANCE_PRINTED}


def _fill_sinusoids(c, d: Disturbances) -> None:
    for i, name in enumerate(Disturbances.CHANNELS):
        s = getattr(d, name)
        c.amplitude[i], c.omega[i], c.phase[i] = s.amplitude, s.omega, s.phase


def _fill_ntsmc(c, n: Ntsmc) -> None:
    for loop in Ntsmc.LOOPS:
        target = getattr(c, loop)
        target.p = getattr(n, f"p_{loop}")
        target.q = getattr(n, f"q_{loop}")
        target.beta = getattr(n, f"beta_{loop}")
        target.eta = getattr(n, f"eta_{loop}")
        target.l_g = getattr(n, f"l_g{loop}")
    c.lg_mode = lib.QS_LG_DISTURBANCE if n.l_g_mode == "disturbance" else lib.QS_LG_BOUND
    c.disturbance_model = _DISTURBANCE_MODELS[n.disturbance]
    c.command_filter_omega = n.command_filter_omega
    c.boundary_layer = n.boundary_layer


def _fill_ftsmc(c, f) -> None:
    for axis in ("x", "y"):
        ch = getattr(c, axis)
        ch.k = getattr(f, f"k_{axis}")
        ch.beta = getattr(f, f"beta_{axis}")
        for i in (1, 2, 3, 4):
            setattr(ch, f"k{i}", getattr(f, f"k_{i}{axis}"))
        ch.alpha = getattr(f, f"alpha_{axis}")
        ch.gamma = getattr(f, f"gamma_{axis}")
    c.k4_on_position = int(f.reaching_linear_term == "position")
    c.disturbance_model = _DISTURBANCE_MODELS[f.disturbance]
    c.pitch_printed_form = int(f.pitch_law == "printed")
    c.x_sign_printed = int(f.x_sign == "printed")


def dryden_params(turbulence: Turbulence):
    """The qs_dryden_params of a [wind.turbulence] table: from the low-altitude model of the
    core (qs_dryden_params_low_altitude) or as given."""
    p = ffi.new("qs_dryden_params *")
    lib.qs_dryden_params_default(p)
    p.standard = STANDARDS[turbulence.standard]
    if turbulence.parameters == "altitude":
        status = lib.qs_dryden_params_low_altitude(p.standard, turbulence.altitude,
                                                   turbulence.w20, p)
        if status != lib.QS_DRYDEN_OK:
            raise ScenarioError(f"wind.turbulence.altitude = {turbulence.altitude!r}: outside "
                                "the Dryden intensity model (0 to 24384 m)")
    else:
        p.sigma_u, p.sigma_v, p.sigma_w = turbulence.sigma_u, turbulence.sigma_v, turbulence.sigma_w
        p.L_u, p.L_v, p.L_w = turbulence.L_u, turbulence.L_v, turbulence.L_w
    p.span_b = turbulence.span
    p.enable_rates = int(turbulence.rates)
    p.v_min = turbulence.v_min
    return p


def _fill_wind(c, w: Wind) -> None:
    c.mean_speed, c.mean_heading = w.mean_speed, w.mean_heading
    t = w.turbulence
    c.turbulence = int(t.enabled)
    c.dryden = dryden_params(t)[0]
    c.airspeed_fixed = int(t.airspeed_rule == "fixed")
    c.airspeed = t.airspeed
    c.airspeed_tolerance = t.airspeed_tolerance
    c.update_hz = t.update_hz
    g = w.gust
    c.gust.t_start, c.gust.duration = g.t_start, g.duration
    c.gust.amplitude = [g.amplitude_x, g.amplitude_y, g.amplitude_z]


def to_c(scenario: Scenario, controller: str):
    """A freshly allocated qs_scenario* for one controller."""
    if controller not in CONTROLLERS:
        raise ValueError(f"controller {controller!r}: must be one of " + ", ".join(CONTROLLERS))
    c = ffi.new("qs_scenario *")
    plant = scenario.plant
    c.plant.m, c.plant.g = plant.m, plant.g
    c.plant.d_xy, c.plant.d_z, c.plant.cd_area = plant.d_xy, plant.d_z, plant.cd_area
    c.plant.air_density = plant.air_density
    _fill_sinusoids(c.disturbance, scenario.disturbance)
    _fill_wind(c.wind, scenario.wind)
    c.noise.std = scenario.noise.std_vector()
    c.noise.bias = scenario.noise.bias_vector()
    c.seed = scenario.sim.seed
    ctl = c.controller
    ctl.kind = CONTROLLERS[controller]
    ctl.plant = c.plant
    ctl.plant.m, ctl.plant.g = scenario.model.m, scenario.model.g
    ctl.altitude.k_z1, ctl.altitude.k_z2 = scenario.altitude.k_z1, scenario.altitude.k_z2
    ctl.yaw.k_psi, ctl.yaw.beta_psi = scenario.yaw.k_psi, scenario.yaw.beta_psi
    ctl.yaw.literal = int(scenario.yaw.law == "literal")
    _fill_ftsmc(ctl.ftsmc, scenario.ftsmc)
    _fill_ntsmc(ctl.ntsmc, scenario.ntsmc)
    ref = scenario.reference
    ctl.reference.x_d, ctl.reference.y_d = ref.x_d, ref.y_d
    ctl.reference.z_d, ctl.reference.psi_d = ref.z_d, ref.psi_d
    _fill_sinusoids(ctl.disturbance, scenario.disturbance)
    c.sim.state0 = scenario.initial.vector()
    c.sim.duration = scenario.sim.duration
    c.sim.control_rate_hz = scenario.sim.control_rate_hz
    c.sim.substeps = scenario.sim.substeps
    return c


def run(c_scenario, record_every: int = 1) -> Tuple[np.ndarray, object]:
    """Run the core: (records as an (n, QS_NRECORD) float array, qs_run_summary*)."""
    summary = ffi.new("qs_run_summary *")
    if record_every:
        capacity = lib.qs_record_count(ffi.addressof(c_scenario.sim), record_every)
        buffer = np.empty((max(capacity, 1), lib.QS_NRECORD), dtype=np.float64)
        pointer = ffi.cast("qs_record *", ffi.from_buffer(buffer))
    else:
        capacity, buffer, pointer = 0, np.empty((0, lib.QS_NRECORD)), ffi.NULL
    status = lib.qs_simulate(c_scenario, pointer, capacity, record_every, summary)
    if status in (lib.QS_ERROR_CAPACITY, lib.QS_ERROR_CONFIG):
        raise RuntimeError(f"core refused the run (status {status}); the scenario passed "
                           "validation, so this is a bug")
    return buffer[: summary.n_records], summary
