"""runs.csv and summary.json from the chunks of a Monte Carlo run."""
from __future__ import annotations

import math
from typing import Any, Dict, List, Sequence

import numpy as np

from ..core import STATUS_CAUSES
from ..output import write_json, write_text
from .engine import metric_names


def _fmt(v: Any) -> str:
    if isinstance(v, str):
        return v if "," not in v else '"' + v.replace('"', '""') + '"'
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    return str(v)


def _status_text(code: int) -> str:
    return "ok" if code == 0 else STATUS_CAUSES.get(int(code), f"status {int(code)}")


def write_runs_csv(path: str, controllers: Sequence[str], runs: np.ndarray, seeds: np.ndarray,
                   draws: Dict[str, np.ndarray], arrays: Dict[str, np.ndarray]) -> None:
    """A row per run and controller: run, seed, controller, the varied values, status,
    fail_time, then every metric flattened (y.settling_time_2pct, controls.u.effort, ...)."""
    names = metric_names()
    header = ["run", "seed", "controller"] + list(draws) + ["status", "fail_time"] + names
    lines = [",".join(header)]
    for controller in controllers:
        metrics = arrays[f"metrics_{controller}"]
        status = arrays[f"status_{controller}"]
        fail = arrays[f"fail_time_{controller}"]
        for i, run in enumerate(runs):
            row = [int(run), int(seeds[i]), controller]
            row += [draws[k][run] for k in draws]
            row += [_status_text(status[i]), float(fail[i]) if status[i] else None]
            row += [float(v) for v in metrics[i]]
            lines.append(",".join(_fmt(v.item() if isinstance(v, np.generic) else v)
                                  for v in row))
    write_text(path, "\n".join(lines) + "\n")


def _stats(values: np.ndarray) -> Dict[str, Any]:
    finite = values[np.isfinite(values)]
    out: Dict[str, Any] = {"n": int(finite.size), "missing": int(values.size - finite.size)}
    if finite.size == 0:
        out.update({k: None for k in ("mean", "std", "p5", "p50", "p95", "worst")})
        return out
    p5, p50, p95 = np.percentile(finite, [5, 50, 95])
    out.update({"mean": float(finite.mean()), "std": float(finite.std(ddof=1))
                if finite.size > 1 else 0.0, "p5": float(p5), "p50": float(p50),
                "p95": float(p95), "worst": float(finite[np.argmax(np.abs(finite))])})
    return out


def summary(controllers: Sequence[str], arrays: Dict[str, np.ndarray],
            meta: Dict[str, Any]) -> Dict[str, Any]:
    """Per controller and metric: n, missing (never settled), mean, std, p5, p50, p95 and worst
    (the value of largest magnitude), over the runs that stayed in the model's domain; and the
    count of runs that left it."""
    out: Dict[str, Any] = {"meta": meta}
    names = metric_names()
    for controller in controllers:
        status = arrays[f"status_{controller}"]
        ok = status == 0
        metrics = arrays[f"metrics_{controller}"][ok]
        causes: Dict[str, int] = {}
        for code in status[~ok]:
            causes[_status_text(code)] = causes.get(_status_text(code), 0) + 1
        entry: Dict[str, Any] = {"runs": int(status.size), "domain_exits": int((~ok).sum()),
                                 "domain_exit_causes": causes, "metrics": {}}
        for j, name in enumerate(names):
            entry["metrics"][name] = _stats(metrics[:, j])
        out[controller] = entry
    return out


def write_summary(path: str, data: Dict[str, Any]) -> None:
    write_json(path, data)


def merge(chunks: List[Dict[str, np.ndarray]]) -> Dict[str, np.ndarray]:
    """Chunk arrays concatenated along the run axis, in chunk order (kept trajectories stay in
    the chunk files)."""
    return {k: np.concatenate([c[k] for c in chunks]) for k in chunks[0]
            if not k.startswith("trajectories_")}
