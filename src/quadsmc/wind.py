"""`quadsmc wind`: Dryden turbulence series from the core, their statistics against the standard,
and the Welch spectrum against the analytic one."""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Dict, List, Optional

import numpy as np

from . import core
from ._core import ffi, lib
from .output import atomic_path, write_json
from .params import Turbulence
from .limits import check_memory
from .schema import ScenarioError, nearest_whole, whole_number

COMPONENTS = ("u", "v", "w", "p", "q", "r")
UNITS = {"u": "m/s", "v": "m/s", "w": "m/s", "p": "rad/s", "q": "rad/s", "r": "rad/s"}
WORKING_COPIES = 3        # the samples, the spectrum estimate's segments and the CSV's columns
WELCH_SEGMENT_S = 81.92   # dryden.md: Hann, 81.92 s segments, 50 % overlap, no detrend


@dataclass(frozen=True)
class WindSeries:
    """Turbulence of `runs` seeded realisations at a fixed airspeed: samples[run, k, component]."""
    turbulence: Turbulence
    airspeed: float
    dt: float
    duration: float
    seed: int
    samples: np.ndarray
    c_params: Any

    @property
    def t(self) -> np.ndarray:
        return np.arange(self.samples.shape[1]) * self.dt

    @property
    def airspeed_used(self) -> float:
        """The airspeed the filters use, V = max(airspeed, v_min), as the core applies it."""
        return float(lib.qs_dryden_airspeed(self.c_params, self.airspeed))

    @property
    def components(self) -> tuple:
        return COMPONENTS if self.turbulence.rates else COMPONENTS[:3]


def check_run(duration: float, dt: float, runs: int, seed: int) -> int:
    """The number of samples per run, or a ScenarioError naming the flag."""
    for key, value in (("--duration", duration), ("--dt", dt)):
        if not np.isfinite(value) or value <= 0:
            raise ScenarioError(f"{key} = {value!r}: must be a finite number > 0")
    if dt > duration:
        raise ScenarioError(f"--dt = {dt!r}: must not exceed --duration = {duration!r}")
    steps = whole_number(duration / dt)
    if steps is None:
        raise ScenarioError(f"--duration = {duration!r}: not a whole number of --dt = {dt!r} "
                            f"steps ({duration / dt:.6g}); nearest valid durations: "
                            f"{nearest_whole(duration / dt, dt, 's')}")
    n = steps + 1
    if n * runs > 50_000_000:
        raise ScenarioError(f"--duration / --dt * --runs = {n * runs}: at most 5e7 samples")
    if not 1 <= runs <= 10_000:
        raise ScenarioError(f"--runs = {runs!r}: must be an integer from 1 to 10000")
    if not 0 <= seed < 2 ** 64:
        raise ScenarioError(f"--seed = {seed!r}: must be an integer from 0 to 2^64 - 1")
    check_memory(WORKING_COPIES * n * runs * 6 * 8, f"{runs} run(s) of {n} samples",
                 "ask for fewer --runs, a shorter --duration or a larger --dt")
    return n


def generate(turbulence: Turbulence, airspeed: float, dt: float, duration: float,
             seed: int = 0, runs: int = 1) -> WindSeries:
    """`runs` realisations with seeds seed, seed + 1, ..., stepped by the core at dt."""
    n = check_run(duration, dt, runs, seed)
    if not np.isfinite(airspeed) or airspeed < 0:
        raise ScenarioError(f"--airspeed = {airspeed!r}: must be a finite number >= 0")
    params = core.dryden_params(turbulence)
    samples = np.empty((runs, n, 6))
    state = ffi.new("qs_dryden_state *")
    for r in range(runs):
        lib.qs_dryden_init(state, params, seed + r)
        lib.qs_dryden_generate(state, params, airspeed, dt, n,
                               ffi.cast("qs_real *", ffi.from_buffer(samples[r])))
    return WindSeries(turbulence, airspeed, dt, duration, seed, samples, params)


def statistics(series: WindSeries) -> Dict[str, Any]:
    """Per component: the standard's sigma and L, the measured sigma (root mean square over every
    run: the mean is known to be zero), the time constant and the airspeed used."""
    p = series.c_params
    v_used = series.airspeed_used
    lengths = {"u": p.L_u, "v": p.L_v, "w": p.L_w}
    out: Dict[str, Any] = {
        "standard": series.turbulence.standard, "airspeed_requested": series.airspeed,
        "airspeed_used": v_used, "airspeed_rule": "V = max(airspeed, v_min)",
        "v_min": p.v_min, "dt": series.dt, "duration": series.duration, "runs":
        series.samples.shape[0], "seed": series.seed, "components": {}}
    if series.turbulence.parameters == "altitude":
        out["altitude"] = series.turbulence.altitude
        out["w20"] = series.turbulence.w20
    for i, name in enumerate(series.components):
        y = series.samples[:, :, i]
        entry = {"unit": UNITS[name],
                 "target_sigma": lib.qs_dryden_sigma(p, i),
                 "measured_sigma": float(np.sqrt(np.mean(y ** 2))),
                 "time_constant_s": lib.qs_dryden_time_constant(p, i, v_used)}
        if name in lengths:
            entry["L"] = lengths[name]
        out["components"][name] = entry
    return out


def analytic_psd_hz(series: WindSeries, component: int, f_hz: np.ndarray) -> np.ndarray:
    """One-sided PSD per Hz from the core's Phi(omega) per rad/s: S(f) = 2 pi Phi(2 pi f)."""
    v_used = series.airspeed_used
    return np.array([2 * np.pi * lib.qs_dryden_psd(series.c_params, component, v_used,
                                                   2 * np.pi * f) for f in f_hz])


def welch_psd(series: WindSeries, component: int):
    """Welch estimate averaged over the runs (Hann, 81.92 s segments, 50 % overlap)."""
    from scipy.signal import welch
    fs = 1.0 / series.dt
    n = series.samples.shape[1]
    nperseg = min(n, int(round(WELCH_SEGMENT_S * fs)))
    f, pxx = welch(series.samples[:, :, component], fs=fs, window="hann", nperseg=nperseg,
                   noverlap=nperseg // 2, detrend=False, axis=-1)
    return f, pxx.mean(axis=0)


def write_csv(path: str, series: WindSeries, run: int = 0) -> None:
    names = series.components
    data = np.column_stack([series.t, series.samples[run, :, :len(names)]])
    with atomic_path(path) as tmp:
        np.savetxt(tmp, data, delimiter=",", header=",".join(("t",) + names), comments="",
                   fmt="%.9g")


def plot_psd(path: str, series: WindSeries) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    names = series.components
    fig, axes = plt.subplots(len(names), 1, figsize=(7.2, 2.2 * len(names) + 0.6), sharex=True,
                             squeeze=False)
    fs = 1.0 / series.dt
    for i, (ax, name) in enumerate(zip(axes[:, 0], names)):
        f, pxx = welch_psd(series, i)
        keep = (f > 0) & (f <= fs / 2)
        ax.loglog(f[keep], pxx[keep], color="#1f5fa8", lw=0.8,
                  label=f"Welch, {series.samples.shape[0]} run(s)")
        ax.loglog(f[keep], analytic_psd_hz(series, i, f[keep]), color="#d1495b", lw=1.4,
                  ls="--", label="analytic (standard)")
        ax.axvline(fs / 20, color="0.5", lw=0.6, ls=":")
        unit = UNITS[name]
        ax.set_ylabel(f"{name} PSD [({unit})$^2$/Hz]")
        ax.grid(True, which="both", lw=0.3, alpha=0.5)
        ax.legend(loc="lower left", fontsize=8)
    axes[-1, 0].set_xlabel("frequency [Hz]  (dotted: fs/20, the aliasing limit of the checks)")
    std = series.turbulence.standard.upper()
    fig.suptitle(f"Dryden turbulence, {std}, V = {series.airspeed_used:g} m/s, "
                 f"dt = {series.dt:g} s", fontsize=10)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=130, format="png")
    plt.close(fig)


def write_outputs(out_dir: str, series: WindSeries) -> Dict[str, Any]:
    os.makedirs(out_dir, exist_ok=True)
    write_csv(os.path.join(out_dir, "wind.csv"), series)
    stats = statistics(series)
    write_json(os.path.join(out_dir, "stats.json"), stats)
    plot_psd(os.path.join(out_dir, "psd.png"), series)
    return stats


def turbulence_from_flags(standard: str, altitude: float, w20: Optional[float],
                          intensity: Optional[str], rates: bool, span: float,
                          sigma: Optional[List[float]], length: Optional[List[float]],
                          v_min: float) -> Turbulence:
    """A validated Turbulence from the command-line flags; errors name the flag."""
    from .scenario import _build
    raw: Dict[str, Any] = {"enabled": True, "standard": standard, "rates": rates, "span": span,
                           "v_min": v_min}
    if sigma is not None or length is not None:
        if sigma is None or length is None:
            raise ScenarioError("--sigma and --length: give both (three values each) or neither")
        raw["parameters"] = "explicit"
        raw.update(dict(zip(("sigma_u", "sigma_v", "sigma_w"), sigma)))
        raw.update(dict(zip(("L_u", "L_v", "L_w"), length)))
    else:
        raw["altitude"] = altitude
        if w20 is not None:
            raw["w20"] = w20
        elif intensity is not None:
            raw["intensity"] = intensity
    try:
        return _build(Turbulence, raw, "--")
    except ScenarioError as exc:  # name the flag the user typed, not the scenario key
        message = str(exc)
        for key, flag in _FLAG_OF_KEY.items():
            message = message.replace(f"--{key} ", f"{flag} ", 1)
        raise ScenarioError(message) from None


_FLAG_OF_KEY = {"sigma_u": "--sigma U", "sigma_v": "--sigma V", "sigma_w": "--sigma W",
                "L_u": "--length U", "L_v": "--length V", "L_w": "--length W",
                "v_min": "--v-min"}
