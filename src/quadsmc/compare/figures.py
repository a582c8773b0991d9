"""The figures of `quadsmc compare`, per scenario, from the Monte Carlo envelope (x, y, z of
every run at about 5 Hz) and runs.csv, over the runs that stayed in the model's domain:

    figures/SCENARIO-paths.png   the path seen from above (and the altitude over time) per
                                 controller: the reference, every run (thin) and the median
                                 flight (the pointwise median of x, y, z)
    figures/SCENARIO-error.png   |p - p_d| over time: median and 5-95 % band per controller
    figures/SCENARIO-boxes.png   the leaderboard's metrics, controllers side by side (box:
                                 quartiles, whiskers: 5-95 %)
"""
from __future__ import annotations

from typing import Dict, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

from ..core import reference_samples  # noqa: E402
from ..montecarlo.plots import _save  # noqa: E402
from ..plots import STYLE  # noqa: E402
from ..scenario import Scenario  # noqa: E402
from .leaderboard import Runs  # noqa: E402


def _span(arrays: Dict[str, np.ndarray], controllers: Sequence[str]) -> int:
    """Envelope samples every included run has."""
    counts = [np.isfinite(arrays[f"envelope_{c}"][arrays[f"status_{c}"] == 0, :, 0]).sum(axis=1)
              for c in controllers]
    counts = np.concatenate(counts)
    return int(counts.min()) if counts.size else 0


def paths_figure(path: str, sc: Scenario, controllers: Sequence[str],
                 arrays: Dict[str, np.ndarray], dt: float, title: str) -> None:
    span = _span(arrays, controllers)
    t = np.arange(span) * dt
    ref = reference_samples(sc, np.linspace(0.0, t[-1] if span else 0.0, 2000))
    n = len(controllers)
    fig, axes = plt.subplots(2, n, figsize=(2.6 * n + 0.6, 5.6), squeeze=False,
                             gridspec_kw={"height_ratios": [2.2, 1]})
    for k, c in enumerate(controllers):
        ax, az = axes[0, k], axes[1, k]
        style = STYLE[c]
        ok = arrays[f"status_{c}"] == 0
        env = arrays[f"envelope_{c}"][ok, :span].astype(float)
        ax.plot(ref[:, 0], ref[:, 1], color="0.2", ls="--", lw=1.0, label="reference")
        az.plot(np.linspace(0.0, t[-1] if span else 0.0, 2000), ref[:, 2], color="0.2",
                ls="--", lw=1.0)
        if env.shape[0] and span:
            # every run as one collection per panel (thousands of separate lines are slow)
            ax.add_collection(LineCollection(env[:, :, :2], colors=style["color"], lw=0.3,
                                             alpha=0.25))
            az.add_collection(LineCollection(
                np.stack([np.broadcast_to(t, env.shape[:2]), env[:, :, 2]], axis=2),
                colors=style["color"], lw=0.3, alpha=0.25))
            ax.autoscale_view()
            az.autoscale_view()
            med = np.median(env, axis=0)
            ax.plot(med[:, 0], med[:, 1], color=style["color"], lw=1.6,
                    label=f"median flight (n={env.shape[0]})")
            az.plot(t, med[:, 2], color=style["color"], lw=1.4)
        else:
            ax.text(0.5, 0.5, "every run left\nthe model's domain", transform=ax.transAxes,
                    ha="center", va="center", fontsize=8)
        exits = int((~ok).sum())
        ax.set_title(style["label"] + (f"\n{exits} runs left the domain" if exits else ""),
                     fontsize=9)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x [m]", fontsize=8)
        az.set_xlabel("time [s]", fontsize=8)
        if k == 0:
            ax.set_ylabel("y [m]", fontsize=8)
            az.set_ylabel("z [m]", fontsize=8)
        for a in (ax, az):
            a.tick_params(labelsize=7)
            a.grid(True, lw=0.4, alpha=0.5)
        ax.legend(fontsize=6.5, loc="upper right", framealpha=0.85)
    fig.suptitle(title + ": paths from above and altitude; thin lines are the runs", fontsize=9)
    fig.subplots_adjust(left=0.07, right=0.99, bottom=0.09, top=0.86, wspace=0.35, hspace=0.35)
    _save(fig, path)


def error_figure(path: str, sc: Scenario, controllers: Sequence[str],
                 arrays: Dict[str, np.ndarray], dt: float, title: str) -> None:
    span = _span(arrays, controllers)
    t = np.arange(span) * dt
    ref = reference_samples(sc, t)[:, :3] if span else np.zeros((0, 3))
    fig, ax = plt.subplots(figsize=(7.5, 4.6), layout="constrained")
    floor = []
    for c in controllers:
        style = STYLE[c]
        ok = arrays[f"status_{c}"] == 0
        env = arrays[f"envelope_{c}"][ok, :span].astype(float)
        if not env.shape[0] or not span:
            continue
        err = np.linalg.norm(env - ref[None], axis=2)
        # a start on the path has zero error at t = 0: left out of the log axis, not clipped to it
        bands = np.percentile(err, [5, 50, 95], axis=0)
        p5, p50, p95 = np.where(bands > 0, bands, np.nan)
        ax.fill_between(t, p5, p95, color=style["color"], alpha=0.12, lw=0)
        ax.plot(t, p50, color=style["color"], lw=1.3,
                label=f"{style['label']} median, 5-95 % (n={env.shape[0]})")
        floor.append(np.nanmin(p50) if np.isfinite(p50).any() else np.nan)
    ax.set_yscale("log")
    if floor and np.isfinite(floor).any():
        ax.set_ylim(bottom=0.5 * np.nanmin(floor))
    ax.set_xlabel("time [s]")
    ax.set_ylabel(r"position error $|p - p_d|$ [m]")
    ax.set_title(title, fontsize=9)
    ax.grid(True, which="both", lw=0.4, alpha=0.5)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3,
              frameon=False)
    _save(fig, path)


SHORT = {"ftsmc": "FTSMC", "ntsmc": "NTSMC", "pid": "PID", "se3": "SE(3)", "sta": "STA"}
BOXES = (("tracking.rms_position", "RMS position error [m]"),
         ("tracking.max_position", "max position error [m]"),
         ("tracking.rms_yaw", "RMS yaw error [rad]"),
         ("controls.u.effort", r"thrust effort $\int (u - mg)^2 dt$ [N$^2$ s]"),
         ("tv_per_s", r"TV of $\ddot\eta$ command per s [rad/s$^3$]"))


def boxes_figure(path: str, controllers: Sequence[str], runs: Dict[str, Runs],
                 title: str) -> None:
    fig, axes = plt.subplots(1, len(BOXES), figsize=(13.5, 3.8))
    for ax, (metric, label) in zip(axes, BOXES):
        data = []
        for c in controllers:
            r = runs[c]
            values = r.tv_per_s() if metric == "tv_per_s" else r.metric(metric)
            values = values[r.ok]
            data.append(values[np.isfinite(values)])
        drawn = [k for k, d in enumerate(data) if d.size]
        if drawn:
            box = ax.boxplot([data[k] for k in drawn], positions=[k + 1 for k in drawn],
                             whis=(5, 95), showfliers=False, patch_artist=True, widths=0.55)
            for patch, k in zip(box["boxes"], drawn):
                patch.set_facecolor(STYLE[controllers[k]]["color"])
                patch.set_alpha(0.4)
            for median in box["medians"]:
                median.set_color("black")
        ax.set_xlim(0.4, len(controllers) + 0.6)
        ax.set_xticks(range(1, len(controllers) + 1), [SHORT.get(c, c) for c in controllers],
                      fontsize=7)
        values = np.concatenate(data) if data else np.array([])
        if values.size and values.min() > 0 and values.max() > 30 * values.min():
            ax.set_yscale("log")
        ax.set_title(label, fontsize=8)
        ax.tick_params(axis="y", labelsize=7)
        ax.grid(True, axis="y", lw=0.4, alpha=0.5)
    fig.suptitle(title + " (box: quartiles, whiskers: 5-95 %, runs in the domain)", fontsize=9)
    fig.subplots_adjust(left=0.05, right=0.99, bottom=0.16, top=0.82, wspace=0.4)
    _save(fig, path)
