"""The emulated check of the flight code on a Cortex-M4F (docs/embedded.md, "The emulated check").

    python native/embedded/check.py [--out DIR] [--markdown] [--json FILE]

1. The host flies each case in double precision (quadsmc.embedded.flight_ticks, noise on) and
   writes what its controller saw at every tick; the controllers' parameters become C source.
2. The harness (harness.c) is cross-compiled with the flight code (-O2, float, the flags of
   native/cortex-m4f.mk) and run on QEMU's mps2-an386 with semihosting and -icount: it replays the
   ticks through every controller and the mixer, times and measures them, runs them through the
   firmware example too, and flies the closed loops with the simulation in float.
3. The target's answers are compared with the host's, the budgets measured (flash, static and
   painted stack, instructions), the firmware image scanned for forbidden symbols, and the
   budgets of docs/embedded.md applied.

A controller is added to the check by one line in CASES (its update function must be named
qs_<controller>_update, the root of its static call tree). Needs quadsmc installed,
arm-none-eabi-gcc with newlib, and qemu-system-arm (missing_tools() says which is missing).
"""
from __future__ import annotations

import argparse
import bisect
import json
import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
NATIVE = os.path.dirname(HERE)
ROOT = os.path.dirname(NATIVE)
DOC = os.path.join(ROOT, "docs", "embedded.md")
QEMU_SHIFT = 10                      # -icount shift: 2^10 ns per instruction
TICKS_PER_INSTRUCTION = 25e6 * 2 ** QEMU_SHIFT / 1e9   # SysTick at the 25 MHz processor clock
REPLAY_SECONDS = 5.0
LOOP_SECONDS = 3.0
LONG_FLIGHT_S = 10000.0              # the clock offset of the long-flight replay
# What the controllers see in the replays (and the closed loops): a typical estimator's noise.
NOISE = {"noise.position_std": [0.005, 0.005, 0.005], "noise.velocity_std": [0.02, 0.02, 0.02],
         "noise.attitude_std": [0.002, 0.002, 0.002], "noise.rate_std": [0.01, 0.01, 0.01]}
# Switching surfaces among the diagnostics (qs_diag_index): s_x, s_y, s_psi, s_theta, s_phi.
SWITCHING_DIAG = (0, 1, 2, 3, 4)
# Comparison tolerances (issue 12).
TORQUE_TOLERANCE = 1e-3              # of a torque's range, on ticks with no switching sign differing
SIGN_FLIP_FRACTION = 0.01            # ticks where a switching sign differs
THRUST_TOLERANCE = 1e-5              # relative
POSITION_TOLERANCE = 1e-3            # m, closed loops
UPDATE_WINDOW, LOOP_WINDOW = 4096, 32768   # bytes the harness paints (harness.c)
# Symbols the flight code must not link (docs/embedded.md, "Forbidden").
FORBIDDEN = re.compile(r"^(__aeabi_[dl]\w*|__aeabi_f2d|__aeabi_[ui]2d|__\w+df\d?|malloc|calloc|"
                       r"realloc|free|_malloc_r|_sbrk\w*|printf|sprintf|snprintf|vprintf|puts|"
                       r"fputs|putchar|_printf\w*|_vfprintf\w*|__errno|errno|_impure_ptr|"
                       r"_impure_data|impure_data|_global_impure_ptr|_reent\w*|abort|exit|"
                       r"__assert_func)$")
# The functions a firmware's flight task links (native/embedded/Makefile FIRMWARE_ROOTS): the
# dispatch, the mixer, and what every flight task calls whatever its controller.
DISPATCH = "qs_controller_update_split"
MIXER = "qs_command_to_rotor_speeds"
TASK_ROOTS = ("qs_controller_reset", "qs_controller_prepare", "qs_controller_update",
              "qs_reference_eval", "qs_reference_eval_split", MIXER)


@dataclass(frozen=True)
class Case:
    """One replay: the first REPLAY_SECONDS of a preset flown by a controller, noise on.
    clock_offset shifts the controller's clock (the long-flight check of the sinusoids' phase)."""
    name: str
    scenario: str
    controller: str
    overrides: Tuple[Tuple[str, object], ...] = ()
    clock_offset: float = 0.0


CASES = (
    Case("paper-ftsmc", "paper", "ftsmc"),
    Case("paper-ntsmc", "paper", "ntsmc"),
    Case("paper-ftsmc-feedforward-10000s", "paper", "ftsmc",
         (("ftsmc.disturbance", "feedforward"),), LONG_FLIGHT_S),
    Case("paper-crazyflie-ftsmc", "paper-crazyflie", "ftsmc"),
    Case("paper-hummingbird-ntsmc", "paper-hummingbird", "ntsmc"),
    Case("crazyflie-circle-se3", "crazyflie-circle", "se3"),
    Case("hummingbird-lissajous-se3", "hummingbird-lissajous", "se3"),
    Case("crazyflie-circle-pid", "crazyflie-circle", "pid"),
    Case("hummingbird-lissajous-pid", "hummingbird-lissajous", "pid"),
    Case("crazyflie-circle-sta", "crazyflie-circle", "sta"),
    Case("hummingbird-lissajous-sta", "hummingbird-lissajous", "sta"),
    Case("crazyflie-figure8-ftsmc", "crazyflie-figure8", "ftsmc"),
    Case("hummingbird-circle-ntsmc", "hummingbird-circle", "ntsmc"),
    Case("crazyflie-hover-wind-ftsmc-observer", "crazyflie-hover-wind", "ftsmc",
         (("ftsmc.acceleration", "observer"),)),
    Case("crazyflie-hover-wind-ftsmc-measured", "crazyflie-hover-wind", "ftsmc",
         (("ftsmc.acceleration", "measured"),)),
)

# Closed loops flown on the target: (name, scenario, controller, record every N plant steps).
LOOPS = (
    ("paper-ftsmc", "paper", "ftsmc", 10),
    ("paper-ntsmc", "paper", "ntsmc", 10),
    ("crazyflie-circle-se3", "crazyflie-circle", "se3", 10),
    ("crazyflie-circle-pid", "crazyflie-circle", "pid", 10),
    ("hummingbird-lissajous-sta", "hummingbird-lissajous", "sta", 10),
)


def missing_tools() -> Optional[str]:
    """None when the check can run, else what is missing (a sentence)."""
    missing = [tool for tool in ("arm-none-eabi-gcc", "arm-none-eabi-objdump", "arm-none-eabi-nm",
                                 "arm-none-eabi-size", "qemu-system-arm", "make")
               if shutil.which(tool) is None]
    if missing:
        return ("needs " + ", ".join(missing) + " (Debian: apt-get install gcc-arm-none-eabi "
                "libnewlib-arm-none-eabi qemu-system-arm)")
    libc = subprocess.run(["arm-none-eabi-gcc", "-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16",
                           "-mfloat-abi=hard", "-print-file-name=libc.a"],
                          capture_output=True, text=True).stdout.strip()
    if not os.path.isabs(libc) or not os.path.exists(libc):
        return "needs newlib for arm-none-eabi (Debian: apt-get install libnewlib-arm-none-eabi)"
    return None


# --- 1. the host's flights -------------------------------------------------------------------

def _load(scenario: str, overrides: Dict[str, object]):
    import quadsmc
    return quadsmc.load_scenario(scenario, overrides)


def _case_scenario(case: Case, seconds: float):
    overrides = dict(NOISE)
    overrides.update(dict(case.overrides))
    overrides["sim.duration"] = seconds
    return _load(case.scenario, overrides)


def _tick_inputs(ticks, rate_hz: int, clock_offset: float) -> np.ndarray:
    """The target's input words per tick: the time as the firmware example takes it from its
    tick counter (flight_task_time, in float), the measurement and the setpoint."""
    n = len(ticks)
    index = np.arange(n, dtype=np.int64)
    dt = np.float32(1) / np.float32(rate_hz)
    whole = (index // rate_hz).astype(np.float32) + np.float32(clock_offset)
    fraction = (index % rate_hz).astype(np.float32) * dt
    m, sp = ticks["measurement"], ticks["setpoint"]
    columns = [whole[:, None], fraction[:, None], np.full((n, 1), dt, np.float32),
               m["position"], m["velocity"], m["euler"], m["euler_rate"], m["rotation"],
               m["body_rate"], m["specific_force"], sp["position"], sp["velocity"],
               sp["acceleration"], sp["jerk"], sp["snap"], sp["yaw"][:, None],
               sp["yaw_rate"][:, None], sp["yaw_acceleration"][:, None]]
    words = np.hstack([np.asarray(c, dtype=np.float32).reshape(n, -1) for c in columns])
    assert words.shape[1] == 48
    return words


def _host_replay(params, ticks, rate_hz: int, clock_offset: float) -> Dict[str, np.ndarray]:
    """The host's double-precision controller on the logged inputs with its clock shifted:
    command, diagnostics and rotor speeds per tick (the mixer on the rigid body)."""
    from quadsmc._core import ffi, lib
    memory = ffi.new("qs_controller_memory *")
    lib.qs_controller_reset(memory)
    m, sp = ffi.new("qs_measurement *"), ffi.new("qs_setpoint *")
    command, diag = ffi.new("qs_command *"), ffi.new("qs_real[12]")
    n = len(ticks)
    out = {"status": np.zeros(n, int), "thrust": np.zeros(n), "torque": np.zeros((n, 3)),
           "diag": np.zeros((n, 12))}
    buffer = ffi.buffer(m)
    sp_buffer = ffi.buffer(sp)
    dt = 1.0 / rate_hz
    for i in range(n):
        buffer[:] = ticks["measurement"][i].tobytes()
        sp_buffer[:] = ticks["setpoint"][i].tobytes()
        whole = float(i // rate_hz) + clock_offset
        fraction = (i % rate_hz) * dt
        out["status"][i] = lib.qs_controller_update_split(params, memory, whole, fraction, dt, m,
                                                          sp, command, diag)
        out["thrust"][i] = command.thrust
        out["torque"][i] = list(command.torque)
        out["diag"][i] = list(diag)
    return out


@dataclass
class Prepared:
    case: Case
    rigid: bool
    rate_hz: int
    host: Dict[str, np.ndarray]
    entry: str


def prepare(work: str) -> Tuple[List[Prepared], List[dict]]:
    """The input files and cases.c in work; the host's answers."""
    from quadsmc import core, embedded
    os.makedirs(work, exist_ok=True)
    prepared: List[Prepared] = []
    sources = ['/* cases.c - generated by native/embedded/check.py: the cases of the emulated '
               'check. */', '#include "harness.h"', '']
    replays = []
    for k, case in enumerate(CASES):
        scenario = _case_scenario(case, REPLAY_SECONDS)
        rate = int(round(scenario.sim.control_rate_hz))
        if abs(rate - scenario.sim.control_rate_hz) > 0:
            raise ValueError(f"{case.name}: the control rate must be a whole number of Hz")
        ticks = embedded.flight_ticks(scenario, case.controller)
        if (ticks["status"] != 0).any():
            raise RuntimeError(f"{case.name}: the host flight left the domain")
        rigid = scenario.plant.model == "rigid-body"
        words = _tick_inputs(ticks, rate, case.clock_offset)
        header = np.array([0x51534D31, len(ticks), rate], dtype=np.uint32)
        with open(os.path.join(work, f"{case.name}.in"), "wb") as f:
            f.write(header.tobytes() + words.astype("<f4").tobytes())
        params = embedded.controller_params(scenario, case.controller)
        if case.clock_offset:
            host = _host_replay(params, ticks, rate, case.clock_offset)
            host["moment"], host["rotor_speed"] = ticks["moment"], ticks["rotor_speed"]
            host["saturated"] = ticks["saturated"]
        else:
            host = {"status": ticks["status"], "thrust": ticks["command"]["thrust"],
                    "torque": ticks["command"]["torque"], "diag": ticks["diag"],
                    "moment": ticks["moment"], "rotor_speed": ticks["rotor_speed"],
                    "saturated": ticks["saturated"]}
        sources.append(f"static const qs_controller_params params_{k} = "
                       + embedded.c_initializer(params[0]) + ";\n")
        first_tick = int(round(case.clock_offset * rate))
        replays.append(f'    {{"{case.name}", &params_{k}, {rate}u, {first_tick}u, {int(rigid)}, '
                       f'"{case.name}.in", "{case.name}.out"}}')
        prepared.append(Prepared(case, rigid, rate, host, f"qs_{case.controller}_update"))
    loops, loop_hosts = [], []
    for k, (name, preset, controller, every) in enumerate(LOOPS):
        overrides = dict(NOISE)
        overrides["sim.duration"] = LOOP_SECONDS
        scenario = _load(preset, overrides)
        sources.append(embedded.scenario_source(scenario, controller, f"scenario_{k}")
                       .replace("const qs_scenario", "static const qs_scenario", 1))
        loops.append(f'    {{"{name}", &scenario_{k}, {every}u, "{name}.loop"}}')
        records, summary = core.run(core.to_c(scenario, controller), every)
        loop_hosts.append({"name": name, "records": records, "status": summary.status})
    sources.append("const harness_replay HARNESS_REPLAYS[] = {\n" + ",\n".join(replays) + "\n};")
    sources.append(f"const int HARNESS_N_REPLAYS = {len(replays)};")
    sources.append("const harness_loop HARNESS_LOOPS[] = {\n" + ",\n".join(loops) + "\n};")
    sources.append(f"const int HARNESS_N_LOOPS = {len(loops)};\n")
    with open(os.path.join(work, "cases.c"), "w") as f:
        f.write("\n".join(sources))
    return prepared, loop_hosts


# --- 2. build and run ------------------------------------------------------------------------

def build(work: str) -> Dict[str, str]:
    out = os.path.join(work, "build")
    for command in (["make", "-s", "-C", NATIVE, "cortex-m4f"],
                    ["make", "-s", "-C", HERE, f"OUT={out}",
                     f"CASES={os.path.join(work, 'cases.c')}"]):
        proc = subprocess.run(command, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError("cross-build failed:\n" + proc.stdout[-3000:]
                               + proc.stderr[-3000:])
    return {"harness": os.path.join(out, "harness.elf"),
            "firmware": os.path.join(out, "firmware.elf"),
            "library_elf": os.path.join(out, "library.elf"),
            "library": os.path.join(NATIVE, "build", "cortex-m4f", "libquadsmc_flight.a"),
            "su": os.path.join(NATIVE, "build", "cortex-m4f", "flight")}


def run_qemu(elf: str, work: str, timeout: float = 120) -> List[str]:
    proc = subprocess.run(["qemu-system-arm", "-M", "mps2-an386", "-nographic", "-monitor", "none",
                           "-serial", "none", "-semihosting-config", "enable=on,target=native",
                           "-icount", f"shift={QEMU_SHIFT}", "-kernel", elf],
                          cwd=work, capture_output=True, text=True, timeout=timeout)
    # QEMU writes the semihosting console to stderr
    lines = [line.strip() for line in (proc.stdout + proc.stderr).splitlines()]
    if proc.returncode != 0 or "done" not in lines:
        raise RuntimeError(f"the harness failed on QEMU (status {proc.returncode}):\n"
                           + proc.stdout[-2000:] + proc.stderr[-2000:])
    return lines


OUTPUT_DTYPE = np.dtype([("status", "<i4"), ("kind", "<i4"), ("saturated", "<i4"),
                         ("thrust", "<f4"), ("torque", "<f4", 3), ("diag", "<f4", 12),
                         ("moment", "<f4", 3), ("rotor_speed", "<f4", 8), ("update_ticks", "<u4"),
                         ("mixer_ticks", "<u4"), ("task_ticks", "<u4"), ("update_stack", "<u4"),
                         ("mixer_stack", "<u4"), ("task_agrees", "<u4")])
assert OUTPUT_DTYPE.itemsize == 36 * 4


# --- 3. comparison ---------------------------------------------------------------------------

def _range(values: np.ndarray) -> np.ndarray:
    spread = values.max(axis=0) - values.min(axis=0)
    return np.where(spread > 0, spread, 1.0)


def compare_replay(p: Prepared, target: np.ndarray, to_instructions) -> dict:
    host = p.host
    n = len(target)
    flips = np.zeros(n, bool)
    for k in SWITCHING_DIAG:
        flips |= np.sign(target["diag"][:, k]) != np.sign(host["diag"][:, k])
    keep = ~flips
    torque_error = np.abs(target["torque"].astype(float) - host["torque"]) / _range(host["torque"])
    thrust_error = np.abs(target["thrust"].astype(float) - host["thrust"]) / np.abs(host["thrust"])
    result = {
        "case": p.case.name, "controller": p.case.controller, "ticks": n,
        "status_mismatches": int((target["status"] != host["status"]).sum()),
        "sign_flip_fraction": float(flips.mean()),
        "torque_error": float(torque_error[keep].max()) if keep.any() else 0.0,
        "torque_error_all_ticks": float(torque_error.max()),
        "thrust_error": float(thrust_error.max()),
        "example_disagrees": int((target["task_agrees"] != 1).sum()),
        "update_instructions": to_instructions(target["update_ticks"]),
        "task_instructions": to_instructions(target["task_ticks"]),
        "update_stack": int(target["update_stack"].max()),
    }
    if p.rigid:
        speed_error = (np.abs(target["rotor_speed"].astype(float) - host["rotor_speed"])
                       / _range(host["rotor_speed"]))
        result["rotor_speed_error"] = float(speed_error[keep].max()) if keep.any() else 0.0
        result["saturated_mismatches"] = int((target["saturated"] != host["saturated"]).sum())
        result["mixer_instructions"] = to_instructions(target["mixer_ticks"])
        result["mixer_stack"] = int(target["mixer_stack"].max())
    return result


def compare_loop(host: dict, target_records: np.ndarray, status: int) -> dict:
    n = min(len(host["records"]), len(target_records))
    position = np.abs(target_records[:n, 1:4].astype(float) - host["records"][:n, 1:4])
    return {"loop": host["name"], "records": n, "host_records": len(host["records"]),
            "status": status, "host_status": host["status"],
            "position_error_m": float(position.max())}


# --- 4. budgets: static analysis of the linked image -----------------------------------------

@dataclass
class Function:
    name: str
    address: int
    size: int
    calls: set = field(default_factory=set)
    data: set = field(default_factory=set)
    frame: int = 0          # bytes, the deepest its own instructions reach (FrameTracker)
    indirect: bool = False


def _symbols(elf: str) -> Tuple[Dict[str, Function], Dict[str, Tuple[int, int]]]:
    """Functions and data objects of an image: name -> (address, size)."""
    out = subprocess.run(["arm-none-eabi-nm", "-S", "--defined-only", elf], capture_output=True,
                         text=True, check=True).stdout
    functions: Dict[str, Function] = {}
    objects: Dict[str, Tuple[int, int]] = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) != 4:
            continue
        address, size, kind, name = int(parts[0], 16), int(parts[1], 16), parts[2], parts[3]
        if kind in "tT":
            functions[name] = Function(name, address & ~1, size)
        elif kind in "rRdDbB":
            objects[name] = (address, size)
    return functions, objects


_PUSH = re.compile(r"\b(?:push(?:\.w)?|stmdb(?:\.w)?\s+sp!,)\s*\{([^}]*)\}")
_POP = re.compile(r"\b(?:pop(?:\.w)?|ldmia(?:\.w)?\s+sp!,)\s*\{([^}]*)\}")
_VPUSH = re.compile(r"\b(?:vpush|vstmdb\s+sp!,)\s*\{([^}]*)\}")
_VPOP = re.compile(r"\b(?:vpop|vldmia\s+sp!,)\s*\{([^}]*)\}")
_STR_PUSH = re.compile(r"\bstr(?:\.w)?\s+\w+,\s*\[sp,\s*#-(\d+)\]!")
_LDR_POP = re.compile(r"\bldr(?:\.w)?\s+(\w+),\s*\[sp\],\s*#(\d+)")
_SUB_SP = re.compile(r"\bsub(?:w|\.w)?\s+sp,\s*(?:sp,\s*)?#(\d+)")
_ADD_SP = re.compile(r"\badd(?:w|\.w)?\s+sp,\s*(?:sp,\s*)?#(\d+)")
_RETURN = re.compile(r"\bbx\s+lr\b")
_CALL = re.compile(r"\b(b(?:l|[a-z]{2})?(?:\.[nw])?)\s+[0-9a-f]+\s+<([^>+]+)>")
_WORD = re.compile(r"^\s*[0-9a-f]+:\s+([0-9a-f]{8})\s+\.word\s+0x([0-9a-f]{8})")
_INDIRECT = re.compile(r"\bblx\s+r\d+")


class FrameTracker:
    """The deepest stack a function's own code reaches, from its instructions in address order:
    pushes and sp decrements deepen it, pops and increments undo it, and after a return (a pop of
    pc, bx lr) the next block starts at the depth the epilogue began from (GCC's shrink-wrapped
    prologues and several epilogues)."""

    def __init__(self) -> None:
        self.depth = self.deepest = 0
        self.before_epilogue: Optional[int] = None

    def _down(self, n: int) -> None:
        self.before_epilogue = None
        self.depth += n
        self.deepest = max(self.deepest, self.depth)

    def _up(self, n: int) -> None:
        if self.before_epilogue is None:
            self.before_epilogue = self.depth
        self.depth -= n

    def _returned(self) -> None:
        if self.before_epilogue is not None:
            self.depth = self.before_epilogue
        self.before_epilogue = None

    def feed(self, line: str) -> None:
        for pattern, width, down in ((_PUSH, 4, True), (_POP, 4, False), (_VPUSH, 0, True),
                                     (_VPOP, 0, False)):
            match = pattern.search(line)
            if match:
                regs = match.group(1)
                size = (width or (8 if regs.strip().startswith("d") else 4)) * _register_count(regs)
                if down:
                    self._down(size)
                else:
                    self._up(size)
                    if "pc" in regs:
                        self._returned()
                return
        match = _STR_PUSH.search(line)
        if match:
            self._down(int(match.group(1)))
            return
        match = _LDR_POP.search(line)
        if match:
            self._up(int(match.group(2)))
            if match.group(1) == "pc":
                self._returned()
            return
        match = _SUB_SP.search(line)
        if match:
            self._down(int(match.group(1)))
            return
        match = _ADD_SP.search(line)
        if match:
            self._up(int(match.group(1)))
            return
        if _RETURN.search(line):
            self._returned()


def _register_count(text: str) -> int:
    count = 0
    for item in text.split(","):
        item = item.strip()
        if "-" in item:
            a, b = item.split("-")
            count += int(b.strip()[1:]) - int(a.strip()[1:]) + 1
        elif item:
            count += 1
    return count


def analyse(elf: str) -> Tuple[Dict[str, Function], Dict[str, Tuple[int, int]]]:
    """Call graph, literal-pool data references and prologue frames of every function."""
    functions, objects = _symbols(elf)
    by_address = sorted(functions.values(), key=lambda f: f.address)
    disassembly = subprocess.run(["arm-none-eabi-objdump", "-d", elf], capture_output=True,
                                 text=True, check=True).stdout
    current: Optional[Function] = None
    tracker = FrameTracker()
    spans = sorted(list(objects.items()) + [(f.name, (f.address, f.size)) for f in by_address],
                   key=lambda item: item[1][0])
    starts = [s[1][0] for s in spans]

    def owner(address: int) -> Optional[str]:
        i = bisect.bisect_right(starts, address) - 1
        if i >= 0:
            name, (start, size) = spans[i]
            if start <= address < start + max(size, 1):
                return name
        return None

    def finish() -> None:
        if current is not None:
            current.frame = tracker.deepest

    for line in disassembly.splitlines():
        header = re.match(r"^([0-9a-f]+) <([^>]+)>:$", line)
        if header:
            finish()
            current = functions.get(header.group(2))
            tracker = FrameTracker()
            continue
        if current is None:
            continue
        word = _WORD.match(line)
        if word:   # a literal: a constant's address, a function pointer, or just a number
            value = int(word.group(2), 16)
            target = owner(value & ~1)
            if target in functions:
                if value & 1 and functions[target].address == value & ~1 \
                        and target != current.name:
                    current.calls.add(target)   # a Thumb function's address: taken as a call
            elif target is not None:
                current.data.add(target)
            continue
        call = _CALL.search(line)
        if call and call.group(2) != current.name and call.group(2) in functions:
            current.calls.add(call.group(2))
        if _INDIRECT.search(line):
            current.indirect = True
        tracker.feed(line)
    finish()
    return functions, objects


def read_stack_usage(directory: str) -> Dict[str, int]:
    """-fstack-usage of the flight code: function -> bytes (the largest of same-named statics)."""
    usage: Dict[str, int] = {}
    for name in sorted(os.listdir(directory)):
        if not name.endswith(".su"):
            continue
        with open(os.path.join(directory, name)) as f:
            for line in f:
                location, size, kind = line.rstrip("\n").split("\t")
                function = location.rsplit(":", 1)[-1]
                if kind.split(",")[0] != "static":
                    raise RuntimeError(f"{name}: {function} has a {kind} stack (not bounded "
                                       "statically)")
                usage[function] = max(usage.get(function, 0), int(size))
    return usage


def closure(functions: Dict[str, Function], roots: List[str]) -> set:
    seen, todo = set(), list(roots)
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        if name not in functions:
            raise RuntimeError(f"{name}: not in the image (a controller's update must be named "
                               "qs_<controller>_update)")
        seen.add(name)
        todo.extend(functions[name].calls)
    return seen


def worst_stack(functions: Dict[str, Function], frames: Dict[str, int], root: str,
                path: Tuple[str, ...] = ()) -> Tuple[int, Tuple[str, ...]]:
    """The deepest static path from root: its bytes and the path (recursion is an error)."""
    if root in path:
        raise RuntimeError("recursion in the flight code: " + " -> ".join(path + (root,)))
    best, best_path = 0, ()
    for callee in sorted(functions[root].calls):
        depth, sub = worst_stack(functions, frames, callee, path + (root,))
        if depth > best:
            best, best_path = depth, sub
    return frames[root] + best, (root,) + best_path


def static_budgets(elf: str, su_dir: str, entries: List[str]) -> dict:
    functions, objects = analyse(elf)
    su = read_stack_usage(su_dir)
    frames = {name: su.get(name, f.frame) for name, f in functions.items()}
    # the prologue reading must agree with -fstack-usage where both exist (checks the reader)
    disagree = {n: (functions[n].frame, su[n]) for n in su if n in functions
                and functions[n].frame != su[n]}
    indirect = sorted(n for n, f in functions.items() if f.indirect)
    result = {"prologue_disagrees_with_su": disagree, "indirect_calls": indirect,
              "controllers": {}}

    def flash(names: set) -> int:
        data = set().union(*(functions[n].data for n in names)) if names else set()
        return sum(functions[n].size for n in names) + sum(objects[d][1] for d in data)

    task = closure(functions, [r for r in TASK_ROOTS if r != "qs_controller_update"])
    for entry in entries:
        names = closure(functions, [entry])
        depth, path = worst_stack(functions, frames, entry)
        if entry != MIXER:   # through the dispatch of qs_controller_update_split
            depth += frames[DISPATCH]
            path = (DISPATCH,) + path
            names = names | {DISPATCH}
        # a firmware flying this controller alone: its tree, the dispatch itself, the mixer,
        # the references, reset and prepare (and what they call)
        firmware = names | task | {DISPATCH, "qs_controller_update"}
        result["controllers"][entry] = {"flash": flash(names), "static_stack": depth,
                                        "path": list(path), "firmware": flash(firmware)}
    return result


def _image(elf: str) -> dict:
    """Flash (code and constants) and writable data of an image, its forbidden symbols and its
    double-precision instructions."""
    sections = subprocess.run(["arm-none-eabi-size", "-A", elf], capture_output=True, text=True,
                              check=True).stdout
    size = {}
    for line in sections.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith("."):
            size[parts[0]] = int(parts[1])
    symbols = subprocess.run(["arm-none-eabi-nm", elf], capture_output=True, text=True,
                             check=True).stdout.split("\n")
    names = {line.split()[-1] for line in symbols if line.strip()}
    disassembly = subprocess.run(["arm-none-eabi-objdump", "-d", elf], capture_output=True,
                                 text=True, check=True).stdout
    return {"flash": size.get(".text", 0) + size.get(".rodata", 0),
            "data_bss": size.get(".data", 0) + size.get(".bss", 0),
            "forbidden": sorted(n for n in names if FORBIDDEN.match(n)),
            "double": sorted({m.group(0) for m in re.finditer(r"\bv\w+\.f64\b", disassembly)})}


def image_budgets(elf: str, library_elf: str, library: str) -> dict:
    """Flash of the firmware image and of the whole library, their writable data, and the
    forbidden-symbol scan of both."""
    firmware, whole = _image(elf), _image(library_elf)
    forbidden = sorted(set(firmware["forbidden"]) | set(whole["forbidden"]))
    double_instructions = sorted(set(firmware["double"]) | set(whole["double"]))
    archive = subprocess.run(["arm-none-eabi-size", "-t", library], capture_output=True, text=True,
                             check=True).stdout.splitlines()[-1].split()
    undefined = subprocess.run(["arm-none-eabi-nm", "-u", library], capture_output=True,
                               text=True, check=True).stdout.split()
    return {"flash": firmware["flash"], "data_bss": firmware["data_bss"],
            "library_flash": whole["flash"], "library_image_data_bss": whole["data_bss"],
            "forbidden_symbols": forbidden, "double_instructions": double_instructions,
            "library_text": int(archive[0]), "library_data_bss": int(archive[1]) + int(archive[2]),
            "library_calls": sorted({u for u in undefined if not u.startswith("qs_")
                                     and not u.endswith(":") and u != "U"})}


# --- cycles: the instruction mix of traced updates under Cortex-M4 timings -------------------

TRACE_TICKS = 20   # ticks of each replay run under QEMU's instruction trace
PIPELINE_REFILL = 3   # P of the Cortex-M4 TRM: 1 to 3 cycles to refill the pipeline; the most
CONDITIONS = ("eq", "ne", "cs", "hs", "cc", "lo", "mi", "pl", "vs", "vc", "hi", "ls", "ge", "lt",
              "gt", "le", "al")
BRANCHES = {"b", "bl", "bx", "blx", "cbz", "cbnz"}
FPU_3 = {"vmla", "vmls", "vnmla", "vnmls", "vfma", "vfms", "vfnma", "vfnms"}
FPU_14 = {"vdiv", "vsqrt"}


def _base_mnemonic(mnemonic: str) -> str:
    m = mnemonic.split(".")[0]
    for cond in CONDITIONS:   # an IT block's condition, or a conditional branch's
        if m.endswith(cond) and len(m) > len(cond):
            stem = m[: -len(cond)]
            if stem in BRANCHES or stem in ("ldr", "str", "mov", "add", "sub", "orn", "vmov",
                                            "vsub", "vadd", "vneg", "it", "cmp", "and", "orr",
                                            "eor", "mvn", "rsb", "lsl", "lsr", "asr", "ldrd",
                                            "strd", "movw", "vmul"):
                return stem
    return m


def _list_words(operands: str) -> int:
    regs = operands[operands.find("{") + 1: operands.find("}")]
    return sum(2 if r.strip().startswith("d") else 1
               for r in regs.split(",") if r.strip()) if "{" in operands else 1


def instruction_cycles(mnemonic: str, operands: str, taken: bool) -> int:
    """Cycles of one instruction on a Cortex-M4F with zero-wait-state memory (ARM DDI 0439B,
    Table 3-1, and its FPU chapter, Table 7-1), with the pipeline refill P at its most."""
    m = _base_mnemonic(mnemonic)
    p = PIPELINE_REFILL
    if m in ("b", "cbz", "cbnz"):
        return 1 + p if taken else 1
    if m in ("bl", "bx", "blx"):
        return 1 + p
    if m in ("tbb", "tbh"):
        return 2 + p
    if m in ("pop", "ldm", "ldmia", "ldmdb"):
        return 1 + _list_words(operands) + (p if "pc" in operands else 0)
    if m in ("push", "stm", "stmia", "stmdb"):
        return 1 + _list_words(operands)
    if m in ("vpush", "vpop", "vldmia", "vldmdb", "vstmia", "vstmdb", "vldm", "vstm"):
        return 1 + _list_words(operands)
    if m in ("ldrd", "strd"):
        return 3
    if m.startswith("ldr"):
        return 2 + (p if operands.startswith("pc") else 0)
    if m.startswith("str") or m in ("vldr", "vstr"):
        return 2
    if m in ("sdiv", "udiv"):
        return 12
    if m in FPU_14:
        return 14
    if m in FPU_3:
        return 3
    return 1


def _parse_trace(path: str):
    """The instructions each executed translation block of a QEMU log (-d in_asm,exec,nochain)
    ran, in order: (start address, [(address, size, mnemonic, operands), ...]). Under -icount a
    block may run not at all, when the instruction decrementer runs out at its start (QEMU logs
    "Stopped execution of TB chain before" it; it is dropped), or only up to an I/O instruction,
    after which QEMU restarts there with a block of a counted length (CF_COUNT_MASK in its
    cflags) starting inside this one (this block is cut at that start)."""
    blocks: Dict[Tuple[int, int], list] = {}
    raw = []
    current: Optional[list] = None
    with open(path, errors="replace") as f:
        for line in f:
            if line.startswith("Trace "):
                fields = line.split("[", 1)[1].split("]", 1)[0].split("/")
                pc, cflags = int(fields[1], 16), int(fields[3], 16)
                if current is not None and current and current[0][0] == pc:
                    blocks[(pc, cflags)] = current   # the translation just logged is this block
                raw.append((pc, cflags, blocks.get((pc, cflags), [])))
                current = None
            elif line.startswith("Stopped execution of TB chain before"):
                pc = int(line.split("[", 1)[1].split("]", 1)[0], 16)
                if raw and raw[-1][0] == pc:   # entered, then left before its first instruction
                    raw.pop()
            elif line.startswith("IN:"):
                current = []
            elif current is not None and line.startswith("0x"):
                parts = re.split(r"\s{2,}", line.strip())
                address = int(parts[0].rstrip(":"), 16)
                size = len(parts[1].replace(" ", "")) // 2
                current.append((address, size, parts[2], parts[3] if len(parts) > 3 else ""))
    executed = []
    for k, (pc, cflags, block) in enumerate(raw):
        if k + 1 < len(raw):
            following, following_cflags = raw[k + 1][0], raw[k + 1][1]
            # a restart is a block of counted length (CF_COUNT_MASK of its cflags) at or inside
            # this one; a loop branching back inside its own block is not cut
            if following_cflags & 0x1FF and block and block[0][0] <= following <= block[-1][0]:
                block = [ins for ins in block if ins[0] < following]
        executed.append((pc, block))
    return executed


def traced_calls(executed, entry: int, caller_ranges) -> List[Tuple[int, int]]:
    """(instructions, cycles) of each call of the function at entry from one of caller_ranges:
    the blocks from its entry until the first block back in a caller."""
    def in_caller(pc: int) -> bool:
        return any(lo <= pc < hi for lo, hi in caller_ranges)
    calls = []
    i = 1
    while i < len(executed):
        if executed[i][0] == entry and in_caller(executed[i - 1][0]):
            instructions = cycles = 0
            j = i
            while j < len(executed) and not in_caller(executed[j][0]):
                block = executed[j][1]
                following = executed[j + 1][0] if j + 1 < len(executed) else None
                for k, (address, size, mnemonic, operands) in enumerate(block):
                    last = k == len(block) - 1
                    taken = last and following is not None and following != address + size
                    instructions += 1
                    cycles += instruction_cycles(mnemonic, operands, taken)
                j += 1
            calls.append((instructions, cycles))
            i = j
        else:
            i += 1
    return calls


def estimate_cycles(work: str, elf: str, prepared: List["Prepared"],
                    counted: Dict[str, Tuple[np.ndarray, np.ndarray]]) -> Dict[str, dict]:
    """Each case's first TRACE_TICKS ticks run again under QEMU's instruction trace; per controller
    (and the mixer) the traced instructions and their cycles under Cortex-M4 timings, and how far
    the traced instructions fall short of those SysTick counted for the same ticks (the few of
    the call's set-up and of reading SysTick, outside the function)."""
    trace_dir = os.path.join(work, "trace")
    os.makedirs(trace_dir, exist_ok=True)
    for p in prepared:
        words = np.fromfile(os.path.join(work, f"{p.case.name}.in"), dtype="<u4")
        n = min(TRACE_TICKS, int(words[1]))
        head = words[:3].copy()
        head[1] = n
        np.concatenate([head, words[3: 3 + 48 * n]]).astype("<u4").tofile(
            os.path.join(trace_dir, f"{p.case.name}.in"))
    open(os.path.join(trace_dir, "trace-run"), "w").close()
    log = os.path.join(trace_dir, "qemu.log")
    proc = subprocess.run(["qemu-system-arm", "-M", "mps2-an386", "-nographic", "-monitor", "none",
                           "-serial", "none", "-semihosting-config", "enable=on,target=native",
                           "-icount", f"shift={QEMU_SHIFT}", "-d", "in_asm,exec,nochain",
                           "-D", log, "-kernel", elf], cwd=trace_dir, capture_output=True,
                          text=True, timeout=120)
    if proc.returncode != 0:
        raise RuntimeError("the trace run failed: " + proc.stderr[-2000:])
    functions, _ = _symbols(elf)
    callers = [(f.address, f.address + f.size) for name, f in functions.items()
               if name in ("main", "replay")]
    executed = _parse_trace(log)
    updates = traced_calls(executed, functions[DISPATCH].address, callers)
    mixers = traced_calls(executed, functions[MIXER].address, callers)
    out: Dict[str, dict] = {}
    u = m = 0
    for p in prepared:
        n = min(TRACE_TICKS, len(p.host["status"]))
        update_counts, mixer_counts = counted[p.case.name]
        groups = [(p.case.controller, updates[u: u + n], update_counts[:n])]
        u += n
        if p.rigid:
            groups.append(("mixer", mixers[m: m + n], mixer_counts[:n]))
            m += n
        for name, calls, counts in groups:
            entry = out.setdefault(name, {"instructions": [], "cycles": [], "shortfall": []})
            entry["instructions"] += [c[0] for c in calls]
            entry["cycles"] += [c[1] for c in calls]
            entry["shortfall"] += [int(k) - c[0] for c, k in zip(calls, counts)]
    if u != len(updates) or m != len(mixers):
        raise RuntimeError(f"the trace has {len(updates)} updates and {len(mixers)} mixer calls, "
                           f"expected {u} and {m}")
    return {name: {"traced_calls": len(e["cycles"]), "cycles_max": max(e["cycles"]),
                   "cycles_mean": float(np.mean(e["cycles"])),
                   "traced_instructions_max": max(e["instructions"]),
                   "trace_shortfall": [min(e["shortfall"]), max(e["shortfall"])],
                   "cycles_per_instruction": float(np.sum(e["cycles"]) / np.sum(e["instructions"]))}
            for name, e in out.items()}


# --- budgets of docs/embedded.md -------------------------------------------------------------

BUDGET_ROW = re.compile(r"^\|\s*`([a-z0-9_.*-]+)`\s*\|\s*([\d,]+)\s*\|")


def read_budgets(path: str = DOC) -> Dict[str, int]:
    """The limits of the budget table of docs/embedded.md: key -> limit."""
    budgets = {}
    with open(path, encoding="utf-8") as f:
        for line in f:
            match = BUDGET_ROW.match(line)
            if match:
                budgets[match.group(1)] = int(match.group(2).replace(",", ""))
    return budgets


def measured_figures(report: dict) -> Dict[str, int]:
    """Every budgeted figure of a report, by the keys of the budget table."""
    figures: Dict[str, int] = {"firmware.data_bss_bytes": report["image"]["data_bss"]}
    for name, c in report["controllers"].items():
        figures[f"{name}.instructions"] = c["instructions_max"]
        figures[f"{name}.stack_bytes"] = max(c["static_stack"], c["painted_stack"])
        figures[f"{name}.flash_bytes"] = c["flash"]
        if name != "mixer":
            figures[f"{name}.firmware_bytes"] = c["firmware"]
    return figures


def budget_violations(report: dict, budgets: Dict[str, int]) -> List[str]:
    """A line per figure above its limit (a controller without its own row takes the `*` rows)."""
    lines = []
    for key, value in measured_figures(report).items():
        limit = budgets.get(key, budgets.get("*." + key.split(".", 1)[1]))
        if limit is None:
            lines.append(f"{key} = {value}: no budget in docs/embedded.md")
        elif value > limit:
            lines.append(f"{key} = {value} exceeds its budget of {limit}")
    return lines


# --- the whole check -------------------------------------------------------------------------

def run_check(work: str) -> dict:
    prepared, loop_hosts = prepare(work)
    paths = build(work)
    lines = run_qemu(paths["harness"], work)
    calibration = next(line.split() for line in lines if line.startswith("calibration"))
    loop_instructions, loop_ticks, empty_ticks = (int(calibration[1]), int(calibration[2]),
                                                 int(calibration[3]))
    ratio = (loop_ticks - empty_ticks) / (loop_instructions - 3)   # the loop's own 2n instructions
    if abs(ratio / TICKS_PER_INSTRUCTION - 1) > 1e-3:
        raise RuntimeError(f"SysTick ticks per instruction {ratio:.4f}, expected "
                           f"{TICKS_PER_INSTRUCTION}: QEMU did not count instructions")

    def to_instructions(ticks: np.ndarray) -> dict:
        counts = np.rint((ticks.astype(float) - empty_ticks) / ratio)
        return {"max": int(counts.max()), "mean": float(counts.mean())}

    replays = []
    counted: Dict[str, Tuple[np.ndarray, np.ndarray]] = {}
    for p in prepared:
        raw = np.fromfile(os.path.join(work, f"{p.case.name}.out"), dtype=OUTPUT_DTYPE)
        replays.append(compare_replay(p, raw, to_instructions))
        counted[p.case.name] = tuple(np.rint((raw[key].astype(float) - empty_ticks) / ratio)
                                     for key in ("update_ticks", "mixer_ticks"))
    loops = []
    for host, line in zip(loop_hosts, [line for line in lines if line.startswith("loop ")]):
        _, name, status, n_records, stack = line.split()
        from quadsmc._core import lib
        records = np.fromfile(os.path.join(work, f"{name}.loop"), dtype="<f4")
        records = records.reshape(-1, lib.QS_NRECORD)
        result = compare_loop(host, records, int(status))
        result["stack_bytes"] = int(stack)
        loops.append(result)

    entries = sorted({p.entry for p in prepared}) + [MIXER]
    static = static_budgets(paths["firmware"], paths["su"], entries)
    image = image_budgets(paths["firmware"], paths["library_elf"], paths["library"])
    controllers: Dict[str, dict] = {}

    def account(name: str, entry: str, case: str, counts: np.ndarray, stack: int) -> None:
        c = controllers.setdefault(name, {"entry": entry, "instructions_max": 0, "ticks": 0,
                                          "instruction_sum": 0.0, "painted_stack": 0,
                                          "cases": []})
        c["instructions_max"] = max(c["instructions_max"], int(counts.max()))
        c["ticks"] += len(counts)
        c["instruction_sum"] += float(counts.sum())
        c["painted_stack"] = max(c["painted_stack"], stack)
        c["cases"].append(case)

    for p, r in zip(prepared, replays):
        update_counts, mixer_counts = counted[p.case.name]
        account(p.case.controller, p.entry, p.case.name, update_counts, r["update_stack"])
        if p.rigid:
            account("mixer", MIXER, p.case.name, mixer_counts, r["mixer_stack"])
    for c in controllers.values():   # the mean over every replayed tick of the controller
        c["instructions_mean"] = c.pop("instruction_sum") / c["ticks"]
    cycles = estimate_cycles(work, paths["harness"], prepared, counted)
    for name, c in controllers.items():
        s = static["controllers"][c["entry"]]
        c.update(flash=s["flash"], static_stack=s["static_stack"], static_path=s["path"],
                 firmware=s["firmware"])
        c.update(cycles[name])
    return {"replays": replays, "loops": loops, "controllers": controllers, "image": image,
            "static": {k: v for k, v in static.items() if k != "controllers"},
            "ticks_per_instruction": ratio}


def failures(report: dict, budgets: Dict[str, int]) -> List[str]:
    """Every way the report falls short of the check's requirements, a line each."""
    out = []
    for r in report["replays"]:
        name = r["case"]
        if r["status_mismatches"]:
            out.append(f"{name}: the status differs on {r['status_mismatches']} ticks")
        if r["sign_flip_fraction"] > SIGN_FLIP_FRACTION:
            out.append(f"{name}: switching signs differ on {r['sign_flip_fraction']:.2%} of ticks")
        if r["torque_error"] > TORQUE_TOLERANCE:
            out.append(f"{name}: torque error {r['torque_error']:.3g} of range")
        if r["thrust_error"] > THRUST_TOLERANCE:
            out.append(f"{name}: thrust error {r['thrust_error']:.3g} relative")
        if r.get("rotor_speed_error", 0) > TORQUE_TOLERANCE:
            out.append(f"{name}: rotor-speed error {r['rotor_speed_error']:.3g} of range")
        if max(r["update_stack"], r.get("mixer_stack", 0)) >= UPDATE_WINDOW:
            out.append(f"{name}: the painted stack window ({UPDATE_WINDOW} bytes) overflowed")
        if r["example_disagrees"]:
            out.append(f"{name}: the firmware example differs on {r['example_disagrees']} ticks")
    for loop in report["loops"]:
        if loop["status"] != loop["host_status"] or loop["records"] != loop["host_records"]:
            out.append(f"loop {loop['loop']}: status {loop['status']} with {loop['records']} "
                       f"records, host {loop['host_status']} with {loop['host_records']}")
        if loop["stack_bytes"] >= LOOP_WINDOW:
            out.append(f"loop {loop['loop']}: the painted stack window overflowed")
        if loop["position_error_m"] > POSITION_TOLERANCE:
            out.append(f"loop {loop['loop']}: positions differ by {loop['position_error_m']:.3g} m")
    image, static = report["image"], report["static"]
    if image["forbidden_symbols"]:
        out.append("forbidden symbols in the flight code: " + ", ".join(image["forbidden_symbols"]))
    if image["double_instructions"]:
        out.append("double-precision instructions: " + ", ".join(image["double_instructions"]))
    if image["library_data_bss"] or image["library_image_data_bss"]:
        out.append(f"the flight library has {image['library_data_bss']} bytes of .data/.bss "
                   f"({image['library_image_data_bss']} linked with its libraries)")
    if static["indirect_calls"]:
        out.append("indirect calls (the static stack bound needs none): "
                   + ", ".join(static["indirect_calls"]))
    if static["prologue_disagrees_with_su"]:
        out.append("prologue frames disagree with -fstack-usage: "
                   + str(static["prologue_disagrees_with_su"]))
    for name, c in report["controllers"].items():
        low, high = c["trace_shortfall"]   # the call's set-up outside the function: constant
        if low != high or not 0 <= low <= 20:
            out.append(f"{name}: the instruction trace and SysTick disagree ({low} to {high} "
                       "instructions more counted by SysTick)")
    out.extend(budget_violations(report, budgets))
    return out


def markdown(report: dict) -> str:
    """The measured tables of docs/embedded.md."""
    lines = ["| controller | update (call-tree root) | instructions: max (mean) | cycles, "
             "estimated: max (mean) | stack, static / painted (bytes) | flash: its tree / a "
             "firmware flying it (bytes) |", "|---|---|---|---|---|---|"]
    for name, c in report["controllers"].items():
        firmware = f"{c['firmware']:,}" if name != "mixer" else "-"
        lines.append(f"| {name} | `{c['entry']}` | {c['instructions_max']:,} "
                     f"({c['instructions_mean']:,.0f}) | {c['cycles_max']:,} "
                     f"({c['cycles_mean']:,.0f}) | {c['static_stack']} / "
                     f"{c['painted_stack']} | {c['flash']:,} / {firmware} |")
    lines += ["", "| replay | ticks | torque error (of range) | switching signs differing | "
              "thrust error (relative) | rotor speeds (of range) |", "|---|---|---|---|---|---|"]
    for r in report["replays"]:
        speed = f"{r['rotor_speed_error']:.2g}" if "rotor_speed_error" in r else "-"
        lines.append(f"| {r['case']} | {r['ticks']:,} | {r['torque_error']:.2g} | "
                     f"{r['sign_flip_fraction']:.2%} | {r['thrust_error']:.2g} | {speed} |")
    lines += ["", "| closed loop on the target | records | position error (m) | stack (bytes) |",
              "|---|---|---|---|"]
    for loop in report["loops"]:
        lines.append(f"| {loop['loop']} | {loop['records']:,} | {loop['position_error_m']:.2g} | "
                     f"{loop['stack_bytes']:,} |")
    image = report["image"]
    lines += ["", f"Firmware image of the flight task with all the controllers: "
              f"{image['flash']:,} bytes of flash, "
              f"{image['data_bss']} of .data/.bss. The whole flight library: "
              f"{image['library_text']:,} bytes of its own code and constants, "
              f"{image['library_flash']:,} linked with all it pulls from newlib and libgcc "
              f"({image['library_image_data_bss']} of .data/.bss); it calls "
              + ", ".join(image["library_calls"]) + "."]
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default=os.path.join(NATIVE, "build", "embedded-check"))
    parser.add_argument("--markdown", action="store_true", help="print the measured tables")
    parser.add_argument("--json", help="write the report here")
    args = parser.parse_args(argv)
    reason = missing_tools()
    if reason:
        print(f"check.py: {reason}", file=sys.stderr)
        return 2
    report = run_check(args.out)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(report, f, indent=2)
    if args.markdown:
        print(markdown(report))
    problems = failures(report, read_budgets())
    for line in problems:
        print("FAIL " + line)
    if not problems:
        print(f"check.py: {len(report['replays'])} replays, {len(report['loops'])} closed loops, "
              "every comparison and budget met")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
