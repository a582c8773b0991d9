"""The metrics of flights in lanes (native/src/lanes/metrics_lane.h, fly_lanes.h): flights that
leave the domain at different steps, among neighbours that fly on, give at every ISA level the
summaries qs_simulate gives them, byte for byte (a flight's metrics are taken out of its lane when
it leaves)."""
from __future__ import annotations

import pytest

from quadsmc import core, scenario as S
from quadsmc.core import ffi, lib


def flights():
    """11 short paper-dryden flights, each its own mass, initial yaw and yaw set-point near +-pi;
    the even ones with a pitch rate that tips some of them over at their own step, some out at
    the first steps."""
    base = S.load_scenario("paper-dryden")
    scenarios = []
    for i in range(11):
        values = {"sim.seed": i + 1, "sim.duration": 2.0, "plant.m": 1.0 + 0.05 * i,
                  "initial.psi": 0.3 * i - 2.5,
                  "reference.psi_d": 3.0 if i % 3 == 0 else -2.9}
        if i % 2 == 0:
            values["initial.theta_dot"] = 3.0 + 4.0 * i
        if i % 5 == 1:
            values["initial.phi"] = 1.5707
            values["initial.phi_dot"] = 80.0
        scenarios.append(S.with_values(base, values))
    return scenarios


@pytest.mark.parametrize("controller", ["ntsmc", "ftsmc"])
def test_exits_in_lanes_match_single_flights(controller):
    scenarios = flights()
    n = len(scenarios)
    array = core.to_c_array(scenarios, controller)
    single = ffi.new("qs_run_summary[]", n)
    for i in range(n):
        lib.qs_simulate_ticks(ffi.addressof(array[i]), ffi.NULL, 0, 0, ffi.NULL, 0,
                              ffi.addressof(single[i]))
    steps = sorted({single[i].n_steps for i in range(n)})
    if controller == "ntsmc":   # the exits this test is about: several, at different steps
        assert len(steps) >= 4, steps
    size = ffi.sizeof("qs_run_summary")
    for level in range(4):
        if not (lib.qs_isa_available() >> level) & 1:
            continue
        for count in (n, 7, 9, 1):   # tail groups around every width
            out = ffi.new("qs_run_summary[]", count)
            in_lanes = ffi.new("size_t *")
            lib.qs_batch_run_isa(array, count, 1, level, ffi.NULL, 0, 0, out, ffi.NULL, in_lanes)
            assert in_lanes[0] == count
            assert ffi.buffer(out, size * count)[:] == ffi.buffer(single, size * count)[:], \
                (level, count)
