"""The `quadsmc` command line.

Exit status: 0 success; 2 bad input (one line naming the key, the value and why); 3 the run left
the model's domain (one line with the cause, the time and the state; the partial timeseries.csv
is still written).
"""
from __future__ import annotations

import argparse
import os
import sys
from typing import List, Optional

EXIT_OK, EXIT_BAD_INPUT, EXIT_DOMAIN = 0, 2, 3


class BadInput(Exception):
    """A user error reported in one line with exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, no usage block
        raise BadInput(f"{self.prog}: {message}")


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from .scenario import load_scenario, preset_names
    for name in preset_names():
        print(f"{name:18s} {load_scenario(name).description}")
    return EXIT_OK


def _load(args: argparse.Namespace):
    from .scenario import load_scenario, parse_overrides
    return load_scenario(args.scenario, parse_overrides(getattr(args, "set", None) or []))


def _cmd_show(args: argparse.Namespace) -> int:
    from .scenario import scenario_to_toml
    sys.stdout.write(scenario_to_toml(_load(args)))
    return EXIT_OK


def _cmd_run(args: argparse.Namespace) -> int:
    from .output import write_json, write_timeseries
    from .simulate import simulate
    scenario = _load(args)
    result = simulate(scenario, args.controller)
    os.makedirs(args.out, exist_ok=True)
    write_timeseries(os.path.join(args.out, "timeseries.csv"), result)
    write_json(os.path.join(args.out, "metrics.json"), result.metrics)
    if result.failure is not None:
        print(f"quadsmc run: {args.controller} on {scenario.name}: {result.failure.message()}",
              file=sys.stderr)
        return EXIT_DOMAIN
    print(f"wrote {args.out}/timeseries.csv and {args.out}/metrics.json")
    return EXIT_OK


def _cmd_wind(args: argparse.Namespace) -> int:
    from .wind import generate, turbulence_from_flags, write_outputs
    turbulence = turbulence_from_flags(args.standard, args.altitude, args.w20, args.intensity,
                                       args.rates, args.span, args.sigma, args.length, args.v_min)
    series = generate(turbulence, args.airspeed, args.dt, args.duration, args.seed, args.runs)
    stats = write_outputs(args.out, series)
    for name, c in stats["components"].items():
        print(f"{name}: target sigma {c['target_sigma']:.4g} {c['unit']}, measured "
              f"{c['measured_sigma']:.4g}, time constant {c['time_constant_s']:.4g} s")
    print(f"wrote {args.out}/wind.csv, {args.out}/stats.json and {args.out}/psd.png")
    return EXIT_OK


def _cmd_montecarlo(args: argparse.Namespace) -> int:
    from .montecarlo import run_montecarlo
    from .scenario import load_scenario
    data = run_montecarlo(load_scenario(args.scenario), runs=args.runs, seed=args.seed,
                          out_dir=args.out, controllers=args.controller or ("ftsmc", "ntsmc"),
                          varies=args.vary or (), workers=args.workers,
                          scheduler=args.scheduler, keep_hz=args.keep_trajectories, log=print)
    for controller in data["meta"]["controllers"]:
        entry = data[controller]
        print(f"{controller}: {entry['runs']} runs, {entry['domain_exits']} left the domain")
    return EXIT_OK


def _cmd_bench(args: argparse.Namespace) -> int:
    from .bench import main_bench
    try:
        sizes = [int(v) for v in args.sizes.split(",")]
    except ValueError:
        raise BadInput(f"--sizes {args.sizes!r}: expected integers separated by commas") from None
    if not sizes or any(n < 1 or n > 1_000_000 for n in sizes):
        raise BadInput(f"--sizes {args.sizes!r}: each batch must have 1 to 1000000 runs")
    if args.threads < 0 or args.threads > 256:
        raise BadInput(f"--threads {args.threads}: must be 0 (the cores) to 256")
    print(main_bench(args.json, sizes, args.threads))
    return EXIT_OK


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from .reproduce import reproduce
    failures = reproduce(args.out, log=print)
    for message in failures:
        print(f"quadsmc reproduce: {message}", file=sys.stderr)
    return EXIT_DOMAIN if failures else EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="quadsmc", description="Robust sliding-mode flight control of "
                     "quadrotors: reproduce Olguin-Roque et al. (2023) and go beyond.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("reproduce", help="FTSMC and NTSMC on the paper scenario: CSV, metrics, "
                       "Figures 2-5 and report.md")
    p.add_argument("--out", required=True, help="output directory")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("run", help="one run: DIR/timeseries.csv and DIR/metrics.json")
    p.add_argument("scenario", help="preset name or TOML path")
    p.add_argument("--controller", required=True, choices=("ftsmc", "ntsmc"))
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a dotted scenario key, e.g. --set ftsmc.k_1y=3 (repeatable)")
    p.add_argument("--out", required=True, help="output directory")
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("wind", help="Dryden turbulence: DIR/wind.csv, DIR/stats.json, DIR/psd.png")
    p.add_argument("--standard", default="mil-f-8785c",
                   help="mil-f-8785c (default) or mil-hdbk-1797")
    p.add_argument("--altitude", type=float, default=10.0, metavar="M",
                   help="height above ground, m (default 10)")
    p.add_argument("--airspeed", type=float, default=5.0, metavar="MPS",
                   help="frozen-field airspeed, m/s (default 5; floored at --v-min)")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--w20", type=float, metavar="MPS", help="mean wind at 20 ft, m/s")
    group.add_argument("--intensity", help="light (default), moderate or severe")
    p.add_argument("--sigma", type=float, nargs=3, metavar=("U", "V", "W"),
                   help="explicit rms of u, v, w, m/s (with --length; replaces altitude/W20)")
    p.add_argument("--length", type=float, nargs=3, metavar=("U", "V", "W"),
                   help="explicit scale lengths of u, v, w, m, in the standard's convention")
    p.add_argument("--rates", action="store_true", help="also generate p, q, r")
    p.add_argument("--span", type=float, default=0.5, metavar="M",
                   help="rotor span b for p, q, r, m (default 0.5)")
    p.add_argument("--v-min", type=float, default=1.0, metavar="MPS",
                   help="airspeed floor, m/s (default 1)")
    p.add_argument("--duration", type=float, default=600.0, metavar="S",
                   help="seconds per run (default 600)")
    p.add_argument("--dt", type=float, default=0.01, metavar="S", help="step, s (default 0.01)")
    p.add_argument("--seed", type=int, default=0, metavar="N", help="seed of the first run")
    p.add_argument("--runs", type=int, default=1, metavar="N",
                   help="realisations (seeds seed .. seed + N - 1) for the statistics")
    p.add_argument("--out", required=True)
    p.set_defaults(func=_cmd_wind)

    p = sub.add_parser("montecarlo", help="seeded batch of flights: runs.csv, summary.json, "
                       "envelope.png, distributions.png")
    p.add_argument("scenario", help="preset name or TOML path")
    p.add_argument("--runs", type=int, required=True, metavar="N")
    p.add_argument("--seed", type=int, required=True, metavar="S")
    p.add_argument("--controller", action="append", choices=("ftsmc", "ntsmc"),
                   help="repeatable; default both")
    p.add_argument("--vary", action="append", metavar="KEY=DIST",
                   help="uniform(a,b), normal(mu,sigma), choice(a,b,...) or a constant over a "
                   "dotted key, e.g. --vary plant.m=uniform(0.8,1.2) (repeatable)")
    p.add_argument("--workers", type=int, metavar="K", help="threads (default: the cores)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the chunks on this Dask cluster, e.g. tcp://127.0.0.1:8786")
    p.add_argument("--keep-trajectories", type=float, metavar="HZ",
                   help="keep every run's trajectory decimated to HZ (in the chunk files)")
    p.add_argument("--out", required=True)
    p.set_defaults(func=_cmd_montecarlo)

    p = sub.add_parser("bench", help="plant steps per second: one paper run and batches")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--sizes", default="1000,10000", help="batch sizes (default 1000,10000)")
    p.add_argument("--threads", type=int, default=0, help="batch threads (default: the cores)")
    p.set_defaults(func=_cmd_bench)

    p = sub.add_parser("scenarios", help="list the presets")
    p.set_defaults(func=_cmd_scenarios)

    p = sub.add_parser("show", help="print the resolved scenario as TOML")
    p.add_argument("scenario")
    p.add_argument("--set", action="append", metavar="KEY=VALUE")
    p.set_defaults(func=_cmd_show)
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    from .schema import ScenarioError
    try:
        args = build_parser().parse_args(argv)
        return args.func(args)
    except (BadInput, ScenarioError) as exc:
        print(f"quadsmc: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:
        print(f"quadsmc: error: {exc.filename or ''}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("quadsmc: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
