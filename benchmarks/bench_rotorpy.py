"""quadsmc against RotorPy, side by side in one process (issue: "At least 1,000 times RotorPy's
steps per second, measured side by side"). Prints figures; asserts nothing; not part of the tests.

    pip install rotorpy     # the optional comparison; without it this script says so, exits 0
    python benchmarks/bench_rotorpy.py [--json] [--duration S] [--repeats N]

The two flights, made as alike as the two simulators allow:

  quadsmc  the paper scenario ("paper", FTSMC): 30 s at 1 kHz, 30,000 RK4 plant steps, the
           controller every step, every step recorded (record_every=1) and the streaming metrics
           updated; median wall time of --repeats runs (default 20).
  RotorPy  its own Environment/simulate API: Multirotor(crazyflie quad_params) with its default
           settings (aero=True, motor dynamics, RK45), SE3Control(crazyflie quad_params),
           HoverTraj at the paper's set-point (6, 6, 4) m with yaw 0, NoWind, sim_rate=1000
           (dt = 1 ms), terminate=False so it flies the whole 30 s, no plots or animation.
           Initial state as the paper's: position (1, 1, 0.1) m, velocity (0.1, 0.1, 0.1) m/s,
           roll = pitch = yaw = 0.1 rad, body rates 0, rotors at the crazyflie hover speed.
           One timed run (it takes about a minute); if a 1 s probe predicts more than
           --max-seconds for the whole flight, a 5 s flight is timed instead and the figure is
           steps/s of that shorter flight (printed as such).

Steps per second = plant steps simulated / wall seconds of the whole run call (quadsmc: core.run;
RotorPy: Environment.run, which includes its per-step sensors and its history bookkeeping, as its
users pay them).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time

import numpy as np

import quadsmc

SET_POINT = (6.0, 6.0, 4.0)         # x_d, y_d, z_d of the paper scenario
INITIAL_POSITION = (1.0, 1.0, 0.1)  # the paper's x0, y0, z0
INITIAL_VELOCITY = (0.1, 0.1, 0.1)
INITIAL_ANGLES = (0.1, 0.1, 0.1)    # roll phi, pitch theta, yaw psi (rad)
RATE_HZ = 1000.0


def time_quadsmc(repeats: int) -> dict:
    """Median wall time of the paper FTSMC run (30 s at 1 kHz, every step recorded)."""
    from quadsmc.bench import single_run
    r = single_run(repeats)
    return {"steps": r["steps"], "wall_s": r["seconds"], "wall_s_min": r["seconds_min"],
            "wall_s_max": r["seconds_max"], "repeats": repeats, "steps_per_s": r["steps_per_s"]}


def rotorpy_environment(rotorpy_modules):
    """The RotorPy flight described in the module docstring, as a fresh Environment."""
    from scipy.spatial.transform import Rotation
    env_mod, multirotor, params, control, hover, winds = rotorpy_modules
    quad_params = params.quad_params
    # RotorPy's default initial rotor speed is the crazyflie hover speed sqrt(m g / (4 k_eta)).
    hover_speed = float(np.sqrt(quad_params["mass"] * 9.81 / (4 * quad_params["k_eta"])))
    x0 = {"x": np.array(INITIAL_POSITION), "v": np.array(INITIAL_VELOCITY),
          "q": Rotation.from_euler("xyz", INITIAL_ANGLES).as_quat(),  # [i, j, k, w]
          "w": np.zeros(3), "wind": np.zeros(3),
          "rotor_speeds": np.full(quad_params["num_rotors"], hover_speed)}
    return env_mod.Environment(vehicle=multirotor.Multirotor(quad_params, initial_state=x0),
                               controller=control.SE3Control(quad_params),
                               trajectory=hover.HoverTraj(x0=np.array(SET_POINT)),
                               wind_profile=winds.NoWind(),
                               sim_rate=RATE_HZ)


def run_rotorpy(env, duration: float) -> dict:
    np.random.seed(0)  # its default mocap/IMU draw noise every step
    start = time.perf_counter()
    result = env.run(t_final=duration, terminate=False, plot=False, animate_bool=False,
                     verbose=False)
    wall = time.perf_counter() - start
    steps = len(result["time"]) - 1
    final = result["state"]["x"][-1]
    return {"duration_s": duration, "steps": steps, "wall_s": wall, "steps_per_s": steps / wall,
            "exit": str(result["exit"].value),
            "final_position_error_m": float(np.linalg.norm(final - np.array(SET_POINT)))}


def probe_rotorpy(rotorpy_modules, duration: float = 1.0) -> dict:
    """A short instrumented flight: where RotorPy's time goes and how many derivative evaluations
    solve_ivp makes per 1 ms step. Wrapping every component costs a little, so this run is not the
    timed one."""
    env = rotorpy_environment(rotorpy_modules)
    parts = {"vehicle.step (scipy solve_ivp RK45)": (env.vehicle, "step"),
             "vehicle.statedot (for the IMU)": (env.vehicle, "statedot"),
             "controller.update (SE3)": (env.controller, "update"),
             "trajectory.update": (env.trajectory, "update"),
             "mocap.measurement": (env.mocap, "measurement"),
             "imu.measurement (x2: noisy, truth)": (env.imu, "measurement"),
             "estimator.step (null)": (env.estimator, "step"),
             "wind.update": (env.wind_profile, "update")}
    spent = {name: 0.0 for name in parts}

    def timed(name, fn):
        def wrapper(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                spent[name] += time.perf_counter() - t0
        return wrapper

    for name, (obj, attr) in parts.items():
        setattr(obj, attr, timed(name, getattr(obj, attr)))
    evaluations = [0]
    s_dot = env.vehicle._s_dot_fn

    def counted(*args, **kwargs):
        evaluations[0] += 1
        return s_dot(*args, **kwargs)
    env.vehicle._s_dot_fn = counted  # looked up on the instance by step() and statedot()
    r = run_rotorpy(env, duration)
    steps = max(r["steps"], 1)
    # statedot evaluates the derivative once per step (IMU input); the rest come from solve_ivp.
    calls_statedot = steps + 1
    return {"duration_s": duration, "steps": r["steps"], "wall_s": r["wall_s"],
            "steps_per_s_instrumented": r["steps_per_s"],
            "derivative_evaluations_per_step_solve_ivp": (evaluations[0] - calls_statedot) / steps,
            "share_of_wall": {k: v / r["wall_s"] for k, v in spent.items()}}


def import_rotorpy():
    try:
        import rotorpy  # noqa: F401
        from rotorpy import environments
        from rotorpy.controllers import quadrotor_control
        from rotorpy.trajectories import hover_traj
        from rotorpy.vehicles import crazyflie_params, multirotor
        from rotorpy.wind import default_winds
    except ImportError as exc:
        return None, str(exc)
    return (environments, multirotor, crazyflie_params, quadrotor_control, hover_traj,
            default_winds), None


def rotorpy_version() -> str:
    try:
        from importlib.metadata import version
        return version("rotorpy")
    except Exception:  # pragma: no cover - metadata missing
        return "unknown"


DIFFERENCES = (
    "Not the same work per step. RotorPy (pure Python + NumPy/SciPy) integrates a 20-state "
    "rigid-body model (position, velocity, unit quaternion, body rates, wind, 4 rotor speeds; "
    "inertia tensor with gyroscopic coupling, first-order motor lag, rotor thrust k_eta w^2, rotor "
    "drag and induced-inflow aero terms) by calling scipy.integrate.solve_ivp (adaptive RK45, "
    "rtol 1e-3) afresh for every 1 ms step: {evals:.2f} derivative evaluations per step (2 to "
    "start solve_ivp and pick its first step, 6 for one RK45 step), each building dicts, a "
    "scipy Rotation and small NumPy arrays, plus one more evaluation for the IMU; around it "
    "each step it runs SE3Control (geometric attitude "
    "control and motor-speed allocation), a noisy mocap measurement, two IMU measurements, a null "
    "estimator, safety checks, and keeps every state/control/sensor dict in Python lists. "
    "quadsmc (C99) integrates the 12-state Euler-angle model of the paper's eq. (1) (thrust and "
    "torques act directly, no motor dynamics, no inertia tensor) by fixed-step RK4 (4 "
    "evaluations), with the six Table 1 sinusoidal disturbances, runs the FTSMC law and the "
    "altitude and yaw laws, records 32 doubles per step into a NumPy buffer and updates its "
    "streaming metrics. Same set-point, initial state and rate; different vehicle (RotorPy's "
    "30 g crazyflie vs the paper's 1 kg point model) and controller.")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    ap.add_argument("--repeats", type=int, default=20, help="quadsmc runs to take the median of")
    ap.add_argument("--duration", type=float, default=30.0, help="RotorPy flight length, s")
    ap.add_argument("--max-seconds", type=float, default=150.0,
                    help="if RotorPy's projected wall time exceeds this, fly 5 s instead")
    args = ap.parse_args(argv)

    modules, error = import_rotorpy()
    if modules is None:
        message = (f"RotorPy is not installed ({error}); `pip install rotorpy` to enable this "
                   "comparison. Skipped.")
        if args.json:
            print(json.dumps({"skipped": True, "reason": message}))
        else:
            print(message)
        return 0

    machine = {"machine": platform.machine(), "processor": _cpu_model(),
               "cores": os.cpu_count(), "python": platform.python_version(),
               "numpy": np.__version__, "scipy": _version("scipy"),
               "rotorpy": rotorpy_version(), "quadsmc": getattr(quadsmc, "__version__", "?")}
    q = time_quadsmc(args.repeats)
    probe = probe_rotorpy(modules)
    duration = args.duration
    scaled_note = None
    projected = duration / probe["steps_per_s_instrumented"] * RATE_HZ
    if projected > args.max_seconds:
        scaled_note = (f"the 1 s probe projected {projected:.0f} s for {duration:g} s, over "
                       f"--max-seconds {args.max_seconds:g}: timed a 5 s flight instead; its "
                       "steps/s stands for the whole flight")
        duration = 5.0
    r = run_rotorpy(rotorpy_environment(modules), duration)
    ratio = q["steps_per_s"] / r["steps_per_s"]
    differences = DIFFERENCES.format(evals=probe["derivative_evaluations_per_step_solve_ivp"])
    out = {"machine": machine, "quadsmc": q, "rotorpy": r, "rotorpy_probe": probe,
           "ratio_quadsmc_over_rotorpy": ratio, "target_ratio": 1000.0,
           "scaled": scaled_note, "differences": differences}
    if args.json:
        print(json.dumps(out, indent=2))
        return 0

    print(f"machine: {machine['processor']}, {machine['cores']} cores, Python "
          f"{machine['python']}, NumPy {machine['numpy']}, SciPy {machine['scipy']}, "
          f"RotorPy {machine['rotorpy']}")
    print(f"quadsmc  paper FTSMC, 30 s at 1 kHz, every step recorded: {q['steps']} steps in "
          f"{1e3 * q['wall_s']:.2f} ms (median of {q['repeats']}; min {1e3 * q['wall_s_min']:.2f}, "
          f"max {1e3 * q['wall_s_max']:.2f}) = {q['steps_per_s']:,.0f} steps/s")
    print(f"RotorPy  crazyflie + SE3Control, HoverTraj to {SET_POINT}, NoWind, {duration:g} s at "
          f"1 kHz: {r['steps']} steps in {r['wall_s']:.2f} s (one run) = "
          f"{r['steps_per_s']:,.1f} steps/s; exit: {r['exit']}; final position error "
          f"{r['final_position_error_m']:.3f} m")
    if scaled_note:
        print(f"         note: {scaled_note}")
    print(f"ratio    quadsmc / RotorPy = {ratio:,.0f}x steps per second "
          f"(target: at least 1,000x) -> {'met' if ratio >= 1000 else 'NOT met'}")
    print(f"RotorPy  1 s instrumented probe ({probe['steps_per_s_instrumented']:.0f} steps/s "
          f"with the wrappers): solve_ivp made "
          f"{probe['derivative_evaluations_per_step_solve_ivp']:.2f} derivative evaluations per "
          "step; share of wall time:")
    for name, share in sorted(probe["share_of_wall"].items(), key=lambda kv: -kv[1]):
        print(f"           {100 * share:5.1f}%  {name}")
    print("differs: " + differences)
    return 0


def _version(name: str) -> str:
    try:
        from importlib.metadata import version
        return version(name)
    except Exception:
        return "?"


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


if __name__ == "__main__":
    sys.exit(main())
