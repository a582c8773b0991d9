"""The controller on a flight computer (docs/embedded.md): the split of flight and simulation code,
the C library and its examples, quadsmc.embedded (C source of a controller, the tick log), and the
emulated Cortex-M4F check of native/embedded/check.py: every controller on QEMU's mps2-an386
against the host, the budgets of docs/embedded.md and the forbidden-symbol scan. The last needs
arm-none-eabi-gcc with newlib and qemu-system-arm and is skipped, saying so, without them."""
from __future__ import annotations

import importlib.util
import json
import shutil
import subprocess
import sys

import numpy as np
import pytest

import quadsmc
from quadsmc import embedded
from quadsmc._core import ffi, lib
from conftest import REPO, run_cli

NATIVE = REPO / "native"
HAVE_CC = shutil.which("make") is not None and shutil.which("cc") is not None
needs_cc = pytest.mark.skipif(not HAVE_CC, reason="needs make and a C compiler")
FLIGHT_HEADERS = ("quadsmc_config.h", "quadsmc_reference.h", "quadsmc_flight.h",
                  "quadsmc_controller.h")
SIM_HEADERS = ("quadsmc.h", "quadsmc_wind.h", "quadsmc_rigid_body.h")


def _load_check():
    spec = importlib.util.spec_from_file_location("embedded_check",
                                                  NATIVE / "embedded" / "check.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["embedded_check"] = module   # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


check = _load_check()


def _make(*args, cwd=NATIVE, timeout=600):
    proc = subprocess.run(["make", "-s", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return proc


# --- the split ---------------------------------------------------------------------------------

def test_flight_headers_include_no_simulation_header():
    for name in FLIGHT_HEADERS:
        text = (NATIVE / "include" / name).read_text()
        for sim in SIM_HEADERS:
            assert f'#include "{sim}"' not in text, f"{name} includes {sim}"
    for path in sorted((NATIVE / "src" / "flight").glob("*")) + [NATIVE / "src" / "internal.h"]:
        text = path.read_text()
        for sim in SIM_HEADERS + ("sim_internal.h",):
            assert f'{sim}"' not in text, f"{path.name} includes {sim}"


def test_the_makefile_lists_the_flight_headers():
    text = (NATIVE / "Makefile").read_text()
    listed = text.split("FLIGHT_HEADERS =", 1)[1].split("\nFLIGHT_SOURCES", 1)[0]
    assert sorted(name for name in FLIGHT_HEADERS) == sorted(
        word.split("/")[-1] for word in listed.replace("\\", " ").split())


@needs_cc
def test_flight_code_builds_with_the_flight_headers_alone(tmp_path):
    _make("lib")
    staged = NATIVE / "build" / "flight-include"
    assert sorted(p.name for p in staged.glob("*.h")) == sorted(FLIGHT_HEADERS)
    # the enforcement is real: a flight file that reached for a simulation declaration fails
    probe = tmp_path / "probe.c"
    probe.write_text('#include "quadsmc.h"\nint probe(void) { return QS_NRECORD; }\n')
    proc = subprocess.run(["cc", "-std=c99", "-fsyntax-only", f"-I{staged}", str(probe)],
                          capture_output=True, text=True)
    assert proc.returncode != 0 and "quadsmc.h" in proc.stderr
    probe.write_text('#include "quadsmc_controller.h"\nint probe(void) { return QS_NDIAG; }\n')
    proc = subprocess.run(["cc", "-std=c99", "-Wall", "-Werror", "-pedantic", "-fsyntax-only",
                           f"-I{staged}", str(probe)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr


# --- the C library and the host example ---------------------------------------------------------

def _parse_example(text):
    values = {}
    for line in text.splitlines():
        key, value = line.split(" ", 1)
        values[key] = value
    return values


@needs_cc
@pytest.mark.parametrize("controller", ["ftsmc", "ntsmc"])
def test_installed_library_flies_the_paper_case_as_the_cli(tmp_path, controller):
    prefix = tmp_path / "prefix"
    _make("install", f"PREFIX={prefix}")
    assert (prefix / "lib" / "libquadsmc.a").exists()
    assert (prefix / "lib" / "libquadsmc_flight.a").exists()
    assert {p.name for p in (prefix / "include").glob("*.h")} >= set(FLIGHT_HEADERS + SIM_HEADERS)
    out = tmp_path / "build"
    out.mkdir()
    binary = out / "fly_paper"
    proc = subprocess.run(["cc", "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic",
                           f"-I{prefix / 'include'}", "-o", str(binary),
                           str(REPO / "examples" / "fly_paper.c"), f"-L{prefix / 'lib'}",
                           "-lquadsmc", "-lm", "-pthread"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    printed = _parse_example(subprocess.run([str(binary), controller], capture_output=True,
                                            text=True, check=True).stdout)
    cli = run_cli("run", "paper", "--controller", controller, "--out", tmp_path / "cli")
    assert cli.returncode == 0, cli.stderr
    metrics = json.loads((tmp_path / "cli" / "metrics.json").read_text())
    assert printed.pop("status") == metrics["status"]
    assert len(printed) == 49
    for key, text in printed.items():
        node = metrics
        for part in key.split("."):
            node = node[part]
        if text == "never":
            assert node is None, key
        else:
            assert float(text) == node, f"{key}: C {text}, CLI {node!r}"   # every bit
            assert repr(float(text)) == repr(node)


def test_example_rejects_an_unknown_controller(tmp_path):
    if not HAVE_CC:
        pytest.skip("needs make and a C compiler")
    _make("-C", str(REPO / "examples"), cwd=REPO)
    proc = subprocess.run([str(REPO / "examples" / "build" / "fly_paper"), "pid"],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stderr.startswith("usage:")


# --- quadsmc.embedded ---------------------------------------------------------------------------

@needs_cc
@pytest.mark.parametrize("preset,controller", [("paper", "ftsmc"), ("paper-hummingbird", "ntsmc"),
                                               ("crazyflie-circle", "se3")])
def test_controller_source_compiles_to_the_simulated_struct(tmp_path, preset, controller):
    """The generated C, compiled against the flight headers alone, holds the bytes of the struct
    the simulation flies (the mixer's derived matrices included)."""
    _make("flight-headers")
    scenario = quadsmc.load_scenario(preset)
    (tmp_path / "params.c").write_text(embedded.controller_source(scenario, controller))
    (tmp_path / "main.c").write_text(
        '#include <stdio.h>\n#include "quadsmc_controller.h"\n'
        "extern const qs_controller_params flight_params;\n"
        "int main(void) { fwrite(&flight_params, sizeof flight_params, 1, stdout); return 0; }\n")
    binary = tmp_path / "dump"
    proc = subprocess.run(["cc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic",
                           f"-I{NATIVE / 'build' / 'flight-include'}", "-o", str(binary),
                           str(tmp_path / "main.c"), str(tmp_path / "params.c")],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    dumped = subprocess.run([str(binary)], capture_output=True, check=True).stdout
    params = embedded.controller_params(scenario, controller)
    assert dumped == bytes(ffi.buffer(params))


def test_controller_source_refuses_what_c_cannot_hold():
    scenario = quadsmc.load_scenario("paper")
    with pytest.raises(ValueError, match="C identifier"):
        embedded.controller_source(scenario, "ftsmc", name="2params")
    c = ffi.new("qs_reference *")
    c.breaks = ffi.new("qs_real[2]")
    with pytest.raises(ValueError, match="pointer"):
        embedded.c_initializer(c[0])


def test_tick_log_replays_bit_for_bit_on_the_host():
    """The logged measurements and setpoints through the host's controller (and mixer) give the
    logged commands exactly: the log is what the controller saw, noise included."""
    overrides = dict(check.NOISE, **{"sim.duration": 0.5})
    for preset, controller in (("paper", "ntsmc"), ("crazyflie-circle", "se3")):
        scenario = quadsmc.load_scenario(preset, overrides)
        ticks = embedded.flight_ticks(scenario, controller)
        assert len(ticks) == 501 and (ticks["status"] == 0).all()
        params = embedded.controller_params(scenario, controller)
        memory = ffi.new("qs_controller_memory *")
        lib.qs_controller_reset(memory)
        m, sp = ffi.new("qs_measurement *"), ffi.new("qs_setpoint *")
        command = ffi.new("qs_command *")
        diag, moment, speed = ffi.new("qs_real[12]"), ffi.new("qs_real[3]"), ffi.new("qs_real[8]")
        for i, tick in enumerate(ticks):
            ffi.buffer(m)[:] = tick["measurement"].tobytes()
            ffi.buffer(sp)[:] = tick["setpoint"].tobytes()
            assert lib.qs_controller_update(params, memory, tick["t"], tick["dt"], m, sp, command,
                                            diag) == 0
            assert command.thrust == tick["command"]["thrust"]
            assert list(command.torque) == list(tick["command"]["torque"])
            assert list(diag) == list(tick["diag"])
            if scenario.plant.model == "rigid-body":
                lib.qs_command_to_rotor_speeds(params, m, command, moment, speed)
                assert list(speed) == list(tick["rotor_speed"])
        # the noise is in the log: the measured x is the flown x plus N(0, 5 mm^2)
        flown = quadsmc.simulate(scenario, controller).states[:: scenario.sim.substeps, 0]
        error = ticks["measurement"]["position"][:, 0] - flown
        assert error.shape == (501,)
        assert 0.8 * 0.005 < error.std() < 1.2 * 0.005 and abs(error.mean()) < 0.001


# --- budgets ------------------------------------------------------------------------------------

def test_budget_table_of_the_docs_covers_every_figure():
    budgets = check.read_budgets()
    assert budgets["*.instructions"] == 2000
    assert budgets["*.stack_bytes"] == 1024
    assert budgets["*.firmware_bytes"] == 16384
    assert budgets["firmware.data_bss_bytes"] == 0


def test_a_figure_over_its_budget_fails():
    report = {"image": {"flash": 20000, "data_bss": 4},
              "controllers": {"ftsmc": {"instructions_max": 2001, "static_stack": 900,
                                        "painted_stack": 500, "flash": 9000, "firmware": 16385},
                              "pid": {"instructions_max": 1500, "static_stack": 1025,
                                      "painted_stack": 500, "flash": 9000, "firmware": 12000}}}
    lines = check.budget_violations(report, check.read_budgets())
    assert any(line.startswith("ftsmc.firmware_bytes = 16385 exceeds") for line in lines)
    assert any(line.startswith("ftsmc.instructions = 2001 exceeds") for line in lines)
    assert any(line.startswith("firmware.data_bss_bytes = 4 exceeds") for line in lines)
    assert any(line.startswith("pid.stack_bytes = 1025 exceeds") for line in lines)   # a * row
    assert len(lines) == 4
    unbudgeted = check.budget_violations(report, {})
    assert unbudgeted and all("no budget" in line for line in unbudgeted)


def test_frame_tracker_reads_shrink_wrapped_functions():
    """Pushes deepen, the epilogue undoes them, and a block after a return starts at the depth
    its epilogue began from (a second exit path of the same frame)."""
    def deepest(lines):
        tracker = check.FrameTracker()
        for line in lines:
            tracker.feed("   0:\t0000\t" + line)
        return tracker.deepest
    assert deepest(("cmp r0, #0", "beq.n 10 <f+0x10>", "push {r4, r5, lr}", "vpush {d8-d9}",
                    "sub sp, #16", "bl 100 <g>", "add sp, #16", "vpop {d8-d9}",
                    "pop {r4, r5, pc}", "vpush {s16}", "vpop {s16}", "add sp, #16",
                    "vpop {d8-d9}", "pop {r4, r5, pc}")) == 12 + 16 + 16 + 4
    assert deepest(("bx lr", "stmdb sp!, {r4, r5, r6, r7, r8, lr}", "sub.w sp, sp, #200",
                    "add.w sp, sp, #200", "ldmia.w sp!, {r4, r5, r6, r7, r8, pc}")) == 224
    assert deepest(("str.w lr, [sp, #-4]!", "sub sp, #12", "add sp, #12",
                    "ldr.w pc, [sp], #4")) == 16


# --- the emulated Cortex-M4F -------------------------------------------------------------------

def test_missing_tools_are_named(monkeypatch):
    real = shutil.which
    monkeypatch.setattr(check.shutil, "which",
                        lambda tool: None if tool == "qemu-system-arm" else real(tool))
    reason = check.missing_tools()
    assert reason is not None and "qemu-system-arm" in reason and "apt-get install" in reason


MISSING = check.missing_tools()


@pytest.mark.skipif(MISSING is not None, reason=f"the emulated Cortex-M4F check {MISSING}")
def test_every_controller_on_an_emulated_cortex_m4f(tmp_path):
    report = check.run_check(str(tmp_path))
    print(check.markdown(report))
    assert check.failures(report, check.read_budgets()) == []
    controllers = report["controllers"]
    assert set(controllers) == {case.controller for case in check.CASES} | {"mixer"}
    for name, c in controllers.items():
        assert c["instructions_max"] > 100 and 0 < c["painted_stack"] <= c["static_stack"], name
    assert len(report["replays"]) == len(check.CASES)
    assert all(r["ticks"] == 5001 for r in report["replays"])
    long_flight = next(r for r in report["replays"] if r["case"].endswith("10000s"))
    assert long_flight["torque_error"] < 1e-4   # 3.6e-2 with the phase in float (issue 12)
    assert [loop["records"] for loop in report["loops"]] == [301] * len(check.LOOPS)
    assert report["image"]["forbidden_symbols"] == [] and report["image"]["data_bss"] == 0
