"""The cost of the super-twisting controller per step, beside SE(3) on the vehicles and the
paper's laws on the paper plant (SE(3) leaves the domain on the paper's step), on the same flights
through the core: ns per plant step of qs_simulate with every step recorded (the controller's
diagnostics too) and with metrics only, the best of 30 runs after a warm-up. The controller runs
at the plant rate on these presets (substeps = 1), so the difference of two controllers' ns per
step is the difference of their updates. Prints figures, asserts nothing.

    python benchmarks/bench_sta.py [--json]
"""
from __future__ import annotations

import json
import sys
import time

import quadsmc
from quadsmc import core

CASES = (("crazyflie-circle", ("se3", "sta")), ("hummingbird-lissajous", ("se3", "sta")),
         ("paper", ("ftsmc", "ntsmc", "sta")))


def ns_per_step(preset: str, controller: str, record_every: int, repeats: int = 30) -> float:
    c = core.to_c(quadsmc.load_scenario(preset), controller)
    _, summary = core.run(c, record_every)   # warm-up
    if summary.status != 0:
        raise RuntimeError(f"{preset} with {controller} left the domain")
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        core.run(c, record_every)
        times.append(time.perf_counter() - start)
    return min(times) / summary.n_steps * 1e9


def main() -> None:
    rows = [{"scenario": p, "controller": c, "recorded_ns_per_step": ns_per_step(p, c, 1),
             "metrics_only_ns_per_step": ns_per_step(p, c, 0)} for p, cs in CASES for c in cs]
    if "--json" in sys.argv[1:]:
        print(json.dumps(rows, indent=2))
        return
    for r in rows:
        print(f"{r['scenario']:<22} {r['controller']:<6} {r['recorded_ns_per_step']:7.1f} ns/step "
              f"recorded, {r['metrics_only_ns_per_step']:7.1f} ns/step metrics only")


if __name__ == "__main__":
    main()
