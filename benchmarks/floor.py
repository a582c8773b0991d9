"""The floor of quadsmc's paper run: operations per plant step counted from the code, against what
this processor can do, and the fraction of it reached. Prints figures; asserts nothing; not part
of the tests. Takes about 10 s (valgrind is the slow part).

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
      Transcendental calls are counted as the compiled code makes them: sin and cos of the same
      angle are one call of the core's own qs_sincos (native/src/lanes/lane_sincos.h, issue 10;
      before it, GCC merged libm's sin and cos into one sincos), which is what callgrind sees
      where it is a call (the controller's two); the plant's eight are inlined from
      lanes/paper_plant_lane.h, so callgrind counts them in the plant's own instructions; the script checks the table against callgrind's call counts, and
      warns when a source file has changed since the table was counted (COUNTED_FROM).
  (b) callgrind (valgrind): instructions executed inside qs_simulate for a 10 s and a 30 s flight
      in one Python process, differenced, divided by the 20,000 extra steps: the per-step cost
      with the set-up removed. Also the instructions per libm call and per function.
  (c) this processor: model and flags from /proc/cpuinfo; the core clock measured by a chain of
      dependent integer adds (1 cycle each on every x86-64 core since the P6, so adds/second is
      cycles/second under whatever turbo the VM gets); the scalar double add/mul/FMA/div rates
      and the glibc libm costs measured by a C microbenchmark compiled here with cc (sincos: the
      core's own qs_sincos, compiled in from native/src/flight/elementary.c), on arguments
      like the run's (sin/cos/sincos/tan of angles within 0.3 rad, as the attitude angles and the
      wind heading 0; also sin of omega t up to 1350 rad, as the disturbances took before they
      went to a recurrence; pow of |s|^1.5 and |s|^0.5 and atan). Throughput = independent calls
      back to back; latency = each argument waits for the previous result. Calls whose
      arguments are special (sin(0) and cos(0) of the wind heading) cost less than measured.
  (d) the floor, cycles per plant step, for the operations of (a) as written:
        throughput bound = arithmetic + divisions x divsd reciprocal throughput + sqrt likewise
                           + sum over libm calls of (calls x measured throughput per call),
                           where arithmetic = the largest of adds / (adds per cycle alone),
                           muls / (muls per cycle alone) and (adds + muls) / (ops per cycle of
                           adds and muls interleaved): each measured in (c), scalar SSE2 (the
                           core is built for baseline x86-64, and -ffp-contract=off keeps FMA
                           out). Where adds and multiplies share two pipes (Intel's cores) the
                           last term is (adds + muls) / 2; where each has pipes of its own (AMD
                           Zen: the mixed stream measured 2.9 per cycle on the VM's Zen 5,
                           2026-12-25, against 2 for either alone) the larger of the first two
                           can be the bound. Before 2026-12-25 the script took (adds + muls) / 2
                           on every processor, which on Zen overstated the floor's cycles and
                           the fraction reached;
        critical path    = the loop-carried dependency chain from one step's state to the next
                           (CRITICAL_PATH below) costed with the measured latencies;
        floor            = max of the two. Also shown: the issue's simple model,
                           flops / 4 (peak scalar flops/cycle with 2 FMA units) + libm calls x
                           their latency, which is no lower bound (it charges every call its
                           full latency) but a common yardstick.
      Measured cycles per step = median wall time of core.run(c, 0) / 30,000 x the measured
      clock (the best run is shown too).
      Fraction reached = floor / measured: 1.0 would be running at the floor.
  (e) the lanes (issue 10, docs/lanes.md): the batch kernel flies W flights per step, each
      counted operation of (a) a W-lane vector operation (the paper FTSMC run calls no libm
      function the lanes keep scalar; the core's sincos is branch-free over the lanes). Assumed:
      a W-lane operation issues at the scalar rate measured in (c) (2 per cycle for add and mul,
      the division's and square root's measured reciprocal throughput), so the vector floor per
      vehicle-step is the scalar floor / W. Measured: vehicle-steps per CPU second of
      qs_batch_run_isa at each ISA level the processor has (64 flights of the paper FTSMC run,
      10 s, one thread, metrics only, best of 3), as cycles per vehicle-step at the clock of (c).
      Fraction of the vector floor reached = (floor / W) / measured.
  (f) the rigid body over lanes (crazyflie-circle SE(3), where the issue asks 20 M vehicle-steps/s
      per core at AVX-512): no hand count, the arithmetic as compiled. benchmarks/
      lane_instructions.py --mix counts under callgrind the floating-point adds, multiplies,
      divisions and square roots the batch kernel executes (4 flights of 2 s; at one lane the
      scalar build's, for the vector levels AVX2's, since valgrind has no AVX-512 and a group
      step has the same operations at every width), per group step of W flights. The floor per
      vehicle-step at W lanes = (the arithmetic bound of (d) on those counts + divisions and
      square roots at their reciprocal throughput) / W, a W-lane instruction issuing at the
      scalar rate as in (e). Against the batch kernel's measured cycles per vehicle-step (64
      flights of 5 s, one thread, best of 3). Loads, stores, selects, loop control and the
      instructions' dependences are not in this floor, so it is what no rearrangement of the
      same arithmetic can beat. Skipped with --no-callgrind or --no-lanes, or without valgrind
      and objdump.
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
                         note="r = -kz1 z_dot - kz2 (z - z_d) [2 mul 2 add]; r_dot, r_ddot "
                              "[2 mul 1 add each]"),
    # altitude.c: qs_thrust -- eq. (2) u = m (g + r) / (cos theta cos phi).
    "thrust": dict(where="internal.h: qs_thrust_from_cosines", per_step=1, add=1, mul=2,
                   div=1, note="the cosines of the attitude trig below"),
    # controller.c: qs_controller_update -- sin and cos of the measured theta and phi, once a
    # tick, shared by the thrust and both FTSMC channels (GCC: two sincos).
    "attitude trig": dict(where="controller.c: qs_controller_update", per_step=1,
                          libm={"sincos": 2}),
    # altitude.c: qs_yaw_torque -- eq. (4), corrected form.
    "yaw law": dict(where="altitude.c: qs_yaw_torque", per_step=1, add=3, mul=3,
                    note="s = psi_dot + b (psi - psi_d); -b psi_dot - k sgn(s)"),
    # controller.c: qs_controller_update -- the g + r <= 0 domain test.
    "thrust domain test": dict(where="controller.c: qs_controller_update", per_step=1, add=1),
    # controller.c: ftsmc_inputs -- per channel: g + r[0]; with disturbance "unknown" the four
    # Gamma inputs are set to 0 (no sinusoid evaluated).
    "FTSMC inputs": dict(where="controller.c: ftsmc_inputs", per_step=2, add=1,
                         note="copies"),
    # ftsmc.c: qs_ftsmc_channel_update -- eqs. (10)-(28), (16), per channel (y/roll, x/pitch):
    #   sin(a), cos(a) from the attitude trig, tan = sin/cos [1 div], sec2 = 1/(c c) [1 mul 1 div];
    #   accel [2 mul]; jerk [4 mul 1 add]; snap_free [10 mul 2 add]; b [2 mul];
    #   nu [1 mul 2 add]; e [1 mul 2 add]; e_dot [2 mul 3 add]; s [1 mul 1 add];
    #   e_ddot_free [2 mul 3 add]; torque eq. (28) [1 mul 2 add 1 div];
    #   angle_d = atan((-nu - k v)/(sign gr)) eq. (16) [2 mul 1 add 1 div, atan].
    "FTSMC channel": dict(where="lanes/paper_laws_lane.h: qs_lane_ftsmc_channel_update", per_step=2,
                          add=17, mul=29, div=3,
                          note="tan from the shared sin/cos; pow gone (see the reaching law); "
                               "the atan and division of eq. (16) only on recorded ticks"),
    # ftsmc.c: qs_ftsmc_reaching_law + internal.h: qs_sig, qs_pow_nonneg -- eq. (26):
    # -k1 sgn s - k2 |s|^1.5 sgn s - k3 |s|^0.5 sgn s - k4 s with alpha = 1.5, gamma = 0.5 taken
    # by qs_pow_nonneg as |s| sqrt|s| and sqrt|s| [2 sqrt, 1 mul]; 2 x sgn [2 mul];
    # k1..k4 [4 mul]; 3 add.
    "reaching law": dict(where="lanes/paper_laws_lane.h: qs_lane_ftsmc_reaching_law, internal.h: qs_sig",
                         per_step=2, add=3, mul=7, sqrt=2,
                         note="exponent tests are compares, not counted"),
    # metrics.c: qs_axis_metrics_update -- x, y, z, psi: e, beyond, h, IAE/ISE/ITAE trapezoids,
    # the 2 % and 5 % bands.
    "axis metrics": dict(where="metrics.c: qs_axis_metrics_update", per_step=4, add=8, mul=9,
                         note="e [1 add]; beyond [1 mul]; h/2 [1 add 1 mul]; iae [1 mul 2 add]; "
                              "ise [3 mul 2 add]; itae [3 mul 2 add]; bands kept from init"),
    # metrics.c: qs_control_metrics_update -- u, tau_theta, tau_phi, tau_psi: effort (ZOH) and
    # total variation.
    "control metrics": dict(where="metrics.c: qs_control_metrics_update", per_step=4, add=6,
                            mul=2, note="w, held [2 add]; effort [2 mul 2 add]; TV [2 add]"),
    # plant.c: qs_sinusoids_rk4 -- Gamma at t, t + h/2, t + h for six channels by angle addition:
    # s_full, c_full [4 mul 2 add]; a s [1 mul]; a (s ch + c sh) [3 mul 1 add]; a s_full [1 mul].
    "disturbance sinusoids": dict(where="plant.c: qs_sinusoids_rk4", per_step=6, add=3, mul=9,
                                  note="6 channels; plus integer step % 1024"),
    # plant.c: stepper_sync -- every QS_SINUSOID_RESYNC = 1024 steps, sin and cos afresh.
    "disturbance resync": dict(where="plant.c: stepper_sync", per_step=6 / 1024, add=1, mul=2,
                               libm={"sincos": 1}, note="6 channels once per 1024 steps"),
    # sim.c: rk4_step -- wind is inactive (ws->active = 0): qs_wind_eval is skipped.
    # plant.c: qs_plant_derivative + rotor_axis, 4 RK4 stages: u/m [1 div]; b3 = (-sin th,
    # cos th sin ph, cos th cos ph) [2 mul, sin/cos of theta and phi: GCC makes 2 sincos];
    # v_dot = (u/m) b3 + Gamma + drag [3 mul 6 add]; - g [1 add]; 3 angular [3 add].
    # The first stage takes the tick's sines and cosines of the same state (issue 10:
    # lanes/paper_plant_lane.h's qs_lane_paper_trig, shared with the laws), so only stages 2-4
    # call qs_sincos: 6 calls a step, with the controller's 2 the 8 callgrind counts (recounted
    # 2026-12-25; the rest of the table was not).
    "plant derivative": dict(where="lanes/paper_plant_lane.h: qs_lane_paper_rk4", per_step=4,
                             add=10, mul=5, div=1, libm={"sincos": 1.5},
                             note="drag skipped (d_xy = d_z = cd_area = 0); sincos in 3 of 4 "
                                  "stages"),
    # sim.c: rk4_step -- the three stage states tmp = x + c h k (12 states each), c h once.
    "RK4 stage states": dict(where="sim.c: rk4_step", per_step=3, add=12, mul=12),
    "RK4 stage constant": dict(where="sim.c: rk4_step", per_step=1, mul=1, note="0.5 h"),
    # sim.c: rk4_step -- x += h/6 (k1 + 2 k2 + 2 k3 + k4): h/6 once, then 3 mul 4 add each.
    "RK4 combine": dict(where="sim.c: rk4_step", per_step=1, add=48, mul=36, div=1),
    # wind.c: qs_wind_step returns at once when the turbulence is off (no operation counted).
}

# The sources OPS was counted from (sha256, first 12 hex digits). The script says which have
# changed since, as the table must then be counted again for them.
COUNTED_FROM = {
    "native/src/sim/sim.c": "2e5ba87fd3c0",
    "native/src/sim/paper_plant.c": "b3d3fb51437a",
    "native/src/flight/controller.c": "3ae4c5b86095",
    "native/src/flight/ftsmc.c": "d0f34095e6c7",
    "native/src/flight/altitude.c": "05d58d5d8fe7",
    "native/src/sim/metrics.c": "4fb49fc59f69",
    "native/src/sim/wind.c": "e6e308488183",
    "native/src/internal.h": "33a531fc245e",
    "src/quadsmc/scenarios/paper.toml": "8cc2fc9fd803",
}

# The loop-carried critical path of one step, for the latency bound: from the pitch angle of the
# state to the next step's pitch angle. Controller (ftsmc.c): sincos(angle) -> c*c -> 1/(c c)
# -> gr*sec2 -> *rate -> jerk add -> *sign -> e_dot (2 adds) -> s add -> sqrt|s| -> |s| sqrt|s|
# -> *sgn -> *k2 -> 3 adds (reaching law) -> 2 adds (torque numerator) -> / b = tau.
# RK4 (sim.c, plant.c): tau + Gamma -> *h/2 -> + theta_dot (= k2 of theta) -> *2 -> 3 adds
# (the combine) -> *h/6 -> + theta. Other chains (the velocities through sincos of the stage
# angles) are about as long; this one stands for them. An estimate, documented, not measured.
CRITICAL_PATH = {"sincos": 1, "sqrt": 1, "div": 2, "mul": 10, "add": 15}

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
static double a_sin[N], a_angle[N], a_atan[N], a_pow[N];  /* a_angle[0] = 0 */
static volatile double sink;

void qs_sincos(double x, double *s, double *c);   /* the core's (native/src/flight/elementary.c) */
static double own_sincos(double x)
{
    double s, c;
    qs_sincos(x, &s, &c);
    return s + c;
}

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

/* Scalar double add/mul/div/FMA: latency of one dependent chain, throughput over independent
 * chains, in x86-64 inline assembly so that the compiler can neither merge nor vectorise the
 * chains. Elsewhere nothing is printed and the Python side uses textbook values, saying so. */
#if defined(__x86_64__) && defined(__GNUC__)
#define R4(s) s s s s
#define R25(s) R4(R4(s)) R4(s) R4(s) s
#define CHAIN 200000L
#define TIME_ASM(label, per_iter, BODY) do {                                         \
    double best = 1e30;                                                              \
    int rep;                                                                         \
    for (rep = 0; rep < REPS; ++rep) {                                               \
        double a0 = 1.0 + 1e-3 * rep, a1 = 1.1, a2 = 1.2, a3 = 1.3, a4 = 1.4, a5 = 1.5, \
               a6 = 1.6, a7 = 1.7, a8 = 1.8, a9 = 1.9, a10 = 2.0, a11 = 2.1;         \
        volatile double vc = 0.9999999, vd = 1e-9;                                   \
        const double c = vc, d = vd;                                                 \
        double t0 = now(), t;                                                        \
        long i;                                                                      \
        for (i = 0; i < CHAIN; ++i) { BODY; }                                        \
        t = (now() - t0) / ((double)CHAIN * (per_iter));                             \
        if (t < best) best = t;                                                      \
        sink = a0 + a1 + a2 + a3 + a4 + a5 + a6 + a7 + a8 + a9 + a10 + a11 + c + d;  \
    }                                                                                \
    printf("%s %.5f\n", label, 1e9 * best);                                          \
} while (0)

#define OUT12 "+x"(a0), "+x"(a1), "+x"(a2), "+x"(a3), "+x"(a4), "+x"(a5), "+x"(a6), \
              "+x"(a7), "+x"(a8), "+x"(a9), "+x"(a10), "+x"(a11)
#define ONE(op) op " %12, %0\n\t"
#define FMA1(k) "vfmadd213sd %13, %12, %" #k "\n\t"
#define FMA12 FMA1(0) FMA1(1) FMA1(2) FMA1(3) FMA1(4) FMA1(5) FMA1(6) FMA1(7) FMA1(8) \
    FMA1(9) FMA1(10) FMA1(11)
#define MIXED12 "addsd %13, %0\n\t" "mulsd %12, %1\n\t" "addsd %13, %2\n\t" "mulsd %12, %3\n\t" \
    "addsd %13, %4\n\t" "mulsd %12, %5\n\t" "addsd %13, %6\n\t" "mulsd %12, %7\n\t"        \
    "addsd %13, %8\n\t" "mulsd %12, %9\n\t" "addsd %13, %10\n\t" "mulsd %12, %11\n\t"
#define TWELVE(op) op " %12, %0\n\t" op " %12, %1\n\t" op " %12, %2\n\t" op " %12, %3\n\t" \
    op " %12, %4\n\t" op " %12, %5\n\t" op " %12, %6\n\t" op " %12, %7\n\t"               \
    op " %12, %8\n\t" op " %12, %9\n\t" op " %12, %10\n\t" op " %12, %11\n\t"

static void scalar_rates(void)
{
    TIME_ASM("add_latency", 100, __asm__ volatile(R25(ONE("addsd") ONE("addsd") ONE("addsd")
             ONE("addsd")) : OUT12 : "x"(d)));
    TIME_ASM("mul_latency", 100, __asm__ volatile(R25(ONE("mulsd") ONE("mulsd") ONE("mulsd")
             ONE("mulsd")) : OUT12 : "x"(c)));
    TIME_ASM("div_latency", 20, __asm__ volatile(R4(ONE("divsd")) R4(ONE("divsd"))
             R4(ONE("divsd")) R4(ONE("divsd")) R4(ONE("divsd")) : OUT12 : "x"(c)));
    TIME_ASM("add_throughput", 120, __asm__ volatile(R4(TWELVE("addsd")) R4(TWELVE("addsd"))
             TWELVE("addsd") TWELVE("addsd") : OUT12 : "x"(d)));
    TIME_ASM("mul_throughput", 120, __asm__ volatile(R4(TWELVE("mulsd")) R4(TWELVE("mulsd"))
             TWELVE("mulsd") TWELVE("mulsd") : OUT12 : "x"(c)));
    TIME_ASM("div_throughput", 24, __asm__ volatile(TWELVE("divsd") TWELVE("divsd")
             : OUT12 : "x"(c)));
    /* adds and multiplies interleaved, six chains each (enough for either's latency): where
     * they issue to pipes of their own (AMD since Zen), more per cycle than either alone */
    TIME_ASM("mixed_throughput", 120, __asm__ volatile(R4(MIXED12) R4(MIXED12) MIXED12 MIXED12
             : OUT12 : "x"(c), "x"(d)));
    if (__builtin_cpu_supports("fma")) {
        /* a = a * c + d (AT&T vfmadd213sd d, c, a) on twelve chains */
        TIME_ASM("fma_throughput", 120, __asm__ volatile(
            R4(FMA12) R4(FMA12) FMA12 FMA12 : OUT12 : "x"(c), "x"(d)));
    }
}
#else
static void scalar_rates(void) {}
#endif

int main(int argc, char **argv)
{
    static const double omega[6] = {40, 45, 30, 30, 35, 45};
    int i;
    if (argc > 1) {               /* "clock": the clock only, around the wall-time runs */
        printf("clock_hz %.6e\n", clock_hz());
        return 0;
    }
    for (i = 0; i < N; ++i) {
        const double t = 1e-3 * i;
        a_sin[i] = omega[i % 6] * t;                 /* A sin(w t), w t up to 1350 rad */
        a_angle[i] = 0.3 * sin(0.37 * i) * exp(-t / 10);    /* angles within +-0.3 rad */
        a_atan[i] = 2.0 * sin(0.11 * i);             /* atan of e.g. (-nu - k v)/(g + r) */
        a_pow[i] = 1e-3 + 2.0 * fabs(sin(0.013 * i)); /* |s| */
    }
    printf("clock_hz %.6e\n", clock_hz());
    scalar_rates();
    BENCH("sin", a_angle, sin(x));
    BENCH("sin_large", a_sin, sin(x));
    BENCH("sincos", a_angle, own_sincos(x));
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
    native = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "native")
    cmd = [cc, "-O2", "-std=c99", "-fno-tree-vectorize", "-ffp-contract=off",
           "-I" + os.path.join(native, "include"), "-o", exe, src,
           os.path.join(native, "src", "flight", "elementary.c"), "-lm"]
    build = subprocess.run(cmd, capture_output=True, text=True)
    if build.returncode:
        return {"error": "cc failed: " + build.stderr[-500:]}
    run = subprocess.run([exe], capture_output=True, text=True, timeout=120)
    raw = {}
    for line in run.stdout.splitlines():
        parts = line.split()
        raw[parts[0]] = [float(p) for p in parts[1:]]
    hz = [raw.get("clock_hz", [0])[0], raw.get("clock_hz_after", [0])[0]]
    out = {"compiler": cc, "flags": " ".join(cmd[1:4]), "exe": exe, "clock_hz_samples": hz,
           "ns": {}}
    for key, values in raw.items():
        if key.startswith("clock_hz"):
            continue
        out["ns"][key] = values
    return out


# Used only where the assembly microbenchmark cannot run (not x86-64): Golden Cove-like values.
TEXTBOOK_CYCLES = {"add": {"latency": 4.0, "throughput": 0.5},
                   "mul": {"latency": 4.0, "throughput": 0.5},
                   "div": {"latency": 14.0, "throughput": 4.0},
                   "fma": {"throughput": 0.5}}


def to_cycles(mb: dict, hz: float) -> dict:
    """Cycles per call or per op: {name: {"throughput": c, "latency": c, ...}}."""
    ns = mb["ns"]
    cyc = {}
    for name in ("sin", "sin_large", "sincos", "cos", "tan", "atan", "pow1.5", "pow0.5", "sqrt",
                 "loop"):
        if name in ns:
            tp, lat = ns[name]
            cyc[name] = {"throughput": tp * hz * 1e-9, "latency": lat * hz * 1e-9}
    assumed = []
    for op in ("add", "mul", "div"):
        if f"{op}_latency" in ns:
            cyc[op] = {"latency": ns[f"{op}_latency"][0] * hz * 1e-9,
                       "throughput": ns[f"{op}_throughput"][0] * hz * 1e-9}
        else:
            cyc[op] = dict(TEXTBOOK_CYCLES[op])
            assumed.append(op)
    if "mixed_throughput" in ns:
        cyc["mixed"] = {"throughput": ns["mixed_throughput"][0] * hz * 1e-9}
    else:   # no measurement: adds and multiplies share their pipes (the conservative case)
        cyc["mixed"] = {"throughput": max(cyc["add"]["throughput"], cyc["mul"]["throughput"])}
        assumed.append("mixed")
    if "fma_throughput" in ns:
        cyc["fma"] = {"throughput": ns["fma_throughput"][0] * hz * 1e-9}
    else:
        cyc["fma"] = dict(TEXTBOOK_CYCLES["fma"])
        assumed.append("fma")
    # The latency loop runs x = a[i] + r*0.0 (a mul and an add) before each call; "loop" is
    # that chain plus one more mul: take the chain off every latency.
    chain = max(cyc["loop"]["latency"] - cyc["mul"]["latency"], 0) if "loop" in cyc else 0
    for name in ("sin", "sin_large", "sincos", "cos", "tan", "atan", "pow1.5", "pow0.5", "sqrt"):
        if name in cyc:
            cyc[name]["latency_net"] = max(cyc[name]["latency"] - chain, 0)
    pw = cyc.get("pow1.5"), cyc.get("pow0.5")
    if all(pw):
        cyc["pow"] = {k: 0.5 * (pw[0][k] + pw[1][k]) for k in pw[0]}
    cyc["assumed"] = assumed
    return cyc


def source_changes() -> list:
    """The files of COUNTED_FROM whose contents differ now (the table may be stale for them)."""
    import hashlib
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    changed = []
    for rel, digest in COUNTED_FROM.items():
        try:
            with open(os.path.join(root, rel), "rb") as f:
                now = hashlib.sha256(f.read()).hexdigest()[:12]
        except OSError:
            now = None
        if now != digest:
            changed.append(rel)
    return changed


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


def clock_sample(exe: str) -> float:
    run = subprocess.run([exe, "clock"], capture_output=True, text=True, timeout=60)
    return float(run.stdout.split()[1])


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


OWN_TRIG = {"qs_sincos": "sincos", "qs_sin": "sin", "qs_cos": "cos"}   # the core's own (issue 10)


def libm_family(fn: str):
    """'__sin_fma' -> 'sin', 'pow@@GLIBC_2.29' -> 'pow', '__ieee754_pow_fma' -> None (internal);
    the core's own qs_sincos, qs_sin and qs_cos count as sincos, sin and cos."""
    base = fn.split("@")[0]
    if base in OWN_TRIG:
        return OWN_TRIG[base]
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
    from quadsmc.bench import single_run
    r = single_run(repeats, "ftsmc", record_every)
    steps = r["steps"]
    return {"record_every": record_every, "steps": steps, "repeats": repeats,
            "median_s": r["seconds"], "min_s": r["seconds_min"],
            "ns_per_step": 1e9 * r["seconds"] / steps,
            "ns_per_step_min": 1e9 * r["seconds_min"] / steps}


# --------------------------------------------------------------------------------------------
# the floor
# --------------------------------------------------------------------------------------------
def arithmetic_terms(adds: float, muls: float, cyc: dict) -> dict:
    """Cycles of the adds at the rate of adds alone, of the multiplies alone, and of both at the
    interleaved rate; their largest is the arithmetic's bound."""
    return {"add": adds * cyc["add"]["throughput"], "mul": muls * cyc["mul"]["throughput"],
            "add+mul": (adds + muls) * cyc["mixed"]["throughput"]}


def floor_model(counted: dict, cyc: dict) -> dict:
    # adds on the add pipes, multiplies on the multiply pipes, both within the mixed stream's
    # rate: the largest of the three is the bound (one term alone where the pipes are shared)
    fp_ops_per_cycle = 1.0 / cyc["mixed"]["throughput"]
    arith_terms = arithmetic_terms(counted["add"], counted["mul"], cyc)
    arith = max(arith_terms.values())
    div = counted["div"] * cyc["div"]["throughput"]
    sqrt = counted["sqrt"] * cyc["sqrt"]["throughput"]
    libm_tp = {name: n * cyc[name]["throughput"] for name, n in counted["libm_calls"].items()}
    libm_lat = {name: n * cyc[name]["latency_net"] for name, n in counted["libm_calls"].items()}
    throughput = arith + div + sqrt + sum(libm_tp.values())
    path = {op: n * cyc[op].get("latency_net", cyc[op]["latency"])
            for op, n in CRITICAL_PATH.items()}
    fma_flops_per_cycle = 2.0 / cyc["fma"]["throughput"]
    simple = counted["flops"] / fma_flops_per_cycle + sum(libm_lat.values())
    return {"scalar_fp_ops_per_cycle": fp_ops_per_cycle,
            "peak_scalar_flops_per_cycle_fma": fma_flops_per_cycle,
            "arith_terms": arith_terms,
            "throughput_bound": {"arith": arith, "div": div, "sqrt": sqrt, "libm": libm_tp,
                                 "total": throughput},
            "critical_path": {"parts": path, "total": sum(path.values())},
            "floor": max(throughput, sum(path.values())),
            "issue_model": {"flops_at_fma_peak": counted["flops"] / fma_flops_per_cycle,
                            "libm_at_latency": libm_lat, "total": simple}}


def batch_rate(array, flights: int, level, out) -> float:
    """Vehicle-steps per CPU second of qs_batch_run_isa on the flights at one level, one
    thread, metrics only, best of 3."""
    from quadsmc.core import ffi, lib
    best = float("inf")
    for _ in range(3):
        start = time.process_time()
        lib.qs_batch_run_isa(array, flights, 1, level.index, ffi.NULL, 0, 0, out, ffi.NULL,
                             ffi.NULL)
        best = min(best, time.process_time() - start)
    return sum(int(out[i].n_steps) for i in range(flights)) / best


def lanes_measure(hz: float, floor_cycles: float) -> list:
    """(e): the batch kernel at each ISA level against the scalar floor / W."""
    from quadsmc import core, isa
    from quadsmc.core import ffi
    from quadsmc.scenario import load_scenario, with_values
    base = load_scenario("paper", {"sim.duration": 10.0})
    flights = 64
    array = core.to_c_array([with_values(base, {"sim.seed": 1 + i}) for i in range(flights)],
                            "ftsmc")
    out = ffi.new("qs_run_summary[]", flights)
    rows = []
    for level in isa.available():
        rate = batch_rate(array, flights, level, out)
        measured = hz / rate
        vector_floor = floor_cycles / level.width
        rows.append({"level": level.name, "lanes": level.width, "vehicle_steps_per_s": rate,
                     "cycles_per_vehicle_step": measured,
                     "vector_floor_cycles_per_vehicle_step": vector_floor,
                     "fraction_of_vector_floor": vector_floor / measured})
    return rows


RIGID_CASE = ("crazyflie-circle", "se3")


def rigid_lanes_measure(hz: float, cyc: dict) -> dict:
    """(f): the rigid body's floor per vehicle-step at each ISA level from its arithmetic as
    compiled (lane_instructions.py --mix under callgrind: the scalar build's at one lane, AVX2's
    for the vector levels, whose group step has the same operations at every width) at the rates
    of (c), against the batch kernel's measured cycles per vehicle-step."""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import lane_instructions
    from quadsmc import core, isa
    from quadsmc.core import ffi
    from quadsmc.scenario import load_scenario, with_values
    if not (shutil.which("valgrind") and shutil.which("objdump")):
        return {"skipped": "needs valgrind and objdump"}
    levels = isa.available()
    counted = {}
    for level in levels:
        if level.name not in ("scalar", "avx2"):
            continue
        try:
            per_step, classes = lane_instructions.count(*RIGID_CASE, level.name, 4, 2.0,
                                                        mix=True)
        except lane_instructions.CountFailed as failed:
            return {"skipped": str(failed)}
        # per group step of level.width flights
        group = {name: v * level.width for name, v in classes}
        counted[level.name] = {"instructions_per_vehicle_step": per_step, "width": level.width,
                               "per_group_step": group}
    base = load_scenario(RIGID_CASE[0], {"sim.duration": 5.0})
    flights = 64
    array = core.to_c_array([with_values(base, {"sim.seed": 1 + i}) for i in range(flights)],
                            RIGID_CASE[1])
    out = ffi.new("qs_run_summary[]", flights)
    rows = []
    for level in levels:
        source = counted.get("scalar" if level.width == 1 else "avx2")
        if source is None:
            continue
        g = source["per_group_step"]
        arith = max(arithmetic_terms(g["fp add/sub"], g["fp mul"], cyc).values())
        floor_group = (arith + g["fp div"] * cyc["div"]["throughput"]
                       + g["fp sqrt"] * cyc["sqrt"]["throughput"])
        rate = batch_rate(array, flights, level, out)
        floor = floor_group / level.width   # a group step serves level.width flights
        measured = hz / rate
        rows.append({"level": level.name, "lanes": level.width, "vehicle_steps_per_s": rate,
                     "cycles_per_vehicle_step": measured,
                     "arithmetic_floor_cycles_per_vehicle_step": floor,
                     "floor_vehicle_steps_per_s": hz / floor,
                     "fraction_of_floor": floor / measured})
    return {"case": "/".join(RIGID_CASE), "counted": counted, "levels": rows}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    ap.add_argument("--no-callgrind", action="store_true", help="skip the valgrind part")
    ap.add_argument("--no-lanes", action="store_true", help="skip the lanes part (e)")
    ap.add_argument("--repeats", type=int, default=50,
                    help="wall-time runs to take the median (and best) of")
    args = ap.parse_args(argv)

    counted = counted_totals()
    cpu = cpu_info()
    with tempfile.TemporaryDirectory(prefix="quadsmc-floor-") as work:
        mb = microbench(work)
        if "error" in mb:
            print(f"microbenchmark failed: {mb['error']}", file=sys.stderr)
            return 1
        clocks = list(mb["clock_hz_samples"])
        clocks.append(clock_sample(mb["exe"]))
        wall0 = wall_time(args.repeats, 0)
        clocks.append(clock_sample(mb["exe"]))
        wall1 = wall_time(args.repeats, 1)
        clocks.append(clock_sample(mb["exe"]))
        cg = {"skipped": True} if args.no_callgrind else callgrind_measure(work)
    clocks = [c for c in clocks if c > 0]
    hz = statistics.median(clocks) if clocks else (cpu.get("cpuinfo_mhz") or 0) * 1e6
    cyc = to_cycles(mb, hz)
    fl = floor_model(counted, cyc)
    measured_cycles = wall0["ns_per_step"] * 1e-9 * hz
    best_cycles = wall0["ns_per_step_min"] * 1e-9 * hz
    result = {"cpu": cpu, "clock_hz": hz, "clock_hz_samples": clocks,
              "counted": counted, "ops_table": OPS, "sources_changed_since_count":
              source_changes(), "critical_path_ops": CRITICAL_PATH, "microbench_cycles": cyc,
              "microbench_raw_ns": mb["ns"], "microbench_flags": mb["flags"], "callgrind": cg,
              "wall_metrics_only": wall0, "wall_recording": wall1,
              "measured_cycles_per_step": measured_cycles,
              "best_run_cycles_per_step": best_cycles, "floor_model": fl,
              "fraction_of_floor_reached": fl["floor"] / measured_cycles,
              "fraction_of_floor_reached_best_run": fl["floor"] / best_cycles,
              "issue_model_fraction": fl["issue_model"]["total"] / measured_cycles}
    if not cg.get("skipped") and "error" not in cg:
        result["ipc"] = cg["instructions_per_step"] / measured_cycles
    if not args.no_lanes:
        result["lanes"] = lanes_measure(hz, fl["floor"])
        if not args.no_callgrind:
            result["rigid_lanes"] = rigid_lanes_measure(hz, cyc)
    if args.json:
        print(json.dumps(result, indent=2, default=str))
        return 0
    report(result)
    return 0


def report(r: dict) -> None:
    cpu, c, cyc, fl, cg = (r["cpu"], r["counted"], r["microbench_cycles"], r["floor_model"],
                           r["callgrind"])
    hz = r["clock_hz"]
    print(f"machine: {cpu.get('model_name')} (family {cpu.get('family')} model "
          f"{cpu.get('model')}{', under a hypervisor' if cpu.get('hypervisor') else ''}), "
          f"{cpu.get('cores')} cores; flags fma={cpu.get('fma')} avx2={cpu.get('avx2')} "
          f"avx512f={cpu.get('avx512f')}")
    if cpu.get("core_guess"):
        print(f"         core, from the flags: {cpu['core_guess']}")
    samples = ", ".join(f"{x / 1e9:.2f}" for x in r["clock_hz_samples"])
    print(f"clock:   {hz / 1e9:.2f} GHz measured, median of [{samples}] (chains of dependent "
          f"integer adds, 1 cycle each); /proc/cpuinfo: {cpu.get('cpuinfo_mhz')} MHz (the TSC "
          "rate, not the core clock)")
    print()
    print("(a) counted from native/src, per plant step (paper FTSMC, metrics only):")
    print(f"    {'entry':28s} {'x':>6s} {'add':>6s} {'mul':>6s} {'div':>5s} {'sqrt':>5s}  "
          f"{'libm calls':18s} where")
    for key, e in OPS.items():
        n = e["per_step"]
        libm = ", ".join(f"{k} {n * v:g}" for k, v in e.get("libm", {}).items())
        print(f"    {key:28s} {n:6.4g} {n * e.get('add', 0):6.4g} {n * e.get('mul', 0):6.4g} "
              f"{n * e.get('div', 0):5.4g} {n * e.get('sqrt', 0):5.4g}  {libm or '-':18s} "
              f"{e['where']}")
    libm_str = ", ".join(f"{k} {v:.4g}" for k, v in sorted(c["libm_calls"].items()))
    print(f"    total: {c['flops']:.0f} flops ({c['add']:.0f} add/sub, {c['mul']:.0f} mul, "
          f"{c['div']:.0f} div, {c['sqrt']:.0f} sqrt) and {c['libm_calls_total']:.3f} libm calls "
          f"({libm_str})")
    print("    not counted: compares, fabs/negation, copies, memset, and the integer i % substeps "
          "and step % 1024 of every step")
    if r["sources_changed_since_count"]:
        print("    WARNING: changed since this table was counted: "
              + ", ".join(r["sources_changed_since_count"]) + " -- the table may be stale there "
              "(callgrind's call counts in (b) check it against the extension as built)")
    print()
    if cg.get("skipped"):
        print("(b) callgrind: skipped (--no-callgrind)")
    elif "error" in cg:
        print(f"(b) callgrind: unavailable ({cg['error']})")
    else:
        print(f"(b) callgrind, inside qs_simulate: ({cg['long_run_ir']:,} - "
              f"{cg['short_run_ir']:,}) Ir / {STEPS_LONG - STEPS_SHORT} steps = "
              f"{cg['instructions_per_step']:,.0f} instructions per plant step (valgrind took "
              f"{cg['valgrind_seconds']:.0f} s)")
        libm_ir = sum(d["ir_per_step"] for d in cg["libm"].values())
        print(f"    libm calls from the core: {libm_ir:,.0f} instructions per step "
              f"({100 * libm_ir / cg['instructions_per_step']:.0f} %); against the table:")
        families = sorted(set(cg["libm"]) | set(c["libm_calls"]),
                          key=lambda f: -cg["libm"].get(f, {}).get("ir_per_step", 0))
        for fam in families:
            d = cg["libm"].get(fam, {"calls_per_step": 0, "ir_per_call": 0, "ir_per_step": 0,
                                     "callers": {}})
            table = c["libm_calls"].get(fam, 0)
            check = "= table" if abs(d["calls_per_step"] - table) < 1e-3 else \
                f"TABLE SAYS {table:g}"
            callers = ", ".join(f"{k} {v:.4g}" for k, v in sorted(d["callers"].items()))
            print(f"      {fam:7s} {d['calls_per_step']:7.3f} calls/step x {d['ir_per_call']:6.1f} "
                  f"Ir = {d['ir_per_step']:7.1f} Ir/step  [{check}] {callers}")
        print("    functions called by qs_simulate, inclusive Ir per step:")
        for fn, d in sorted(cg["called_from_qs_simulate"].items(),
                            key=lambda kv: -kv[1]["inclusive_ir_per_step"]):
            print(f"      {d['inclusive_ir_per_step']:7.1f}  {fn} (x{d['calls_per_step']:.4g})")
        print(f"      {cg['exclusive_ir_per_step'].get('qs_simulate', 0):7.1f}  qs_simulate "
              "itself (loop, state_status, rk4_step, metrics glue: inlined)")
    print()
    assumed = cyc.get("assumed") or []
    print(f"(c) this processor, C microbenchmark (cc {r['microbench_flags']}; scalar rates in "
          f"inline assembly), cycles at {hz / 1e9:.2f} GHz"
          + (f"; ASSUMED, not measured: {', '.join(assumed)}" if assumed else "") + ":")
    print(f"    scalar double latency: add {cyc['add']['latency']:.2f}, mul "
          f"{cyc['mul']['latency']:.2f}, div {cyc['div']['latency']:.1f}; throughput: add "
          f"{1 / cyc['add']['throughput']:.2f}/cycle, mul "
          f"{1 / cyc['mul']['throughput']:.2f}/cycle, add and mul interleaved "
          f"{1 / cyc['mixed']['throughput']:.2f}/cycle, "
          f"FMA {1 / cyc['fma']['throughput']:.2f}/cycle (= "
          f"{2 / cyc['fma']['throughput']:.1f} flops/cycle), div 1 per "
          f"{cyc['div']['throughput']:.1f} cycles")
    print("    glibc libm, cycles per call: throughput (independent calls) / latency (chained; "
          "the chain's own mul+add taken off):")
    notes = {"sin": "angles within 0.3 rad", "sin_large": "arguments w t up to 1350 rad",
             "sincos": "angles within 0.3 rad",
             "cos": "angles within 0.3 rad", "tan": "angles within 0.3 rad", "atan": "|x| < 2",
             "pow1.5": "|s| in [0.001, 2]", "pow0.5": "|s| in [0.001, 2]",
             "sqrt": "|s| in [0.001, 2]"}
    for name in ("sin", "sin_large", "sincos", "cos", "tan", "atan", "pow1.5", "pow0.5",
                 "sqrt"):
        if name in cyc:
            used = c["libm_calls"].get(name.replace("1.5", "").replace("0.5", ""), 0) or (
                name == "sqrt" and c["sqrt"])
            note = notes[name] + ("" if used else "; not called in this run")
            print(f"      {name:7s} {cyc[name]['throughput']:6.1f} / "
                  f"{cyc[name]['latency_net']:6.1f}   {note}")
    print()
    w0, w1 = r["wall_metrics_only"], r["wall_recording"]
    print(f"measured: core.run(c, 0), metrics only: {w0['ns_per_step']:.1f} ns per step (median "
          f"of {w0['repeats']} runs of {w0['steps']} steps) = "
          f"{r['measured_cycles_per_step']:.0f} cycles per step; best run "
          f"{w0['ns_per_step_min']:.1f} ns = {r['best_run_cycles_per_step']:.0f} cycles"
          + (f"; IPC {r['ipc']:.2f} (callgrind instructions / these cycles)" if "ipc" in r
             else ""))
    print(f"          core.run(c, 1), recording every step: {w1['ns_per_step']:.1f} ns per step")
    print()
    tb, cp = fl["throughput_bound"], fl["critical_path"]
    libm_parts = ", ".join(f"{k} {v:.0f}" for k, v in sorted(tb["libm"].items(),
                                                              key=lambda kv: -kv[1]))
    print("(d) the floor, cycles per plant step, for the operations counted in (a):")
    at = fl["arith_terms"]
    print(f"    arithmetic = the largest of {c['add']:.0f} add / "
          f"{1 / cyc['add']['throughput']:.2f} per cycle ({at['add']:.0f}), {c['mul']:.0f} mul / "
          f"{1 / cyc['mul']['throughput']:.2f} ({at['mul']:.0f}) and {c['add'] + c['mul']:.0f} "
          f"add+mul / {fl['scalar_fp_ops_per_cycle']:.2f} interleaved ({at['add+mul']:.0f})")
    print(f"    throughput bound = arithmetic ({tb['arith']:.0f}) + {c['div']:.0f} "
          f"div ({tb['div']:.0f}) + {c['sqrt']:.0f} sqrt ({tb['sqrt']:.0f}) + libm "
          f"({libm_parts}) = {tb['total']:.0f}")
    parts = ", ".join(f"{k} {CRITICAL_PATH[k]} = {v:.0f}" for k, v in cp["parts"].items())
    print(f"    critical path (loop-carried chain, an estimate): {parts}; total {cp['total']:.0f}")
    if "ipc" in r and "Golden" in (cpu.get("core_guess") or ""):
        print("    (for the code as compiled, not the operations: "
              f"{cg['instructions_per_step']:,.0f} "
              f"instructions at the 6 per cycle a Golden Cove core renames (assumed) = "
              f"{cg['instructions_per_step'] / 6:.0f} cycles)")
    print(f"    floor = the larger = {fl['floor']:.0f} cycles = {fl['floor'] / hz * 1e9:.1f} ns "
          f"per step = {hz / fl['floor'] / 1e6:.2f} M steps/s")
    im = fl["issue_model"]
    print(f"    (yardstick of the issue: {c['flops']:.0f} flops / "
          f"{fl['peak_scalar_flops_per_cycle_fma']:.1f} flops/cycle = "
          f"{im['flops_at_fma_peak']:.0f} + libm calls at full latency "
          f"{sum(im['libm_at_latency'].values()):.0f} = {im['total']:.0f} cycles: not a lower "
          "bound, it serialises the calls and fuses every op)")
    print(f"fraction of the floor reached: floor {fl['floor']:.0f} / measured "
          f"{r['measured_cycles_per_step']:.0f} cycles = {r['fraction_of_floor_reached']:.2f} "
          f"(best run: {r['fraction_of_floor_reached_best_run']:.2f}; yardstick: "
          f"{im['total']:.0f} / {r['measured_cycles_per_step']:.0f} = "
          f"{r['issue_model_fraction']:.2f})")
    if r.get("lanes"):
        print("(e) the lanes: the scalar floor / W against the batch kernel at each ISA level "
              "(64 paper FTSMC flights, one thread):")
        print(f"    {'level':8s} {'lanes':>5s} {'M veh-steps/s':>13s} {'cycles/veh-step':>15s} "
              f"{'vector floor':>12s} {'fraction':>8s}")
        for row in r["lanes"]:
            print(f"    {row['level']:8s} {row['lanes']:5d} {row['vehicle_steps_per_s'] / 1e6:13.2f} "
                  f"{row['cycles_per_vehicle_step']:15.0f} "
                  f"{row['vector_floor_cycles_per_vehicle_step']:12.0f} "
                  f"{row['fraction_of_vector_floor']:8.2f}")
    rl = r.get("rigid_lanes")
    if rl and rl.get("skipped"):
        print(f"(f) the rigid body over lanes: skipped ({rl['skipped']})")
    elif rl:
        print(f"(f) the rigid body over lanes ({rl['case']}, 64 flights of 5 s, one thread): the "
              "floor of its floating-point instructions as compiled (callgrind and objdump; the "
              "vector levels' from AVX2's group step) at the rates of (c), per vehicle-step:")
        for level, n in rl["counted"].items():
            g = n["per_group_step"]
            lanes = f"{n['width']} lane" + ("s" if n["width"] > 1 else "")
            print(f"    {level} ({lanes}): {n['instructions_per_vehicle_step']:,.0f} "
                  f"instructions per vehicle-step; per group step {g['fp add/sub']:,.0f} add/sub, "
                  f"{g['fp mul']:,.0f} mul, {g['fp div']:.0f} div, {g['fp sqrt']:.0f} sqrt")
        print(f"    {'level':8s} {'lanes':>5s} {'M veh-steps/s':>13s} {'cycles/veh-step':>15s} "
              f"{'arith floor':>11s} {'floor M/s':>9s} {'fraction':>8s}")
        for row in rl["levels"]:
            print(f"    {row['level']:8s} {row['lanes']:5d} {row['vehicle_steps_per_s'] / 1e6:13.2f} "
                  f"{row['cycles_per_vehicle_step']:15.0f} "
                  f"{row['arithmetic_floor_cycles_per_vehicle_step']:11.0f} "
                  f"{row['floor_vehicle_steps_per_s'] / 1e6:9.1f} {row['fraction_of_floor']:8.2f}")
    print("caveats: a 2-vCPU VM on a shared host: clock and timings move by several per cent "
          "between runs (and more when the other vCPU is busy); the floor is for these "
          "operations as written, so removing operations lowers it; libm costs depend on the "
          "arguments; the critical path is counted by hand.")


if __name__ == "__main__":
    sys.exit(main())
