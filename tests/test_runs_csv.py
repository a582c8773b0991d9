"""runs.csv's writer formats a column at a time; its text must be what the per-value rule (_fmt,
row by row: repr of a float, '' where not finite or absent) gives, for the values a run can hold:
zeros of both signs, subnormals, the largest doubles, NaN and infinities, integer and string
draws, a failed run's fail time."""
from __future__ import annotations

import csv
import math

import numpy as np

from quadsmc.montecarlo.engine import metric_names
from quadsmc.montecarlo.summary import _fmt, _status_text, write_runs_csv

AWKWARD = [0.0, -0.0, 5e-324, -2.2250738585072014e-308, 1.7976931348623157e308, math.nan,
           math.inf, -math.inf, 0.1, 1e16, 1e-5, 123456789.125, -3.0, 2.0 ** 60]


def _cell(v):
    """The rule, value by value: repr of a float, '' where not finite; anything else by _fmt."""
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ""
    return _fmt(v)


def _row_by_row(controllers, runs, seeds, draws, arrays):
    """The rule of the writer before it went column-wise: every value by itself (_cell)."""
    names = metric_names()
    lines = [",".join(["run", "seed", "controller"] + list(draws) + ["status", "fail_time"]
                      + names + ["t_end"])]
    for controller in controllers:
        metrics = arrays[f"metrics_{controller}"]
        status = arrays[f"status_{controller}"]
        fail = arrays[f"fail_time_{controller}"]
        t_end = arrays[f"t_end_{controller}"]
        for i, run in enumerate(runs):
            row = [int(run), int(seeds[i]), controller]
            row += [draws[k][run] for k in draws]
            row += [_status_text(status[i]), float(fail[i]) if status[i] else None]
            row += [float(v) for v in metrics[i]]
            row.append(float(t_end[i]))
            lines.append(",".join(_cell(v.item() if isinstance(v, np.generic) else v)
                                  for v in row))
    return "\n".join(lines) + "\n"


def _arrays(controllers, n, rng):
    m = len(metric_names())
    arrays = {}
    for c in controllers:
        metrics = rng.choice(np.array(AWKWARD), size=(n, m))
        metrics[:, ::7] = rng.standard_normal((n, len(range(0, m, 7)))) * 10.0 ** rng.integers(
            -300, 300, size=(n, len(range(0, m, 7))))
        status = rng.choice(np.array([0, 0, 1, 2], np.int64), size=n)
        arrays.update({f"metrics_{c}": metrics, f"status_{c}": status,
                       f"fail_time_{c}": rng.choice(np.array(AWKWARD), size=n),
                       f"t_end_{c}": rng.choice(np.array(AWKWARD), size=n)})
    return arrays


def test_column_wise_text_is_the_per_value_rule(tmp_path):
    rng = np.random.default_rng(7)
    controllers = ["ftsmc", "ntsmc"]
    n = 41
    runs = np.arange(n) + 3
    seeds = rng.integers(0, 2 ** 63, size=n, dtype=np.uint64)
    draws = {"plant.m": rng.uniform(0.8, 1.2, size=n + 3),
             "sim.seed": np.arange(n + 3, dtype=np.int64),
             "wind.kind": np.array(["a,b", 'q"x', "plain"] * ((n + 3) // 3 + 1))[:n + 3]}
    arrays = _arrays(controllers, n, rng)
    path = tmp_path / "runs.csv"
    write_runs_csv(str(path), controllers, runs, seeds, draws, arrays)
    assert path.read_text(encoding="utf-8") == _row_by_row(controllers, runs, seeds, draws,
                                                           arrays)


def test_cells_parse_back_to_the_same_doubles(tmp_path):
    rng = np.random.default_rng(11)
    arrays = _arrays(["sta"], 17, rng)
    path = tmp_path / "runs.csv"
    write_runs_csv(str(path), ["sta"], np.arange(17), np.arange(17), {}, arrays)
    with open(path, encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    metrics = arrays["metrics_sta"]
    for i, row in enumerate(rows):
        for j, name in enumerate(metric_names()):
            value = metrics[i, j]
            if math.isfinite(value):
                assert float(row[name]).hex() == float(value).hex()
            else:
                assert row[name] == ""
        assert row["fail_time"] == ("" if arrays["status_sta"][i] == 0
                                    or not math.isfinite(arrays["fail_time_sta"][i])
                                    else repr(float(arrays["fail_time_sta"][i])))
