"""The optimiser of `quadsmc tune`: SciPy's differential_evolution over the box of the searched
gains (space.Gain.box), seeded, deterministic, within the evaluation budget.

Why differential evolution: the cost is a median of flights, piecewise smooth at best (a remedy
switches kind, a gain crosses a stability margin, a seed leaves the domain), so gradient and
model-based methods (Nelder-Mead, BFGS, Bayesian optimisation's smooth surrogates) are misled
by its steps and its penalties; DE needs only comparisons of costs, handles the remedy kind as an
integer (`integrality`), is deterministic for a seed with `updating="immediate"` and one worker,
and ships with SciPy. `polish=False`: the polish is an L-BFGS-B run on this non-smooth cost that
would spend evaluations outside the budget. `workers=1` for SciPy: the parallelism is inside each
evaluation (its N flights on the batch core's threads or Dask's workers), which keeps the search
path independent of the machine.
"""
from __future__ import annotations

import math
from typing import Any, Callable, List, Optional, Sequence, Tuple

import numpy as np
from scipy.optimize import differential_evolution

from ..schema import ScenarioError
from .cost import Evaluation
from .space import Gain, decode


def population(budget: int, dims: int) -> Tuple[int, int, int]:
    """(popsize multiplier, members, generations after the first) for a budget of evaluations:
    about sqrt(budget) members (at least 5, SciPy's minimum), as many generations as fit."""
    popsize = max(1, int(math.isqrt(budget)) // dims)
    members = max(5, popsize * dims)
    return popsize, members, budget // members - 1


def check_budget(budget: int, dims: int) -> None:
    if isinstance(budget, bool) or not isinstance(budget, int) or not 1 <= budget <= 1_000_000:
        raise ScenarioError(f"--budget = {budget!r}: must be an integer from 1 to 1000000")
    _, members, generations = population(budget, dims)
    if generations < 1:
        raise ScenarioError(f"--budget {budget}: too small for {dims} gains; the search needs "
                            f"at least {2 * members} evaluations (two generations of "
                            f"{members})")


def search(gains: Sequence[Gain], objective: Callable[[List[Any]], Evaluation], budget: int,
           seed: int, x0: Optional[np.ndarray]) -> None:
    """Runs DE; every evaluation goes through objective(values), which records it."""
    popsize, members, generations = population(budget, len(gains))
    bounds = [g.box() for g in gains]
    integrality = [g.scale == "choice" for g in gains]

    def cost(x: np.ndarray) -> float:
        return objective(decode(gains, x)).cost

    differential_evolution(cost, bounds, maxiter=generations, popsize=popsize, tol=0.0, atol=0.0,
                           rng=np.random.default_rng(np.random.SeedSequence([seed, 1])),
                           polish=False, init="latinhypercube", updating="immediate",
                           workers=1, x0=x0, integrality=integrality if any(integrality) else None)


def best(rows: Sequence[Tuple[Sequence[Any], Evaluation]]) -> Optional[int]:
    """The index of the cheapest evaluation among those whose every seed stayed in the domain
    (status "ok"), the first of equal costs; None when there is none."""
    ok = [(ev.cost, i) for i, (_, ev) in enumerate(rows) if ev.status == "ok" and ev.exits == 0]
    return min(ok)[1] if ok else None
