"""Vehicle-steps per second of the batch kernel at every ISA level the processor has, side by side
with the single flight (qs_simulate: the kernel at one lane) and sim.c's own loop
(qs_simulate_ticks), one thread, metrics only, CPU time, best of three. Prints figures; asserts
nothing; not part of the tests.

    python benchmarks/bench_lanes.py [--flights 64] [--duration 5] [--repeats 3] [--json]
"""
from __future__ import annotations

import argparse
import json
import time

from quadsmc import core, isa
from quadsmc.core import ffi, lib
from quadsmc.scenario import load_scenario, with_values

CASES = [("paper", "ftsmc"), ("paper", "ntsmc"), ("paper-dryden", "ftsmc"),
         ("paper-dryden", "ntsmc"), ("crazyflie-circle", "se3"), ("hummingbird-figure8-wind", "pid"),
         ("crazyflie-hover-wind", "sta"), ("hummingbird-lissajous", "ftsmc")]


def _best(run, repeats: int = 3) -> float:
    best = float("inf")
    for _ in range(repeats):
        start = time.process_time()
        run()
        best = min(best, time.process_time() - start)
    return best


def measure(name: str, controller: str, flights: int, duration: float, repeats: int) -> dict:
    base = load_scenario(name, {"sim.duration": duration})
    scenarios = [with_values(base, {"sim.seed": 1 + i}) for i in range(flights)]
    array = core.to_c_array(scenarios, controller)
    out = ffi.new("qs_run_summary[]", flights)

    def single():
        for i in range(flights):
            lib.qs_simulate(ffi.addressof(array[i]), ffi.NULL, 0, 0, ffi.addressof(out[i]))

    def loop():
        for i in range(flights):
            lib.qs_simulate_ticks(ffi.addressof(array[i]), ffi.NULL, 0, 0, ffi.NULL, 0,
                                  ffi.addressof(out[i]))

    steps = None
    row = {"scenario": name, "controller": controller, "flights": flights}
    for key, run in (("sim_loop", loop), ("single", single)):
        seconds = _best(run, repeats)
        steps = sum(int(out[i].n_steps) for i in range(flights))
        row[key] = steps / seconds
    for level in isa.available():
        seconds = _best(lambda: lib.qs_batch_run_isa(array, flights, 1, level.index, ffi.NULL, 0,
                                                     0, out, ffi.NULL, ffi.NULL), repeats)
        row[level.name] = steps / seconds
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--flights", type=int, default=64)
    parser.add_argument("--duration", type=float, default=5.0)
    parser.add_argument("--repeats", type=int, default=3, help="best of this many")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    rows = [measure(n, c, args.flights, args.duration, args.repeats) for n, c in CASES]
    if args.json:
        print(json.dumps(rows, indent=2))
        return
    levels = [lv.name for lv in isa.available()]
    print(f"M vehicle-steps/s, one thread, CPU time (best of {args.repeats})")
    print(f"{'case':34s} {'sim.c loop':>10s} {'single':>8s} " + " ".join(f"{n:>8s}" for n in levels))
    for r in rows:
        print(f"{r['scenario'] + ' ' + r['controller']:34s} {r['sim_loop'] / 1e6:10.2f} "
              f"{r['single'] / 1e6:8.2f} " + " ".join(f"{r[n] / 1e6:8.2f}" for n in levels))


if __name__ == "__main__":
    main()
