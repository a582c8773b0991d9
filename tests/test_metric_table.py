"""The Monte Carlo chunk's fast paths against the slow ones they replace: every run's metrics read
from the summaries' memory at once (simulate.metric_table) against metrics_dict run by run, and
one conversion copied with each seed (core.seeded_array) against a conversion per run."""
from __future__ import annotations

import gc

import numpy as np

import quadsmc
from quadsmc import core, isa
from quadsmc._core import ffi
from quadsmc.scenario import with_values
from quadsmc.simulate import metric_fields, metric_table, metrics_dict


def _batch(c_array, n):
    summaries = ffi.new("qs_run_summary[]", n)
    code, in_lanes = isa.batch_run(c_array, n, 1, summaries)
    assert code == 0 and in_lanes == n
    return summaries


def _flat(summary, controller):
    """metrics_dict of one run flattened in metric_fields' order, None as NaN."""
    metrics, out = metrics_dict(summary, controller, "x"), []
    for name, _ in metric_fields():
        node = metrics
        for part in name.split("."):
            node = node[part]
        out.append(np.nan if node is None else node)
    return out


def test_metric_table_is_metrics_dict_of_every_run_that_stays_or_leaves():
    base = quadsmc.load_scenario("paper-dryden", {"sim.duration": 0.5})
    scenarios = []
    for i, spin in enumerate([0.0, 100.0, 0.0, 30.0, 0.0, 60.0, 0.0]):
        over = {"initial.theta_dot": spin, "sim.seed": 70 + i}
        if i == 2:
            over["initial.z_dot"] = 1000.0   # out of the domain at the first step
        scenarios.append(with_values(base, over))
    n = len(scenarios)
    for controller in ("ftsmc", "ntsmc"):
        summaries = _batch(core.to_c_array(scenarios, controller), n)
        table = metric_table(summaries, n)
        expected = np.array([_flat(summaries[i], controller) for i in range(n)])
        assert table.shape == (n, len(metric_fields()))
        np.testing.assert_array_equal(table, expected)   # NaN where expected is None
        assert {int(summaries[i].status) for i in range(n)} != {0}   # some runs left
        settling = [j for j, (name, _) in enumerate(metric_fields()) if "settling" in name]
        assert np.isnan(table[:, settling]).any()   # never settled: NaN, not the core's -1


def test_seeded_array_flies_as_a_conversion_per_seed():
    seeds = [3, 2 ** 63 + 5, 11]
    for name, controller in (("paper-dryden", "ntsmc"), ("hummingbird-minsnap", "se3")):
        base = quadsmc.load_scenario(name, {"sim.duration": 0.5})
        copies = core.seeded_array(base, controller, seeds)
        gc.collect()   # what the copies point into (the path's arrays) is kept alive
        each = core.to_c_array([with_values(base, {"sim.seed": s}) for s in seeds], controller)
        assert [int(copies[i].seed) for i in range(3)] == seeds
        a, b = _batch(copies, 3), _batch(each, 3)
        size = ffi.sizeof("qs_run_summary")
        assert ffi.buffer(a, 3 * size)[:] == ffi.buffer(b, 3 * size)[:], name
