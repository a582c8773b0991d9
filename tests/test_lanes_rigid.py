"""Rigid-body flights in the lane kernels (issue 10, docs/lanes.md): a batch mixing vehicles (the
Crazyflie, the Hummingbird, a hexacopter), aerodynamics on and off, every controller, wind,
sensor noise, both mixer rules, the forms of the laws and flights that leave the domain at different steps (quaternion drift, rotor
limits, non-finite commands) flies every flight in lanes at every ISA level this processor has, on one and two
threads, and gives the summaries and records of qs_simulate flying each flight alone, byte for
byte (groups of W, tails of fewer, neighbours of other shapes)."""
from __future__ import annotations

import math

import pytest

from quadsmc import core
from quadsmc._core import ffi, lib
from quadsmc.scenario import load_scenario, with_values

HEXA = {"vehicle.rotor_pos": tuple((0.1 * math.cos(k * math.pi / 3),
                                    0.1 * math.sin(k * math.pi / 3), 0.0) for k in range(6)),
        "vehicle.rotor_directions": (1.0, -1.0, 1.0, -1.0, 1.0, -1.0)}   # 1.3 times the mass
VARIANTS = [{}, {"vehicle.aero": False}, {"noise.position_std": (0.01, 0.01, 0.01),
                                          "noise.accel_std": (0.1, 0.1, 0.1)},
            {"initial.theta": 1.2, "initial.phi": -0.9}, {"initial.theta_dot": 30.0},
            {"initial.x_dot": 99.9},
            {"sim.control_rate_hz": 50.0, "wind.turbulence.update_hz": 25.0,
             "initial.psi_dot": 80.0},                               # the quaternion drifts
            HEXA,
            # the other forms the lanes keep as the group's: the mixer's clip, STA's boundary
            # layers, the FTSMC's measured acceleration (the accelerometer per flight), NTSMC's tanh
            {"mixer.saturation": "clip", "sta.switching_position": "sat",
             "sta.switching_attitude": "tanh", "ftsmc.acceleration": "measured",
             "ntsmc.switching_x": "tanh", "initial.theta": 0.6}]
FLIGHTS = [("crazyflie-circle", "se3"), ("hummingbird-figure8-wind", "pid"),
           ("crazyflie-hover-wind", "sta"), ("hummingbird-circle", "ftsmc"),
           ("crazyflie-figure8", "ntsmc")]
EVERY = 5


def batch():
    """The flights (some twice, with other seeds) as one qs_scenario array, and what it keeps."""
    scenarios = []
    for i, (name, controller) in enumerate(FLIGHTS):
        base = load_scenario(name)
        for j, variant in enumerate(VARIANTS):
            for seed in range(1 + (i + j) % 2):
                heavier = {"vehicle.mass": 1.3 * base.vehicle.mass} if variant is HEXA else {}
                sc = with_values(base, {"sim.duration": 1.5, "sim.seed": 10 * i + j + seed,
                                        **variant, **heavier})
                scenarios.append(core.to_c(sc, controller))
    array = ffi.new("qs_scenario[]", len(scenarios))
    for i, one in enumerate(scenarios):
        array[i] = one[0]
    return array, scenarios


def test_rigid_body_batches_fly_in_lanes_identical_to_single_runs():
    array, keep = batch()
    n = len(keep)
    per_run = max(lib.qs_record_count(ffi.addressof(array[i].sim), EVERY) for i in range(n))
    records = ffi.new("qs_record[]", n * per_run)
    summaries = ffi.new("qs_run_summary[]", n)
    for i in range(n):
        lib.qs_simulate_ticks(ffi.addressof(array[i]), ffi.addressof(records[i * per_run]),
                              per_run, EVERY, ffi.NULL, 0, ffi.addressof(summaries[i]))
    statuses = {summaries[i].status for i in range(n)}
    assert {lib.QS_OK, lib.QS_DOMAIN_ROTOR, lib.QS_DOMAIN_ATTITUDE} <= statuses
    assert len({summaries[i].n_steps for i in range(n)}) >= 4   # exits at different steps
    want_records = ffi.buffer(records, ffi.sizeof("qs_record") * n * per_run)[:]
    want_summaries = ffi.buffer(summaries, ffi.sizeof("qs_run_summary") * n)[:]
    levels = [level for level in range(lib.QS_ISA_LEVELS) if lib.qs_isa_available() >> level & 1]
    assert levels and levels[0] == lib.QS_ISA_SCALAR
    for level in levels:
        for threads in (1, 2):
            got = ffi.new("qs_record[]", n * per_run)
            out = ffi.new("qs_run_summary[]", n)
            in_lanes = ffi.new("size_t *")
            assert lib.qs_batch_run_isa(array, n, threads, level, got, per_run, EVERY, out,
                                        ffi.NULL, in_lanes) == 0
            assert in_lanes[0] == n, (level, threads)
            assert ffi.buffer(out, len(want_summaries))[:] == want_summaries, (level, threads)
            assert ffi.buffer(got, len(want_records))[:] == want_records, (level, threads)


@pytest.mark.parametrize("level", range(4))
def test_metrics_only_batch_is_identical(level):
    if not lib.qs_isa_available() >> level & 1:
        pytest.skip("level not on this processor")
    array, keep = batch()
    n = len(keep)
    want = ffi.new("qs_run_summary[]", n)
    for i in range(n):
        lib.qs_simulate_ticks(ffi.addressof(array[i]), ffi.NULL, 0, 0, ffi.NULL, 0,
                              ffi.addressof(want[i]))
    out = ffi.new("qs_run_summary[]", n)
    assert lib.qs_batch_run_isa(array, n, 1, level, ffi.NULL, 0, 0, out, ffi.NULL,
                                ffi.NULL) == 0
    size = ffi.sizeof("qs_run_summary") * n
    assert ffi.buffer(out, size)[:] == ffi.buffer(want, size)[:]
