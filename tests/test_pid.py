"""The PX4 cascade `pid` (native/src/flight/pid.c, pid_attitude.c; docs/controllers.md): its
defaults per vehicle, the hover equilibrium through the controller interface, tracking on
RotorPy's circle against the SE(3) baseline, steps on every axis, the anti-windup after a long
saturation (against the same flight without it), the tilt limit, vertical priority, and flights
on both plants and every reference kind. The controller-level properties are also checked in C
(native/tests/test_pid.c)."""
from __future__ import annotations

import math

import numpy as np
import pytest

import quadsmc
from quadsmc import core
from quadsmc._core import ffi, lib
from quadsmc.scenario import ScenarioError, load_scenario
from quadsmc.vehicles import PX4_REFERENCE_AIRFRAME, VEHICLES, px4_authority, px4_time_scale

PLANTS = ("paper", "crazyflie", "hummingbird")

# hover at (0, 0, 1) with the reference there; the tests step or move it
HOVER = {"reference.kind": "setpoint", "reference.x_d": 0.0, "reference.y_d": 0.0,
         "reference.z_d": 1.0, "reference.psi_d": 0.0, "initial.x": 0.0, "initial.y": 0.0,
         "initial.z": 1.0}


def scenario(plant: str, **keys):
    """crazyflie-circle (no disturbances, at rest) on one plant, with dotted keys on top."""
    over = {("plant.model" if plant == "paper" else "plant.vehicle"):
            ("paper" if plant == "paper" else plant)}
    over.update({k.replace("__", "."): v for k, v in keys.items()})
    return load_scenario("crazyflie-circle", over)


def fly(plant: str, keys: dict, controller: str = "pid"):
    result = quadsmc.simulate(scenario(plant, **{k.replace(".", "__"): v
                                                 for k, v in keys.items()}), controller)
    assert result.ok, result.failure.message()
    return result


def tilt_of(result) -> np.ndarray:
    """The angle between the body z axis and the world z axis, from the recorded quaternion
    (paper plant: from theta and phi, cos(tilt) = cos(theta) cos(phi))."""
    if result.scenario.plant.model == "paper":
        return np.arccos(np.cos(result.column("theta")) * np.cos(result.column("phi")))
    q_i, q_j = result.column("q_i"), result.column("q_j")
    return np.arccos(np.clip(1 - 2 * (q_i ** 2 + q_j ** 2), -1, 1))


def commanded_tilt(result) -> np.ndarray:
    return np.arccos(np.cos(result.column("theta_d")) * np.cos(result.column("phi_d")))


# --- defaults ---------------------------------------------------------------------------------

def test_time_scale_is_froude_scaling_from_px4s_reference_airframe():
    """c = sqrt(alpha / alpha_x500): the x500's roll authority of one unit of normalised torque
    is 2 l f_max / J (PX4's allocator on a quad-X), and Froude-similar vehicles (alpha ~ g / l)
    have time scales in the ratio sqrt(l). The paper's plant takes the time scale of [vehicle]
    (the Crazyflie unless set), as the SE(3) attitude gains do."""
    x500 = px4_authority(PX4_REFERENCE_AIRFRAME)
    f_max = 8.54858e-06 * 1000.0 ** 2
    assert x500[0] == pytest.approx(2 * 0.174 * math.sqrt(2) * f_max / 0.0216667, rel=1e-12)
    assert x500[2] == pytest.approx(4 * 0.016 * f_max / 0.04, rel=1e-12)
    for name in VEHICLES:
        v = VEHICLES[name]
        arm = math.hypot(*v["rotor_pos"][0][:2])
        alpha = 2 * arm * v["k_eta"] * v["rotor_speed_max"] ** 2 / max(v["Ixx"], v["Iyy"])
        assert px4_time_scale(v) == pytest.approx(math.sqrt(alpha / x500[0]), rel=1e-9)
    assert load_scenario("crazyflie-circle").pid.time_scale == pytest.approx(2.1100, abs=1e-4)
    assert load_scenario("hummingbird-lissajous").pid.time_scale == pytest.approx(2.4419, abs=1e-4)
    assert load_scenario("paper").pid.time_scale == pytest.approx(2.1100, abs=1e-4)
    assert load_scenario("paper", {"plant.vehicle": "hummingbird"}).pid.time_scale == \
        pytest.approx(2.4419, abs=1e-4)
    assert load_scenario("crazyflie-circle", {"pid.time_scale": 1.5}).pid.time_scale == 1.5


def test_gains_reach_the_core_scaled_by_the_time_scale():
    """A gain of dimension 1/s^k is multiplied by c^k; the rate gains come from PX4's
    normalised torque through the x500's authority."""
    sc = load_scenario("crazyflie-circle")
    owner = core.to_c(sc, "pid")   # keeps the struct alive
    c, k = owner.controller.pid, sc.pid.time_scale
    x500 = px4_authority(PX4_REFERENCE_AIRFRAME)
    assert list(c.position_p) == pytest.approx([0.95 * k, 0.95 * k, 1.0 * k])
    assert list(c.velocity_i) == pytest.approx([0.4 * k * k, 0.4 * k * k, 2.0 * k * k])
    assert list(c.velocity_d) == pytest.approx([0.2, 0.2, 0.0])
    assert list(c.rate_p) == pytest.approx([0.15 * x500[0] * k, 0.15 * x500[1] * k,
                                            0.2 * x500[2] * k])
    assert list(c.rate_i_limit) == pytest.approx([0.3 * a * k * k for a in x500])
    assert c.rate_d_cutoff_hz == pytest.approx(20 * k)
    assert c.tilt_max == pytest.approx(math.pi / 4)


@pytest.mark.parametrize("keys,words", [
    ({"pid.tilt_max": math.pi / 2}, ["pid.tilt_max", "< 1.57"]),
    ({"pid.yaw_weight": 1.5}, ["pid.yaw_weight", "<= 1"]),
    ({"pid.velocity_p": [1.8, 0.0, 4.0]}, ["pid.velocity_p", "> 0"]),
    ({"pid.thrust_max": 0.5}, ["pid.thrust_max", "could not hover"]),
    ({"pid.rate_p": [0.1, 0.1]}, ["pid.rate_p", "3 finite numbers"]),
    ({"pid.gain": 1.0}, ["pid.gain", "unknown key"]),
])
def test_bad_keys_are_refused_naming_them(keys, words):
    with pytest.raises(ScenarioError) as info:
        load_scenario("crazyflie-circle", keys)
    for word in words:
        assert word in str(info.value), (word, str(info.value))


# --- the hover equilibrium --------------------------------------------------------------------

@pytest.mark.parametrize("plant", PLANTS)
def test_hover_is_an_equilibrium_of_the_command(plant):
    """At rest at the set-point, at any yaw, the command is the hover thrust m g and no moment,
    on the first tick and after (the filters and integrators then hold zeros)."""
    yaw = 0.7
    sc = scenario(plant, reference__kind="setpoint", reference__psi_d=yaw, reference__x_d=1.0,
                  reference__y_d=-2.0, reference__z_d=1.0)
    c = core.to_c(sc, "pid")
    params = ffi.addressof(c.controller)
    m = ffi.new("qs_measurement *")
    state = [1.0, -2.0, 1.0, 0.0, 0.0, yaw] + [0.0] * 6
    lib.qs_measurement_from_paper_state(state, 1, m)
    sp = ffi.new("qs_setpoint *")
    lib.qs_reference_eval(ffi.addressof(c.reference), 0.0, sp)
    memory = ffi.new("qs_controller_memory *")
    lib.qs_controller_reset(memory)
    command = ffi.new("qs_command *")
    weight = sc.model.m * sc.model.g
    for tick in range(3):
        assert lib.qs_controller_update(params, memory, tick * 1e-3, 1e-3, m, sp, command,
                                        ffi.NULL) == lib.QS_OK
        assert command.kind == lib.QS_COMMAND_MOMENT
        assert command.thrust == pytest.approx(weight, rel=1e-14)
        assert max(abs(command.torque[i]) for i in range(3)) < 1e-14


@pytest.mark.parametrize("plant", PLANTS)
def test_hover_flight_stays_put(plant):
    result = fly(plant, {**HOVER, "sim.duration": 3.0})
    e = result.metrics["tracking"]["max_position"]
    assert e < 1e-9, e


# --- tracking ---------------------------------------------------------------------------------

def rms_after_first_period(result, period: float) -> float:
    keep = result.t >= period
    e2 = sum((result.column(a)[keep] - result.column(a + "_d")[keep]) ** 2 for a in "xyz")
    return float(np.sqrt(np.mean(e2)))


def test_crazyflie_circle_is_tracked_like_se3():
    """RotorPy's circle (1 m, 0.2 Hz) on its Crazyflie. After the first period (5 s) the error is
    nearly a constant vector in the circle's rotating frame (the rotor drag, 0.31 m/s^2 along
    -v, and the attitude lag), whose size is the disturbance over the loop's stiffness
    |(1 + K_vd) (jw)^2 + (K_vp + K_vi / jw)(jw + K_pos)| at w = 1.26 rad/s: 7.7 1/s^2 for the
    PID's time-scaled gains, 7.0 for SE(3)'s (kp 6.5, kd 4). So the two are of the same size:
    bound 2.5 cm, twice SE(3)'s 1.25 cm (RotorPy's own figure, reproduced here), and within a
    factor 2 of the SE(3) flown here. Measured: 1.18 cm."""
    pid = rms_after_first_period(quadsmc.simulate("crazyflie-circle", "pid"), 5.0)
    se3 = rms_after_first_period(quadsmc.simulate("crazyflie-circle", "se3"), 5.0)
    assert se3 == pytest.approx(0.0125, abs=5e-4)
    assert pid < 0.025 and pid < 2 * se3, (pid, se3)


@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize("axis,key", [("x", "reference.x_d"), ("y", "reference.y_d"),
                                      ("z", "reference.z_d"), ("psi", "reference.psi_d")])
def test_step_moves_the_right_way_on_every_axis(plant, axis, key):
    """A step of +0.5 (m or rad) from hover: the stepped axis moves toward it from the start,
    ends within 1 % of it, and the other axes stay within 2 % of the step."""
    keys = {**HOVER, "sim.duration": 12.0}
    keys[key] += 0.5
    result = fly(plant, keys)
    value = result.column(axis) - result.column(axis)[0]
    early = value[np.searchsorted(result.t, 0.3)]
    assert early > 0.01 * 0.5, early
    assert np.all(value[result.t <= 0.3] > -1e-3 * 0.5)
    assert abs(value[-1] - 0.5) < 0.01 * 0.5, value[-1]
    for other in set("x y z psi".split()) - {axis}:
        drift = np.abs(result.column(other) - result.column(other)[0]).max()
        assert drift < 0.02 * 0.5, (other, drift)


# --- saturation: anti-windup, tilt limit, vertical priority ----------------------------------

LONG_STEP = {**HOVER, "reference.x_d": 20.0, "sim.duration": 30.0, "pid.tilt_max": 0.1745}


@pytest.mark.parametrize("plant", ("crazyflie", "hummingbird"))
def test_anti_windup_bounds_the_overshoot_after_a_long_saturation(plant):
    """A 20 m step against a 10 deg tilt limit: the velocity loop asks for far more than the
    tilt allows (g tan 10 deg = 1.7 m/s^2) for seconds. PX4's tracking anti-windup keeps the
    overshoot below 1 % of the step; the same flight integrating the raw error overshoots by
    more than half the step."""
    with_aw = fly(plant, LONG_STEP)
    without = fly(plant, {**LONG_STEP, "pid.anti_windup": False})
    saturated = commanded_tilt(with_aw) >= 0.1745 - 1e-9
    assert np.sum(saturated) * (with_aw.t[1] - with_aw.t[0]) > 3.0   # several seconds at the limit
    overshoot = with_aw.column("x").max() - 20.0
    assert overshoot < 0.01 * 20.0, overshoot
    assert abs(with_aw.column("x")[-1] - 20.0) < 0.01
    assert without.column("x").max() - 20.0 > 0.5 * 20.0


@pytest.mark.parametrize("plant", PLANTS)
def test_tilt_limit_is_respected(plant):
    """The commanded attitude never tilts beyond tilt_max; the flown one by at most the
    attitude loop's transient (0.01 rad)."""
    result = fly(plant, {**LONG_STEP, "sim.duration": 8.0})
    assert commanded_tilt(result).max() <= 0.1745 + 1e-9
    assert abs(commanded_tilt(result).max() - 0.1745) < 1e-9        # it was reached
    assert tilt_of(result).max() < 0.1745 + 0.01, tilt_of(result).max()


def test_vertical_priority_keeps_the_altitude():
    """A 10 m lateral step on the Crazyflie with a 69 deg tilt limit: the lateral demand takes
    the thrust to its ceiling T_max = 4 k_eta w_max^2 (1.95 m g) for most of a second. The
    vertical thrust is kept and the horizontal cut, so the altitude holds within 5 cm; scaling
    the whole thrust vector to T_max at the tilt limit instead would leave T_max cos(69 deg)
    = 0.70 m g and lose 0.5 m in that time."""
    result = fly("crazyflie", {**HOVER, "reference.x_d": 10.0, "sim.duration": 10.0,
                               "pid.tilt_max": 1.2})
    v = result.scenario.vehicle
    t_max = 4 * v.k_eta * v.rotor_speed_max ** 2
    at_ceiling = result.column("u") >= (1 - 1e-9) * t_max
    seconds = np.sum(at_ceiling) * (result.t[1] - result.t[0])
    assert seconds > 0.5, seconds
    weight = v.mass * result.scenario.plant.g
    scaled_loss = 0.5 * (weight - t_max * math.cos(1.2)) / v.mass * seconds ** 2
    assert scaled_loss > 0.3
    assert np.abs(result.column("z") - 1.0).max() < 0.05


# --- every plant, every reference -------------------------------------------------------------

REFERENCES = {
    "setpoint": {"reference.kind": "setpoint", "reference.x_d": 1.0, "reference.y_d": -0.5,
                 "reference.z_d": 1.5},
    "circle": {"reference.kind": "circle"},
    "lissajous": {"reference.kind": "lissajous", "reference.A": 1.0, "reference.B": 0.5,
                  "reference.a": 1.0, "reference.b": 2.0, "reference.height": 1.0,
                  "initial.x": 0.0},
    "polynomial": {"reference.kind": "polynomial", "initial.x": 0.0,
                   "reference.waypoints": [[0, 0, 1], [1, 0, 1.5], [1, 1, 1], [0, 1, 1.2]]},
}


@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize("kind", [*REFERENCES, "file"])
def test_flies_every_reference_on_both_plants(plant, kind, tmp_path):
    """Each reference kind on the paper's plant and both vehicles, within the domain and on the
    path at the end: the position error of the last second below 10 cm (measured 0.01 to 6.9
    cm, the largest the Lissajous on the paper's plant, whose y runs at 2 rad/s). On the rigid
    body the polynomial and the file also yaw; on the paper's plant, whose thrust does not turn
    with yaw (eq. 1), a geometric controller is flown at psi_d = 0."""
    keys = {"initial.x": 1.0, "initial.y": 0.0, "initial.z": 1.0, "sim.duration": 12.0}
    if kind == "file":
        t = np.linspace(0.0, 12.0, 241)
        yaw = 0.3 * np.sin(0.4 * t) if plant != "paper" else 0 * t
        rows = np.column_stack([t, np.sin(0.5 * t), 0.5 * np.sin(t), 1 + 0.2 * np.sin(0.7 * t),
                                yaw])
        path = tmp_path / "path.csv"
        np.savetxt(path, rows, delimiter=",", header="t,x,y,z,psi", comments="")
        keys.update({"reference.kind": "file", "reference.file": str(path), "initial.x": 0.0})
    else:
        keys.update(REFERENCES[kind])
        if kind == "polynomial" and plant != "paper":
            keys["reference.waypoints"] = [[0, 0, 1, 0], [1, 0, 1.5, 0.5], [1, 1, 1, 1.0],
                                           [0, 1, 1.2, 0.5]]
    result = fly(plant, keys)
    last = result.t >= result.t[-1] - 1.0
    e = np.sqrt(sum((result.column(a)[last] - result.column(a + "_d")[last]) ** 2
                    for a in "xyz"))
    assert e.max() < 0.10, e.max()


def test_rotorpy_adapter_runs_the_pid():
    """quadsmc.rotorpy takes the PID by name: at RotorPy's hover state it commands the hover
    rotor speeds."""
    from quadsmc.rotorpy import QuadsmcController
    from quadsmc.vehicles import hover_speed
    params = {k: v for k, v in VEHICLES["crazyflie"].items() if k not in ("kp_att", "kd_att",
                                                                          "aero")}
    ctl = QuadsmcController(params, controller="pid", scenario="crazyflie-circle")
    state = {"x": np.array([1.0, 0.0, 1.0]), "v": np.zeros(3), "q": np.array([0, 0, 0, 1.0]),
             "w": np.zeros(3), "rotor_speeds": np.full(4, 1789.0)}
    flat = {"x": np.array([1.0, 0.0, 1.0]), "yaw": 0.0}
    out = ctl.update(0.0, state, flat)
    assert out["cmd_motor_speeds"] == pytest.approx(
        np.full(4, hover_speed(VEHICLES["crazyflie"])), rel=1e-9)


# --- an independent oracle: PX4's formulas on quaternions, the first tick ---------------------

def _qmul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw])


def _qconj(q):
    return np.array([q[0], -q[1], -q[2], -q[3]])


def _quat_of(R):
    from scipy.spatial.transform import Rotation
    x, y, z, w = Rotation.from_matrix(R).as_quat()
    return np.array([w, x, y, z])


def _px4_first_tick(c, model_mass, g, inertia, p, v, R, w, sp_p, sp_v, sp_a, yaw, yaw_rate,
                    t_max):
    """PX4's cascade at its first tick (integrators and derivative filters zero), written from
    PositionControl, ControlMath and AttitudeControl in ENU: thrust and moment."""
    a = sp_a + c["velocity_p"] * (sp_v + c["position_p"] * (sp_p - p) - v)
    body_z = np.array([a[0], a[1], g]) / np.linalg.norm([a[0], a[1], g])
    angle = min(math.acos(body_z[2]), c["tilt_max"])            # limitTilt
    rejection = body_z - body_z[2] * np.array([0, 0, 1.0])
    body_z = math.cos(angle) * np.array([0, 0, 1.0]) + math.sin(angle) * rejection / np.linalg.norm(
        rejection)
    thrust = max(model_mass * (g + a[2]) / body_z[2], c["thrust_min"] * model_mass * g)
    F = thrust * body_z
    margin = c["margin"] * t_max / c["thrust_max"]
    F[2] = min(F[2], math.sqrt(t_max ** 2 - min(np.hypot(F[0], F[1]), margin) ** 2))
    xy_max = math.sqrt(max(t_max ** 2 - F[2] ** 2, 0.0))
    if np.hypot(F[0], F[1]) > xy_max:
        F[:2] *= xy_max / np.hypot(F[0], F[1])
    b3 = F / np.linalg.norm(F)                                   # bodyzToAttitude
    y_c = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
    b1 = np.cross(y_c, b3)
    b1 /= np.linalg.norm(b1)
    R_d = np.column_stack([b1, np.cross(b3, b1), b3])
    q, q_d = _quat_of(R), _quat_of(R_d)                          # AttitudeControl::update
    e_z, e_zd = R[:, 2], R_d[:, 2]
    q_red = np.concatenate([[1 + e_z @ e_zd], np.cross(e_z, e_zd)])
    q_red /= np.linalg.norm(q_red)
    q_dred = _qmul(q_red, q)
    q_mix = _qmul(_qconj(q_dred), q_d)
    q_mix = q_mix if q_mix[0] >= 0 else -q_mix
    weight = c["yaw_weight"]
    q_d2 = _qmul(q_dred, np.array([math.cos(weight * math.acos(np.clip(q_mix[0], -1, 1))), 0, 0,
                                   math.sin(weight * math.asin(np.clip(q_mix[3], -1, 1)))]))
    q_e = _qmul(_qconj(q), q_d2)
    q_e = q_e if q_e[0] >= 0 else -q_e
    gain = c["attitude_p"] / np.array([1, 1, weight])
    rate_sp = 2 * q_e[1:] * gain + R.T[:, 2] * yaw_rate
    rate_sp = np.clip(rate_sp, -c["rate_max"], c["rate_max"])
    alpha = c["rate_p"] * (rate_sp - w)                          # RateControl, first tick
    J = np.diag(inertia)
    return np.linalg.norm(F), J @ alpha + np.cross(w, J @ w)


def test_first_tick_equals_px4s_formulas_on_quaternions():
    """The core (which forms no quaternions: pid_attitude.c) against PX4's AttitudeControl
    written on quaternions as PX4 writes it (acos and asin of q_mix, the shortest arc q_red), and
    the position, velocity and thrust steps before it, at random states, set-points and yaws on
    the Crazyflie: thrust and moment equal to rounding."""
    sc = load_scenario("crazyflie-circle", {"reference.kind": "setpoint"})
    owner = core.to_c(sc, "pid")
    params = ffi.addressof(owner.controller)
    pid = owner.controller.pid
    gains = {name: np.array(list(getattr(pid, name))) for name in
             ("position_p", "velocity_p", "attitude_p", "rate_max", "rate_p")}
    gains.update(tilt_max=pid.tilt_max, thrust_min=pid.thrust_min, thrust_max=pid.thrust_max,
                 margin=pid.thrust_xy_margin, yaw_weight=pid.yaw_weight)
    v = sc.vehicle
    t_max = pid.thrust_max * 4 * sc.model.k_eta * v.rotor_speed_max ** 2
    inertia = np.array([sc.model.Ixx, sc.model.Iyy, sc.model.Izz])
    rng = np.random.default_rng(7)
    memory = ffi.new("qs_controller_memory *")
    m = ffi.new("qs_measurement *")
    sp = ffi.new("qs_setpoint *")
    command = ffi.new("qs_command *")
    for _ in range(200):
        p, vel = rng.normal(0, 0.3, 3), rng.normal(0, 0.5, 3)
        euler = rng.uniform(-0.6, 0.6, 3) * np.array([1, 1, 5])
        rates = rng.normal(0, 1.0, 3)
        lib.qs_measurement_from_paper_state(list(p) + list(euler) + list(vel) + list(rates), 1, m)
        R = np.array(list(m.rotation)).reshape(3, 3)
        w = np.array(list(m.body_rate))
        sp_p, sp_v, sp_a = rng.normal(0, 0.3, 3), rng.normal(0, 0.5, 3), rng.normal(0, 2, 3)
        yaw, yaw_rate = rng.uniform(-3, 3), rng.normal(0, 0.5)
        sp.position, sp.velocity, sp.acceleration = list(sp_p), list(sp_v), list(sp_a)
        sp.yaw, sp.yaw_rate = yaw, yaw_rate
        lib.qs_controller_reset(memory)
        lib.qs_controller_update(params, memory, 0.0, 1e-3, m, sp, command, ffi.NULL)
        thrust, moment = _px4_first_tick(gains, sc.model.m, sc.model.g, inertia, p, vel, R, w,
                                         sp_p, sp_v, sp_a, yaw, yaw_rate, t_max)
        assert command.thrust == pytest.approx(thrust, rel=1e-12)
        scale = np.abs(moment).max() + 1e-9
        assert np.abs(np.array(list(command.torque)) - moment).max() < 1e-9 * scale
