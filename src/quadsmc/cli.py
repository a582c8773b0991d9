"""The `quadsmc` command line.

Exit status: 0 success; 2 bad input or a refused request (one line naming the cause, no
traceback); 3 a flight left the model's domain (one line with the cause, the time and the state;
the partial timeseries.csv and a metrics.json marked "domain_exit" are still written); 130
interrupted (Ctrl-C; no file is left half-written); 141 the reader of the output went away
(`quadsmc scenarios | head -1`), as for any Unix tool killed by SIGPIPE.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
from typing import List, Optional, Sequence

from .controllers import CONTROLLER_NAMES

EXIT_OK, EXIT_BAD_INPUT, EXIT_DOMAIN, EXIT_INTERRUPTED, EXIT_PIPE = 0, 2, 3, 130, 141


class BadInput(Exception):
    """A user error reported in one line with exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, no usage block; main adds "quadsmc: error:"
        raise BadInput(f"{message} (see {self.prog} --help)")


def _stderr(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


EXIT_LINES = {
    0: "0    success",
    2: "2    bad input or a refused request: one line on stderr naming the cause",
    3: "3    a flight left the model's domain: cause, time and state on stderr; the partial\n"
       "       files are written and marked",
    130: "130  interrupted (Ctrl-C): every file written is whole; run the same command again",
}


def _epilog(examples: Sequence[str], exits: Sequence[int] = (0, 2, 130),
            notes: str = "") -> str:
    """The end of a subcommand's --help: notes, examples that work when pasted into a shell,
    and the exit statuses it can end with."""
    text = (notes.rstrip() + "\n\n") if notes else ""
    text += "examples:\n" + "\n".join(f"  {e}" for e in examples)
    return text + "\n\nexit status:\n" + "\n".join(f"  {EXIT_LINES[c]}" for c in exits)


def _out_dir(text: str) -> str:
    """argparse type of --out: a directory name (it may not exist yet)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("must name a directory, e.g. --out out (it is empty)")
    if os.path.exists(text) and not os.path.isdir(text):
        raise argparse.ArgumentTypeError(f"{text!r} exists and is not a directory")
    return text


def ensure_out(path: str) -> None:
    """Make the output directory and check that files can be written in it, before any work."""
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as exc:
        raise BadInput(f"--out {path!r}: cannot create it: {exc.strerror or exc}"
                       + (f" ({exc.filename})" if exc.filename not in (None, path) else "")
                       ) from None
    try:
        fd, probe = tempfile.mkstemp(dir=path, prefix=".quadsmc-write-test.")
    except OSError as exc:
        raise BadInput(f"--out {path!r}: cannot write there: {exc.strerror or exc}") from None
    os.close(fd)
    os.unlink(probe)


def _require_stdout() -> None:
    """For the commands whose product is their standard output."""
    if sys.stdout is None:
        raise BadInput("standard output is closed; this command writes its result there")


def _stdout_errors(write) -> None:
    """Run write(); an error writing standard output (a full disk, /dev/full) names it, and a
    closed pipe stays a BrokenPipeError for main."""
    try:
        write()
    except BrokenPipeError:
        raise
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror, "standard output") from None


def _out(text: str = "", end: str = "\n") -> None:
    """print() to standard output (nothing when it is closed)."""
    if sys.stdout is not None:
        _stdout_errors(lambda: print(text, end=end))


def _flush_stdout() -> None:
    """Flush standard output here, so that a failed write shows as one line naming it."""
    if sys.stdout is not None:
        _stdout_errors(sys.stdout.flush)


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from .scenario import load_scenario, preset_names
    _require_stdout()
    for name in preset_names():
        _out(f"{name:18s} {load_scenario(name).description}")
    return EXIT_OK


def _load(args: argparse.Namespace):
    from .scenario import load_scenario, parse_overrides
    return load_scenario(args.scenario, parse_overrides(getattr(args, "set", None) or []))


def _cmd_show(args: argparse.Namespace) -> int:
    from .scenario import scenario_to_toml
    text = scenario_to_toml(_load(args))
    _require_stdout()
    _out(text, end="")
    return EXIT_OK


def _record_every(args: argparse.Namespace, scenario) -> int:
    """--record-every N or --record-hz HZ as the number of plant steps between records."""
    from .schema import nearest_whole, whole_number
    plant_hz = scenario.sim.control_rate_hz * scenario.sim.substeps
    if args.record_hz is None:
        if args.record_every < 1:
            raise BadInput(f"--record-every {args.record_every}: must be an integer >= 1")
        return args.record_every
    hz = args.record_hz
    if not (0 < hz <= plant_hz):
        raise BadInput(f"--record-hz {hz:g}: must be > 0 and at most the plant rate "
                       f"{plant_hz:g} Hz (sim.control_rate_hz * sim.substeps)")
    every = whole_number(plant_hz / hz)
    if every is None:
        raise BadInput(f"--record-hz {hz:g}: the plant rate {plant_hz:g} Hz is not a whole "
                       f"number of record periods ({plant_hz / hz:.6g}); nearest valid rates: "
                       f"{nearest_whole(plant_hz / hz, plant_hz, 'Hz', invert=True)}")
    return every


RUN_MEMORY_REMEDY = ("record fewer steps with --record-every N or --record-hz HZ (metrics are "
                     "computed at every step either way), or fly a shorter sim.duration")


def _cmd_run(args: argparse.Namespace) -> int:
    from .limits import check_disk, csv_bytes
    from .output import timeseries_width, write_json, write_timeseries
    from .simulate import check_request, simulate
    scenario = _load(args)
    every = _record_every(args, scenario)
    records = check_request(scenario, args.controller, every, RUN_MEMORY_REMEDY)
    check_disk(csv_bytes(records, timeseries_width(args.controller, scenario)), args.out,
               f"timeseries.csv ({records} rows)", RUN_MEMORY_REMEDY)
    ensure_out(args.out)
    result = simulate(scenario, args.controller, record_every=every, remedy=RUN_MEMORY_REMEDY)
    write_timeseries(os.path.join(args.out, "timeseries.csv"), result)
    write_json(os.path.join(args.out, "metrics.json"), result.metrics)
    if result.failure is not None:
        _stderr(f"quadsmc run: {args.controller} on {scenario.name}: {result.failure.message()}")
        return EXIT_DOMAIN
    _out(f"wrote {args.out}/timeseries.csv and {args.out}/metrics.json")
    return EXIT_OK


def _cmd_wind(args: argparse.Namespace) -> int:
    from .wind import check_run, generate, turbulence_from_flags, write_outputs
    turbulence = turbulence_from_flags(args.standard, args.altitude, args.w20, args.intensity,
                                       args.rates, args.span, args.sigma, args.length, args.v_min)
    check_run(args.duration, args.dt, args.runs, args.seed)
    ensure_out(args.out)
    series = generate(turbulence, args.airspeed, args.dt, args.duration, args.seed, args.runs)
    stats = write_outputs(args.out, series)
    for name, c in stats["components"].items():
        _out(f"{name}: target sigma {c['target_sigma']:.4g} {c['unit']}, measured "
              f"{c['measured_sigma']:.4g}, time constant {c['time_constant_s']:.4g} s")
    _out(f"wrote {args.out}/wind.csv, {args.out}/stats.json and {args.out}/psd.png")
    return EXIT_OK


def _cmd_montecarlo(args: argparse.Namespace) -> int:
    from .montecarlo import Interrupted, run_montecarlo
    try:
        data = run_montecarlo(_load(args), runs=args.runs, seed=args.seed, out_dir=args.out,
                              controllers=args.controller or ("ftsmc", "ntsmc"),
                              varies=args.vary or (), workers=args.workers,
                              scheduler=args.scheduler, keep_hz=args.keep_trajectories,
                              chunk_size=args.chunk_size, log=print)
    except Interrupted as exc:
        print(f"quadsmc: {exc}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print("quadsmc: interrupted before the runs started; run the same command again to "
              "start", file=sys.stderr)
        return 130
    for controller in data["meta"]["controllers"]:
        entry = data[controller]
        print(f"{controller}: {entry['runs']} runs, {entry['domain_exits']} left the domain")
    return EXIT_OK


def _csv_list(text: Optional[str], option: str) -> Optional[List[str]]:
    if text is None:
        return None
    items = [t.strip() for t in text.split(",")]
    if not all(items):
        raise BadInput(f"{option} {text!r}: expected names separated by commas")
    return items


def _cmd_tune(args: argparse.Namespace) -> int:
    from .tuning import Interrupted, NoneInDomain, run_tune
    try:
        data = run_tune(_load(args), args.controller, runs=args.runs, seed=args.seed,
                        out_dir=args.out, budget=args.budget,
                        params=_csv_list(args.params, "--params"), bounds=args.bound or (),
                        workers=args.workers, scheduler=args.scheduler, metric=args.metric,
                        effort=args.effort, weight=args.weight,
                        holdout_runs=args.holdout_runs, log=print)
    except NoneInDomain as exc:
        print(f"quadsmc tune: {exc}", file=sys.stderr)
        return EXIT_DOMAIN
    except Interrupted as exc:
        print(f"quadsmc: {exc}", file=sys.stderr)
        return EXIT_INTERRUPTED
    except KeyboardInterrupt:
        print("quadsmc: interrupted before the search started; run the same command again to "
              "start", file=sys.stderr)
        return EXIT_INTERRUPTED
    train, hold = data["training"], data["holdout"]
    print(f"{args.controller}: best of {data['evaluations']} evaluations: training cost "
          f"{train['cost']:.6g}; hold-out cost {hold['tuned']['cost']:.6g} "
          f"({hold['tuned']['domain_exits']} of {hold['runs']} left the domain), the "
          f"scenario's gains {hold['scenario_gains']['cost']:.6g}")
    return EXIT_OK


def _cmd_compare(args: argparse.Namespace) -> int:
    from .compare import Interrupted, run_compare
    from .scenario import load_scenario, parse_overrides
    overrides = parse_overrides(args.set or [])
    scenarios = [load_scenario(name, overrides)
                 for name in _csv_list(args.scenarios, "--scenarios")]
    try:
        rows = run_compare(_csv_list(args.controllers, "--controllers"), scenarios,
                           runs=args.runs, seed=args.seed, out_dir=args.out, gains=args.gains,
                           workers=args.workers, scheduler=args.scheduler, log=print)
    except Interrupted as exc:
        print(f"quadsmc: {exc}", file=sys.stderr)
        return EXIT_INTERRUPTED
    except KeyboardInterrupt:
        print("quadsmc: interrupted before the runs started; run the same command again to "
              "start", file=sys.stderr)
        return EXIT_INTERRUPTED
    for row in rows:
        if row["best"]:
            median = row["rms_position_median"]
            print(f"{row['scenario']}: best {row['controller']}"
                  + (f", median RMS position error {100 * median:.3g} cm" if median else ""))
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
    _require_stdout()
    _out(main_bench(args.json, sizes, args.threads, log=_stderr))
    return EXIT_OK


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from .reproduce import reproduce
    ensure_out(args.out)
    failures = reproduce(args.out, log=_stderr)
    for message in failures:
        _stderr(f"quadsmc reproduce: {message}")
    if not failures:
        _out(f"wrote {args.out}/report.md and the cases under {args.out}/")
    return EXIT_DOMAIN if failures else EXIT_OK


ISA_NOTE = ("QUADSMC_ISA=scalar|sse2|avx2|avx512 forces the batches' ISA level (unset: the "
            "best\nthe processor has; the same results at every level; docs/lanes.md).")

SET_HELP = ("override a dotted scenario key with a TOML value, e.g. --set ftsmc.k_1y=3 "
            "(repeatable; `quadsmc show SCENARIO` lists the keys)")


def _sub(sub, name: str, summary: str, examples: Sequence[str], exits: Sequence[int] = (0, 2, 130),
         notes: str = ""):
    """A subcommand whose --help ends with its examples and exit statuses."""
    return sub.add_parser(name, help=summary, description=summary,
                          epilog=_epilog(examples, exits, notes),
                          formatter_class=argparse.RawDescriptionHelpFormatter)


def build_parser() -> argparse.ArgumentParser:
    from . import __version__
    parser = _Parser(prog="quadsmc", description="Robust sliding-mode flight control of "
                     "quadrotors: reproduce Olguin-Roque et al. (2023) and go beyond.",
                     epilog=_epilog(("quadsmc reproduce --out out",
                                     "quadsmc run paper --controller ftsmc --out out/ftsmc",
                                     "quadsmc run --help"), (0, 2, 3, 130)),
                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"quadsmc {__version__}",
                        help="print the version and exit")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser,
                                metavar="command")

    p = _sub(sub, "reproduce", "the paper's study: FTSMC and NTSMC on paper, paper-dryden, "
             "paper-gust and the real vehicles paper-crazyflie and paper-hummingbird; time series, "
             "metrics, Figures 2-5 per case and report.md",
             ("quadsmc reproduce --out out",
              "quadsmc reproduce --out study 2> progress.txt"), (0, 2, 3, 130),
             notes="Layout: DIR/CASE/{ftsmc,ntsmc}/timeseries.csv, DIR/CASE/metrics.json and "
             "DIR/CASE/fig2.png ..\nfig5.png for every case; the paper case also at "
             "DIR/{ftsmc,ntsmc}/timeseries.csv, DIR/metrics.json and\nDIR/fig2.png .. fig5.png; "
             "DIR/report.md. Progress goes to stderr, one line per case.")
    p.add_argument("--out", required=True, type=_out_dir, metavar="DIR",
                   help="output directory (made if missing)")
    p.set_defaults(func=_cmd_reproduce)

    p = _sub(sub, "run", "one flight: DIR/timeseries.csv and DIR/metrics.json",
             ("quadsmc run paper --controller ftsmc --out out/ftsmc",
              "quadsmc run paper-dryden --controller ntsmc --set sim.duration=10 "
              "--set ntsmc.beta_x=0.5 --out out/dryden",
              "quadsmc run paper --controller ftsmc --set sim.duration=600 --record-hz 100 "
              "--out out/long"), (0, 2, 3, 130),
             notes="The flight's memory need (records = steps kept x 52 x 8 bytes) is checked "
             "before anything is\nallocated: a flight that would take over half the memory "
             "available is refused; keep fewer\nsteps with --record-every or --record-hz "
             "(metrics.json is computed at every step either way).")
    p.add_argument("scenario", help="preset name (quadsmc scenarios) or TOML path")
    p.add_argument("--controller", required=True, choices=CONTROLLER_NAMES,
                   help="ftsmc (fixed-time SMC, the paper's), ntsmc (non-singular terminal SMC), "
                   "se3 (the geometric controller of Lee et al., RotorPy's SE3Control), pid "
                   "(PX4's multicopter cascade) or sta (super-twisting sliding mode; "
                   "docs/controllers.md)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help=SET_HELP)
    group = p.add_mutually_exclusive_group()
    group.add_argument("--record-every", type=int, default=1, metavar="N",
                       help="write every N-th plant step to timeseries.csv: rows at steps 0, "
                       "N, 2N, ... and the step a domain exit happens (default 1: every step)")
    group.add_argument("--record-hz", type=float, metavar="HZ",
                       help="write the time series at HZ; the plant rate must be a whole "
                       "multiple of HZ")
    p.add_argument("--out", required=True, type=_out_dir, metavar="DIR",
                   help="output directory (made if missing)")
    p.set_defaults(func=_cmd_run)

    p = _sub(sub, "wind", "Dryden turbulence: DIR/wind.csv, DIR/stats.json, DIR/psd.png",
             ("quadsmc wind --out wind",
              "quadsmc wind --intensity moderate --altitude 50 --airspeed 10 --runs 20 "
              "--out wind-moderate",
              "quadsmc wind --standard mil-hdbk-1797 --sigma 1 1 0.5 --length 200 200 50 "
              "--rates --duration 300 --out wind-explicit"))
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
                   help="seconds per run, a whole number of --dt (default 600)")
    p.add_argument("--dt", type=float, default=0.01, metavar="S", help="step, s (default 0.01)")
    p.add_argument("--seed", type=int, default=0, metavar="N", help="seed of the first run")
    p.add_argument("--runs", type=int, default=1, metavar="N",
                   help="realisations (seeds seed .. seed + N - 1) for the statistics")
    p.add_argument("--out", required=True, type=_out_dir, metavar="DIR",
                   help="output directory (made if missing)")
    p.set_defaults(func=_cmd_wind)

    p = _sub(sub, "montecarlo", "seeded batch of flights: runs.csv, summary.json, envelope.png, "
             "distributions.png",
             ("quadsmc montecarlo paper-dryden --runs 100 --seed 1 --out mc",
              "quadsmc montecarlo paper --runs 100 --seed 7 --vary 'plant.m=uniform(0.8,1.2)' "
              "--set sim.duration=15 --out mc-mass",
              "quadsmc montecarlo crazyflie-hover-wind --runs 50 --seed 3 --controller se3 "
              "--controller ntsmc --out mc-wind"), (0, 2, 130),
             notes="Rerunning the same command on the same DIR resumes after an interruption; a "
             "different request\non a DIR that holds another run's chunks is refused, and DIR "
             "is locked while a run writes it.\nSee docs/montecarlo.md.\n" + ISA_NOTE)
    p.add_argument("scenario", help="preset name (quadsmc scenarios) or TOML path")
    p.add_argument("--runs", type=int, required=True, metavar="N", help="flights per controller")
    p.add_argument("--seed", type=int, required=True, metavar="S",
                   help="the study's seed: every run's seed and drawn values derive from it")
    p.add_argument("--controller", action="append", choices=CONTROLLER_NAMES,
                   help="repeatable; default ftsmc and ntsmc, the paper's two")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a dotted scenario key for every run, e.g. --set "
                   "sim.duration=10 (repeatable)")
    p.add_argument("--vary", action="append", metavar="KEY=DIST",
                   help="uniform(a,b), normal(mu,sigma), choice(a,b,...) or a constant over a "
                   "dotted key, e.g. --vary 'plant.m=uniform(0.8,1.2)' (repeatable)")
    p.add_argument("--workers", type=int, metavar="K", help="threads (default: the cores)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the chunks on this Dask cluster, e.g. tcp://127.0.0.1:8786")
    p.add_argument("--keep-trajectories", type=float, metavar="HZ",
                   help="keep every run's trajectory decimated to HZ (in the chunk files)")
    p.add_argument("--chunk-size", type=int, default=0, metavar="K",
                   help="runs a chunk (default: a 1/8 of the runs, at most 250)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (made if "
                   "missing; a rerun resumes there)")
    p.set_defaults(func=_cmd_montecarlo)

    p = _sub(sub, "tune", "tune a controller's gains by differential evolution on seeded "
             "training flights: best.toml, history.csv, convergence.png, holdout.json",
             ("quadsmc tune crazyflie-hover-wind --controller ftsmc --runs 4 --seed 1 --budget 28 "
              "--set sim.duration=5 --out tune-ftsmc",
              "quadsmc tune crazyflie-circle --controller se3 --params kp_position.xy,"
              "kd_position.xy --bound kp_position.xy=2,20 --runs 1 --budget 30 --out tune-se3 "
              "&& quadsmc run tune-se3/best.toml --controller se3 --out flight"),
             (0, 2, 3, 130),
             notes="cost = median over the training seeds of --metric + --weight x median of "
             "--effort; a gain set\nwith which any seed leaves the model's domain is penalised "
             "and never reported best. Rerunning\nthe same command resumes from DIR/history.csv; "
             "DIR is locked while a run uses it. Exit 3: no\nevaluated gain set kept every "
             "training flight in the domain. See docs/tuning.md.")
    p.add_argument("scenario", help="preset name (quadsmc scenarios) or TOML path")
    p.add_argument("--controller", required=True, choices=CONTROLLER_NAMES,
                   help="the controller whose gains are tuned")
    p.add_argument("--params", metavar="KEY,...",
                   help="the gains searched (default: the controller's, docs/tuning.md), e.g. "
                   "k_x,k_y,switching or yaw.k_psi or kp_position.xy")
    p.add_argument("--bound", action="append", metavar="KEY=LOW,HIGH",
                   help="bounds of a searched gain (or KEY=sat,tanh for a remedy); repeatable")
    p.add_argument("--runs", type=int, default=8, metavar="N",
                   help="training flights per evaluation (default 8)")
    p.add_argument("--holdout-runs", type=int, metavar="M",
                   help="hold-out flights of the tuned and the scenario's gains (default N)")
    p.add_argument("--seed", type=int, default=0, metavar="S",
                   help="seed of the search and of both seed sets (default 0)")
    p.add_argument("--budget", type=int, default=100, metavar="EVALS",
                   help="at most this many evaluations (default 100)")
    p.add_argument("--metric", default="tracking.rms_position", metavar="NAME",
                   help="the metric whose median is minimised (a runs.csv column; default "
                   "tracking.rms_position)")
    p.add_argument("--effort", default="controls.u.effort", metavar="NAME",
                   help="the effort metric weighted into the cost (default controls.u.effort)")
    p.add_argument("--weight", type=float, default=0.0, metavar="W",
                   help="weight of the effort's median in the cost (default 0)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a dotted scenario key for every flight (repeatable)")
    p.add_argument("--workers", type=int, metavar="K", help="threads (default: the cores)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="fly each evaluation's batches on this Dask cluster, e.g. "
                   "tcp://127.0.0.1:8786")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output directory (made if missing; a rerun resumes there)")
    p.set_defaults(func=_cmd_tune)

    p = _sub(sub, "compare", "every controller on every scenario over the same seeds: "
             "leaderboard.csv, leaderboard.md, report.md, figures/",
             ("quadsmc compare --controllers ftsmc,ntsmc,pid,se3,sta --scenarios "
              "crazyflie-circle,hummingbird-circle --runs 10 --seed 1 --gains tuned --out cmp",
              "quadsmc compare --controllers ftsmc,ntsmc --scenarios paper-dryden --runs 20 "
              "--gains defaults --out cmp-paper"), (0, 2, 130),
             notes="One Monte Carlo run per scenario in DIR/SCENARIO (resumable and locked as "
             "quadsmc montecarlo);\n--gains tuned flies quadsmc/gains/VEHICLE.toml, DIR the "
             "VEHICLE.toml files of DIR, defaults the\nscenario's own gains. See "
             "docs/comparison.md.")
    p.add_argument("--controllers", default="ftsmc,ntsmc,pid,se3,sta", metavar="NAME,...",
                   help="controllers (default ftsmc,ntsmc,pid,se3,sta)")
    p.add_argument("--scenarios", required=True, metavar="NAME,...",
                   help="presets or TOML paths, separated by commas")
    p.add_argument("--runs", type=int, default=100, metavar="N",
                   help="seeded flights per controller and scenario (default 100)")
    p.add_argument("--seed", type=int, default=1, metavar="S",
                   help="the Monte Carlo seed (default 1)")
    p.add_argument("--gains", default="tuned", metavar="tuned|defaults|DIR",
                   help="tuned (the shipped gains, default), defaults (the scenarios' own) or a "
                   "directory of VEHICLE.toml gains files")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a dotted key in every scenario, e.g. --set sim.duration=10")
    p.add_argument("--workers", type=int, metavar="K", help="threads (default: the cores)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the chunks on this Dask cluster, e.g. tcp://127.0.0.1:8786")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output directory (made if missing; a rerun resumes there)")
    p.set_defaults(func=_cmd_compare)

    p = _sub(sub, "bench", "plant steps per second: one paper run and batches (what it measures "
             "goes to stderr as it measures)",
             ("quadsmc bench --sizes 100",
              "quadsmc bench --sizes 1000 --threads 1",
              "quadsmc bench --json > bench.json"), notes=ISA_NOTE)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--sizes", default="1000,10000", metavar="N,N,...",
                   help="batch sizes, runs per batch (default 1000,10000)")
    p.add_argument("--threads", type=int, default=0, metavar="K",
                   help="batch threads (default 0: the cores)")
    p.set_defaults(func=_cmd_bench)

    p = _sub(sub, "scenarios", "list the presets",
             ("quadsmc scenarios", "quadsmc scenarios | cut -d ' ' -f 1"))
    p.set_defaults(func=_cmd_scenarios)

    p = _sub(sub, "show", "print the resolved scenario as TOML (every key, validated)",
             ("quadsmc show paper",
              "quadsmc show paper-dryden --set wind.turbulence.intensity=moderate",
              "quadsmc show paper --set ftsmc.k_1y=3 > mine.toml && "
              "quadsmc run mine.toml --controller ftsmc --out out/mine"),
             notes="A TOML file that sets only some keys inherits the rest from the defaults "
             "(Table 1), or from\nthe preset or file it names in base = \"...\".")
    p.add_argument("scenario", help="preset name (quadsmc scenarios) or TOML path")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help=SET_HELP)
    p.set_defaults(func=_cmd_show)
    return parser


def _quiet_stdout() -> None:
    """After a broken pipe: point stdout at /dev/null so that Python's last flush is silent."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, AttributeError, ValueError):
        pass


def _os_error(exc: OSError) -> str:
    names = [str(n) for n in (exc.filename, exc.filename2) if n is not None]
    return ": ".join(names + [exc.strerror or str(exc)]) if names else str(exc)


def main(argv: Optional[List[str]] = None) -> int:
    from .schema import ScenarioError
    try:
        args = build_parser().parse_args(argv)
        status = args.func(args)
        _flush_stdout()  # a closed pipe or a full disk shows here, not in Python's exit
        return status
    except BrokenPipeError:
        _quiet_stdout()
        return EXIT_PIPE
    except (BadInput, ScenarioError) as exc:
        _stderr(f"quadsmc: error: {exc}")
        return EXIT_BAD_INPUT
    except OSError as exc:
        _stderr(f"quadsmc: error: {_os_error(exc)}")
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        _stderr("quadsmc: interrupted; every file written is whole; run the same command "
                "again to redo (montecarlo: to resume)")
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
