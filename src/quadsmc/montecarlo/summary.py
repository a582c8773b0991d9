"""runs.csv and summary.json from the merged chunks of a Monte Carlo run.

runs.csv keeps every run's raw metrics (settling times by the standard definition). summary.json
and the figures use the runs that stayed in the model's domain only, and of the settling times only
those settled and held (quadsmc.simulate.settled_and_held: the band entered at least
SETTLING_HOLD_S before the run's end)."""
from __future__ import annotations

from typing import Any, Dict, Sequence

import numpy as np

from ..core import STATUS_CAUSES
from ..output import atomic_path, write_json
from ..simulate import SETTLING_HOLD_S, settled_and_held
from .engine import metric_names

SETTLING_SUFFIXES = (".settling_time_2pct", ".settling_time_5pct")


def _float_cells(column: np.ndarray) -> list:
    """The text of each double of a column: repr (the shortest text that reads back to the same
    double), '' where it is not finite. Python's repr is mapped over the column at once (a
    million cells in a large runs.csv)."""
    cells = list(map(repr, column.tolist()))
    for i in np.flatnonzero(~np.isfinite(column)):
        cells[i] = ""
    return cells


def _fmt(v: Any) -> str:
    """The text of one cell: a float by _float_cells, a string quoted when it holds a comma,
    '' for None."""
    if isinstance(v, (float, np.floating)):
        return _float_cells(np.array([float(v)]))[0]
    if isinstance(v, str):
        return v if "," not in v else '"' + v.replace('"', '""') + '"'
    if v is None:
        return ""
    return str(v)


def _status_text(code: int) -> str:
    return "ok" if code == 0 else STATUS_CAUSES.get(int(code), f"status {int(code)}")


def _cells(values: np.ndarray) -> list:
    """_fmt of every value of a column: a float column through _float_cells at once."""
    array = np.asarray(values)
    if array.dtype.kind == "f":
        return _float_cells(array.astype(np.float64, copy=False))
    return [_fmt(v) for v in array.tolist()]


def write_runs_csv(path: str, controllers: Sequence[str], runs: np.ndarray, seeds: np.ndarray,
                   draws: Dict[str, np.ndarray], arrays: Dict[str, np.ndarray]) -> None:
    """A row per run and controller: run, seed, controller, the varied values, status,
    fail_time, every metric flattened (y.settling_time_2pct, controls.u.effort, ...), then t_end
    (the run's end: its last step, or its fail time). Each controller's cells are formatted a
    column at a time (the same text as _fmt of each value), then written row by row."""
    names = metric_names()
    header = ["run", "seed", "controller"] + list(draws) + ["status", "fail_time"] + names \
        + ["t_end"]
    run_cells, seed_cells = _cells(runs), _cells(seeds)
    draw_cells = [_cells(np.asarray(draws[k])[np.asarray(runs)]) for k in draws]
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(",".join(header) + "\n")
            for controller in controllers:
                metrics = arrays[f"metrics_{controller}"]
                status = arrays[f"status_{controller}"]
                failed = np.asarray(status) != 0
                fail = np.where(failed, arrays[f"fail_time_{controller}"], np.nan)
                columns = [run_cells, seed_cells, [_fmt(controller)] * len(runs), *draw_cells,
                           [_status_text(code) for code in status], _cells(fail)]
                columns += [_cells(metrics[:, j]) for j in range(metrics.shape[1])]
                columns.append(_cells(arrays[f"t_end_{controller}"]))
                f.writelines(",".join(row) + "\n" for row in zip(*columns))


def held_metrics(arrays: Dict[str, np.ndarray], controller: str) -> np.ndarray:
    """The controller's metrics[run, metric] with every settling time that was not settled and
    held (settled_and_held against the run's end) set to NaN, like a run that never settled."""
    metrics = arrays[f"metrics_{controller}"].copy()
    t_end = arrays[f"t_end_{controller}"]
    for j, name in enumerate(metric_names()):
        if name.endswith(SETTLING_SUFFIXES):
            column = metrics[:, j]
            for i in np.flatnonzero(np.isfinite(column)):
                if not settled_and_held(float(column[i]), float(t_end[i])):
                    column[i] = np.nan
    return metrics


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
    """Per controller: runs, flights_in_lanes (how many of them the batch core flew in SIMD
    lanes; the others ran one by one on the scalar core, docs/lanes.md: the same count at every
    ISA level), domain_exits (with their causes) and included_runs (the others);
    per metric over the included runs: n, missing (null: never settled, or for settling times
    not held), mean, std, p5, p50, p95 and worst (the value of largest magnitude); settling
    times also give not_held (settled by the standard definition, not held)."""
    meta = {**meta, "included": "runs that left the model's domain are left out of every "
                                "metric (domain_exits counts them)",
            "settling_hold_s": SETTLING_HOLD_S,
            "settling_rule": "a settling time counts only when the band was held "
                             f"{SETTLING_HOLD_S:g} s before the run's end (t_end in runs.csv)"}
    meta["flights"] = int(sum(arrays[f"status_{c}"].size for c in controllers))
    meta["flights_in_lanes"] = int(sum(arrays[f"in_lanes_{c}"].sum() for c in controllers))
    out: Dict[str, Any] = {"meta": meta}
    names = metric_names()
    for controller in controllers:
        status = arrays[f"status_{controller}"]
        ok = status == 0
        raw = arrays[f"metrics_{controller}"][ok]
        held = held_metrics(arrays, controller)[ok]
        causes: Dict[str, int] = {}
        for code in status[~ok]:
            causes[_status_text(code)] = causes.get(_status_text(code), 0) + 1
        entry: Dict[str, Any] = {"runs": int(status.size),
                                 "flights_in_lanes": int(arrays[f"in_lanes_{controller}"].sum()),
                                 "domain_exits": int((~ok).sum()),
                                 "domain_exit_causes": causes, "included_runs": int(ok.sum()),
                                 "metrics": {}}
        for j, name in enumerate(names):
            stats = _stats(held[:, j])
            if name.endswith(SETTLING_SUFFIXES):
                stats["not_held"] = int(np.isfinite(raw[:, j]).sum() - stats["n"])
            entry["metrics"][name] = stats
        out[controller] = entry
    return out


def write_summary(path: str, data: Dict[str, Any]) -> None:
    write_json(path, data)
