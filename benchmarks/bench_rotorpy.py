"""quadsmc against RotorPy on the same physics and the same flight, side by side in one process
(issue: "at least 2,000 times RotorPy's steps per second, measured side by side in one run, with
where RotorPy's time goes"). Prints figures; asserts nothing; not part of the tests.

    pip install rotorpy     # the optional comparison; without it this script says so, exits 0
    python benchmarks/bench_rotorpy.py [--json] [--duration S] [--repeats N]

The one flight, flown by both: RotorPy 3.0.0's Crazyflie (its parameters; the rigid body with
rotor drag and induced inflow, motor lag and rotor-speed limits) with SE3Control and RotorPy's
gains on ThreeDCircularTraj (radius 1 m, 0.2 Hz, 1 m up: the preset crazyflie-circle), starting at
rest on the circle with the rotors at hover speed, no wind, controller and plant at 1 kHz, 30 s.

  quadsmc  `crazyflie-circle` with --controller se3 and mixer.saturation = "clip" (RotorPy's
           allocation), the plant by RK4 at 1 kHz, every step recorded (52 doubles) and the
           streaming metrics updated; median wall time of --repeats runs (default 20).
  RotorPy  Multirotor(crazyflie quad_params, cmd_motor_speeds, aero=True, its default RK45),
           SE3Control, the trajectory above, NoWind, Environment at sim_rate = 1000 with
           terminate=False, no plots or animation. One timed run (about a minute); if a 1 s probe
           predicts more than --max-seconds for the whole flight, a 5 s flight is timed instead.

Steps per second = plant steps simulated / wall seconds of the whole run call (quadsmc: core.run;
RotorPy: Environment.run, with the per-step sensors and the history its users pay for). The two
trajectories are compared too: they agree to the accuracy of RotorPy's default integrator
(tests/test_rotorpy_crosscheck.py holds the same physics to 1e-11 m against tight integration).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time

import numpy as np

from quadsmc.bench import machine, package_version

import quadsmc

SCENARIO = "crazyflie-circle"
RATE_HZ = 1000.0
CENTER, RADIUS, FREQ = (0.0, 0.0, 1.0), (1.0, 1.0, 0.0), (0.2, 0.2, 0.0)


def quadsmc_scenario(duration: float):
    return quadsmc.load_scenario(SCENARIO, {"sim.duration": duration, "mixer.saturation": "clip",
                                            "sim.control_rate_hz": RATE_HZ, "sim.substeps": 1})


def time_quadsmc(repeats: int, duration: float) -> dict:
    """Median wall time of the flight in the core, every step recorded."""
    import statistics
    from quadsmc import core
    c = core.to_c(quadsmc_scenario(duration), "se3")
    core.run(c, 1)   # warm-up
    times, steps = [], 0
    for _ in range(repeats):
        start = time.perf_counter()
        _, summary = core.run(c, 1)
        times.append(time.perf_counter() - start)
        steps = int(summary.n_steps)
    median = statistics.median(times)
    return {"steps": steps, "wall_s": median, "wall_s_min": min(times), "wall_s_max": max(times),
            "repeats": repeats, "steps_per_s": steps / median}


def rotorpy_environment(rotorpy_modules):
    """The RotorPy flight described in the module docstring, as a fresh Environment."""
    env_mod, multirotor, params, control, circle, winds = rotorpy_modules
    quad_params = params.quad_params
    hover_speed = float(np.sqrt(quad_params["mass"] * 9.81 / (4 * quad_params["k_eta"])))
    trajectory = circle.ThreeDCircularTraj(center=np.array(CENTER), radius=np.array(RADIUS),
                                           freq=np.array(FREQ))
    x0 = {"x": np.array(trajectory.update(0.0)["x"], dtype=float), "v": np.zeros(3),
          "q": np.array([0.0, 0.0, 0.0, 1.0]), "w": np.zeros(3), "wind": np.zeros(3),
          "rotor_speeds": np.full(quad_params["num_rotors"], hover_speed)}
    vehicle = multirotor.Multirotor(quad_params, initial_state=x0,
                                    control_abstraction="cmd_motor_speeds", aero=True)
    return env_mod.Environment(vehicle=vehicle, controller=control.SE3Control(quad_params),
                               trajectory=trajectory, wind_profile=winds.NoWind(),
                               sim_rate=RATE_HZ)


def run_rotorpy(env, duration: float) -> dict:
    np.random.seed(0)  # its default mocap/IMU draw noise every step
    start = time.perf_counter()
    result = env.run(t_final=duration, terminate=False, plot=False, animate_bool=False,
                     verbose=False)
    wall = time.perf_counter() - start
    steps = len(result["time"]) - 1
    return {"duration_s": duration, "steps": steps, "wall_s": wall, "steps_per_s": steps / wall,
            "exit": str(result["exit"].value), "x": result["state"]["x"]}


def same_flight(rotorpy_x: np.ndarray, duration: float) -> dict:
    """How far quadsmc's flight is from RotorPy's (its default integrator) over the flight."""
    res = quadsmc.simulate(quadsmc_scenario(duration), "se3", record_every=1)
    ours = np.column_stack([res.column(a) for a in "xyz"])
    n = min(len(ours), len(rotorpy_x))
    return {"max_position_difference_m": float(np.abs(ours[:n] - rotorpy_x[:n]).max()),
            "samples": n}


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
        from rotorpy.trajectories import circular_traj
        from rotorpy.vehicles import crazyflie_params, multirotor
        from rotorpy.wind import default_winds
    except ImportError as exc:
        return None, str(exc)
    return (environments, multirotor, crazyflie_params, quadrotor_control, circular_traj,
            default_winds), None


def rotorpy_version() -> str:
    return package_version("rotorpy", "unknown")


DIFFERENCES = (
    "The same physics (the 20-state rigid body: position, velocity, unit quaternion, body rates, "
    "wind, 4 rotor speeds; inertia with gyroscopic coupling, first-order motor lag, thrust k_eta "
    "w^2, rotor drag and induced inflow), the same controller (SE3Control, RotorPy's gains) and "
    "allocation (clipped), the same trajectory and rate. What differs is how each step is done. "
    "RotorPy (Python + NumPy/SciPy) calls scipy.integrate.solve_ivp (adaptive RK45, rtol 1e-3) "
    "afresh for every 1 ms step: {evals:.2f} derivative evaluations per step, each building "
    "dicts, a scipy Rotation and small NumPy arrays, plus one more for the IMU; around it each "
    "step it runs SE3Control, a noisy mocap measurement, two IMU measurements, a null estimator, "
    "safety checks, and keeps every state/control/sensor dict in Python lists. quadsmc (C99) "
    "takes one fixed RK4 step (4 evaluations), runs the same law and mixer, records 52 doubles "
    "per step into a NumPy buffer and updates its streaming metrics.")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    ap.add_argument("--repeats", type=int, default=20, help="quadsmc runs to take the median of")
    ap.add_argument("--duration", type=float, default=30.0, help="flight length, s")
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

    host = {"machine": platform.machine(), "processor": machine()["processor"],
               "cores": os.cpu_count(), "python": platform.python_version(),
               "numpy": np.__version__, "scipy": package_version("scipy"),
               "rotorpy": rotorpy_version(), "quadsmc": getattr(quadsmc, "__version__", "?")}
    q = time_quadsmc(args.repeats, args.duration)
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
    agreement = same_flight(r.pop("x"), duration)
    ratio = q["steps_per_s"] / r["steps_per_s"]
    differences = DIFFERENCES.format(evals=probe["derivative_evaluations_per_step_solve_ivp"])
    out = {"machine": host, "quadsmc": q, "rotorpy": r, "rotorpy_probe": probe,
           "same_flight": agreement, "ratio_quadsmc_over_rotorpy": ratio, "target_ratio": 2000.0,
           "scaled": scaled_note, "differences": differences}
    if args.json:
        print(json.dumps(out, indent=2))
        return 0

    print(f"machine: {host['processor']}, {host['cores']} cores, Python "
          f"{host['python']}, NumPy {host['numpy']}, SciPy {host['scipy']}, "
          f"RotorPy {host['rotorpy']}")
    print(f"quadsmc  {SCENARIO} (rigid body, SE(3), clip), {args.duration:g} s at 1 kHz, every "
          f"step recorded: {q['steps']} steps in "
          f"{1e3 * q['wall_s']:.2f} ms (median of {q['repeats']}; min {1e3 * q['wall_s_min']:.2f}, "
          f"max {1e3 * q['wall_s_max']:.2f}) = {q['steps_per_s']:,.0f} steps/s")
    print(f"RotorPy  crazyflie + SE3Control on ThreeDCircularTraj, NoWind, {duration:g} s at "
          f"1 kHz: {r['steps']} steps in {r['wall_s']:.2f} s (one run) = "
          f"{r['steps_per_s']:,.1f} steps/s; exit: {r['exit']}")
    print(f"same     the two flights differ by at most "
          f"{1e3 * agreement['max_position_difference_m']:.3g} mm in position (RotorPy's default "
          "RK45 against quadsmc's RK4)")
    if scaled_note:
        print(f"         note: {scaled_note}")
    print(f"ratio    quadsmc / RotorPy = {ratio:,.0f}x steps per second "
          f"(target: at least 2,000x) -> {'met' if ratio >= 2000 else 'NOT met'}")
    print(f"RotorPy  1 s instrumented probe ({probe['steps_per_s_instrumented']:.0f} steps/s "
          f"with the wrappers): solve_ivp made "
          f"{probe['derivative_evaluations_per_step_solve_ivp']:.2f} derivative evaluations per "
          "step; share of wall time:")
    for name, share in sorted(probe["share_of_wall"].items(), key=lambda kv: -kv[1]):
        print(f"           {100 * share:5.1f}%  {name}")
    print("differs: " + differences)
    return 0


if __name__ == "__main__":
    sys.exit(main())
