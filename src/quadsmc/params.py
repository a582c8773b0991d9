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

from .schema import choice, finite, flag, nonnegative, param, positive, vector


def table(cls: type) -> Any:
    """A field holding a nested table (a sub-dataclass)."""
    return dataclasses.field(default_factory=cls, metadata={"table": cls})


@dataclass(frozen=True)
class Plant:
    """Eq. (1), mass placed as in Lozano (2010). Table 1 gives neither m nor g. The drag terms,
    through which wind acts (dryden.md), are not in the paper's model and default to zero."""
    m: float = positive(1.0, "kg", "vehicle mass")
    g: float = positive(9.81, "m/s^2", "gravitational acceleration")
    d_xy: float = nonnegative(0.0, "N s/m", "linear rotor drag across the rotor axis "
                              "(typical d_xy/m: 0.15-0.45 1/s)")
    d_z: float = nonnegative(0.0, "N s/m", "linear rotor drag along the rotor axis")
    cd_area: float = nonnegative(0.0, "m^2", "quadratic body drag C_D A (typical 0.01-0.03)")
    air_density: float = positive(1.225, "kg/m^3", "air density rho")


@dataclass(frozen=True)
class Model:
    """The controller's model of the vehicle. 0 stands for the plant's value as the scenario is
    loaded (a controller designed for the vehicle); Monte Carlo variations of the plant then
    leave the model at its nominal value."""
    m: float = nonnegative(0.0, "kg", "mass the controllers assume; 0 = plant.m")
    g: float = nonnegative(0.0, "m/s^2", "gravity the controllers assume; 0 = plant.g")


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

    def vector(self) -> list:
        return [getattr(self, f.name) for f in dataclasses.fields(self)]


@dataclass(frozen=True)
class Reference:
    """Constant set-points (Table 1)."""
    x_d: float = finite(6.0, "m")
    y_d: float = finite(6.0, "m")
    z_d: float = finite(4.0, "m")
    psi_d: float = finite(0.0, "rad")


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


@dataclass(frozen=True)
class Altitude:
    """Eq. (3) with the two gains of Table 1."""
    k_z1: float = positive(1.0, "1/s", "velocity gain of r")
    k_z2: float = positive(1.0, "1/s^2", "position gain of r")


@dataclass(frozen=True)
class Yaw:
    """Eq. (4). beta_psi is not in Table 1 (docs/paper-notes.md)."""
    k_psi: float = nonnegative(1.0, "rad/s^2", "switching gain, must dominate |Gamma_psi|")
    beta_psi: float = positive(1.0, "1/s", "slope of s = psi_dot + beta_psi (psi - psi_d)")
    law: str = choice("corrected", ("corrected", "literal"),
                      "corrected: -beta psi_dot - k sgn s; literal: psi_dot - k sgn s (printed)")

    SHORTHANDS: ClassVar[Dict[str, Dict[str, Dict[str, Any]]]] = {"variant": {
        "corrected": {"law": "corrected"}, "literal": {"law": "literal"}}}


@dataclass(frozen=True)
class Ftsmc:
    """Eqs. (7)-(42), Table 1 gains. The four reading switches default to the corrected reading."""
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

    SHORTHANDS: ClassVar[Dict[str, Dict[str, Dict[str, Any]]]] = {"variant": {
        "corrected": {"reaching_linear_term": "s", "disturbance": "unknown",
                      "pitch_law": "corrected", "x_sign": "model"},
        "literal": {"reaching_linear_term": "position", "disturbance": "printed",
                    "pitch_law": "printed", "x_sign": "printed"},
    }}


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
    boundary_layer: float = nonnegative(0.0, "", "outer switching sat(s/layer); 0 = sgn(s)")

    LOOPS: ClassVar = ("y", "x", "phi", "theta")
    SHORTHANDS: ClassVar[Dict[str, Dict[str, Dict[str, Any]]]] = {"variant": {
        "corrected": {"l_g_mode": "bound", **{f"{k}_{l}": v for l in ("y", "x", "phi", "theta")
                                              for k, v in (("p", 5.0), ("q", 3.0))}},
        "literal": {"l_g_mode": "disturbance", **{f"{k}_{l}": v for l in ("y", "x", "phi", "theta")
                                                  for k, v in (("p", 2.0), ("q", 1.0))}},
    }}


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

    def std_vector(self) -> list:
        return [*self.position_std, *self.attitude_std, *self.velocity_std, *self.rate_std]

    def bias_vector(self) -> list:
        return [*self.position_bias, *self.attitude_bias, *self.velocity_bias, *self.rate_bias]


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
