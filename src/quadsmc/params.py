"""Frozen parameter sets of a scenario, SI units, radians. Defaults are Table 1 of the paper
(Olguin-Roque et al. 2023) and, where Table 1 is silent, the choices stated in docs/paper-notes.md.

Field names are the TOML keys (`ftsmc.k_1y`, `plant.m`, ...). A table that has a `VARIANTS`
mapping also accepts the key `variant`, shorthand for a set of its keys (given keys override it).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, ClassVar, Dict

from .schema import (choice, finite, flag, nonnegative, param, points, positive, real_list, text,
                     vector)
from .vehicles import VEHICLE_NAMES, VEHICLES


def table(cls: type) -> Any:
    """A field holding a nested table (a sub-dataclass)."""
    return dataclasses.field(default_factory=cls, metadata={"table": cls})


@dataclass(frozen=True)
class Plant:
    """The plant: eq. (1), mass placed as in Lozano (2010) (`model = "paper"`), or the rigid-body
    multirotor of RotorPy 3.0.0 (`"rigid-body"`, parameters in [vehicle], docs/vehicles.md).
    Table 1 gives neither m nor g. The drag terms of the paper's plant, through which wind acts
    (dryden.md), are not in the paper's model and default to zero."""
    model: str = choice("paper", ("paper", "rigid-body"),
                        "paper: eq. (1); rigid-body: RotorPy's multirotor with rotors, motor lag "
                        "and limits ([vehicle])")
    vehicle: str = choice("crazyflie", VEHICLE_NAMES,
                          "rigid-body preset: [vehicle] starts from its values (setting it "
                          "replaces every [vehicle] value)")
    m: float = positive(1.0, "kg", "vehicle mass (paper plant)")
    g: float = positive(9.81, "m/s^2", "gravitational acceleration")
    d_xy: float = nonnegative(0.0, "N s/m", "linear rotor drag across the rotor axis "
                              "(typical d_xy/m: 0.15-0.45 1/s)")
    d_z: float = nonnegative(0.0, "N s/m", "linear rotor drag along the rotor axis")
    cd_area: float = nonnegative(0.0, "m^2", "quadratic body drag C_D A (typical 0.01-0.03)")
    air_density: float = positive(1.225, "kg/m^3", "air density rho")


_CF = VEHICLES["crazyflie"]


@dataclass(frozen=True)
class Vehicle:
    """The rigid body (plant.model = "rigid-body"), with the names of RotorPy's vehicle
    dictionaries. A scenario's [vehicle] starts from the preset plant.vehicle; the keys it names
    override it (docs/vehicles.md gives the models, values and sources)."""
    mass: float = positive(_CF["mass"], "kg")
    Ixx: float = positive(_CF["Ixx"], "kg m^2")
    Iyy: float = positive(_CF["Iyy"], "kg m^2")
    Izz: float = positive(_CF["Izz"], "kg m^2")
    Ixy: float = finite(_CF["Ixy"], "kg m^2")
    Ixz: float = finite(_CF["Ixz"], "kg m^2")
    Iyz: float = finite(_CF["Iyz"], "kg m^2")
    rotor_pos: tuple = points(_CF["rotor_pos"], "m", "rotor positions in the body frame "
                              "(x forward, y left, z up), rotors in the body x-y plane",
                              min_len=4, max_len=8)
    rotor_directions: tuple = real_list(_CF["rotor_directions"], "", "+1 or -1 per rotor: "
                                      "the sign of its yaw moment k_m w^2", min_len=4, max_len=8,
                                      low=-1.0, high=1.0)
    c_Dx: float = nonnegative(_CF["c_Dx"], "N/(m/s)^2", "parasitic drag along body x")
    c_Dy: float = nonnegative(_CF["c_Dy"], "N/(m/s)^2")
    c_Dz: float = nonnegative(_CF["c_Dz"], "N/(m/s)^2")
    k_eta: float = positive(_CF["k_eta"], "N/(rad/s)^2", "thrust coefficient")
    k_m: float = positive(_CF["k_m"], "N m/(rad/s)^2", "yaw moment coefficient")
    k_d: float = nonnegative(_CF["k_d"], "N/(rad m/s^2)", "rotor drag coefficient")
    k_z: float = nonnegative(_CF["k_z"], "N/(rad m/s^2)", "induced inflow coefficient")
    k_h: float = nonnegative(_CF["k_h"], "N/(m/s)^2", "translational lift coefficient")
    k_flap: float = nonnegative(_CF["k_flap"], "N m/(rad m/s^2)", "flapping moment coefficient")
    tau_m: float = positive(_CF["tau_m"], "s", "motor time constant")
    rotor_speed_min: float = nonnegative(_CF["rotor_speed_min"], "rad/s")
    rotor_speed_max: float = positive(_CF["rotor_speed_max"], "rad/s")
    aero: bool = flag(_CF["aero"], "lift, rotor drag, flapping and parasitic drag on (RotorPy's "
                      "aero = True)")
    kp_att: float = positive(_CF["kp_att"], "1/s^2", "RotorPy's SE3Control attitude gain for "
                             "this vehicle (the default of se3.kp_attitude)")
    kd_att: float = positive(_CF["kd_att"], "1/s", "its rate gain (the default of "
                             "se3.kd_attitude)")


@dataclass(frozen=True)
class Model:
    """The controller's model of the vehicle. 0 stands for the plant's value as the scenario is
    loaded (a controller designed for the vehicle); Monte Carlo variations of the plant then
    leave the model at its nominal value. On the rigid body the model also holds the inertia and
    the rotor coefficients the controller and its mixer use; on the paper's plant the inertia is
    the identity (its torques are angular accelerations)."""
    m: float = nonnegative(0.0, "kg", "mass the controllers assume; 0 = plant.m (vehicle.mass)")
    g: float = nonnegative(0.0, "m/s^2", "gravity the controllers assume; 0 = plant.g")
    Ixx: float = nonnegative(0.0, "kg m^2", "rigid body: inertia the controllers assume; "
                             "0 = vehicle.Ixx")
    Iyy: float = nonnegative(0.0, "kg m^2", "0 = vehicle.Iyy")
    Izz: float = nonnegative(0.0, "kg m^2", "0 = vehicle.Izz")
    k_eta: float = nonnegative(0.0, "N/(rad/s)^2", "rigid body: the mixer's thrust coefficient; "
                               "0 = vehicle.k_eta")
    k_m: float = nonnegative(0.0, "N m/(rad/s)^2", "the mixer's yaw moment coefficient; "
                             "0 = vehicle.k_m")


@dataclass(frozen=True)
class Initial:
    """Initial state (Table 1, I.C.)."""
    x: float = finite(1.0, "m")
    y: float = finite(1.0, "m")
    z: float = finite(0.1, "m")
    theta: float = param(0.1, "rad", "pitch", low=-math.pi / 2, high=math.pi / 2,
                         low_open=True, high_open=True)
    phi: float = param(0.1, "rad", "roll", low=-math.pi / 2, high=math.pi / 2,
                       low_open=True, high_open=True)
    psi: float = finite(0.1, "rad", "yaw")
    x_dot: float = finite(0.1, "m/s")
    y_dot: float = finite(0.1, "m/s")
    z_dot: float = finite(0.1, "m/s")
    theta_dot: float = finite(0.0, "rad/s")
    phi_dot: float = finite(0.0, "rad/s")
    psi_dot: float = finite(0.0, "rad/s")
    rotor_speeds: tuple = real_list((), "rad/s", "rigid body: initial rotor speeds, one per rotor; "
                                  "empty = the hover speed", max_len=8, low=0.0)

    def vector(self) -> list:
        """The 12 initial states in the paper's state order."""
        return [getattr(self, f.name) for f in dataclasses.fields(self)][:12]


@dataclass(frozen=True)
class Reference:
    """What the vehicle follows (docs/references.md): the constant set-points of Table 1
    (`kind = "setpoint"`), RotorPy's circle and Lissajous, a minimum-snap polynomial through
    waypoints, or a path read from a CSV file. psi_d is the yaw of every kind but the polynomial
    with 4-number waypoints and the file with a psi column."""
    kind: str = choice("setpoint", ("setpoint", "circle", "lissajous", "sinusoids", "polynomial",
                                    "file"))
    x_d: float = finite(6.0, "m", "setpoint")
    y_d: float = finite(6.0, "m", "setpoint")
    z_d: float = finite(4.0, "m", "setpoint")
    psi_d: float = finite(0.0, "rad", "yaw")
    center: tuple = vector((0.0, 0.0, 1.0), "m", "circle: x = cx + rx cos(2 pi fx t), "
                           "y = cy + ry sin(2 pi fy t), z = cz + rz sin(2 pi fz t)")
    radius: tuple = vector((1.0, 1.0, 0.0), "m", "circle radii rx, ry, rz")
    freq: tuple = vector((0.2, 0.2, 0.0), "Hz", "circle frequencies fx, fy, fz", low=0.0)
    amplitude: tuple = vector((1.25, 0.0, 0.75), "m", "sinusoids: p_i = center_i + amplitude_i "
                              "sin(omega_i t + phase_i) (default: the Neural-Fly figure-8)")
    omega: tuple = vector((1.0, 0.0, 2.0), "rad/s", "sinusoids: angular rate per axis", low=0.0)
    phase: tuple = vector((0.0, 0.0, 0.0), "rad", "sinusoids: phase per axis")
    A: float = finite(1.0, "m", "Lissajous: x = x_offset + A sin(a t + delta)")
    B: float = finite(1.0, "m", "Lissajous: y = y_offset + B sin(b t)")
    a: float = finite(1.0, "rad/s")
    b: float = finite(1.0, "rad/s")
    delta: float = finite(0.0, "rad")
    x_offset: float = finite(0.0, "m")
    y_offset: float = finite(0.0, "m")
    height: float = finite(1.0, "m", "Lissajous: z")
    waypoints: tuple = points(((0.0, 0.0, 1.0), (1.0, 0.0, 1.0)), "m",
                              "polynomial: [x, y, z] or [x, y, z, psi] per waypoint",
                              min_len=2, max_len=10_000, width=(3, 4))
    segment_times: tuple = real_list((), "s", "polynomial: the time of each segment; empty = from "
                                   "speed", max_len=10_000, low=0.0, low_open=True)
    speed: float = positive(1.0, "m/s", "polynomial: average speed giving the segment times")
    file: str = text("", "file: a CSV of t,x,y,z[,psi] (path as given, relative to the "
                     "directory quadsmc runs in)")
    smoothing: float = nonnegative(1e-3, "m", "file: the noise level the spline smooths "
                                   "(0 = interpolate)")


@dataclass(frozen=True)
class Sinusoid:
    """Gamma(t) = amplitude sin(omega t + phase); an acceleration (m/s^2 or rad/s^2)."""
    amplitude: float = finite(0.0, "m/s^2 or rad/s^2")
    omega: float = nonnegative(0.0, "rad/s")
    phase: float = finite(0.0, "rad")


def _sin(omega: float) -> Any:
    return dataclasses.field(default_factory=lambda: Sinusoid(1.0, omega, 0.0),
                             metadata={"table": Sinusoid})


@dataclass(frozen=True)
class Disturbances:
    """Table 1: Gamma_x = sin 40t, Gamma_y = sin 45t, Gamma_z = sin 30t, Gamma_theta = sin 30t,
    Gamma_phi = sin 35t, Gamma_psi = sin 45t."""
    x: Sinusoid = _sin(40.0)
    y: Sinusoid = _sin(45.0)
    z: Sinusoid = _sin(30.0)
    theta: Sinusoid = _sin(30.0)
    phi: Sinusoid = _sin(35.0)
    psi: Sinusoid = _sin(45.0)

    CHANNELS: ClassVar = ("x", "y", "z", "theta", "phi", "psi")


SWITCHINGS = ("sgn", "sat", "tanh")   # chattering remedies of a switching term (controllers.md)
FRAMES = ("auto", "world", "yaw")     # design frame of the paper's horizontal channels


def _switching(doc: str) -> Any:
    return choice("sgn", SWITCHINGS, doc + ": sgn(s) as printed, sat(s / width) or "
                  "tanh(s / width)")


def _switching_shorthand(fields: tuple) -> Dict[str, Dict[str, Any]]:
    """`switching = KIND`: every loop's switching_* key of a table set to KIND."""
    return {kind: {name: kind for name in fields} for kind in SWITCHINGS}


@dataclass(frozen=True)
class Altitude:
    """Eq. (3) with the two gains of Table 1, for a reference: r = z_d_ddot - k_z1 (z_dot -
    z_d_dot) - k_z2 (z - z_d)."""
    k_z1: float = positive(1.0, "1/s", "velocity gain of r")
    k_z2: float = positive(1.0, "1/s^2", "position gain of r")


@dataclass(frozen=True)
class Yaw:
    """Eq. (4) for a reference, on s = e_psi_dot + beta_psi e_psi with e_psi = psi - psi_d
    wrapped to (-pi, pi]. beta_psi is not in Table 1 (docs/paper-notes.md)."""
    k_psi: float = nonnegative(1.0, "rad/s^2", "switching gain, must dominate |Gamma_psi|")
    beta_psi: float = positive(1.0, "1/s", "slope of s = e_psi_dot + beta_psi e_psi")
    law: str = choice("corrected", ("corrected", "literal"),
                      "corrected: psi_d_ddot - beta e_psi_dot - k sw(s); literal: psi_d_ddot + "
                      "e_psi_dot - k sw(s) (printed +psi_dot)")
    switching: str = _switching("the k_psi term")
    width: float = positive(0.1, "rad/s", "phi of sat and tanh")

    SHORTHANDS: ClassVar[Dict[str, Dict[str, Dict[str, Any]]]] = {"variant": {
        "corrected": {"law": "corrected"}, "literal": {"law": "literal"}}}


@dataclass(frozen=True)
class Ftsmc:
    """Eqs. (7)-(42), Table 1 gains, on the tracking error eps = p - p_d (docs/paper-notes.md).
    The four reading switches default to the corrected reading. `acceleration` is what the error
    E of eq. (17) is built from: the model's (the paper), the accelerometer's, or the model's plus
    an observer's estimate of the disturbance (which removes the offset a slow disturbance
    leaves)."""
    k_y: float = positive(1.0, "1/s", "eq. (10)")
    k_x: float = positive(1.0, "1/s", "eq. (33)")
    beta_y: float = positive(0.35, "1/s", "eq. (23)")
    beta_x: float = positive(0.5, "1/s", "eq. (38)")
    k_1y: float = nonnegative(2.5, "", "sgn gain of eq. (26)")
    k_2y: float = nonnegative(1.0, "", "|s|^alpha gain")
    k_3y: float = nonnegative(1.0, "", "|s|^gamma gain")
    k_4y: float = nonnegative(1.0, "", "linear gain")
    k_1x: float = nonnegative(2.5, "", "sgn gain of eq. (41)")
    k_2x: float = nonnegative(1.0)
    k_3x: float = nonnegative(1.0)
    k_4x: float = nonnegative(1.0)
    alpha_y: float = param(1.5, "", "exponent > 1", low=1.0, low_open=True, high=10.0)
    gamma_y: float = param(0.5, "", "exponent in (0, 1)", low=0.0, high=1.0, low_open=True,
                           high_open=True)
    alpha_x: float = param(1.5, "", "exponent > 1", low=1.0, low_open=True, high=10.0)
    gamma_x: float = param(0.5, "", "exponent in (0, 1)", low=0.0, high=1.0, low_open=True,
                           high_open=True)
    reaching_linear_term: str = choice("s", ("s", "position"),
                                       "-k4 s (consistent with eq. 27) or -k4 y as printed in (26)")
    disturbance: str = choice("unknown", ("unknown", "feedforward", "printed"),
                              "unknown: robust; feedforward: exact cancellation of the known "
                              "sinusoids; printed: Gamma where eqs. (17)-(19), (28) print it")
    pitch_law: str = choice("corrected", ("corrected", "printed"),
                            "eq. (42): cos^2(theta), -beta e_dot; printed: cos^2(phi), -e_dot")
    x_sign: str = choice("model", ("model", "printed"),
                         "design on x_ddot = -(g+r) tan(theta) of eq. (1), or + of eq. (5a)")
    acceleration: str = choice("nominal", ("nominal", "measured", "observer"),
                               "the acceleration in E: nominal (g+r) tan (the paper); measured "
                               "(accelerometer, R f - g e_z); observer (nominal + the "
                               "disturbance estimate)")
    observer_bandwidth: float = param(5.0, "rad/s", "observer error dynamics (s + w)^2",
                                      low=0.0, low_open=True, high=1e4)
    frame: str = choice("auto", FRAMES, "design frame of x and y: world, yaw (world vectors "
                        "rotated by -psi), auto = world on the paper plant, yaw on the rigid body")
    switching_y: str = _switching("the k_1y term of eq. (26)")
    width_y: float = positive(0.1, "m/s^3", "phi of sat and tanh, y")
    switching_x: str = _switching("the k_1x term of eq. (41)")
    width_x: float = positive(0.1, "m/s^3", "phi of sat and tanh, x")

    SHORTHANDS: ClassVar[Dict[str, Dict[str, Dict[str, Any]]]] = {
        "variant": {
            "corrected": {"reaching_linear_term": "s", "disturbance": "unknown",
                          "pitch_law": "corrected", "x_sign": "model"},
            "literal": {"reaching_linear_term": "position", "disturbance": "printed",
                        "pitch_law": "printed", "x_sign": "printed"},
        },
        "switching": _switching_shorthand(("switching_y", "switching_x")),
    }


@dataclass(frozen=True)
class Ntsmc:
    """Eqs. (43)-(56) after Feng, Yu and Man (2002). Table 1 gives eta = 1, q = 1, p = 2 and
    l_g = the disturbance; the betas are not in Table 1. Corrected defaults: p/q = 5/3 (Feng's
    condition 1 < p/q < 2 with odd p, q), l_g a constant bound equal to the amplitude (1), and
    betas chosen in docs/paper-notes.md."""
    p_y: float = positive(5.0, "", "numerator of p/q")
    q_y: float = positive(3.0, "", "denominator of p/q")
    beta_y: float = positive(1.0, "", "surface gain, s = e + sig^(p/q)(e_dot) / beta")
    eta_y: float = positive(1.0, "m/s^2", "reaching margin")
    l_gy: float = nonnegative(1.0, "m/s^2", "disturbance bound")
    p_x: float = positive(5.0)
    q_x: float = positive(3.0)
    beta_x: float = positive(1.0)
    eta_x: float = positive(1.0, "m/s^2")
    l_gx: float = nonnegative(1.0, "m/s^2")
    p_phi: float = positive(5.0)
    q_phi: float = positive(3.0)
    beta_phi: float = positive(10.0)
    eta_phi: float = positive(1.0, "rad/s^2")
    l_gphi: float = nonnegative(1.0, "rad/s^2")
    p_theta: float = positive(5.0)
    q_theta: float = positive(3.0)
    beta_theta: float = positive(10.0)
    eta_theta: float = positive(1.0, "rad/s^2")
    l_gtheta: float = nonnegative(1.0, "rad/s^2")
    l_g_mode: str = choice("bound", ("bound", "disturbance"),
                           "bound: l_g is a constant bound (Feng); disturbance: l_g(t) = Gamma(t), "
                           "as Table 1 prints it")
    disturbance: str = choice("unknown", ("unknown", "feedforward"))
    command_filter_omega: float = nonnegative(
        20.0, "rad/s", "critically damped filter on the attitude command giving its derivatives "
        "to the inner loop; 0 = raw command, derivatives dropped")
    boundary_layer: float = nonnegative(0.0, "m", "old name: > 0 sets switching_y = "
                                        "switching_x = \"sat\" with this width; 0 = as they say")
    frame: str = choice("auto", FRAMES, "design frame of x and y: world, yaw (world vectors "
                        "rotated by -psi), auto = world on the paper plant, yaw on the rigid body")
    switching_y: str = _switching("the (l_gy + eta_y) term of the outer y loop")
    width_y: float = positive(0.05, "m", "phi of sat and tanh, outer y")
    switching_x: str = _switching("the outer x loop's switching term")
    width_x: float = positive(0.05, "m", "phi of sat and tanh, outer x")
    switching_phi: str = _switching("the inner roll loop's switching term")
    width_phi: float = positive(0.05, "rad", "phi of sat and tanh, inner roll")
    switching_theta: str = _switching("the inner pitch loop's switching term")
    width_theta: float = positive(0.05, "rad", "phi of sat and tanh, inner pitch")

    LOOPS: ClassVar = ("y", "x", "phi", "theta")
    SHORTHANDS: ClassVar[Dict[str, Dict[str, Dict[str, Any]]]] = {
        "variant": {
            "corrected": {"l_g_mode": "bound", **{f"{k}_{l}": v
                                                  for l in ("y", "x", "phi", "theta")
                                                  for k, v in (("p", 5.0), ("q", 3.0))}},
            "literal": {"l_g_mode": "disturbance", **{f"{k}_{l}": v
                                                      for l in ("y", "x", "phi", "theta")
                                                      for k, v in (("p", 2.0), ("q", 1.0))}},
        },
        "switching": _switching_shorthand(("switching_y", "switching_x", "switching_phi",
                                           "switching_theta")),
    }


W20_BY_INTENSITY = {"light": 7.717, "moderate": 15.433, "severe": 23.150}  # m/s: 15, 30, 45 kt


@dataclass(frozen=True)
class Turbulence:
    """Dryden turbulence (dryden.md), stepped with the plant. Sigmas and lengths come from the
    low-altitude model at `altitude` for the wind `w20` at 20 ft (`parameters = "altitude"`), or
    are given (`"explicit"`). `intensity` is shorthand for w20 (light 15 kt, moderate 30 kt,
    severe 45 kt)."""
    enabled: bool = flag(False, "Dryden turbulence on")
    standard: str = choice("mil-f-8785c", ("mil-f-8785c", "mil-hdbk-1797"))
    parameters: str = choice("altitude", ("altitude", "explicit"),
                             "altitude: sigma and L from altitude and w20; explicit: as given")
    altitude: float = param(4.0, "m", "height above ground of the low-altitude model "
                            "(clamped to >= 10 ft inside the model)", low=0.0, high=24384.0)
    w20: float = param(7.717, "m/s", "mean wind at 20 ft (light 7.717, moderate 15.433, "
                       "severe 23.150)", low=0.0, high=100.0)
    sigma_u: float = nonnegative(1.0, "m/s", "explicit rms of u")
    sigma_v: float = nonnegative(1.0, "m/s", "explicit rms of v")
    sigma_w: float = nonnegative(1.0, "m/s", "explicit rms of w")
    L_u: float = positive(10.0, "m", "explicit scale length of u")
    L_v: float = positive(10.0, "m", "explicit scale length of v, in the standard's convention")
    L_w: float = positive(2.0, "m", "explicit scale length of w, in the standard's convention")
    airspeed_rule: str = choice("relative", ("relative", "fixed"),
                                "relative: V = max(|v - W_mean|, v_min); fixed: V = airspeed")
    airspeed: float = positive(5.0, "m/s", "frozen-field airspeed when airspeed_rule = fixed")
    v_min: float = positive(1.0, "m/s", "airspeed floor of the relative rule")
    airspeed_tolerance: float = param(0.01, "", "relative airspeed change that refreshes the "
                                      "filter coefficients", low=0.0, high=0.5)
    update_hz: float = param(0.0, "Hz", "turbulence steps per second in a flight (exact "
                             "discretisation, held between steps); 0 = every plant step",
                             low=0.0, high=1e6)
    rates: bool = flag(False, "also generate the gust rates p, q, r (recorded, not applied)")
    span: float = positive(0.5, "m", "rotor tip-to-tip span b of the gust-rate filters")

    SHORTHANDS: ClassVar[Dict[str, Dict[str, Dict[str, Any]]]] = {
        "intensity": {k: {"w20": v} for k, v in W20_BY_INTENSITY.items()}}


@dataclass(frozen=True)
class Gust:
    """1-cosine discrete gust, world axes: A/2 (1 - cos(2 pi (t - t0)/T)) on [t0, t0 + T]."""
    t_start: float = nonnegative(0.0, "s", "start time t0")
    duration: float = nonnegative(0.0, "s", "length T; 0 = no gust")
    amplitude_x: float = finite(0.0, "m/s")
    amplitude_y: float = finite(0.0, "m/s")
    amplitude_z: float = finite(0.0, "m/s")


@dataclass(frozen=True)
class Wind:
    """World-frame wind W = mean + turbulence + gust; it acts through the drag of [plant]."""
    mean_speed: float = param(0.0, "m/s", "mean wind speed", low=0.0, high=100.0)
    mean_heading: float = finite(0.0, "rad", "direction the air moves toward, from +x toward +y")
    turbulence: Turbulence = table(Turbulence)
    gust: Gust = table(Gust)


@dataclass(frozen=True)
class Noise:
    """What the controllers see: truth + bias + N(0, std^2) per component; the truth is what
    is recorded. Vectors are (x, y, z) or (theta, phi, psi)."""
    position_std: tuple = vector((0.0, 0.0, 0.0), "m", low=0.0)
    velocity_std: tuple = vector((0.0, 0.0, 0.0), "m/s", low=0.0)
    attitude_std: tuple = vector((0.0, 0.0, 0.0), "rad", low=0.0)
    rate_std: tuple = vector((0.0, 0.0, 0.0), "rad/s", low=0.0)
    position_bias: tuple = vector((0.0, 0.0, 0.0), "m")
    velocity_bias: tuple = vector((0.0, 0.0, 0.0), "m/s")
    attitude_bias: tuple = vector((0.0, 0.0, 0.0), "rad")
    rate_bias: tuple = vector((0.0, 0.0, 0.0), "rad/s")
    accel_std: tuple = vector((0.0, 0.0, 0.0), "m/s^2", "accelerometer, body frame", low=0.0)
    accel_bias: tuple = vector((0.0, 0.0, 0.0), "m/s^2")

    def std_vector(self) -> list:
        return [*self.position_std, *self.attitude_std, *self.velocity_std, *self.rate_std]

    def bias_vector(self) -> list:
        return [*self.position_bias, *self.attitude_bias, *self.velocity_bias, *self.rate_bias]


@dataclass(frozen=True)
class Se3:
    """The SE(3) geometric controller (Lee, Leok and McClamroch 2010) in the form of RotorPy
    3.0.0's SE3Control, with its gains as defaults."""
    kp_position: tuple = vector((6.5, 6.5, 15.0), "1/s^2", "position gains", low=0.0)
    kd_position: tuple = vector((4.0, 4.0, 9.0), "1/s", "velocity gains", low=0.0)
    kp_attitude: float = nonnegative(0.0, "1/s^2", "attitude gain; 0 = vehicle.kp_att")
    kd_attitude: float = nonnegative(0.0, "1/s", "body-rate gain; 0 = vehicle.kd_att")


_DEG = math.pi / 180.0


@dataclass(frozen=True)
class Pid:
    """The PX4 multicopter cascade (docs/controllers.md, section "pid"): P on position, PID on
    velocity giving an acceleration, the thrust vector with a tilt limit and vertical priority,
    the quaternion attitude P on the reduced attitude and PID on the body rates. Defaults are
    PX4's parameters (v1.17, named in each key's text), in PX4's units and on PX4's time scale:
    the rate gains and the rate integrator limits in normalised torque as PX4 applies them to
    its reference airframe (the x500 of its simulator). `time_scale` carries them to the vehicle
    flown: each gain of dimension 1/s^k is multiplied by c^k (docs/controllers.md)."""
    position_p: tuple = vector((0.95, 0.95, 1.0), "1/s", "MPC_XY_P, MPC_XY_P, MPC_Z_P",
                               low=0.0)
    velocity_p: tuple = vector((1.8, 1.8, 4.0), "1/s", "MPC_XY_VEL_P_ACC (x, y), "
                               "MPC_Z_VEL_P_ACC", low=0.0, low_open=True)
    velocity_i: tuple = vector((0.4, 0.4, 2.0), "1/s^2", "MPC_XY_VEL_I_ACC, MPC_Z_VEL_I_ACC",
                               low=0.0)
    velocity_d: tuple = vector((0.2, 0.2, 0.0), "", "MPC_XY_VEL_D_ACC, MPC_Z_VEL_D_ACC",
                               low=0.0)
    velocity_i_limit: tuple = vector((0.0, 0.0, 9.80665), "m/s^2", "bound on each velocity "
                                     "integrator; 0 = none (PX4: g vertically)", low=0.0)
    velocity_d_cutoff: float = nonnegative(5.0, "Hz", "low pass on the velocity derivative "
                                           "(MPC_VELD_LP); 0 = none")
    acceleration_decouple: bool = flag(True, "the tilt ignores the vertical acceleration "
                                       "(MPC_ACC_DECOUPLE); false: thrust along a + g e_z")
    anti_windup: bool = flag(True, "PX4's velocity anti-windup (conditional vertical, "
                             "tracking horizontal); false: plain integration, for comparison")
    tilt_max: float = param(45.0 * _DEG, "rad", "MPC_TILTMAX_AIR (45 deg)", low=0.0,
                            high=math.pi / 2, low_open=True, high_open=True)
    thrust_min: float = param(0.24, "", "minimum collective thrust / hover thrust m g "
                              "(MPC_THR_MIN 0.12 / MPC_THR_HOVER 0.5)", low=0.0, high=1.0,
                              high_open=True)
    thrust_max: float = param(1.0, "", "maximum collective thrust / the rotors' full thrust "
                              "(MPC_THR_MAX); rigid body only", low=0.0, high=1.0,
                              low_open=True)
    thrust_xy_margin: float = param(0.3, "", "horizontal thrust kept when the vertical "
                                    "saturates / full thrust (MPC_THR_XY_MARG)", low=0.0,
                                    high=1.0, high_open=True)
    attitude_p: tuple = vector((4.0, 4.0, 2.8), "1/s", "MC_ROLL_P, MC_PITCH_P, MC_YAW_P",
                               low=0.0)
    yaw_weight: float = param(0.4, "", "MC_YAW_WEIGHT", low=0.0, high=1.0)
    rate_max: tuple = vector((220.0 * _DEG, 220.0 * _DEG, 200.0 * _DEG), "rad/s",
                             "MC_ROLLRATE_MAX, MC_PITCHRATE_MAX, MC_YAWRATE_MAX "
                             "(220, 220, 200 deg/s)", low=0.0, low_open=True)
    rate_p: tuple = vector((0.15, 0.15, 0.2), "1/(rad/s)", "MC_ROLLRATE_P, MC_PITCHRATE_P, "
                           "MC_YAWRATE_P (normalised torque)", low=0.0)
    rate_i: tuple = vector((0.2, 0.2, 0.1), "1/rad", "MC_ROLLRATE_I, MC_PITCHRATE_I, "
                           "MC_YAWRATE_I (normalised torque)", low=0.0)
    rate_d: tuple = vector((0.003, 0.003, 0.0), "1/(rad/s^2)", "MC_ROLLRATE_D, "
                           "MC_PITCHRATE_D, MC_YAWRATE_D (normalised torque)", low=0.0)
    rate_i_limit: tuple = vector((0.3, 0.3, 0.3), "", "MC_RR_INT_LIM, MC_PR_INT_LIM, "
                                 "MC_YR_INT_LIM (normalised torque); 0 = none", low=0.0)
    rate_d_cutoff: float = nonnegative(20.0, "Hz", "low pass on the angular acceleration "
                                       "(IMU_DGYRO_CUTOFF); 0 = none")
    time_scale: float = nonnegative(0.0, "", "c: every loop runs c times faster than PX4's "
                                    "on its reference airframe (Froude scaling); 0 = the "
                                    "vehicle's, sqrt(its angular authority / the x500's)")


SWITCHING = ("sgn", "sat", "tanh")


# The disturbance bounds L of [sta] by plant: (L_position in m/s^3, L_attitude in rad/s^3), what
# sta.L_position = 0 and sta.L_attitude = 0 stand for (docs/controllers.md derives each).
STA_BOUNDS = {"paper": (0.5, 50.0), "crazyflie": (0.5, 20.0), "hummingbird": (1.2, 100.0)}


@dataclass(frozen=True)
class Sta:
    """The super-twisting sliding mode controller (Levant 1993; docs/controllers.md): sliding
    variables s_p = e_v + lambda_p e_p per world axis and s_R = e_w + lambda_R e_R per body axis,
    each driven by u = -k1 |s|^(1/2) psi(s) + v, v_dot = -k2 psi(s). L bounds the derivative of
    the loop's lumped disturbance (|d_dot| <= L in s_dot = u + d); 0 stands for the plant's value
    (STA_BOUNDS), and a zero gain for its value derived from L, k2 = 2 L and k1 = 3.5 sqrt(L),
    which satisfy Levant's condition k2 > L, k1^2 >= 4 L (k2 + L) / (k2 - L) (checked on load)."""
    lambda_position: float = positive(2.0, "1/s", "slope of s_p = e_v + lambda e_p")
    L_position: float = nonnegative(0.0, "m/s^3", "bound on the derivative of the lumped "
                                    "translational disturbance acceleration; 0 = the plant's "
                                    "(paper 0.5, crazyflie 0.5, hummingbird 1.2)")
    k1_position: float = nonnegative(0.0, "m^(1/2)/s^(3/2)", "gain of |s|^(1/2) psi(s); "
                                     "0 = 3.5 sqrt(L_position)")
    k2_position: float = nonnegative(0.0, "m/s^3", "gain of the integral term; "
                                     "0 = 2 L_position")
    switching_position: str = choice("sgn", SWITCHING, "psi(s): sgn (as printed), or the "
                                     "boundary layer sat(s/width) or tanh(s/width)")
    width_position: float = positive(0.05, "m/s", "boundary-layer width phi of sat and tanh")
    lambda_attitude: float = positive(10.0, "1/s", "slope of s_R = e_w + lambda e_R")
    L_attitude: float = nonnegative(0.0, "rad/s^3", "bound on the derivative of the lumped "
                                    "angular-acceleration disturbance; 0 = the plant's (paper 50, "
                                    "crazyflie 20, hummingbird 100)")
    k1_attitude: float = nonnegative(0.0, "rad^(1/2)/s^(3/2)", "0 = 3.5 sqrt(L_attitude)")
    k2_attitude: float = nonnegative(0.0, "rad/s^3", "0 = 2 L_attitude")
    switching_attitude: str = choice("sgn", SWITCHING, "psi(s) of the attitude loop")
    width_attitude: float = positive(0.2, "rad/s", "boundary-layer width phi of sat and tanh")

    LOOPS: ClassVar = ("position", "attitude")
    K2_PER_L: ClassVar[float] = 2.0        # k2 = 2 L: a margin of L over the disturbance's slope
    K1_PER_ROOT_L: ClassVar[float] = 3.5   # k1 = 3.5 sqrt(L): k1^2 = 12.25 L, just above the 12 L
                                           # Levant's condition needs with k2 = 2 L

    def gains(self, loop: str) -> tuple:
        """(k1, k2) of a loop: as given, or, where 0, derived from its L."""
        L = getattr(self, f"L_{loop}")
        return (getattr(self, f"k1_{loop}") or self.K1_PER_ROOT_L * math.sqrt(L),
                getattr(self, f"k2_{loop}") or self.K2_PER_L * L)


@dataclass(frozen=True)
class Mixer:
    """Thrust and moment to rotor speeds on the rigid body (the allocation of the rotor layout)."""
    saturation: str = choice("prioritized", ("prioritized", "clip"),
                             "prioritized: roll and pitch first, then thrust, yaw given up first "
                             "(PX4); clip: each rotor speed clipped on its own (RotorPy)")


@dataclass(frozen=True)
class Sim:
    """The sampled-data loop: controller at control_rate_hz with a zero-order hold, the plant by
    RK4 with `substeps` steps per control period."""
    duration: float = param(30.0, "s", "simulated time", low=0.0, low_open=True, high=1e5)
    control_rate_hz: float = param(1000.0, "Hz", "controller rate", low=0.0, low_open=True,
                                   high=1e6)
    substeps: int = param(1, "", "RK4 plant steps per control period", kind="int", low=1,
                          high=1000)
    seed: int = param(0, "", "the run's seed: turbulence and noise streams derive from it",
                      kind="int", low=0, high=2 ** 64 - 1)

    MAX_STEPS: ClassVar[int] = 100_000_000
