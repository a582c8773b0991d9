"""The bridge to the C core: a validated Scenario becomes a qs_scenario struct, and records come
back as NumPy arrays without copies. Python computes nothing here that the core computes."""
from __future__ import annotations

import weakref
from typing import List, Sequence, Tuple

import numpy as np

from ._core import ffi, lib
from .controllers import CONTROLLER_NAMES
from .params import Disturbances, Ntsmc, Pid, Reference, Sta, Turbulence, Vehicle, Wind
from .scenario import Scenario, ScenarioError, reference_piecewise
from .vehicles import PX4_REFERENCE_AIRFRAME, px4_authority

_X500_AUTHORITY = px4_authority(PX4_REFERENCE_AIRFRAME)   # rad/s^2 per unit normalised torque

STANDARDS = {"mil-f-8785c": lib.QS_MIL_F_8785C, "mil-hdbk-1797": lib.QS_MIL_HDBK_1797}

CONTROLLERS = {"ftsmc": lib.QS_CONTROLLER_FTSMC, "ntsmc": lib.QS_CONTROLLER_NTSMC,
               "se3": lib.QS_CONTROLLER_SE3, "pid": lib.QS_CONTROLLER_PID,
               "sta": lib.QS_CONTROLLER_STA}
assert tuple(CONTROLLERS) == CONTROLLER_NAMES

REFERENCE_KINDS = {"setpoint": lib.QS_REFERENCE_SETPOINT, "circle": lib.QS_REFERENCE_CIRCLE,
                   "lissajous": lib.QS_REFERENCE_LISSAJOUS,
                   "sinusoids": lib.QS_REFERENCE_SINUSOIDS,
                   "polynomial": lib.QS_REFERENCE_PIECEWISE, "file": lib.QS_REFERENCE_PIECEWISE}
SATURATION_RULES = {"prioritized": lib.QS_SATURATION_PRIORITIZED, "clip": lib.QS_SATURATION_CLIP}

# What a qs_scenario points into (the piecewise polynomial of a reference), kept alive as long as
# the struct is: cdata -> the owners of the arrays.
_KEEP_ALIVE: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()

STATE_NAMES = ("x", "y", "z", "theta", "phi", "psi",
               "x_dot", "y_dot", "z_dot", "theta_dot", "phi_dot", "psi_dot")
INPUT_NAMES = ("u", "tau_theta", "tau_phi", "tau_psi")
DIAG_NAMES = ("s_x", "s_y", "s_psi", "s_theta", "s_phi", "e_x", "e_y", "theta_d", "phi_d",
              "r", "r_dot", "r_ddot")
WIND_NAMES = ("wind_x", "wind_y", "wind_z")
REFERENCE_NAMES = ("x_d", "y_d", "z_d", "psi_d")
MOMENT_NAMES = ("M_x", "M_y", "M_z")
ROTOR_NAMES = tuple(f"w_{i}" for i in range(1, lib.QS_MAX_ROTORS + 1))
QUATERNION_NAMES = ("q_i", "q_j", "q_k", "q_w")
RECORD_COLUMNS = (("t",) + STATE_NAMES + INPUT_NAMES + DIAG_NAMES + WIND_NAMES + REFERENCE_NAMES
                  + MOMENT_NAMES + ROTOR_NAMES + QUATERNION_NAMES + ("saturated",))
assert len(RECORD_COLUMNS) == lib.QS_NRECORD

STATUS_CAUSES = {
    lib.QS_DOMAIN_TILT: "|theta| or |phi| reached pi/2",
    lib.QS_DOMAIN_THRUST: "g + r reached 0 (eq. 2 has no positive thrust)",
    lib.QS_DOMAIN_NONFINITE: "a state or an input is not finite",
    lib.QS_DOMAIN_ATTITUDE: "the attitude quaternion is no longer a rotation (integration failed)",
    lib.QS_DOMAIN_ROTOR: "a rotor speed left [rotor_speed_min, rotor_speed_max]",
    lib.QS_DOMAIN_SPEED: "the vehicle is out of control (|v| > 100 m/s or |w| > 100 rad/s)",
}

SWITCHING_KINDS = {"sgn": lib.QS_SWITCH_SGN, "sat": lib.QS_SWITCH_SAT, "tanh": lib.QS_SWITCH_TANH}
FTSMC_ACCELERATIONS = {"nominal": lib.QS_ACCELERATION_NOMINAL,
                       "measured": lib.QS_ACCELERATION_MEASURED,
                       "observer": lib.QS_ACCELERATION_OBSERVER}

_DISTURBANCE_MODELS = {"unknown": lib.QS_DISTURBANCE_UNKNOWN,
                       "feedforward": lib.QS_DISTURBANCE_FEEDFORWARD,
                       "printed": lib.QS_DISTURBANCE_PRINTED}


def _fill_sinusoids(c, d: Disturbances) -> None:
    for i, name in enumerate(Disturbances.CHANNELS):
        s = getattr(d, name)
        c.amplitude[i], c.omega[i], c.phase[i] = s.amplitude, s.omega, s.phase


def _fill_switching(c, kind: str, width: float) -> None:
    """A qs_switch_params: the chattering remedy of one switching term."""
    c.kind, c.width = SWITCHING_KINDS[kind], width


def _frame(frame: str, plant_model: str) -> int:
    """The design frame of the paper's horizontal channels; auto = the plant's kinematics (the
    paper's plant ignores yaw in its translational equations, the rigid body does not)."""
    if frame == "auto":
        frame = "yaw" if plant_model == "rigid-body" else "world"
    return lib.QS_FRAME_YAW if frame == "yaw" else lib.QS_FRAME_WORLD


def _fill_ntsmc(c, n: Ntsmc, plant_model: str) -> None:
    for loop in Ntsmc.LOOPS:
        target = getattr(c, loop)
        target.p = getattr(n, f"p_{loop}")
        target.q = getattr(n, f"q_{loop}")
        target.beta = getattr(n, f"beta_{loop}")
        target.eta = getattr(n, f"eta_{loop}")
        target.l_g = getattr(n, f"l_g{loop}")
        if loop in ("x", "y") and n.boundary_layer > 0:   # the old key: sat on the outer loops
            _fill_switching(target.switching, "sat", n.boundary_layer)
        else:
            _fill_switching(target.switching, getattr(n, f"switching_{loop}"),
                            getattr(n, f"width_{loop}"))
    c.lg_mode = lib.QS_LG_DISTURBANCE if n.l_g_mode == "disturbance" else lib.QS_LG_BOUND
    c.disturbance_model = _DISTURBANCE_MODELS[n.disturbance]
    c.command_filter_omega = n.command_filter_omega
    c.frame = _frame(n.frame, plant_model)


def _fill_ftsmc(c, f, plant_model: str) -> None:
    for axis in ("x", "y"):
        ch = getattr(c, axis)
        ch.k = getattr(f, f"k_{axis}")
        ch.beta = getattr(f, f"beta_{axis}")
        for i in (1, 2, 3, 4):
            setattr(ch, f"k{i}", getattr(f, f"k_{i}{axis}"))
        ch.alpha = getattr(f, f"alpha_{axis}")
        ch.gamma = getattr(f, f"gamma_{axis}")
        _fill_switching(ch.switching, getattr(f, f"switching_{axis}"), getattr(f, f"width_{axis}"))
    c.k4_on_position = int(f.reaching_linear_term == "position")
    c.disturbance_model = _DISTURBANCE_MODELS[f.disturbance]
    c.pitch_printed_form = int(f.pitch_law == "printed")
    c.x_sign_printed = int(f.x_sign == "printed")
    c.frame = _frame(f.frame, plant_model)
    c.acceleration = FTSMC_ACCELERATIONS[f.acceleration]
    c.observer_bandwidth = f.observer_bandwidth


def _fill_pid(c, p: Pid) -> None:
    """The qs_pid_params of a [pid] table: PX4's gains carried to the vehicle by the time scale
    c (a gain of dimension 1/s^k times c^k), the rate gains and the rate integrator limits from
    PX4's normalised torque to angular acceleration with the authority of PX4's reference
    airframe (vehicles.px4_authority; docs/controllers.md)."""
    k, authority = p.time_scale, _X500_AUTHORITY
    c.position_p = [g * k for g in p.position_p]
    c.velocity_p = [g * k for g in p.velocity_p]
    c.velocity_i = [g * k * k for g in p.velocity_i]
    c.velocity_d = list(p.velocity_d)
    c.velocity_i_limit = list(p.velocity_i_limit)
    c.attitude_p = [g * k for g in p.attitude_p]
    c.rate_max = [r * k for r in p.rate_max]
    c.rate_p = [g * a * k for g, a in zip(p.rate_p, authority)]
    c.rate_i = [g * a * k * k for g, a in zip(p.rate_i, authority)]
    c.rate_d = [g * a for g, a in zip(p.rate_d, authority)]
    c.rate_i_limit = [g * a * k * k for g, a in zip(p.rate_i_limit, authority)]
    c.velocity_d_cutoff_hz, c.rate_d_cutoff_hz = p.velocity_d_cutoff * k, p.rate_d_cutoff * k
    c.acceleration_decouple, c.anti_windup = int(p.acceleration_decouple), int(p.anti_windup)
    c.tilt_max, c.yaw_weight = p.tilt_max, p.yaw_weight
    c.thrust_min, c.thrust_max, c.thrust_xy_margin = p.thrust_min, p.thrust_max, \
        p.thrust_xy_margin


SWITCHING_KINDS = {"sgn": lib.QS_SWITCH_SGN, "sat": lib.QS_SWITCH_SAT, "tanh": lib.QS_SWITCH_TANH}


def _fill_sta(c, sta: Sta) -> None:
    for name in Sta.LOOPS:
        loop = getattr(c, name)
        loop.k1, loop.k2 = sta.gains(name)
        setattr(loop, "lambda", getattr(sta, f"lambda_{name}"))   # a Python keyword
        loop.switching.kind = SWITCHING_KINDS[getattr(sta, f"switching_{name}")]
        loop.switching.width = getattr(sta, f"width_{name}")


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


def _fill_reference(c, ref: Reference) -> list:
    """The qs_reference of a [reference] table; returns what must outlive it."""
    c.kind = REFERENCE_KINDS[ref.kind]
    c.position = [ref.x_d, ref.y_d, ref.z_d]
    c.yaw = ref.psi_d
    c.center, c.radius, c.frequency = list(ref.center), list(ref.radius), list(ref.freq)
    c.amplitude, c.omega, c.phase = list(ref.amplitude), list(ref.omega), list(ref.phase)
    c.A, c.B, c.a, c.b, c.delta = ref.A, ref.B, ref.a, ref.b, ref.delta
    c.x_offset, c.y_offset, c.height = ref.x_offset, ref.y_offset, ref.height
    if ref.kind not in ("polynomial", "file"):
        return []
    owner = reference_piecewise(ref).to_c(ffi)
    c.n_segments, c.degree = owner.reference.n_segments, owner.reference.degree
    c.breaks, c.coefficients = owner.reference.breaks, owner.reference.coefficients
    return [owner]


def _fill_vehicle(c, v: Vehicle, g: float) -> None:
    """The qs_rigid_body_params of a [vehicle] table, checked and completed by the core."""
    c.mass, c.g = v.mass, g
    c.inertia = [v.Ixx, v.Ixy, v.Ixz, v.Ixy, v.Iyy, v.Iyz, v.Ixz, v.Iyz, v.Izz]
    c.rotors.n_rotors = len(v.rotor_pos)
    for i, (r, d) in enumerate(zip(v.rotor_pos, v.rotor_directions)):
        c.rotors.position[i] = list(r)
        c.rotors.direction[i] = d
    c.k_eta, c.k_m, c.k_d, c.k_z, c.k_h, c.k_flap = v.k_eta, v.k_m, v.k_d, v.k_z, v.k_h, v.k_flap
    c.c_d = [v.c_Dx, v.c_Dy, v.c_Dz]
    c.tau_m = v.tau_m
    c.rotor_speed_min, c.rotor_speed_max = v.rotor_speed_min, v.rotor_speed_max
    c.aero = int(v.aero)
    if lib.qs_rigid_body_init(ffi.addressof(c)) != 0:
        raise ScenarioError("[vehicle]: the core refuses these parameters (mass, k_eta, k_m, "
                            "tau_m, inertia, rotor speeds or layout out of range)")


def _fill_rigid_body(c, scenario: Scenario) -> None:
    """The rigid body, the controller's model of it and its mixer, and the initial rotor speeds."""
    v, m = scenario.vehicle, scenario.model
    c.plant_model = lib.QS_PLANT_RIGID_BODY
    _fill_vehicle(c.vehicle, v, scenario.plant.g)
    model = c.controller.model
    model.inertia = [m.Ixx, v.Ixy, v.Ixz, v.Ixy, m.Iyy, v.Iyz, v.Ixz, v.Iyz, m.Izz]
    if lib.qs_mixer_init(ffi.addressof(c.controller.mixer), ffi.addressof(c.vehicle.rotors),
                         m.k_eta, m.k_m, v.rotor_speed_min, v.rotor_speed_max,
                         SATURATION_RULES[scenario.mixer.saturation]) != 0:
        raise ScenarioError("[vehicle]: the rotor layout has no mixer (the allocation matrix "
                            "has no right inverse)")
    if scenario.initial.rotor_speeds:
        c.sim.rotor_speed0 = list(scenario.initial.rotor_speeds)
    else:
        lib.qs_rigid_body_hover_speeds(ffi.addressof(c.vehicle), c.sim.rotor_speed0)


def to_c(scenario: Scenario, controller: str):
    """A freshly allocated qs_scenario* for one controller."""
    if controller not in CONTROLLERS:
        raise ValueError(f"controller {controller!r}: must be one of " + ", ".join(CONTROLLERS))
    c = ffi.new("qs_scenario *")
    c.plant_model = lib.QS_PLANT_PAPER
    plant = scenario.plant
    c.plant.m, c.plant.g = plant.m, plant.g
    c.plant.d_xy, c.plant.d_z, c.plant.cd_area = plant.d_xy, plant.d_z, plant.cd_area
    c.plant.air_density = plant.air_density
    _fill_sinusoids(c.disturbance, scenario.disturbance)
    _fill_wind(c.wind, scenario.wind)
    c.noise.std = scenario.noise.std_vector()
    c.noise.bias = scenario.noise.bias_vector()
    c.noise.accel_std, c.noise.accel_bias = list(scenario.noise.accel_std), \
        list(scenario.noise.accel_bias)
    c.seed = scenario.sim.seed
    ctl = c.controller
    ctl.kind = CONTROLLERS[controller]
    ctl.model.mass, ctl.model.g = scenario.model.m, scenario.model.g
    ctl.model.inertia = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    ctl.altitude.k_z1, ctl.altitude.k_z2 = scenario.altitude.k_z1, scenario.altitude.k_z2
    ctl.yaw.k_psi, ctl.yaw.beta_psi = scenario.yaw.k_psi, scenario.yaw.beta_psi
    ctl.yaw.literal = int(scenario.yaw.law == "literal")
    _fill_switching(ctl.yaw.switching, scenario.yaw.switching, scenario.yaw.width)
    _fill_ftsmc(ctl.ftsmc, scenario.ftsmc, scenario.plant.model)
    _fill_ntsmc(ctl.ntsmc, scenario.ntsmc, scenario.plant.model)
    ctl.wants_specific_force = int(controller == "ftsmc"
                                   and scenario.ftsmc.acceleration == "measured")
    se3 = scenario.se3
    ctl.se3.kp_position, ctl.se3.kd_position = list(se3.kp_position), list(se3.kd_position)
    ctl.se3.kp_attitude, ctl.se3.kd_attitude = se3.kp_attitude, se3.kd_attitude
    _fill_sta(ctl.sta, scenario.sta)
    _fill_sinusoids(ctl.disturbance, scenario.disturbance)
    keep = _fill_reference(c.reference, scenario.reference)
    c.sim.state0 = scenario.initial.vector()
    c.sim.duration = scenario.sim.duration
    c.sim.control_rate_hz = scenario.sim.control_rate_hz
    c.sim.substeps = scenario.sim.substeps
    if scenario.plant.model == "rigid-body":
        _fill_rigid_body(c, scenario)
    _fill_pid(ctl.pid, scenario.pid)
    if keep:
        _KEEP_ALIVE[c] = keep
    return c


def to_c_array(scenarios: Sequence[Scenario], controller: str):
    """A qs_scenario[] of one controller over many scenarios (for qs_batch_run), with what its
    entries point into kept alive as long as the array."""
    array = ffi.new("qs_scenario[]", len(scenarios))
    keep: List[object] = []
    for i, sc in enumerate(scenarios):
        one = to_c(sc, controller)
        array[i] = one[0]
        keep.extend(_KEEP_ALIVE.get(one, ()))
    if keep:
        _KEEP_ALIVE[array] = keep
    return array


def seeded_array(scenario: Scenario, controller: str, seeds: Sequence[int]):
    """A qs_scenario[] of one controller: the scenario once per seed, sim.seed replaced, as
    to_c_array gives it for the scenario with each seed, at the cost of one conversion."""
    one = to_c(scenario, controller)
    array = ffi.new("qs_scenario[]", len(seeds))
    for i, seed in enumerate(seeds):
        array[i] = one[0]
        array[i].seed = seed
    if one in _KEEP_ALIVE:
        _KEEP_ALIVE[array] = list(_KEEP_ALIVE[one])
    return array


def reference_samples(scenario: Scenario, t: np.ndarray) -> np.ndarray:
    """The scenario's reference (x_d, y_d, z_d, psi_d) at the times t, as the core evaluates it:
    an (n, 4) array."""
    c = ffi.new("qs_reference *")
    keep = _fill_reference(c[0], scenario.reference)   # noqa: F841 (what c points into)
    setpoint = ffi.new("qs_setpoint *")
    out = np.empty((len(t), 4))
    for k, tk in enumerate(np.asarray(t, dtype=float)):
        lib.qs_reference_eval(c, float(tk), setpoint)
        out[k, :3] = ffi.unpack(setpoint.position, 3)
        out[k, 3] = setpoint.yaw
    return out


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
