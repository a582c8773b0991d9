"""envelope.png and distributions.png of a Monte Carlo run."""
from __future__ import annotations

from typing import Dict, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..output import atomic_path  # noqa: E402
from ..plots import STYLE  # noqa: E402
from ..scenario import Scenario  # noqa: E402
from .engine import metric_names  # noqa: E402

DISTRIBUTION_METRICS = (
    ("x.settling_time_2pct", "x settling 2 % [s]"), ("y.settling_time_2pct", "y settling 2 % [s]"),
    ("x.rmse", "x RMSE [m]"), ("y.rmse", "y RMSE [m]"), ("z.rmse", "z RMSE [m]"),
    ("controls.tau_phi.total_variation", r"TV $\tau_\phi$ [rad/s$^2$]"),
    ("controls.tau_theta.total_variation", r"TV $\tau_\theta$ [rad/s$^2$]"),
    ("controls.u.effort", r"effort $\int (u - mg)^2 dt$ [N$^2$ s]"),
)


def _save(fig, path: str) -> None:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=130, format="png")
    plt.close(fig)


def envelope_figure(path: str, scenario: Scenario, controllers: Sequence[str], t: np.ndarray,
                    arrays: Dict[str, np.ndarray], title: str) -> None:
    """Median and 5-95 % band of x, y, z over time, per controller."""
    fig, axes = plt.subplots(3, 1, figsize=(7.2, 7.6), sharex=True)
    for k, (ax, axis) in enumerate(zip(axes, ("x", "y", "z"))):
        for controller in controllers:
            traj = arrays[f"envelope_{controller}"][:, :, k].astype(float)
            if not np.isfinite(traj).any():
                continue
            style = STYLE[controller]
            p5, p50, p95 = np.nanpercentile(traj, [5, 50, 95], axis=0)
            ax.fill_between(t, p5, p95, color=style["color"], alpha=0.22, lw=0,
                            label=f"{style['label']} 5-95 %")
            ax.plot(t, p50, color=style["color"], lw=1.2, label=f"{style['label']} median")
        ax.axhline(getattr(scenario.reference, f"{axis}_d"), color="0.25", ls="--", lw=1.0,
                   label="reference")
        ax.set_ylabel(f"{axis} [m]")
        ax.grid(True, lw=0.4, alpha=0.6)
        ax.legend(loc="lower right", fontsize=7, ncol=2, framealpha=0.85)
    axes[-1].set_xlabel("time [s]")
    axes[-1].set_xlim(t[0], t[-1])
    fig.suptitle(title, fontsize=10)
    fig.subplots_adjust(left=0.11, right=0.98, bottom=0.07, top=0.93, hspace=0.15)
    _save(fig, path)


def distributions_figure(path: str, controllers: Sequence[str], arrays: Dict[str, np.ndarray],
                         title: str) -> None:
    """The main metrics, controllers side by side (box: quartiles, whiskers: 5-95 %)."""
    names = metric_names()
    fig, axes = plt.subplots(2, 4, figsize=(10.5, 5.6))
    for ax, (metric, label) in zip(axes.ravel(), DISTRIBUTION_METRICS):
        j = names.index(metric)
        data, labels, colors, missing = [], [], [], []
        for controller in controllers:
            ok = arrays[f"status_{controller}"] == 0
            values = arrays[f"metrics_{controller}"][ok, j]
            finite = values[np.isfinite(values)]
            data.append(finite if finite.size else np.array([np.nan]))
            labels.append(STYLE[controller]["label"])
            colors.append(STYLE[controller]["color"])
            missing.append(values.size - finite.size)
        box = ax.boxplot(data, whis=(5, 95), showfliers=False, patch_artist=True, widths=0.55)
        for patch, color in zip(box["boxes"], colors):
            patch.set_facecolor(color)
            patch.set_alpha(0.35)
        for median in box["medians"]:
            median.set_color("black")
        ax.set_xticks(range(1, len(labels) + 1), labels)
        positive = [d[np.isfinite(d)] for d in data]
        positive = np.concatenate(positive) if positive else np.array([])
        if positive.size and positive.min() > 0 and positive.max() > 100 * positive.min():
            ax.set_yscale("log")   # controllers orders of magnitude apart
        note = ("\nnever settled: " + ", ".join(f"{lab} {m}" for lab, m in zip(labels, missing))
                if any(missing) else "")
        ax.set_title(label + note, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, axis="y", lw=0.4, alpha=0.6)
    fig.suptitle(title, fontsize=10)
    fig.subplots_adjust(left=0.06, right=0.99, bottom=0.06, top=0.86, wspace=0.35, hspace=0.4)
    _save(fig, path)
