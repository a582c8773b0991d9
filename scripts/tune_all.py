"""Tunes every controller for each vehicle with one procedure and one budget, and writes the gains
that `quadsmc compare --gains tuned` flies: src/quadsmc/gains/VEHICLE.toml.

    python scripts/tune_all.py                       # the shipped gains (resumable: rerun it)
    python scripts/tune_all.py --budget 40 --runs 8 --out /tmp/gains --work /tmp/tune

Each (vehicle, controller) is one `quadsmc tune` (quadsmc.tuning.run_tune) on the vehicle's
circle preset (crazyflie-circle, hummingbird-circle) in a 1 m/s mean wind with light Dryden
turbulence (TRAINING_SET), so that the training seeds differ (in calm air every seed flies the
same flight), over the controller's default gains and bounds (docs/tuning.md), with the same
budget, training flights, hold-out flights and seed for all. The work directories keep every
evaluation: an interrupted run resumes where it stopped.
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import tomli_w

from quadsmc.output import write_text
from quadsmc.scenario import load_scenario, parse_overrides
from quadsmc.tuning import run_tune
from quadsmc.tuning.space import gains_for, values_of

VEHICLES = {"crazyflie": "crazyflie-circle", "hummingbird": "hummingbird-circle"}
CONTROLLERS = ("ftsmc", "ntsmc", "pid", "se3", "sta")
TRAINING_SET = ("wind.mean_speed=1.0", "wind.turbulence.enabled=true",
                "wind.turbulence.altitude=1.0", "wind.turbulence.intensity=\"light\"",
                "wind.turbulence.update_hz=100.0")
HERE = os.path.dirname(os.path.abspath(__file__))


def _plain(value):
    return list(value) if isinstance(value, tuple) else value


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--budget", type=int, default=100, help="evaluations per controller")
    p.add_argument("--runs", type=int, default=16, help="training flights per evaluation")
    p.add_argument("--holdout-runs", type=int, default=32, help="hold-out flights")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--workers", type=int, default=None, help="threads (default: the cores)")
    p.add_argument("--vehicles", default=",".join(VEHICLES))
    p.add_argument("--out", default=os.path.join(HERE, "..", "src", "quadsmc", "gains"))
    p.add_argument("--work", default="out/tune-all", help="the tune directories (resumable)")
    args = p.parse_args(argv)
    for vehicle in args.vehicles.split(","):
        preset = VEHICLES[vehicle]
        base = load_scenario(preset, parse_overrides(list(TRAINING_SET)))
        doc = {"tuning": {"vehicle": vehicle, "scenario": preset, "set": list(TRAINING_SET),
                          "budget": args.budget, "runs": args.runs,
                          "holdout_runs": args.holdout_runs, "seed": args.seed,
                          "metric": "tracking.rms_position", "weight": 0.0,
                          "optimiser": "scipy.optimize.differential_evolution (best1bin, "
                                       "latin hypercube, polish off)",
                          "command": "python scripts/tune_all.py " + " ".join(
                              argv if argv is not None else sys.argv[1:])}}
        for controller in CONTROLLERS:
            start = time.perf_counter()
            data = run_tune(base, controller, runs=args.runs, seed=args.seed,
                            out_dir=os.path.join(args.work, vehicle, controller),
                            budget=args.budget, workers=args.workers,
                            holdout_runs=args.holdout_runs,
                            log=lambda m: print(m, file=sys.stderr))
            seconds = time.perf_counter() - start
            gains = gains_for(base, controller)
            overrides = values_of(base, gains, [data["gains"][g.name] for g in gains])
            hold = data["holdout"]
            doc[controller] = {
                "evaluations": data["evaluations"], "seconds": round(seconds, 1),
                "training_cost": data["training"]["cost"],
                "holdout_cost": hold["tuned"]["cost"],
                "holdout_domain_exits": hold["tuned"]["domain_exits"],
                "holdout_cost_of_the_preset_gains": hold["scenario_gains"]["cost"],
                "bounds": data["bounds"],
                "gains": {k: _plain(v) for k, v in overrides.items()}}
            print(f"{vehicle} {controller}: {data['evaluations']} evaluations in {seconds:.0f} s;"
                  f" hold-out RMS {100 * hold['tuned']['cost']:.3g} cm (preset gains "
                  f"{100 * hold['scenario_gains']['cost']:.3g} cm)", flush=True)
        header = (f"# The tuned gains of every controller on the {vehicle}, written by "
                  "scripts/tune_all.py (docs/tuning.md).\n# One procedure and one budget for "
                  "all: quadsmc tune on [tuning].scenario with [tuning].set.\n")
        write_text(os.path.join(args.out, f"{vehicle}.toml"), header + tomli_w.dumps(doc))
    return 0


if __name__ == "__main__":
    sys.exit(main())
