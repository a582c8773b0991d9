"""quadsmc.rotorpy: quadsmc's controllers flown inside RotorPy 3.0.0 (against the real RotorPy)."""
from __future__ import annotations

import numpy as np
import pytest

from quadsmc.scenario import ScenarioError

rotorpy = pytest.importorskip("rotorpy", reason="RotorPy is an optional extra: "
                              "pip install 'quadsmc[rotorpy]' (the test extra installs it)")

from rotorpy.controllers.quadrotor_control import SE3Control  # noqa: E402
from rotorpy.environments import Environment  # noqa: E402
from rotorpy.trajectories.circular_traj import ThreeDCircularTraj  # noqa: E402
from rotorpy.trajectories.hover_traj import HoverTraj  # noqa: E402
from rotorpy.vehicles.crazyflie_params import quad_params as crazyflie  # noqa: E402
from rotorpy.vehicles.hummingbird_params import quad_params as hummingbird  # noqa: E402
from rotorpy.vehicles.multirotor import Multirotor  # noqa: E402

from quadsmc.rotorpy import QuadsmcController, vehicle_overrides  # noqa: E402

TIGHT = {"method": "RK45", "rtol": 1e-10, "atol": 1e-12}


def _fly(params, controller, trajectory, start, t_final=2.0, rate=100):
    hover = np.sqrt(params["mass"] * 9.81 / (4 * params["k_eta"]))
    state = {"x": np.array(start, dtype=float), "v": np.zeros(3), "q": np.array([0, 0, 0, 1.0]),
             "w": np.zeros(3), "wind": np.zeros(3), "rotor_speeds": np.full(4, hover)}
    vehicle = Multirotor(params, initial_state=state, control_abstraction="cmd_motor_speeds",
                         aero=True, integrator_kwargs=TIGHT)
    env = Environment(vehicle=vehicle, controller=controller, trajectory=trajectory,
                      sim_rate=rate)
    np.random.seed(0)
    result = env.run(t_final=t_final, terminate=False, plot=False, animate_bool=False,
                     verbose=False)
    assert result["exit"].name == "TIMEOUT", result["exit"]
    return result


@pytest.mark.parametrize("params", [crazyflie, hummingbird], ids=["crazyflie", "hummingbird"])
def test_quadsmc_se3_inside_rotorpy_flies_as_rotorpys_se3(params):
    """The same law (SE3Control) run through quadsmc's core, with the mixer clipping as RotorPy
    does: the same flight to rounding. (RotorPy's controller hands the plant sgn(f) sqrt(|f| /
    k_eta), negative where a rotor would have to pull, and the plant clips; quadsmc's mixer
    returns the clipped speeds, so the commands are compared after RotorPy's clip.)"""
    traj = ThreeDCircularTraj(center=np.array([0, 0, 1.0]), radius=np.array([1, 1, 0.0]),
                              freq=np.array([0.2, 0.2, 0.0]))
    theirs = _fly(params, SE3Control(params), traj, [1.0, 0.0, 1.0])
    ours = _fly(params, QuadsmcController(params, "se3", overrides={"mixer.saturation": "clip"}),
                traj, [1.0, 0.0, 1.0])
    assert np.abs(ours["state"]["x"] - theirs["state"]["x"]).max() < 1e-9
    clipped = np.clip(theirs["control"]["cmd_motor_speeds"], params["rotor_speed_min"],
                      params["rotor_speed_max"])
    np.testing.assert_allclose(ours["control"]["cmd_motor_speeds"], clipped, rtol=1e-9,
                               atol=1e-6)


@pytest.mark.parametrize("controller", ["ftsmc", "ntsmc"])
def test_the_paper_laws_fly_rotorpys_crazyflie(controller):
    """The paper's FTSMC and NTSMC (Table 1 gains) as RotorPy controllers: a 0.5 m step flown by
    RotorPy's Crazyflie converges toward the set-point without leaving RotorPy's safe set."""
    result = _fly(crazyflie, QuadsmcController(crazyflie, controller), HoverTraj(
        x0=np.array([0.5, 0.0, 1.0])), [0.0, 0.0, 1.0], t_final=6.0)
    x = result["state"]["x"]
    assert abs(x[-1, 0] - 0.5) < 0.5 * abs(x[0, 0] - 0.5)
    assert np.abs(x[:, 2] - 1.0).max() < 0.2


def test_vehicle_overrides_take_rotorpys_dictionary():
    keys = vehicle_overrides(hummingbird)
    assert keys["vehicle.mass"] == 0.5 and keys["vehicle.k_h"] == 3.39e-3
    assert len(keys["vehicle.rotor_pos"]) == 4
    with pytest.raises(ScenarioError, match="missing mass"):
        vehicle_overrides({k: v for k, v in hummingbird.items() if k != "mass"})


def test_bad_controller_or_rate_is_refused():
    with pytest.raises(ScenarioError, match="controller 'lqr'"):
        QuadsmcController(crazyflie, "lqr")
    with pytest.raises(ScenarioError, match="rate_hz"):
        QuadsmcController(crazyflie, "se3", rate_hz=0.0)
