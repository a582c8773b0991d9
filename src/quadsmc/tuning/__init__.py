"""`quadsmc tune`: a controller's gains tuned by differential evolution on training seeds, each
evaluation a batch of N seeded flights through the Monte Carlo engine, then judged on hold-out
seeds the search never saw (docs/tuning.md).

    from quadsmc.tuning import run_tune
    run_tune("crazyflie-circle", "ftsmc", runs=8, seed=1, budget=80, out_dir="tune-ftsmc")

Everything that can be refused is refused before anything is written; then DIR is locked
(montecarlo.store.locked), history.csv is checked row by row (history.History), and the search
runs. Ctrl-C keeps every evaluation done: the same command replays them from history.csv (the
optimiser is deterministic, so it asks for the same points) and goes on.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
from typing import Any, Callable, Dict, List, Optional, Sequence

import numpy as np

from .. import core, isa
from ..limits import check_memory
from ..montecarlo import Interrupted
from ..montecarlo.cluster import check_worker_memory, connect, parse_scheduler
from ..montecarlo.engine import chunk_bytes, make_spec, plan
from ..montecarlo.store import check_out_dir, locked, writing
from ..progress import Progress
from ..scenario import Scenario, ScenarioError, load_scenario, scenario_to_toml, with_values
from .cost import (DEFAULT_EFFORT, DEFAULT_METRIC, HOLDOUT, PENALTY, TRAINING, Evaluation,
                   Evaluator, check_disjoint, check_metric, flight_seeds, study_seed)
from .history import History, check_manifest
from .outputs import convergence_figure, write_best, write_holdout
from .search import best, check_budget, population, search
from .space import Gain, current_values, gains_for, parse_bounds, start_point, values_of

__all__ = ["run_tune", "Interrupted", "NoneInDomain", "PENALTY"]


class NoneInDomain(Exception):
    """No evaluated gain set kept every training flight in the model's domain (exit 3)."""
LABEL = "quadsmc tune"


def _int(value: Any, option: str, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or \
            not low <= value <= high:
        raise ScenarioError(f"{option} = {value!r}: must be an integer from {low} to {high}")
    return int(value)


def fingerprint(base: Scenario, controller: str, gains: Sequence[Gain], runs: int, seed: int,
                budget: int, metric: str, effort: str, weight: float) -> str:
    text = json.dumps({"scenario": scenario_to_toml(base), "controller": controller,
                       "gains": [g.text() + repr(g.targets) for g in gains], "runs": runs,
                       "seed": seed, "budget": budget, "metric": metric, "effort": effort,
                       "weight": weight}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def _eval_dict(ev: Evaluation) -> Dict[str, Any]:
    return {"cost": ev.cost, "metric_median": ev.metric if math.isfinite(ev.metric) else None,
            "effort_median": ev.effort if math.isfinite(ev.effort) else None,
            "domain_exits": ev.exits, "status": ev.status}


def run_tune(scenario: "str | Scenario", controller: str, runs: int, seed: int, out_dir: str,
             budget: int = 100, params: Optional[Sequence[str]] = None,
             bounds: Sequence[str] = (), workers: Optional[int] = None,
             scheduler: Optional[str] = None, metric: str = DEFAULT_METRIC,
             effort: str = DEFAULT_EFFORT, weight: float = 0.0,
             holdout_runs: Optional[int] = None,
             log: Optional[Callable[[str], None]] = None) -> Dict[str, Any]:
    """Tunes (or resumes tuning) into out_dir and returns holdout.json's content. Raises
    ScenarioError for anything refused (before anything is written), Interrupted on Ctrl-C."""
    log = log or (lambda message: None)
    base = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    if controller not in core.CONTROLLERS:
        raise ScenarioError(f"--controller = {controller!r}: must be one of "
                            + ", ".join(core.CONTROLLERS))
    runs = _int(runs, "--runs", 1, 100_000)
    seed = _int(seed, "--seed", 0, 2 ** 63 - 1)
    holdout_runs = runs if holdout_runs is None else _int(holdout_runs, "--holdout-runs", 1,
                                                          100_000)
    workers = (os.cpu_count() or 1) if workers is None else _int(workers, "--workers", 1, 256)
    if isinstance(weight, bool) or not isinstance(weight, (int, float)) or \
            not (math.isfinite(weight) and weight >= 0):
        raise ScenarioError(f"--weight = {weight!r}: must be a finite number >= 0")
    check_metric(metric, "--metric")
    check_metric(effort, "--effort")
    gains = gains_for(base, controller, params, parse_bounds(bounds))
    check_budget(budget, len(gains))
    check_disjoint(seed, runs, holdout_runs)
    check_out_dir(out_dir)
    isa.chosen()   # an unknown or unavailable QUADSMC_ISA is refused before any work
    if scheduler is not None:
        parse_scheduler(scheduler)
    spec = make_spec(base, max(runs, holdout_runs), 0, [controller], (), None,
                     max(runs, holdout_runs))
    layout = plan(spec, base)
    check_memory(chunk_bytes(spec, layout, spec.runs), f"a batch of {spec.runs} flights",
                 "use fewer --runs or --holdout-runs, or a shorter sim.duration")
    client = connect(scheduler) if scheduler is not None else None
    try:
        if client is not None:
            check_worker_memory(client, make_spec(base, runs, 0, [controller], (), None), layout)
        with writing(out_dir):
            os.makedirs(out_dir, exist_ok=True)
        with locked(out_dir):
            common = dict(base=base, controller=controller, metric=metric, effort=effort,
                          weight=float(weight), workers=workers, client=client,
                          scheduler=scheduler, seed=seed)
            return _run(out_dir, gains, budget, runs, holdout_runs, common, log)
    finally:
        if client is not None:
            client.close()


def _run(out_dir: str, gains: List[Gain], budget: int, runs: int, holdout_runs: int,
         common: Dict[str, Any], log: Callable[[str], None]) -> Dict[str, Any]:
    base, controller, seed = common["base"], common["controller"], common["seed"]
    fp = fingerprint(base, controller, gains, runs, seed, budget, common["metric"],
                         common["effort"], common["weight"])
    request = {"scenario": base.name, "controller": controller,
               "gains": [g.text() for g in gains], "runs": runs, "seed": seed,
               "budget": budget, "metric": common["metric"], "effort": common["effort"],
               "weight": common["weight"]}
    check_manifest(out_dir, fp, request, log)
    history = History(out_dir, fp, [g.name for g in gains])
    kept = history.load(log)
    if kept:
        log(f"resuming: {kept} evaluations are replayed from {history.path}")
    train = Evaluator(runs=runs, which=TRAINING, **common)
    _, members, generations = population(budget, len(gains))
    total = members * (generations + 1)

    def objective(values: List[Any]) -> Evaluation:
        ev = history.lookup(values)
        if ev is None:
            ev = train(values_of(base, gains, values))
        history.add(values, ev)
        progress.advance(1)
        return ev

    try:
        header = None if common["client"] is not None else isa.progress_header(isa.chosen())
        with Progress(total, "evaluations", LABEL, header=header) as progress:
            search(gains, objective, budget, seed, start_point(base, gains))
    except KeyboardInterrupt:
        raise Interrupted(f"interrupted: {len(history.rows)} evaluations are saved in "
                          f"{history.path}; run the same command again to resume") from None
    try:
        return _finish(out_dir, gains, history, runs, holdout_runs, common, log)
    except KeyboardInterrupt:
        raise Interrupted(f"interrupted during the hold-out flights; the {len(history.rows)} "
                          f"evaluations are saved in {history.path}: run the same command "
                          "again to finish") from None


def _finish(out_dir: str, gains: List[Gain], history: History, runs: int, holdout_runs: int,
            common: Dict[str, Any], log: Callable[[str], None]) -> Dict[str, Any]:
    base, controller, seed = common["base"], common["controller"], common["seed"]
    title = (f"{base.name}, {controller}: {len(history.rows)} evaluations of {runs} training "
             f"flights, seed {seed}")
    convergence_figure(os.path.join(out_dir, "convergence.png"), history.rows, controller,
                       title, common["metric"], common["weight"])
    index = best(history.rows)
    if index is None:
        raise NoneInDomain(f"no gain set of the {len(history.rows)} evaluated kept every "
                            f"training flight in the model's domain; widen or move the bounds "
                            f"(history in {history.path})")
    key, ev = history.rows[index]
    values = [_typed(g, k) for g, k in zip(gains, key)]
    tuned = with_values(base, values_of(base, gains, values))
    write_best(os.path.join(out_dir, "best.toml"), tuned, controller,
               f"evaluation {index} of {len(history.rows)}, training cost {ev.cost:.6g}")
    holdout = Evaluator(runs=holdout_runs, which=HOLDOUT, **common)
    with Progress(2, "hold-out batches", LABEL) as progress:
        tuned_ev = holdout(values_of(base, gains, values))
        progress.advance(1)
        default_ev = holdout(values_of(base, gains, current_values(base, gains)))
        progress.advance(1)
    data = {
        "scenario": base.name, "controller": controller, "metric": common["metric"],
        "effort": common["effort"], "weight": common["weight"],
        "cost": f"median {common['metric']} + {common['weight']:g} x median {common['effort']}",
        "gains": {g.name: v for g, v in zip(gains, values)},
        "bounds": [g.text() for g in gains],
        "best_evaluation": index, "evaluations": len(history.rows),
        "training": {"study_seed": study_seed(seed, TRAINING), "runs": runs,
                     "flight_seeds": flight_seeds(seed, TRAINING, runs), **_eval_dict(ev)},
        "holdout": {"study_seed": study_seed(seed, HOLDOUT), "runs": holdout_runs,
                    "flight_seeds": flight_seeds(seed, HOLDOUT, holdout_runs),
                    "tuned": _eval_dict(tuned_ev),
                    "scenario_gains": {"gains": dict(zip((g.name for g in gains),
                                                         current_values(base, gains))),
                                       **_eval_dict(default_ev)}},
        "seeds": "training: Monte Carlo runs 0..N-1 of study seed SeedSequence([S, 2]); "
                 "hold-out: of SeedSequence([S, 3]); flight i's sim.seed is the word of "
                 "SeedSequence([study seed, 0, i]); the two sets are checked disjoint",
    }
    write_holdout(os.path.join(out_dir, "holdout.json"), data)
    log(f"wrote {out_dir}/best.toml, history.csv, convergence.png and holdout.json")
    return data


def _typed(gain: Gain, text: str) -> Any:
    return text if gain.scale == "choice" else float(text)
