"""The cost of each controller in the core, per plant step and per control tick. Prints figures,
asserts nothing; not part of the tests.

    python benchmarks/bench_controllers.py [--json] [--repeats N]

For each controller, one rigid-body flight of 30 s on RotorPy's Crazyflie (ftsmc and ntsmc on
paper-crazyflie, a set-point; se3 and pid on crazyflie-circle), metrics only (no records), best
of N through qs_simulate:
  - ns per plant step with the controller at 1 kHz and one plant step per tick;
  - ns per control tick: the same flight with the controller at 100 Hz (ten plant steps per
    tick, the same 30,000 plant steps) takes less time by the 27,000 ticks it does not run, so
    (t_1kHz - t_100Hz) / 27,000 is one tick: the measurement, the controller's update and the
    mixer (the records and the metrics run every plant step in both).
"""
from __future__ import annotations

import argparse
import json
import time

from quadsmc import core
from quadsmc._core import ffi, lib
from quadsmc.scenario import load_scenario

CASES = (("ftsmc", "paper-crazyflie"), ("ntsmc", "paper-crazyflie"), ("se3", "crazyflie-circle"),
         ("pid", "crazyflie-circle"))


def best_time(c_scenario, repeats: int) -> "tuple[float, int]":
    summary = ffi.new("qs_run_summary *")
    lib.qs_simulate(c_scenario, ffi.NULL, 0, 0, summary)   # warm-up
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        lib.qs_simulate(c_scenario, ffi.NULL, 0, 0, summary)
        best = min(best, time.perf_counter() - start)
    return best, int(summary.n_steps)


def measure(controller: str, preset: str, repeats: int) -> dict:
    fast = load_scenario(preset, {"sim.duration": 30.0, "sim.control_rate_hz": 1000.0,
                                  "sim.substeps": 1})
    slow = load_scenario(preset, {"sim.duration": 30.0, "sim.control_rate_hz": 100.0,
                                  "sim.substeps": 10})
    t_fast, steps = best_time(core.to_c(fast, controller), repeats)
    t_slow, steps_slow = best_time(core.to_c(slow, controller), repeats)
    assert steps == steps_slow
    ticks_saved = steps - steps // 10
    return {"controller": controller, "scenario": preset, "plant_steps": steps,
            "ns_per_plant_step": 1e9 * t_fast / steps,
            "ns_per_control_tick": 1e9 * (t_fast - t_slow) / ticks_saved}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    rows = [measure(c, p, args.repeats) for c, p in CASES]
    if args.json:
        print(json.dumps(rows, indent=2))
        return
    for r in rows:
        print(f"{r['controller']:6s} on {r['scenario']:17s}: {r['ns_per_plant_step']:7.0f} ns per "
              f"plant step, {r['ns_per_control_tick']:6.0f} ns per control tick "
              "(measure + update + mixer)")


if __name__ == "__main__":
    main()
