"""What `quadsmc tune` leaves in DIR besides history.csv: best.toml (the scenario with the tuned
gains, runnable as is), convergence.png and holdout.json."""
from __future__ import annotations

from typing import Any, Dict, Sequence, Tuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..montecarlo.plots import _save  # noqa: E402
from ..montecarlo.store import writing  # noqa: E402
from ..output import write_json, write_text  # noqa: E402
from ..plots import STYLE  # noqa: E402
from ..scenario import Scenario, scenario_to_toml  # noqa: E402
from .cost import Evaluation  # noqa: E402


def write_best(path: str, tuned: Scenario, controller: str, note: str) -> None:
    header = (f"# quadsmc tune: the tuned gains of {controller} ({note}).\n"
              f"# Run it as is, from its directory: quadsmc run best.toml --controller "
              f"{controller} --out flight\n")
    with writing(path):
        write_text(path, header + scenario_to_toml(tuned))


def write_holdout(path: str, data: Dict[str, Any]) -> None:
    with writing(path):
        write_json(path, data)


def convergence_figure(path: str, rows: Sequence[Tuple[Sequence[Any], Evaluation]],
                       controller: str, title: str, metric: str, weight: float) -> None:
    """Every evaluation's cost (log axis) and the best so far; gain sets that lost a seed are
    marked along the top, outside the axis of finite costs."""
    cost = np.array([ev.cost for _, ev in rows])
    ok = np.array([ev.status == "ok" for _, ev in rows])
    n = np.arange(1, len(rows) + 1)
    fig, ax = plt.subplots(figsize=(7.5, 4.6), layout="constrained")
    color = STYLE[controller]["color"]
    if ok.any():
        ax.plot(n[ok], cost[ok], "o", ms=3.5, color=color, alpha=0.55,
                label="cost of an evaluation")
        best = np.minimum.accumulate(np.where(ok, cost, np.inf))
        seen = np.isfinite(best)
        ax.step(n[seen], best[seen], where="post", color="black", lw=1.6, label="best so far")
        ax.set_yscale("log")
        top = cost[ok].max()
    else:
        top = 1.0
    if (~ok).any():
        ax.plot(n[~ok], np.full((~ok).sum(), top * 1.6), "x", color="tab:red", ms=5,
                label="a seed left the domain (penalised)")
    ax.set_xlabel("evaluation")
    what = metric + (f" + {weight:g} effort" if weight else "")
    ax.set_ylabel(f"cost: median {what}")
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3,
              frameon=False)
    with writing(path):
        _save(fig, path)
