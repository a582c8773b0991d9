"""The cost of one gain set: a batch of N seeded flights through the Monte Carlo engine
(montecarlo.engine.compute_chunk on the batch core's threads, or its chunks as tasks on a Dask
cluster), reduced to one number.

    cost = median over the seeds of METRIC + weight * median over the seeds of EFFORT

METRIC defaults to tracking.rms_position (m), EFFORT to controls.u.effort (the integral of the
squared thrust deviation from m g, N^2 s); weight defaults to 0. A gain set with which any seed
leaves the model's domain (or whose metric is undefined on a seed, or which the scenario rules
reject) costs PENALTY * (1 + share of seeds lost + share of the flight time not flown), more than
any finite cost of a gain set that kept every seed, and is never reported best (search.best).

Seeds: the training flights are the Monte Carlo runs 0..N-1 of the study seed T = word of
SeedSequence([S, 2]), the hold-out flights those of H = word of SeedSequence([S, 3]); each
flight's sim.seed is then the word of SeedSequence([T, 0, i]) (montecarlo.engine.run_seeds).
check_disjoint refuses a request whose two sets share a seed.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, List, Optional

import numpy as np

from ..montecarlo import run_cancellable
from ..montecarlo.cluster import compute_on_cluster
from ..montecarlo.engine import compute_chunk, make_spec, metric_names, plan, run_seeds
from ..scenario import Scenario, ScenarioError, with_values

PENALTY = 1e9
DEFAULT_METRIC = "tracking.rms_position"
DEFAULT_EFFORT = "controls.u.effort"
TRAINING, HOLDOUT = 2, 3   # the second word of the seed sequences of the two seed sets


def study_seed(seed: int, which: int) -> int:
    """The Monte Carlo study seed of the training (which = 2) or hold-out (3) flights: the first
    63 bits of SeedSequence([seed, which])."""
    words = np.random.SeedSequence([seed, which]).generate_state(2, np.uint32)
    return (int(words[0]) | (int(words[1]) << 32)) & (2 ** 63 - 1)


def flight_seeds(seed: int, which: int, runs: int) -> List[int]:
    """Every flight's sim.seed of a seed set."""
    return run_seeds(study_seed(seed, which), range(runs))


def check_disjoint(seed: int, runs: int, holdout_runs: int) -> None:
    common = set(flight_seeds(seed, TRAINING, runs)) & set(flight_seeds(seed, HOLDOUT,
                                                                         holdout_runs))
    if common:   # a 64-bit collision: never seen, but then the hold-out would not be held out
        raise ScenarioError(f"--seed {seed}: a training and a hold-out flight share the seed "
                            f"{min(common)}; use another --seed")


def check_metric(name: str, option: str) -> None:
    if name not in metric_names():
        raise ScenarioError(f"{option} {name!r}: not a metric of a run; one of "
                            + ", ".join(metric_names()))


@dataclass(frozen=True)
class Evaluation:
    """One gain set on one seed set: its cost, the medians it is made of, the seeds that left
    the domain, and what happened ("ok", "domain exit", "rejected" by the scenario rules, or
    "metric undefined" on a seed)."""
    cost: float
    metric: float
    effort: float
    exits: int
    status: str


@dataclass(frozen=True)
class Evaluator:
    base: Scenario
    controller: str
    runs: int
    seed: int
    which: int
    metric: str = DEFAULT_METRIC
    effort: str = DEFAULT_EFFORT
    weight: float = 0.0
    workers: int = 1
    client: Any = None
    scheduler: Optional[str] = None

    def __call__(self, overrides: Dict[str, Any]) -> Evaluation:
        try:
            sc = with_values(self.base, overrides)
        except ScenarioError as exc:
            del exc   # a point the scenario rules refuse (a rule tying keys together)
            return Evaluation(PENALTY * 3, float("nan"), float("nan"), self.runs, "rejected")
        arrays = self.flights(sc)
        return self.reduce(arrays, sc.sim.duration)

    def flights(self, sc: Scenario) -> Dict[str, np.ndarray]:
        """The metrics and statuses of the N flights (the chunks' arrays, merged)."""
        local = self.client is None
        spec = make_spec(sc, self.runs, study_seed(self.seed, self.which), [self.controller],
                         (), None, self.runs if local else 0)
        layout = plan(spec, sc)
        results: Dict[int, Any] = {}
        if local:
            run_cancellable(lambda cancel: results.__setitem__(
                0, compute_chunk(spec, 0, self.workers, layout, cancel)))
        else:
            compute_on_cluster(self.client, self.scheduler, spec, layout, range(spec.chunks),
                               lambda chunk, result: results.__setitem__(chunk, result))
        keys = (f"metrics_{self.controller}", f"status_{self.controller}",
                f"t_end_{self.controller}")
        return {k: np.concatenate([results[c].arrays[k] for c in sorted(results)]) for k in keys}

    def reduce(self, arrays: Dict[str, np.ndarray], duration: float) -> Evaluation:
        names = metric_names()
        metrics = arrays[f"metrics_{self.controller}"]
        status = arrays[f"status_{self.controller}"]
        t_end = arrays[f"t_end_{self.controller}"]
        exits = int(np.count_nonzero(status))
        metric = metrics[:, names.index(self.metric)]
        effort = metrics[:, names.index(self.effort)]
        if exits:
            lost = exits / self.runs + float(np.mean(1.0 - np.minimum(t_end / duration, 1.0)))
            return Evaluation(PENALTY * (1.0 + lost), float("nan"), float("nan"), exits,
                              "domain exit")
        if not (np.all(np.isfinite(metric)) and np.all(np.isfinite(effort))):
            return Evaluation(PENALTY * 3, float("nan"), float("nan"), 0, "metric undefined")
        m, e = float(np.median(metric)), float(np.median(effort))
        return Evaluation(m + self.weight * e, m, e, 0, "ok")
