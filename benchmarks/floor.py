"""The floor of quadsmc's paper run: operations per plant step counted from the code, against what
this processor can do, and the fraction of it reached. Prints figures; asserts nothing; not part
of the tests. Takes about a minute (valgrind is the slow part).

    python benchmarks/floor.py [--json] [--no-callgrind] [--repeats N]

What it does, and the assumptions (each also printed):

  (a) OPS below: the floating-point work of one plant step of the paper FTSMC run, counted by
      reading native/src, entry by entry with the file and function. The run as configured by
      scenarios/paper.toml: substeps = 1 (controller every plant step), disturbance model
      "unknown" (the controller evaluates no sinusoid), no drag (d_xy = d_z = cd_area = 0), no wind
      (mean 0, turbulence and gust off), no measurement noise; metrics only (record_every = 0),
      so record writing is not counted. Counted as flops: +, -, *, / and sqrt of doubles. Not
      counted: negation and fabs (sign-bit operations), comparisons, int-to-double conversions,
      loads/stores/copies, and the integer `i % substeps` (an integer division per step, noted).
      Transcendental calls are counted as the compiled code makes them: the source of
      qs_plant_derivative calls sin/cos 5 times, GCC merges them into 2 sincos (one per angle),
      which is what callgrind sees; the script checks the table against callgrind's call counts.
  (b) callgrind (valgrind): instructions executed inside qs_simulate for a 10 s and a 30 s flight
      in one Python process, differenced, divided by the 20,000 extra steps: the per-step cost
      with the set-up removed. Also the instructions per libm call and per function.
  (c) this processor: model and flags from /proc/cpuinfo; the core clock measured by a chain of
      dependent integer adds (1 cycle each on every x86-64 core since the P6, so adds/second is
      cycles/second under whatever turbo the VM gets); the scalar double add/mul/FMA/div rates
      and the glibc libm costs measured by a C microbenchmark compiled here with cc, on arguments
      like the run's (sin of omega*t up to 1350 rad, sincos/cos/tan of small angles, pow of
      |s|^1.5 and |s|^0.5, atan). Throughput = independent calls back to back; latency = each
      argument depends on the previous result.
  (d) the floor, cycles per plant step, for the operations of (a) as written:
        throughput bound = (adds + muls) / (scalar FP ops per cycle measured, 2 here: the core
                           is built for baseline x86-64, SSE2, and -std=c99 turns off FMA
                           contraction) + divisions x divsd reciprocal throughput + sqrt likewise
                           + sum over libm calls of (calls x measured throughput per call);
        critical path    = the loop-carried dependency chain from one step's state to the next
                           (CRITICAL_PATH below) costed with the measured latencies;
        floor            = max of the two. Also shown: the issue's simple model,
                           flops / 4 (peak scalar flops/cycle with 2 FMA units) + libm calls x
                           their latency, which is no lower bound (it charges every call its
                           full latency) but a common yardstick.
      Measured cycles per step = median wall time of core.run(c, 0) / 30,000 x the measured clock.
      Fraction reached = floor / measured: 1.0 would be running at the floor.
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections import Counter

import quadsmc
from quadsmc import core

# --------------------------------------------------------------------------------------------
# (a) Operations per plant step, counted from native/src for the paper FTSMC run (see the module
# docstring for what is and is not counted). Each entry: where (file: function), per_step (how
# many times per plant step), and the counts for ONE execution: add (add/sub), mul, div, sqrt,
# libm (transcendental calls as compiled). `note` explains the count.
# --------------------------------------------------------------------------------------------
OPS = {
    # sim.c: qs_simulate -- t = (qs_real)i * h at the top of the loop.
    "loop time": dict(where="sim.c: qs_simulate", per_step=1, mul=1,
                      note="t = i*h; also the integer i % substeps (a 64-bit division)"),
    # sim.c: state_status -- is_finite(v) is v - v == 0 on all 12 states; |theta|, |phi| < pi/2.
    "state check": dict(where="sim.c: state_status", per_step=1, add=12,
                        note="12 x (v - v == 0), 2 fabs + compares"),
    # sim.c: input_status -- is_finite on the 4 inputs.
    "input check": dict(where="sim.c: input_status", per_step=1, add=4, note="4 x (v - v)"),
    # altitude.c: qs_altitude_law -- eq. (3) r, eq. (20) r_dot, r_ddot.
    "altitude law": dict(where="altitude.c: qs_altitude_law", per_step=1, add=4, mul=6,
                         note="r = -kz1 z_dot - kz2 (z - z_d); r_dot, r_ddot: 2 mul 1 add each"),
    # altitude.c: qs_thrust -- eq. (2) u = m (g + r) / (cos theta cos phi).
    "thrust": dict(where="altitude.c: qs_thrust", per_step=1, add=1, mul=2, div=1,
                   libm={"cos": 2}, note="cos(theta), cos(phi): two separate calls"),
    # altitude.c: qs_yaw_torque -- eq. (4), corrected form.
    "yaw law": dict(where="altitude.c: qs_yaw_torque", per_step=1, add=3, mul=3,
                    note="s = psi_dot + b (psi - psi_d); -b psi_dot - k sgn(s)"),
    # controller.c: qs_controller_update -- the g + r <= 0 domain test.
    "thrust domain test": dict(where="controller.c: qs_controller_update", per_step=1, add=1),
    # controller.c: ftsmc_inputs -- per channel: g + r[0]; with disturbance "unknown" the three
    # Gamma arrays are memset to 0 (no sinusoid evaluated).
    "FTSMC inputs": dict(where="controller.c: ftsmc_inputs", per_step=2, add=1,
                         note="2 channels; memset of 3 x 6 doubles, copies"),
    # ftsmc.c: qs_ftsmc_channel_update -- eqs. (10)-(28), (16), per channel (y/roll, x/pitch):
    #   tan, cos, sec2 = 1/(c c) [1 mul 1 div]; accel [2 mul]; jerk [4 mul 1 add];
    #   snap_free [10 mul 2 add]; b [2 mul]; nu [1 mul 2 add]; e [1 mul 2 add];
    #   e_dot [2 mul 3 add]; s [1 mul 1 add]; e_ddot_free [2 mul 3 add];
    #   reaching law eq. (26): k1 sgn, k2 sig^alpha, k3 sig^gamma (2 pow), k4 s [6 mul 3 add];
    #   torque eq. (28) [1 mul 2 add 1 div]; angle_d = atan(.../(sign gr)) [2 mul 1 add 1 div].
    "FTSMC channel": dict(where="ftsmc.c: qs_ftsmc_channel_update (+ qs_ftsmc_reaching_law)",
                          per_step=2, add=20, mul=35, div=3,
                          libm={"tan": 1, "cos": 1, "pow": 2, "atan": 1},
                          note="2 channels; pow(|s|, 1.5) and pow(|s|, 0.5) in qs_sig"),
    # metrics.c: qs_axis_metrics_update -- x, y, z, psi: e, beyond, h, IAE/ISE/ITAE trapezoids,
    # the 2 % and 5 % bands.
    "axis metrics": dict(where="metrics.c: qs_axis_metrics_update", per_step=4, add=8, mul=13,
                         note="e [1 add]; beyond [1 mul]; h [1 add]; iae [2 mul 2 add]; "
                              "ise [4 mul 2 add]; itae [4 mul 2 add]; bands [2 mul]"),
    # metrics.c: qs_control_metrics_update -- u, tau_theta, tau_phi, tau_psi: effort (ZOH) and
    # total variation.
    "control metrics": dict(where="metrics.c: qs_control_metrics_update", per_step=4, add=6,
                            mul=2, note="w, held [2 add]; effort [2 mul 2 add]; TV [2 add]"),
    # sim.c: rk4_step -- t + h/2, t + h.
    "RK4 stage times": dict(where="sim.c: rk4_step", per_step=1, add=2, mul=1),
    # plant.c: qs_sinusoids_eval (derivative 0) at t, t + h/2, t + h: six channels, each
    # A sin(w t + phase) [2 mul 1 add, 1 sin]; arguments w t grow to 45 x 30 = 1350 rad.
    "disturbance sinusoids": dict(where="plant.c: qs_sinusoids_eval", per_step=3, add=6, mul=12,
                                  libm={"sin": 6}, note="3 evaluations x 6 channels"),
    # wind.c: qs_wind_eval at t, t + h/2, t + h: mean + turbulence + gust (gust off).
    "wind at stage times": dict(where="wind.c: qs_wind_eval", per_step=3, add=6,
                                note="3 components x 2 adds; all zeros in this run"),
    # plant.c: qs_plant_derivative, 4 RK4 stages: u/m [1 div]; x_ddot [1 mul 2 add];
    # y_ddot [2 mul 2 add]; z_ddot [2 mul 3 add]; 3 angular [3 add]. The source calls
    # sin(theta), cos(theta) twice, sin(phi), cos(phi); GCC makes 2 sincos.
    "plant derivative": dict(where="plant.c: qs_plant_derivative", per_step=4, add=10, mul=5,
                             div=1, libm={"sincos": 2},
                             note="4 stages; drag skipped (d_xy = d_z = cd_area = 0)"),
    # sim.c: rk4_step -- the three stage states tmp = x + c h k (12 states each).
    "RK4 stage states": dict(where="sim.c: rk4_step", per_step=3, add=12, mul=12),
    # sim.c: rk4_step -- x += h/6 (k1 + 2 k2 + 2 k3 + k4): h/6 once, then 3 mul 4 add each.
    "RK4 combine": dict(where="sim.c: rk4_step", per_step=1, add=48, mul=36, div=1),
    # wind.c: qs_wind_step -> qs_wind_airspeed -> qs_wind_mean: called every step although the
    # turbulence is off; the early return comes after the airspeed is computed:
    # mean = speed (cos, sin)(heading) [2 mul, sin, cos]; |v - mean| [3 add 3 mul 3 add, sqrt].
    "wind step (unused airspeed)": dict(where="wind.c: qs_wind_step / qs_wind_airspeed / "
                                              "qs_wind_mean",
                                        per_step=1, add=6, mul=5, sqrt=1,
                                        libm={"sin": 1, "cos": 1},
                                        note="wasted: turbulence is off in this run"),
}

# The loop-carried critical path of one step, for the latency bound: from the pitch angle of the
# state to the next step's pitch angle. Controller (ftsmc.c): cos(angle) -> c*c -> 1/(c c) ->
# gr*sec2 -> *rate -> jerk add -> e_dot (2 adds) -> s add -> pow(|s|) -> *sgn -> *k2 -> 2 adds
# (reaching law) -> 2 adds (torque numerator) -> / b = tau. RK4 (sim.c, plant.c): tau + Gamma ->
# *h/2 -> + theta_dot (k2) -> *2 -> + (sum) -> + -> * h/6 -> + theta. Other chains (the position
# and velocity through sincos of the stage angles) are about as long; this one is taken as the
# representative. An estimate, documented, not a measurement.
CRITICAL_PATH = {"cos": 1, "pow": 1, "div": 2, "mul": 8, "add": 12}

STEPS_SHORT, STEPS_LONG = 10_000, 30_000   # the two callgrind flights: 10 s and 30 s at 1 kHz

LIBM_FAMILIES = ("sincos", "sin", "cos", "tan", "atan", "pow", "exp", "expm1", "log", "sqrt")


def counted_totals() -> dict:
    totals = Counter()
    libm = Counter()
    for entry in OPS.values():
        n = entry["per_step"]
        for key in ("add", "mul", "div", "sqrt"):
            totals[key] += n * entry.get(key, 0)
        for name, calls in entry.get("libm", {}).items():
            libm[name] += n * calls
    flops = totals["add"] + totals["mul"] + totals["div"] + totals["sqrt"]
    return {"add": totals["add"], "mul": totals["mul"], "div": totals["div"],
            "sqrt": totals["sqrt"], "flops": flops, "libm_calls": dict(libm),
            "libm_calls_total": sum(libm.values())}


# --------------------------------------------------------------------------------------------
# (c) The processor: /proc/cpuinfo, and a C microbenchmark compiled on the fly.
# --------------------------------------------------------------------------------------------
def cpu_info() -> dict:
    info = {"machine": platform.machine(), "cores": os.cpu_count()}
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            text = f.read()
    except OSError:
        return info
    first = text.split("\n\n")[0]
    fields = dict((k.strip(), v.strip()) for k, _, v in
                  (line.partition(":") for line in first.splitlines()) if k.strip())
    flags = set(fields.get("flags", "").split())
    info.update({"model_name": fields.get("model name"), "family": fields.get("cpu family"),
                 "model": fields.get("model"), "cpuinfo_mhz": _float(fields.get("cpu MHz")),
                 "hypervisor": "hypervisor" in flags,
                 "fma": "fma" in flags, "avx2": "avx2" in flags, "avx512f": "avx512f" in flags})
    # Guess the core from the flags, as a hypervisor may mask the model number.
    if {"amx_tile", "avx512_fp16"} <= flags:
        info["core_guess"] = ("Sapphire/Emerald Rapids class (Golden/Raptor Cove core: 2 FMA "
                              "ports, 4 scalar double flops/cycle peak with FMA)")
    elif "avx512f" in flags:
        info["core_guess"] = "AVX-512 Intel core (2 FMA ports typical)"
    elif "fma" in flags:
        info["core_guess"] = "x86-64 with FMA (2 FMA ports typical)"
    return info


def _float(s):
    try:
        return float(s)
    except (TypeError, ValueError):
        return None


MICROBENCH_C = r"""
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <time.h>

#define N 30000           /* one argument per plant step of the 30 s flight */
#define REPS 9            /* best of REPS passes: the least disturbed one */
static double a_sin[N], a_angle[N], a_atan[N], a_pow[N];
static volatile double sink;

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Core clock: dependent integer adds, one cycle each. */
static double clock_hz(void)
{
#if defined(__x86_64__)
#define A1 "add %1, %0\n\t"
#define A10 A1 A1 A1 A1 A1 A1 A1 A1 A1 A1
#define A100 A10 A10 A10 A10 A10 A10 A10 A10 A10 A10
    uint64_t x = 0, y = 1;
    double best = 1e30;
    long i, n = 400000;
    int r;
    for (r = 0; r < REPS; ++r) {
        double t0 = now(), t;
        for (i = 0; i < n; ++i)
            __asm__ volatile(A100 : "+r"(x) : "r"(y));
        t = now() - t0;
        if (t < best) best = t;
    }
    sink = (double)x;
    return 100.0 * (double)n / best;
#else
    return 0;
#endif
}

/* ns per call: throughput (independent arguments) and latency (each argument waits for the
 * previous result through x = a[i] + r * 0.0, which the compiler must keep). */
#define BENCH(label, ARR, EXPR) do {                                               \
    double best_tp = 1e30, best_lat = 1e30;                                        \
    int rep, i;                                                                    \
    for (rep = 0; rep < REPS; ++rep) {                                             \
        double acc = 0, r = 0, t0 = now(), t1, t2;                                 \
        for (i = 0; i < N; ++i) { const double x = ARR[i]; acc += (EXPR); }        \
        t1 = now();                                                                \
        for (i = 0; i < N; ++i) { const double x = ARR[i] + r * 0.0; r = (EXPR); } \
        t2 = now();                                                                \
        sink = acc + r;                                                            \
        if (t1 - t0 < best_tp) best_tp = t1 - t0;                                  \
        if (t2 - t1 < best_lat) best_lat = t2 - t1;                                \
    }                                                                              \
    printf("%s %.4f %.4f\n", label, 1e9 * best_tp / N, 1e9 * best_lat / N);        \
} while (0)

/* Scalar FP: latency of a dependent chain, throughput over 8 (10 for FMA) chains. */
#define CHAIN 2000000L
static void scalar_rates(void)
{
    double best[6] = {1e30, 1e30, 1e30, 1e30, 1e30, 1e30};
    int rep;
    for (rep = 0; rep < REPS; ++rep) {
        volatile double vc = 0.9999999, vd = 1e-9;
        const double c = vc, d = vd;
        double r = 1, r0 = 1, r1 = 1, r2 = 1, r3 = 1, r4 = 1, r5 = 1, r6 = 1, r7 = 1;
        double t0, t;
        long i;
        t0 = now(); for (i = 0; i < CHAIN; ++i) r = r + d; t = now() - t0;
        if (t < best[0]) best[0] = t; sink = r;
        t0 = now(); for (i = 0; i < CHAIN; ++i) r = r * c; t = now() - t0;
        if (t < best[1]) best[1] = t; sink = r;
        t0 = now(); for (i = 0; i < CHAIN / 4; ++i) r = r / c; t = now() - t0;
        if (t < best[2]) best[2] = 4 * t; sink = r;
        t0 = now();
        for (i = 0; i < CHAIN; ++i) {
            r0 += d; r1 += d; r2 += d; r3 += d; r4 += d; r5 += d; r6 += d; r7 += d;
        }
        t = (now() - t0) / 8; if (t < best[3]) best[3] = t;
        sink = r0 + r1 + r2 + r3 + r4 + r5 + r6 + r7;
        t0 = now();
        for (i = 0; i < CHAIN; ++i) {
            r0 *= c; r1 *= c; r2 *= c; r3 *= c; r4 *= c; r5 *= c; r6 *= c; r7 *= c;
        }
        t = (now() - t0) / 8; if (t < best[4]) best[4] = t;
        sink = r0 + r1 + r2 + r3 + r4 + r5 + r6 + r7;
        t0 = now();
        for (i = 0; i < CHAIN / 4; ++i) {
            r0 = c / r0; r1 = c / r1; r2 = c / r2; r3 = c / r3;
            r4 = c / r4; r5 = c / r5; r6 = c / r6; r7 = c / r7;
        }
        t = 4 * (now() - t0) / 8; if (t < best[5]) best[5] = t;
        sink = r0 + r1 + r2 + r3 + r4 + r5 + r6 + r7;
    }
    printf("add_latency %.4f\nmul_latency %.4f\ndiv_latency %.4f\n",
           1e9 * best[0] / CHAIN, 1e9 * best[1] / CHAIN, 1e9 * best[2] / CHAIN);
    printf("add_throughput %.4f\nmul_throughput %.4f\ndiv_throughput %.4f\n",
           1e9 * best[3] / CHAIN, 1e9 * best[4] / CHAIN, 1e9 * best[5] / CHAIN);
}

#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("fma"))) static void fma_rate(void)
{
    double best = 1e30;
    int rep;
    if (!__builtin_cpu_supports("fma")) return;
    for (rep = 0; rep < REPS; ++rep) {
        volatile double vc = 0.9999999, vd = 1e-9;
        const double c = vc, d = vd;
        double r[10] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1}, t0, t;
        long i;
        int k;
        t0 = now();
        for (i = 0; i < CHAIN; ++i)
            for (k = 0; k < 10; ++k) r[k] = __builtin_fma(r[k], c, d);
        t = (now() - t0) / 10;
        if (t < best) best = t;
        sink = r[0] + r[9];
    }
    printf("fma_throughput %.4f\n", 1e9 * best / CHAIN);
}
#else
static void fma_rate(void) {}
#endif

int main(void)
{
    static const double omega[6] = {40, 45, 30, 30, 35, 45};
    int i;
    for (i = 0; i < N; ++i) {
        const double t = 1e-3 * i;
        a_sin[i] = omega[i % 6] * t;                 /* A sin(w t), w t up to 1350 rad */
        a_angle[i] = 0.3 * sin(0.37 * i) * exp(-t / 10);    /* angles within +-0.3 rad */
        a_atan[i] = 2.0 * sin(0.11 * i);             /* atan of e.g. (-nu - k v)/(g + r) */
        a_pow[i] = 1e-3 + 2.0 * fabs(sin(0.013 * i)); /* |s| */
    }
    printf("clock_hz %.6e\n", clock_hz());
    scalar_rates();
    fma_rate();
    BENCH("sin", a_sin, sin(x));
    BENCH("sincos", a_angle, sin(x) + cos(x));
    BENCH("cos", a_angle, cos(x));
    BENCH("tan", a_angle, tan(x));
    BENCH("atan", a_atan, atan(x));
    BENCH("pow1.5", a_pow, pow(x, 1.5));
    BENCH("pow0.5", a_pow, pow(x, 0.5));
    BENCH("sqrt", a_pow, sqrt(x));
    BENCH("loop", a_pow, x * 1.0000001);
    printf("clock_hz_after %.6e\n", clock_hz());
    return 0;
}
"""


def microbench(workdir: str) -> dict:
    """Compile and run MICROBENCH_C: ns figures, converted to cycles with the measured clock."""
    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if not cc:
        return {"error": "no C compiler (cc) found"}
    src = os.path.join(workdir, "microbench.c")
    exe = os.path.join(workdir, "microbench")
    with open(src, "w", encoding="utf-8") as f:
        f.write(MICROBENCH_C)
    # -O2 -std=c99 as the core is built (src/quadsmc/_build.py); no vectorisation, so the
    # independent chains stay scalar.
    cmd = [cc, "-O2", "-std=c99", "-fno-tree-vectorize", "-o", exe, src, "-lm"]
    build = subprocess.run(cmd, capture_output=True, text=True)
    if build.returncode:
        return {"error": "cc failed: " + build.stderr[-500:]}
    run = subprocess.run([exe], capture_output=True, text=True, timeout=120)
    raw = {}
    for line in run.stdout.splitlines():
        parts = line.split()
        raw[parts[0]] = [float(p) for p in parts[1:]]
    hz = [raw.get("clock_hz", [0])[0], raw.get("clock_hz_after", [0])[0]]
    out = {"compiler": cc, "flags": " ".join(cmd[1:4]), "clock_hz_before": hz[0],
           "clock_hz_after": hz[1], "ns": {}, "cycles": {}}
    out["clock_hz"] = max(hz) if max(hz) > 0 else None
    for key, values in raw.items():
        if key.startswith("clock_hz"):
            continue
        out["ns"][key] = values
    return out


def to_cycles(mb: dict, hz: float) -> dict:
    """Cycles per call or per op: {name: {"throughput": c, "latency": c}}."""
    ns = mb["ns"]
    cyc = {}
    for name in ("sin", "sincos", "cos", "tan", "atan", "pow1.5", "pow0.5", "sqrt", "loop"):
        if name in ns:
            tp, lat = ns[name]
            cyc[name] = {"throughput": tp * hz * 1e-9, "latency": lat * hz * 1e-9}
    # The latency loop adds x = a[i] + r*0.0 (a mul and an add) to each call: remove it.
    if "loop" in cyc:
        chain = cyc["loop"]["latency"] - (ns["mul_latency"][0] * hz * 1e-9)  # loop: r = x*c
        for name in cyc:
            if name != "loop":
                cyc[name]["latency_net"] = max(cyc[name]["latency"] - max(chain, 0), 0)
    for op in ("add", "mul", "div"):
        cyc[op] = {"latency": ns[f"{op}_latency"][0] * hz * 1e-9,
                   "throughput": ns[f"{op}_throughput"][0] * hz * 1e-9}
    if "fma_throughput" in ns:
        cyc["fma"] = {"throughput": ns["fma_throughput"][0] * hz * 1e-9}
    pw = cyc.get("pow1.5"), cyc.get("pow0.5")
    if all(pw):  # the run makes one of each per channel
        cyc["pow"] = {k: 0.5 * (pw[0][k] + pw[1][k]) for k in pw[0]}
    return cyc


# --------------------------------------------------------------------------------------------
# (b) callgrind
# --------------------------------------------------------------------------------------------
CALLGRIND_DRIVER = """
import quadsmc
from quadsmc import core
c = core.to_c(quadsmc.load_scenario("paper"), "ftsmc")
for duration in (%r, %r):
    c.sim.duration = duration
    _, s = core.run(c, 0)
    print(duration, s.n_steps, s.status)
""" % (STEPS_SHORT / 1000.0, STEPS_LONG / 1000.0)


def parse_callgrind(path: str):
    """Exclusive Ir per function, and calls / inclusive Ir per (caller, callee)."""
    names, objects, fn_object = {}, {}, {}
    exclusive, calls, inclusive = Counter(), Counter(), Counter()
    fn = cfn = None
    ob = None
    after_calls, ncalls = False, 0

    def name(table, text):
        m = re.match(r"\((\d+)\)(?:\s+(.*))?$", text.strip())
        if not m:
            return text.strip()
        if m.group(2) is not None:
            table[m.group(1)] = m.group(2)
        return table.get(m.group(1), "?")

    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            line = line.rstrip("\n")
            if not line or line[0] == "#":
                continue
            if line.startswith("ob="):
                ob = name(objects, line[3:])
            elif line.startswith("fn="):
                fn = name(names, line[3:])
                fn_object[fn] = ob
            elif line.startswith("cob="):
                name(objects, line[4:])
            elif line.startswith("cfn="):
                cfn = name(names, line[4:])
            elif line.startswith("calls="):
                ncalls, after_calls = int(line[6:].split()[0]), True
            elif line[0] in "0123456789+-*":
                parts = line.split()
                cost = int(parts[1]) if len(parts) > 1 else 0
                if after_calls:
                    calls[(fn, cfn)] += ncalls
                    inclusive[(fn, cfn)] += cost
                    after_calls = False
                else:
                    exclusive[fn] += cost
    return exclusive, calls, inclusive, fn_object


def libm_family(fn: str):
    """'__sin_fma' -> 'sin', 'pow@@GLIBC_2.29' -> 'pow', '__ieee754_pow_fma' -> None (internal)."""
    base = fn.split("@")[0]
    if base.startswith("__ieee754_"):
        return None
    base = re.sub(r"^_+", "", base)
    base = re.sub(r"_(fma4?|avx2?|sse2|sse41)$", "", base)
    return base if base in LIBM_FAMILIES else None


def callgrind_measure(workdir: str) -> dict:
    valgrind = shutil.which("valgrind")
    if not valgrind:
        return {"error": "valgrind not found"}
    out_pattern = os.path.join(workdir, "cg.%p")
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    cmd = [valgrind, "--tool=callgrind", "--toggle-collect=qs_simulate",
           "--dump-after=qs_simulate", f"--callgrind-out-file={out_pattern}",
           sys.executable, "-c", CALLGRIND_DRIVER]
    start = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    elapsed = time.perf_counter() - start
    if proc.returncode:
        return {"error": "valgrind failed: " + proc.stderr[-800:]}
    dumps = sorted(glob.glob(os.path.join(workdir, "cg.*.*")),
                   key=lambda p: int(p.rsplit(".", 1)[1]))
    if len(dumps) < 2:
        return {"error": f"expected 2 callgrind dumps, found {dumps}"}
    short, long_ = parse_callgrind(dumps[0]), parse_callgrind(dumps[1])
    steps = STEPS_LONG - STEPS_SHORT
    total = (sum(long_[0].values()) - sum(short[0].values())) / steps
    per_fn = {k: (long_[0][k] - short[0][k]) / steps for k in set(long_[0]) | set(short[0])}
    per_fn = {k: v for k, v in per_fn.items() if abs(v) >= 0.5}
    core_objects = {fn for fn, obj in long_[3].items() if obj and "_core" in obj}
    libm = {}
    for (caller, callee) in set(long_[1]) | set(short[1]):
        family = libm_family(callee or "")
        if family is None or caller not in core_objects:
            continue
        n = (long_[1][(caller, callee)] - short[1][(caller, callee)]) / steps
        ir = (long_[2][(caller, callee)] - short[2][(caller, callee)]) / steps
        if n <= 0:
            continue
        d = libm.setdefault(family, {"calls_per_step": 0.0, "ir_per_step": 0.0, "callers": {}})
        d["calls_per_step"] += n
        d["ir_per_step"] += ir
        d["callers"][caller] = d["callers"].get(caller, 0) + n
    for d in libm.values():
        d["ir_per_call"] = d["ir_per_step"] / d["calls_per_step"]
    # Inclusive instructions per step of quadsmc's own functions, called from qs_simulate.
    top = {}
    for (caller, callee), n in long_[1].items():
        if caller == "qs_simulate":
            dn = (n - short[1][(caller, callee)]) / steps
            ir = (long_[2][(caller, callee)] - short[2][(caller, callee)]) / steps
            if dn > 0:
                top[callee] = {"calls_per_step": dn, "inclusive_ir_per_step": ir}
    return {"instructions_per_step": total, "libm": libm, "exclusive_ir_per_step": per_fn,
            "called_from_qs_simulate": top, "valgrind_seconds": elapsed,
            "short_run_ir": sum(short[0].values()), "long_run_ir": sum(long_[0].values())}


# --------------------------------------------------------------------------------------------
# wall clock
# --------------------------------------------------------------------------------------------
def wall_time(repeats: int, record_every: int) -> dict:
    c = core.to_c(quadsmc.load_scenario("paper"), "ftsmc")
    core.run(c, record_every)
    samples, steps = [], 0
    for _ in range(repeats):
        t0 = time.perf_counter()
        _, s = core.run(c, record_every)
        samples.append(time.perf_counter() - t0)
        steps = s.n_steps
    med = statistics.median(samples)
    return {"record_every": record_every, "steps": int(steps), "median_s": med,
            "min_s": min(samples), "ns_per_step": 1e9 * med / steps,
            "ns_per_step_min": 1e9 * min(samples) / steps}


# --------------------------------------------------------------------------------------------
# the floor
# --------------------------------------------------------------------------------------------
def floor_model(counted: dict, cyc: dict) -> dict:
    fp_ops_per_cycle = 1.0 / max(cyc["add"]["throughput"], cyc["mul"]["throughput"])
    arith = (counted["add"] + counted["mul"]) / fp_ops_per_cycle
    div = counted["div"] * cyc["div"]["throughput"]
    sqrt = counted["sqrt"] * cyc["sqrt"]["throughput"]
    libm_tp = {name: n * cyc[name]["throughput"] for name, n in counted["libm_calls"].items()}
    libm_lat = {name: n * cyc[name]["latency_net"] for name, n in counted["libm_calls"].items()}
    throughput = arith + div + sqrt + sum(libm_tp.values())
    path = 0.0
    for op, n in CRITICAL_PATH.items():
        path += n * (cyc[op]["latency_net"] if op in ("cos", "pow") else cyc[op]["latency"])
    fma_flops_per_cycle = (2.0 / cyc["fma"]["throughput"]) if "fma" in cyc else 4.0
    simple = counted["flops"] / fma_flops_per_cycle + sum(libm_lat.values())
    return {"scalar_fp_ops_per_cycle": fp_ops_per_cycle,
            "peak_scalar_flops_per_cycle_fma": fma_flops_per_cycle,
            "throughput_bound": {"arith": arith, "div": div, "sqrt": sqrt, "libm": libm_tp,
                                 "total": throughput},
            "critical_path": path,
            "floor": max(throughput, path),
            "issue_model": {"flops_at_fma_peak": counted["flops"] / fma_flops_per_cycle,
                            "libm_at_latency": libm_lat, "total": simple}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    ap.add_argument("--no-callgrind", action="store_true", help="skip the valgrind part")
    ap.add_argument("--repeats", type=int, default=20, help="wall-time runs to take the median of")
    args = ap.parse_args(argv)

    counted = counted_totals()
    cpu = cpu_info()
    with tempfile.TemporaryDirectory(prefix="quadsmc-floor-") as work:
        mb = microbench(work)
        wall0 = wall_time(args.repeats, 0)
        wall1 = wall_time(args.repeats, 1)
        cg = {"skipped": True} if args.no_callgrind else callgrind_measure(work)
    if "error" in mb:
        print(f"microbenchmark failed: {mb['error']}", file=sys.stderr)
        return 1
    hz = mb["clock_hz"] or (cpu.get("cpuinfo_mhz") or 0) * 1e6
    cyc = to_cycles(mb, hz)
    fl = floor_model(counted, cyc)
    measured_cycles = wall0["ns_per_step"] * 1e-9 * hz
    fraction = fl["floor"] / measured_cycles
    result = {"cpu": cpu, "clock_hz": hz, "counted": counted, "ops_table": OPS,
              "critical_path_ops": CRITICAL_PATH, "microbench_cycles": cyc,
              "microbench_raw_ns": mb["ns"], "callgrind": cg, "wall_metrics_only": wall0,
              "wall_recording": wall1, "measured_cycles_per_step": measured_cycles,
              "floor_model": fl, "fraction_of_floor_reached": fraction}
    if not cg.get("skipped") and "error" not in cg:
        result["ipc"] = cg["instructions_per_step"] / measured_cycles
    if args.json:
        print(json.dumps(result, indent=2, default=str))
        return 0
    report(result, mb)
    return 0


def report(r: dict, mb: dict) -> None:
    cpu, c, cyc, fl, cg = r["cpu"], r["counted"], r["microbench_cycles"], r["floor_model"], \
        r["callgrind"]
    hz = r["clock_hz"]
    print(f"machine: {cpu.get('model_name')} (family {cpu.get('family')} model "
          f"{cpu.get('model')}{', under a hypervisor' if cpu.get('hypervisor') else ''}), "
          f"{cpu.get('cores')} cores; flags fma={cpu.get('fma')} avx2={cpu.get('avx2')} "
          f"avx512f={cpu.get('avx512f')}")
    if cpu.get("core_guess"):
        print(f"         core, from the flags: {cpu['core_guess']}")
    print(f"clock:   {hz / 1e9:.2f} GHz measured (dependent integer adds; before "
          f"{mb['clock_hz_before'] / 1e9:.2f}, after {mb['clock_hz_after'] / 1e9:.2f}; the "
          f"larger is used); /proc/cpuinfo says {cpu.get('cpuinfo_mhz')} MHz (the TSC)")
    print()
    print("(a) counted from native/src, per plant step (paper FTSMC, metrics only):")
    print(f"    {'entry':30s} {'x':>3s} {'add':>5s} {'mul':>5s} {'div':>4s}  libm    where")
    for key, e in OPS.items():
        n = e["per_step"]
        libm = ",".join(f"{k}{'x' + str(n * v) if n * v != 1 else ''}"
                        for k, v in e.get("libm", {}).items())
        print(f"    {key:30s} {n:3d} {n * e.get('add', 0):5d} {n * e.get('mul', 0):5d} "
              f"{n * (e.get('div', 0) + e.get('sqrt', 0)):4d}  {libm or '-':7s} {e['where']}")
    libm_str = ", ".join(f"{k} {v}" for k, v in sorted(c["libm_calls"].items()))
    print(f"    total: {c['flops']} flops ({c['add']} add/sub, {c['mul']} mul, {c['div']} div, "
          f"{c['sqrt']} sqrt) and {c['libm_calls_total']} libm calls ({libm_str})")
    print("    (no FMA: the core is compiled -O2 -std=c99 for baseline x86-64; one 64-bit integer "
          "division per step for i % substeps)")
    print()
    if cg.get("skipped"):
        print("(b) callgrind: skipped (--no-callgrind)")
    elif "error" in cg:
        print(f"(b) callgrind: unavailable ({cg['error']})")
    else:
        print(f"(b) callgrind, inside qs_simulate, ({cg['long_run_ir']:,} - {cg['short_run_ir']:,}) "
              f"Ir / {STEPS_LONG - STEPS_SHORT} steps = {cg['instructions_per_step']:,.0f} "
              f"instructions per plant step (valgrind took {cg['valgrind_seconds']:.0f} s)")
        libm_ir = sum(d["ir_per_step"] for d in cg["libm"].values())
        print(f"    libm calls from the core: {libm_ir:,.0f} instructions per step "
              f"({100 * libm_ir / cg['instructions_per_step']:.0f} %):")
        for fam, d in sorted(cg["libm"].items(), key=lambda kv: -kv[1]["ir_per_step"]):
            table = c["libm_calls"].get(fam, 0)
            check = "matches the table" if abs(d["calls_per_step"] - table) < 1e-6 else \
                f"TABLE SAYS {table}"
            callers = ", ".join(f"{k} {v:g}" for k, v in sorted(d["callers"].items()))
            print(f"      {fam:7s} {d['calls_per_step']:5.2f} calls/step x {d['ir_per_call']:6.1f} "
                  f"Ir = {d['ir_per_step']:7.1f} Ir/step  [{check}; from {callers}]")
        print("    quadsmc's functions called by qs_simulate, inclusive Ir per step:")
        for fn, d in sorted(cg["called_from_qs_simulate"].items(),
                            key=lambda kv: -kv[1]["inclusive_ir_per_step"]):
            print(f"      {d['inclusive_ir_per_step']:7.1f}  {fn} (x{d['calls_per_step']:g})")
        print(f"      {cg['exclusive_ir_per_step'].get('qs_simulate', 0):7.1f}  qs_simulate "
              "itself (the loop, state_status, rk4_step and metrics glue inlined)")
    print()
    print("(c) this processor, C microbenchmark (cc " + mb["flags"] + "), cycles at the "
          "measured clock:")
    print(f"    scalar double: add latency {cyc['add']['latency']:.2f}, mul latency "
          f"{cyc['mul']['latency']:.2f}, div latency {cyc['div']['latency']:.2f}; throughput "
          f"add {1 / cyc['add']['throughput']:.2f}/cycle, mul {1 / cyc['mul']['throughput']:.2f}"
          f"/cycle, div one per {cyc['div']['throughput']:.2f} cycles"
          + (f", FMA {1 / cyc['fma']['throughput']:.2f}/cycle (= "
             f"{2 / cyc['fma']['throughput']:.1f} flops/cycle)" if "fma" in cyc else ""))
    print("    libm (glibc), cycles per call: throughput (independent calls) / latency (chained, "
          "the chain's own mul+add removed)")
    for name in ("sin", "sincos", "cos", "tan", "atan", "pow1.5", "pow0.5", "sqrt"):
        if name in cyc:
            print(f"      {name:7s} {cyc[name]['throughput']:6.1f} / {cyc[name]['latency_net']:6.1f}"
                  + ("   (args w t up to 1350 rad, as the disturbances)" if name == "sin" else ""))
    print()
    w0, w1 = r["wall_metrics_only"], r["wall_recording"]
    print(f"measured: core.run, metrics only: {w0['ns_per_step']:.1f} ns per step (median of "
          f"{w0['steps'] and len([0])} x {r['wall_metrics_only']['steps']} steps, best "
          f"{w0['ns_per_step_min']:.1f}) = {r['measured_cycles_per_step']:.0f} cycles per step"
          + (f", IPC {r['ipc']:.2f}" if "ipc" in r else ""))
    print(f"          (recording every step: {w1['ns_per_step']:.1f} ns per step)")
    print()
    tb = fl["throughput_bound"]
    libm_parts = ", ".join(f"{k} {v:.0f}" for k, v in sorted(tb["libm"].items(),
                                                              key=lambda kv: -kv[1]))
    print("(d) floor, cycles per plant step, for the operations counted in (a):")
    print(f"    throughput bound: {c['add'] + c['mul']} add+mul / "
          f"{fl['scalar_fp_ops_per_cycle']:.2f} per cycle = {tb['arith']:.0f}; {c['div']} div = "
          f"{tb['div']:.0f}; sqrt {tb['sqrt']:.0f}; libm {sum(tb['libm'].values()):.0f} "
          f"({libm_parts}); total {tb['total']:.0f}")
    print(f"    critical path (loop-carried chain, estimate): {fl['critical_path']:.0f}")
    print(f"    floor = max = {fl['floor']:.0f} cycles = {fl['floor'] / hz * 1e9:.1f} ns per step "
          f"= {hz / fl['floor'] / 1e6:.2f} M steps/s")
    im = fl["issue_model"]
    print(f"    (the issue's yardstick: {c['flops']} flops / "
          f"{fl['peak_scalar_flops_per_cycle_fma']:.1f} flops/cycle = "
          f"{im['flops_at_fma_peak']:.0f} + libm calls at their latency "
          f"{sum(im['libm_at_latency'].values()):.0f} = {im['total']:.0f} cycles)")
    print(f"fraction of the floor reached: {fl['floor']:.0f} / {r['measured_cycles_per_step']:.0f}"
          f" = {r['fraction_of_floor_reached']:.2f}  (yardstick: "
          f"{im['total'] / r['measured_cycles_per_step']:.2f})")
    print("caveats: a VM with a shared host, so the clock and the timings move by several per "
          "cent between runs; the floor is for these operations as written (fewer operations, "
          "e.g. sinusoids by recurrence, would lower it); libm costs depend on the arguments.")


if __name__ == "__main__":
    sys.exit(main())
