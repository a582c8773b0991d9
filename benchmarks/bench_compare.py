"""Times `quadsmc compare` (5 controllers x 6 scenarios x 100 seeds = 3,000 flights of 15-30 s at
1 kHz) and `quadsmc tune` (200 evaluations of 32 seeds, the FTSMC on crazyflie-circle in light
turbulence), each end to end into a fresh directory. Prints the figures; asserts nothing.

    python benchmarks/bench_compare.py [--runs 100] [--budget 200] [--tune-runs 32]
        [--workers K] [--gains tuned|defaults] [--json]

The targets of issue 11 (2 minutes and 5 minutes on a 2-core machine) are printed beside the
figures. The machine's load is printed too: other work on it slows both.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time

from quadsmc.compare import run_compare
from quadsmc.scenario import load_scenario, parse_overrides
from quadsmc.tuning import run_tune

SCENARIOS = ("crazyflie-circle", "crazyflie-figure8", "crazyflie-hover-wind",
             "hummingbird-circle", "hummingbird-lissajous", "hummingbird-figure8-wind")
CONTROLLERS = ("ftsmc", "ntsmc", "pid", "se3", "sta")
TURBULENCE = ("wind.mean_speed=1.0", "wind.turbulence.enabled=true",
              "wind.turbulence.altitude=1.0", "wind.turbulence.intensity=\"light\"",
              "wind.turbulence.update_hz=100.0")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=100)
    p.add_argument("--budget", type=int, default=200)
    p.add_argument("--tune-runs", type=int, default=32)
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--gains", default="tuned")
    p.add_argument("--skip", choices=("compare", "tune"), default=None)
    p.add_argument("--json", action="store_true")
    args = p.parse_args()
    out: dict = {"cpus": os.cpu_count(), "load_before": os.getloadavg()}
    with tempfile.TemporaryDirectory() as tmp:
        if args.skip != "compare":
            flights = 0
            for name in SCENARIOS:
                sc = load_scenario(name)
                flights += args.runs * len(CONTROLLERS)
                out.setdefault("durations_s", {})[name] = sc.sim.duration
            start = time.perf_counter()
            run_compare(CONTROLLERS, SCENARIOS, runs=args.runs, seed=1,
                        out_dir=os.path.join(tmp, "compare"), gains=args.gains,
                        workers=args.workers)
            seconds = time.perf_counter() - start
            out["compare"] = {"flights": flights, "seconds": round(seconds, 2),
                              "flights_per_s": round(flights / seconds, 1),
                              "target_s": 120}
        if args.skip != "tune":
            base = load_scenario("crazyflie-circle", parse_overrides(list(TURBULENCE)))
            start = time.perf_counter()
            data = run_tune(base, "ftsmc", runs=args.tune_runs, seed=1,
                            out_dir=os.path.join(tmp, "tune"), budget=args.budget,
                            workers=args.workers)
            seconds = time.perf_counter() - start
            flights = data["evaluations"] * args.tune_runs + 2 * args.tune_runs
            out["tune"] = {"evaluations": data["evaluations"], "flights": flights,
                           "seconds": round(seconds, 2),
                           "flights_per_s": round(flights / seconds, 1), "target_s": 300}
    out["load_after"] = os.getloadavg()
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"{out['cpus']} CPUs; load average before {out['load_before'][0]:.2f}, after "
              f"{out['load_after'][0]:.2f} (other work on the machine slows these figures)")
        for key in ("compare", "tune"):
            if key in out:
                r = out[key]
                print(f"{key}: {r['flights']} flights in {r['seconds']:.1f} s "
                      f"({r['flights_per_s']:.0f} flights/s; target {r['target_s']} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
