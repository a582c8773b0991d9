"""The rigid-body plant, the SE(3) controller and the mixer against the real RotorPy 3.0.0.

At random states (attitude, rates, velocities, rotor speeds, wind; quaternions slightly off unit
length, as RotorPy's integrator hands them to its derivative), quadsmc's qs_rigid_body_derivative
equals RotorPy's Multirotor._s_dot_fn for the same state and the same clipped commands, for the
crazyflie, the hummingbird and a vehicle with every aerodynamic term, products of inertia and
rotors off the x-y plane; qs_se3_update with the CLIP mixer equals SE3Control.update; and the
mixer's allocation is RotorPy's f_to_TM and TM_to_f. Skipped when RotorPy 3.0.0 is not
installed (it is an optional extra: `pip install rotorpy==3.0.0`, part of the `test` extra).
"""
from __future__ import annotations

import copy
from importlib import metadata

import numpy as np
import pytest

rotorpy = pytest.importorskip(
    "rotorpy", reason="RotorPy is not installed (pip install rotorpy==3.0.0): nothing to check against")
if metadata.version("rotorpy") != "3.0.0":
    pytest.skip(f"the cross-check is against RotorPy 3.0.0, {metadata.version('rotorpy')} is "
                "installed", allow_module_level=True)

from rotorpy.controllers.quadrotor_control import SE3Control  # noqa: E402
from rotorpy.vehicles.crazyflie_params import quad_params as CRAZYFLIE  # noqa: E402
from rotorpy.vehicles.hummingbird_params import quad_params as HUMMINGBIRD  # noqa: E402
from rotorpy.vehicles.multirotor import Multirotor  # noqa: E402

from quadsmc._core import ffi, lib  # noqa: E402

G = 9.81  # RotorPy's gravity (Multirotor and SE3Control hard-code it)


def every_term() -> dict:
    """The hummingbird with every term of the wrench non-zero: translational lift, rotor drag,
    flapping and parasitic drag, products of inertia, and rotors 2 cm above the centre of mass
    (so that r_i x H_i has every component)."""
    p = copy.deepcopy(HUMMINGBIRD)
    p["k_flap"] = 2e-5
    p["Ixy"], p["Ixz"], p["Iyz"] = 1.1e-4, -0.7e-4, 0.4e-4
    p["rotor_pos"] = {k: v + np.array([0.0, 0.0, 0.02]) for k, v in p["rotor_pos"].items()}
    return p


VEHICLES = {"crazyflie": CRAZYFLIE, "hummingbird": HUMMINGBIRD, "every-term": every_term()}


def rigid_body_params(d: dict, aero: bool = True):
    """qs_rigid_body_params from a RotorPy parameter dict (the minimal version of this test; the
    scenario layer has its own)."""
    p = ffi.new("qs_rigid_body_params *")
    p.mass = d["mass"]
    p.g = G
    J = [[d["Ixx"], d["Ixy"], d["Ixz"]], [d["Ixy"], d["Iyy"], d["Iyz"]],
         [d["Ixz"], d["Iyz"], d["Izz"]]]
    for i in range(3):
        for j in range(3):
            p.inertia[3 * i + j] = J[i][j]
    p.rotors.n_rotors = d["num_rotors"]
    for i, r in enumerate(d["rotor_pos"].values()):
        for k in range(3):
            p.rotors.position[i][k] = float(r[k])
        p.rotors.direction[i] = float(d["rotor_directions"][i])
    p.k_eta, p.k_m = d["k_eta"], d["k_m"]
    p.k_d, p.k_z = d.get("k_d", 0.0), d.get("k_z", 0.0)
    p.k_h, p.k_flap = d.get("k_h", 0.0), d.get("k_flap", 0.0)
    p.c_d = [d.get("c_Dx", 0.0), d.get("c_Dy", 0.0), d.get("c_Dz", 0.0)]
    p.tau_m = d["tau_m"]
    p.rotor_speed_min, p.rotor_speed_max = d["rotor_speed_min"], d["rotor_speed_max"]
    p.aero = int(aero)
    assert lib.qs_rigid_body_init(p) == 0
    return p


def random_state(rng: np.random.Generator, d: dict, unit: bool = False) -> dict:
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    if not unit:
        q *= rng.uniform(0.97, 1.03)
    return {"x": rng.uniform(-5, 5, 3), "v": rng.uniform(-8, 8, 3), "q": q,
            "w": rng.uniform(-6, 6, 3), "wind": rng.uniform(-5, 5, 3),
            "rotor_speeds": rng.uniform(d["rotor_speed_min"], d["rotor_speed_max"], 4)}


def quaternion_product(a, b) -> np.ndarray:
    """a b for quaternions (i, j, k, w)."""
    (x1, y1, z1, w1), (x2, y2, z2, w2) = a, b
    return np.array([w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2, w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                     w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2, w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2])


def state_vector(s: dict) -> np.ndarray:
    return np.concatenate([s["x"], s["v"], s["q"], s["w"], s["rotor_speeds"]])


def blockwise_relative_error(ours: np.ndarray, theirs: np.ndarray, blocks) -> float:
    """max over the blocks (x_dot, v_dot, q_dot, w_dot, rotor accelerations) of
    max |ours - theirs| / max |theirs| in that block: each block is measured on its own scale."""
    worst = 0.0
    for a, b in blocks:
        scale = np.max(np.abs(theirs[a:b]))
        worst = max(worst, float(np.max(np.abs(ours[a:b] - theirs[a:b])) / scale))
    return worst


@pytest.mark.parametrize("name", list(VEHICLES))
@pytest.mark.parametrize("aero", [True, False])
def test_derivative_equals_rotorpy(name, aero):
    d = VEHICLES[name]
    rotorpy_vehicle = Multirotor(d, aero=aero)
    p = rigid_body_params(d, aero)
    rng = np.random.default_rng(20240 + len(name) + aero)
    ours = ffi.new("qs_real[21]")
    state = ffi.new("qs_real[21]")
    command = ffi.new("qs_real[8]")
    wind = ffi.new("qs_real[3]")
    worst = 0.0
    for _ in range(300):
        s = random_state(rng, d)
        # commands beyond the limits: RotorPy clips them in step() before _s_dot_fn, quadsmc in
        # the derivative
        cmd = rng.uniform(-0.2, 1.2, 4) * d["rotor_speed_max"]
        clipped = np.clip(cmd, d["rotor_speed_min"], d["rotor_speed_max"])
        packed = Multirotor._pack_state(s)
        theirs = rotorpy_vehicle._s_dot_fn(0.0, packed, clipped)
        theirs = np.concatenate([theirs[:13], theirs[16:]])
        state[0:17] = state_vector(s).tolist()
        command[0:4] = cmd.tolist()
        wind[0:3] = s["wind"].tolist()
        lib.qs_rigid_body_derivative(p, state, command, wind, ffi.NULL, ours)
        mine = np.array(ffi.unpack(ours, 17))
        worst = max(worst, blockwise_relative_error(
            mine, theirs, [(0, 3), (3, 6), (6, 10), (10, 13), (13, 17)]))
    print(f"{name} aero={aero}: derivative max relative error {worst:.2e}")
    assert worst < 1e-12


def test_every_term_is_exercised():
    """The every-term vehicle really has each aerodynamic term: switching any one of them off
    changes RotorPy's derivative, so the agreement above covers it."""
    d = VEHICLES["every-term"]
    rng = np.random.default_rng(7)
    s = random_state(rng, d, unit=True)
    packed = Multirotor._pack_state(s)
    full = Multirotor(d)._s_dot_fn(0.0, packed, s["rotor_speeds"])
    for key in ["k_d", "k_z", "k_h", "k_flap", "c_Dx", "c_Dz", "Ixy"]:
        e = copy.deepcopy(d)
        e[key] = 0.0
        changed = Multirotor(e)._s_dot_fn(0.0, packed, s["rotor_speeds"])
        assert np.max(np.abs(changed[10:13] - full[10:13])) > 1e-6 * np.max(np.abs(full[10:13])) \
            or np.max(np.abs(changed[3:6] - full[3:6])) > 1e-6 * np.max(np.abs(full[3:6])), key


def se3_objects(d: dict):
    gains = ffi.new("qs_se3_params *")
    gains.kp_position = [6.5, 6.5, 15.0]
    gains.kd_position = [4.0, 4.0, 9.0]
    gains.kp_attitude = d.get("kp_att", 310)
    gains.kd_attitude = d.get("kd_att", 57.0)
    model = ffi.new("qs_vehicle_model *")
    model.mass = d["mass"]
    model.g = G
    J = [d["Ixx"], d["Ixy"], d["Ixz"], d["Ixy"], d["Iyy"], d["Iyz"], d["Ixz"], d["Iyz"], d["Izz"]]
    model.inertia = J
    mixer = ffi.new("qs_mixer *")
    p = rigid_body_params(d)
    assert lib.qs_mixer_init(mixer, ffi.addressof(p, "rotors"), d["k_eta"], d["k_m"],
                             d["rotor_speed_min"], d["rotor_speed_max"],
                             lib.QS_SATURATION_CLIP) == 0
    return gains, model, mixer, p


@pytest.mark.parametrize("name", list(VEHICLES))
def test_se3_and_clip_mixer_equal_rotorpy(name):
    d = VEHICLES[name]
    controller = SE3Control(d)
    gains, model, mixer, p = se3_objects(d)
    rng = np.random.default_rng(99 + len(name))
    state = ffi.new("qs_real[21]")
    measurement = ffi.new("qs_measurement *")
    setpoint = ffi.new("qs_setpoint *")
    command = ffi.new("qs_command *")
    speeds = ffi.new("qs_real[8]")
    worst = {"thrust": 0.0, "moment": 0.0, "speeds": 0.0}
    saturated_cases = 0
    for case in range(300):
        s = random_state(rng, d, unit=True)
        s["x"] = rng.uniform(-1, 1, 3)
        s["v"] = rng.uniform(-2, 2, 3)
        s["w"] = rng.uniform(-3, 3, 3)
        if case % 2:   # near hover: a tilt within ~0.1 rad, slow rates, so that some fit
            tilt = np.concatenate([rng.uniform(-0.05, 0.05, 2), [0.0, 1.0]])
            yaw = rng.uniform(-np.pi, np.pi)
            s["q"] = quaternion_product([0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2)],
                                        tilt / np.linalg.norm(tilt))
            s["w"] = rng.uniform(-0.2, 0.2, 3)
        spread = 0.05 if case % 2 else 1.0
        flat = {"x": s["x"] + spread * rng.uniform(-1.5, 1.5, 3),
                "x_dot": s["v"] + spread * rng.uniform(-2, 2, 3),
                "x_ddot": spread * rng.uniform(-3, 3, 3), "x_dddot": rng.uniform(-5, 5, 3),
                "x_ddddot": rng.uniform(-5, 5, 3),
                "yaw": yaw + spread * rng.uniform(-3, 3) if case % 2 else rng.uniform(-np.pi, np.pi),
                "yaw_dot": rng.uniform(-2, 2), "yaw_ddot": rng.uniform(-2, 2)}
        theirs = controller.update(0.0, s, flat)
        state[0:17] = state_vector(s).tolist()
        lib.qs_rigid_body_measure(p, state, measurement)
        setpoint.position = flat["x"].tolist()
        setpoint.velocity = flat["x_dot"].tolist()
        setpoint.acceleration = flat["x_ddot"].tolist()
        setpoint.jerk = flat["x_dddot"].tolist()
        setpoint.snap = flat["x_ddddot"].tolist()
        setpoint.yaw, setpoint.yaw_rate = flat["yaw"], flat["yaw_dot"]
        setpoint.yaw_acceleration = flat["yaw_ddot"]
        lib.qs_se3_update(gains, model, measurement, setpoint, command)
        assert command.kind == lib.QS_COMMAND_MOMENT
        saturated = lib.qs_mixer_allocate(mixer, command.thrust, command.torque, speeds)
        clipped = np.clip(theirs["cmd_motor_speeds"], d["rotor_speed_min"], d["rotor_speed_max"])
        saturated_cases += saturated
        assert saturated == int(np.any(clipped != theirs["cmd_motor_speeds"]))
        # F_des . b3 relative to |F_des|: at large tilts the projection itself is small
        worst["thrust"] = max(worst["thrust"], abs(command.thrust - theirs["cmd_thrust"])
                              / (d["mass"] * np.linalg.norm(theirs["cmd_acc"])))
        moment = np.array(list(command.torque))
        worst["moment"] = max(worst["moment"], float(np.max(np.abs(moment - theirs["cmd_moment"]))
                                                     / np.max(np.abs(theirs["cmd_moment"]))))
        # relative to the speed range: near f = 0 the square root makes any speed ill-conditioned
        worst["speeds"] = max(worst["speeds"], float(np.max(np.abs(np.array(ffi.unpack(speeds, 4)) - clipped))
                                                     / d["rotor_speed_max"]))
    print(f"{name}: SE(3) + clip mixer max relative errors "
          + ", ".join(f"{k} {v:.2e}" for k, v in worst.items()) + f"; {saturated_cases} of 300 clipped")
    assert worst["thrust"] < 1e-12 and worst["moment"] < 1e-12 and worst["speeds"] < 1e-12
    assert 0 < saturated_cases < 300, "the random cases exercise both sides of the clip"


@pytest.mark.parametrize("name", list(VEHICLES))
def test_allocation_equals_rotorpy(name):
    d = VEHICLES[name]
    vehicle = Multirotor(d)
    _, _, mixer, _ = se3_objects(d)
    A = np.array([[mixer.allocation[r][i] for i in range(4)] for r in range(4)])
    inverse = np.array([[mixer.inverse[i][c] for c in range(4)] for i in range(4)])
    assert np.max(np.abs(A - vehicle.f_to_TM)) <= 1e-15 * np.max(np.abs(vehicle.f_to_TM))
    error = np.max(np.abs(inverse - vehicle.TM_to_f)) / np.max(np.abs(vehicle.TM_to_f))
    print(f"{name}: allocation inverse max relative error {error:.2e}")
    assert error < 1e-13


def test_quaternion_conventions_equal_scipy():
    """qs_rotation_from_quaternion and qs_quaternion_from_rotation are SciPy's from_quat/as_matrix
    and from_matrix/as_quat (the conventions RotorPy relies on), non-unit quaternions included."""
    from scipy.spatial.transform import Rotation
    rng = np.random.default_rng(5)
    q = ffi.new("qs_real[4]")
    R = ffi.new("qs_real[9]")
    back = ffi.new("qs_real[4]")
    for _ in range(500):
        quat = rng.normal(size=4) * rng.uniform(0.5, 2)
        q[0:4] = quat.tolist()
        lib.qs_rotation_from_quaternion(q, R)
        theirs = Rotation.from_quat(quat).as_matrix()
        assert np.max(np.abs(np.array(ffi.unpack(R, 9)).reshape(3, 3) - theirs)) < 1e-15
        lib.qs_quaternion_from_rotation(R, back)
        assert np.max(np.abs(np.array(ffi.unpack(back, 4)) - Rotation.from_matrix(theirs).as_quat())) < 1e-15
