"""envelope.png and distributions.png of a Monte Carlo run.

Both use the runs that stayed in the model's domain only and say, per controller, how many left it
and were left out; a controller whose runs all left is named in the figure instead of drawn as
empty axes. Every box of distributions.png shows how many runs it was drawn from."""
from __future__ import annotations

import textwrap
from typing import Dict, List, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..core import reference_samples  # noqa: E402
from ..output import atomic_path  # noqa: E402
from ..plots import STYLE  # noqa: E402
from ..scenario import Scenario  # noqa: E402
from .engine import metric_names  # noqa: E402
from .summary import SETTLING_SUFFIXES, held_metrics  # noqa: E402

DISTRIBUTION_METRICS = (
    ("x.settling_time_2pct", "x settling 2 % [s]"), ("y.settling_time_2pct", "y settling 2 % [s]"),
    ("x.rmse", "x RMSE [m]"), ("y.rmse", "y RMSE [m]"), ("z.rmse", "z RMSE [m]"),
    ("controls.tau_phi.total_variation", r"TV $\tau_\phi$ [rad/s$^2$]"),
    ("controls.tau_theta.total_variation", r"TV $\tau_\theta$ [rad/s$^2$]"),
    ("controls.u.effort", r"effort $\int (u - mg)^2 dt$ [N$^2$ s]"),
)
# For a path, where settling times mean nothing: the tracking block in their place.
TRACKING_DISTRIBUTION_METRICS = (
    ("tracking.rms_position", "RMS position error [m]"),
    ("tracking.max_position", "max position error [m]"),
) + DISTRIBUTION_METRICS[2:]


def _save(fig, path: str) -> None:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=130, format="png")
    plt.close(fig)


def exit_notes(controllers: Sequence[str], arrays: Dict[str, np.ndarray]) -> List[str]:
    """Per controller with domain exits: 'FTSMC: 33 of 40 runs left the model's domain, left
    out' (or 'all 40 runs ...')."""
    notes = []
    for controller in controllers:
        status = arrays[f"status_{controller}"]
        exits, total = int((status != 0).sum()), int(status.size)
        label = STYLE[controller]["label"]
        if exits == total:
            notes.append(f"{label}: all {total} runs left the model's domain")
        elif exits:
            notes.append(f"{label}: {exits} of {total} runs left the model's domain, left out")
    return notes


def _title(title: str, notes: Sequence[str]) -> str:
    return "\n".join(textwrap.wrap(title, 120) + (["; ".join(notes)] if notes else []))


def build_envelope(scenario: Scenario, controllers: Sequence[str], dt: float,
                   arrays: Dict[str, np.ndarray], title: str):
    """The envelope figure: median and 5-95 % band of x, y, z over time per controller, over
    the runs that stayed in the domain, on the span every such run covers."""
    included = {c: arrays[f"status_{c}"] == 0 for c in controllers}
    lengths = [np.isfinite(arrays[f"envelope_{c}"][included[c], :, 0]).sum(axis=1)
               for c in controllers]
    lengths = np.concatenate(lengths) if lengths else np.array([], dtype=int)
    span = int(lengths.min()) if lengths.size else 0
    t = np.arange(span) * dt
    notes = exit_notes(controllers, arrays)
    ends = np.concatenate([arrays[f"t_end_{c}"][included[c]] for c in controllers])
    if span and ends.max() - ends.min() > 1e-9 * ends.max():
        notes.append(f"drawn over the span all runs share, 0-{t[-1]:.4g} s (runs last "
                     f"{ends.min():.4g}-{ends.max():.4g} s)")
    reference = reference_samples(scenario, t) if span else None
    fig, axes = plt.subplots(3, 1, figsize=(7.2, 7.6), sharex=True)
    for k, (ax, axis) in enumerate(zip(axes, ("x", "y", "z"))):
        absent = []
        for controller in controllers:
            style = STYLE[controller]
            runs = int(included[controller].sum())
            if runs == 0 or span == 0:
                absent.append(f"{style['label']}: all "
                              f"{arrays[f'status_{controller}'].size} runs left the model's "
                              "domain; nothing to draw")
                continue
            traj = arrays[f"envelope_{controller}"][included[controller], :span, k]
            p5, p50, p95 = np.percentile(traj.astype(float), [5, 50, 95], axis=0)
            ax.fill_between(t, p5, p95, color=style["color"], alpha=0.22, lw=0,
                            label=f"{style['label']} 5-95 %")
            ax.plot(t, p50, color=style["color"], lw=1.2,
                    label=f"{style['label']} median (n={runs})")
        if absent:
            ax.text(0.02, 0.95, "\n".join(absent), transform=ax.transAxes, fontsize=8,
                    va="top", ha="left", color="0.15",
                    bbox={"facecolor": "white", "edgecolor": "0.6", "alpha": 0.9})
        if span:   # the reference over the span drawn: a line for a set-point, else the path
            ax.plot(t, reference[:, k], color="0.25", ls="--", lw=1.0, label="reference")
        ax.set_ylabel(f"{axis} [m]")
        ax.grid(True, lw=0.4, alpha=0.6)
        if ax.get_legend_handles_labels()[0]:   # nothing labelled when every run left the domain
            ax.legend(loc="lower right", fontsize=7, ncol=2, framealpha=0.85)
    axes[-1].set_xlabel("time [s]")
    if span > 1:
        axes[-1].set_xlim(t[0], t[-1])
    fig.suptitle(_title(title, notes), fontsize=9)
    fig.subplots_adjust(left=0.11, right=0.98, bottom=0.07, top=0.90 if notes else 0.93,
                        hspace=0.15)
    return fig


def envelope_figure(path: str, scenario: Scenario, controllers: Sequence[str], dt: float,
                    arrays: Dict[str, np.ndarray], title: str) -> None:
    _save(build_envelope(scenario, controllers, dt, arrays, title), path)


def build_distributions(controllers: Sequence[str], arrays: Dict[str, np.ndarray], title: str,
                        tracking: bool = False):
    """The main metrics, controllers side by side (box: quartiles, whiskers: 5-95 %), over the
    runs that stayed in the domain; settling times settled and held only (for a path, tracking,
    the tracking errors in their place). Each box's label gives its n."""
    names = metric_names()
    held = {c: held_metrics(arrays, c)[arrays[f"status_{c}"] == 0] for c in controllers}
    fig, axes = plt.subplots(2, 4, figsize=(10.5, 5.8))
    panels = TRACKING_DISTRIBUTION_METRICS if tracking else DISTRIBUTION_METRICS
    for ax, (metric, label) in zip(axes.ravel(), panels):
        j = names.index(metric)
        data, labels, colors, missing = [], [], [], []
        for controller in controllers:
            values = held[controller][:, j]
            finite = values[np.isfinite(values)]
            data.append(finite)
            labels.append(f"{STYLE[controller]['label']}\nn={finite.size}")
            colors.append(STYLE[controller]["color"])
            missing.append(values.size - finite.size)
        drawn = [k for k, d in enumerate(data) if d.size]
        if drawn:
            box = ax.boxplot([data[k] for k in drawn], positions=[k + 1 for k in drawn],
                             whis=(5, 95), showfliers=False, patch_artist=True, widths=0.55)
            for patch, k in zip(box["boxes"], drawn):
                patch.set_facecolor(colors[k])
                patch.set_alpha(0.35)
            for median in box["medians"]:
                median.set_color("black")
        for k, d in enumerate(data):
            if not d.size:
                ax.text(k + 1, 0.5, "no value", transform=ax.get_xaxis_transform(),
                        ha="center", va="center", fontsize=7, color="0.3")
        ax.set_xlim(0.4, len(labels) + 0.6)
        ax.set_xticks(range(1, len(labels) + 1), labels)
        values = np.concatenate(data) if data else np.array([])
        if values.size and values.min() > 0 and values.max() > 100 * values.min():
            ax.set_yscale("log")   # controllers orders of magnitude apart
        what = ("never settled or not held" if metric.endswith(SETTLING_SUFFIXES)
                else "no value")
        short = [lab.split("\n")[0] for lab in labels]
        note = ("\n" + "\n".join(textwrap.wrap(f"{what}: " + ", ".join(
            f"{lab} {m}" for lab, m in zip(short, missing)), 40)) if any(missing) else "")
        ax.set_title(label + note, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, axis="y", lw=0.4, alpha=0.6)
    notes = exit_notes(controllers, arrays)
    fig.suptitle(_title(title, notes), fontsize=9)
    fig.subplots_adjust(left=0.06, right=0.99, bottom=0.09, top=0.84 if notes else 0.86,
                        wspace=0.35, hspace=0.5)
    return fig


def distributions_figure(path: str, controllers: Sequence[str], arrays: Dict[str, np.ndarray],
                         title: str, tracking: bool = False) -> None:
    _save(build_distributions(controllers, arrays, title, tracking), path)
