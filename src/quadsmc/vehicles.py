"""Vehicle presets of the rigid-body plant: RotorPy 3.0.0's parameter dictionaries, as data.

The keys are RotorPy's (`rotorpy/vehicles/crazyflie_params.py`, `hummingbird_params.py`), so a
`[vehicle]` table in a scenario overrides them by the names RotorPy users know; the values and
their sources are in docs/vehicles.md. `kp_att` and `kd_att` are RotorPy's attitude gains of its
SE3Control for that vehicle; they seed the `[se3]` defaults.
"""
from __future__ import annotations

import math
from typing import Any, Dict, List

_DIAGONAL = 0.70710678118


def _quad_x(arm: float) -> List[List[float]]:
    """RotorPy's quad-X: rotors 1-4 at (+,+), (+,-), (-,-), (-,+) times arm / sqrt(2)."""
    return [[arm * _DIAGONAL, arm * _DIAGONAL, 0.0], [arm * _DIAGONAL, -arm * _DIAGONAL, 0.0],
            [-arm * _DIAGONAL, -arm * _DIAGONAL, 0.0], [-arm * _DIAGONAL, arm * _DIAGONAL, 0.0]]


VEHICLES: Dict[str, Dict[str, Any]] = {
    # Bitcraze Crazyflie 2.0 (RotorPy 3.0.0 crazyflie_params.py): Forster 2015 system
    # identification for k_eta and k_m; tau_m from Eschmann et al. 2024.
    "crazyflie": {
        "mass": 0.03, "Ixx": 1.43e-5, "Iyy": 1.43e-5, "Izz": 2.89e-5,
        "Ixy": 0.0, "Ixz": 0.0, "Iyz": 0.0,
        "rotor_pos": _quad_x(0.043), "rotor_directions": [1.0, -1.0, 1.0, -1.0],
        "c_Dx": 0.0, "c_Dy": 0.0, "c_Dz": 0.0,
        "k_eta": 2.3e-08, "k_m": 7.8e-10, "k_d": 10.2506e-07, "k_z": 7.553e-07,
        "k_h": 0.0, "k_flap": 0.0,
        "tau_m": 0.072, "rotor_speed_min": 0.0, "rotor_speed_max": 2500.0,
        "aero": True, "kp_att": 310.0, "kd_att": 57.0,
    },
    # AscTec Hummingbird (RotorPy 3.0.0 hummingbird_params.py).
    "hummingbird": {
        "mass": 0.5, "Ixx": 3.65e-3, "Iyy": 3.68e-3, "Izz": 7.03e-3,
        "Ixy": 0.0, "Ixz": 0.0, "Iyz": 0.0,
        "rotor_pos": _quad_x(0.17), "rotor_directions": [1.0, -1.0, 1.0, -1.0],
        "c_Dx": 0.5e-2, "c_Dy": 0.5e-2, "c_Dz": 1e-2,
        "k_eta": 5.57e-06, "k_m": 1.36e-07, "k_d": 1.19e-04, "k_z": 2.32e-04,
        "k_h": 3.39e-3, "k_flap": 0.0,
        "tau_m": 0.005, "rotor_speed_min": 0.0, "rotor_speed_max": 1500.0,
        "aero": True, "kp_att": 544.0, "kd_att": 46.64,
    },
}

VEHICLE_NAMES = tuple(VEHICLES)


def vehicle_values(name: str) -> Dict[str, Any]:
    """A fresh copy of a preset's values (nested lists copied too)."""
    values = dict(VEHICLES[name])
    values["rotor_pos"] = [list(r) for r in values["rotor_pos"]]
    values["rotor_directions"] = list(values["rotor_directions"])
    return values


def hover_speed(values: Dict[str, Any], g: float = 9.81) -> float:
    """sqrt(m g / (n k_eta)): the rotor speed of every rotor in a level hover in still air."""
    return math.sqrt(values["mass"] * g / (len(values["rotor_pos"]) * values["k_eta"]))


# PX4's reference airframe: the x500 of its Gazebo simulator (PX4-gazebo-models, models/x500_base
# and models/x500: mass 2.0 kg, inertia 0.0216667, 0.0216667, 0.04 kg m^2, rotors at
# (+-0.174, +-0.174) m, motorConstant 8.54858e-6 N/(rad/s)^2, momentConstant 0.016 m,
# maxRotVelocity 1000 rad/s). PX4's default gains are tuned for airframes like it.
PX4_REFERENCE_AIRFRAME: Dict[str, Any] = {
    "mass": 2.0, "Ixx": 0.0216667, "Iyy": 0.0216667, "Izz": 0.04,
    "rotor_pos": [[0.174, -0.174, 0.0], [-0.174, 0.174, 0.0], [0.174, 0.174, 0.0],
                  [-0.174, -0.174, 0.0]],
    "rotor_directions": [1.0, 1.0, -1.0, -1.0],
    "k_eta": 8.54858e-06, "k_m": 0.016 * 8.54858e-06, "rotor_speed_max": 1000.0,
}


def px4_authority(values: Dict[str, Any]) -> List[float]:
    """The angular acceleration (rad/s^2 about x, y, z) of one unit of PX4's normalised torque
    on a vehicle (a dict with RotorPy's keys): px4_torque_unit over the diagonal inertia."""
    unit = px4_torque_unit(values["rotor_pos"], values["rotor_directions"], values["k_eta"],
                           values["k_m"], values["rotor_speed_max"])
    return [unit[0] / values["Ixx"], unit[1] / values["Iyy"], unit[2] / values["Izz"]]


def px4_time_scale(values: Dict[str, Any]) -> float:
    """c = sqrt(alpha / alpha_x500), alpha the smaller roll and pitch authority (px4_authority):
    the ratio of time scales of two Froude-similar multirotors (t ~ sqrt(l / g), alpha ~ g / l),
    by which PX4's tuning of its reference airframe is carried to this vehicle."""
    mine = px4_authority(values)
    reference = px4_authority(PX4_REFERENCE_AIRFRAME)
    return math.sqrt(min(mine[0], mine[1]) / min(reference[0], reference[1]))


def px4_torque_unit(rotor_pos: List[List[float]], rotor_directions: List[float], k_eta: float,
                    k_m: float, rotor_speed_max: float) -> List[float]:
    """The body moment (N m about x, y, z) of one unit of PX4's normalised torque on a rotor
    layout: what PX4's control allocator (ControlAllocationPseudoInverse, with its roll-pitch-yaw
    normalisation) makes of a unit torque command, the actuators being rotor thrusts in units of
    the full rotor thrust f_max = k_eta w_max^2. With A the allocation (T, M) = A f and A^+ its
    pseudo-inverse (columns a_x, a_y, a_z for the moments): roll and pitch share the scale
    f_max / sqrt(max(|a_x|^2, |a_y|^2) / (n / 2)), yaw has f_max / max |a_z|. On a quad-X of
    arm l this is 2 l f_max about x and y and 4 (k_m / k_eta) f_max about z."""
    import numpy as np
    ratio = k_m / k_eta
    allocation = np.array([[1.0] * len(rotor_pos), [r[1] for r in rotor_pos],
                           [-r[0] for r in rotor_pos], [d * ratio for d in rotor_directions]])
    mix = np.linalg.pinv(allocation)
    f_max = k_eta * rotor_speed_max ** 2
    n = len(rotor_pos)
    roll_pitch = math.sqrt(max(mix[:, 1] @ mix[:, 1], mix[:, 2] @ mix[:, 2]) / (n / 2.0))
    yaw = float(np.max(np.abs(mix[:, 3])))
    return [f_max / roll_pitch, f_max / roll_pitch, f_max / yaw]
