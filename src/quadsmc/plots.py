"""Figures 2-5 of the paper from simulated flights, controllers overlaid, SI units."""
from __future__ import annotations

import os
from typing import Dict, Sequence, Tuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .output import atomic_path  # noqa: E402
from .simulate import Result  # noqa: E402

STYLE = {"ftsmc": {"color": "#1f5fa8", "label": "FTSMC", "lw": 1.1, "zorder": 3},
         "ntsmc": {"color": "#d1495b", "label": "NTSMC", "lw": 0.9, "zorder": 2}}
REFERENCE_STYLE = {"color": "0.25", "ls": "--", "lw": 1.0, "label": "reference"}

# figure number -> (file stem, panels: (column, axis label, reference attribute or None), caption)
FIGURES: Dict[int, Tuple[str, Sequence[Tuple[str, str, str]], str]] = {
    2: ("fig2", (("y", "y [m]", "y_d"), ("x", "x [m]", "x_d"), ("z", "z [m]", "z_d")),
        "Position: (a) y, (b) x, (c) altitude z"),
    3: ("fig3", (("phi", r"roll $\phi$ [rad]", None), ("theta", r"pitch $\theta$ [rad]", None),
                 ("psi", r"yaw $\psi$ [rad]", "psi_d")),
        "Attitude: (a) roll, (b) pitch, (c) yaw"),
    4: ("fig4", (("tau_phi", r"$\tau_\phi$ [rad/s$^2$]", None),
                 ("tau_theta", r"$\tau_\theta$ [rad/s$^2$]", None),
                 ("tau_psi", r"$\tau_\psi$ [rad/s$^2$]", None)),
        "Torque inputs: (a) roll, (b) pitch, (c) yaw"),
    5: ("fig5", (("u", "thrust u [N]", None),), "Total thrust u"),
}


def envelope(t: np.ndarray, y: np.ndarray, buckets: int = 1500) -> Tuple[np.ndarray, np.ndarray]:
    """Min-max decimation for drawing: per bucket of consecutive samples, its minimum and maximum
    in time order. At the figure's resolution (under 1000 px wide) the drawn envelope of a
    chattering signal is the same as with every sample, at a fraction of the rendering time."""
    n = len(t)
    if n <= 4 * buckets:
        return t, y
    size = n // buckets
    m = size * buckets
    tb, yb = t[:m].reshape(buckets, size), y[:m].reshape(buckets, size)
    i_min, i_max = yb.argmin(axis=1), yb.argmax(axis=1)
    first = np.minimum(i_min, i_max)
    second = np.maximum(i_min, i_max)
    rows = np.arange(buckets)
    td = np.column_stack((tb[rows, first], tb[rows, second])).ravel()
    yd = np.column_stack((yb[rows, first], yb[rows, second])).ravel()
    return np.concatenate((td, t[m:])), np.concatenate((yd, y[m:]))


def _chatter_inset(ax, results: Sequence[Result], column: str) -> bool:
    """A 20 ms zoom at mid-run when a series switches sign at the control rate, so that its
    switching shows instead of a filled band. Returns whether it drew one."""
    for res in results:
        y = res.column(column) - (res.scenario.plant.m * res.scenario.plant.g if column == "u"
                                  else 0.0)
        if np.count_nonzero(np.diff(np.sign(y)) != 0) / max(res.t[-1], 1e-9) > 100:
            break
    else:
        return False
    t0 = 0.5 * results[0].t[-1]
    inset = ax.inset_axes([0.62, 0.58, 0.36, 0.38])
    for res in results:
        mask = (res.t >= t0) & (res.t <= t0 + 0.02)
        inset.step(res.t[mask], res.column(column)[mask], where="post",
                   color=STYLE[res.controller]["color"], lw=0.8)
    inset.set_title(f"zoom {t0:g}-{t0 + 0.02:g} s", fontsize=7)
    inset.tick_params(labelsize=6)
    inset.grid(True, lw=0.3, alpha=0.5)
    return True


def _robust_limits(values: Sequence[np.ndarray]) -> Tuple[float, float]:
    """Axis limits that show the bulk of a chattering signal: the 0.2-99.8 percentile range of
    every series, padded. Spikes beyond are clipped and the panel says so."""
    lo = min(np.percentile(v, 0.2) for v in values)
    hi = max(np.percentile(v, 99.8) for v in values)
    pad = 0.08 * (hi - lo if hi > lo else max(abs(hi), 1.0))
    return lo - pad, hi + pad


def figure(number: int, results: Sequence[Result], title_suffix: str = ""):
    """One of Figures 2-5 as a matplotlib Figure."""
    stem, panels, caption = FIGURES[number]
    height = 2.3 * len(panels) + 0.6
    fig, axes = plt.subplots(len(panels), 1, figsize=(7.2, height), sharex=True, squeeze=False)
    for k, (ax, (column, ylabel, ref)) in enumerate(zip(axes[:, 0], panels)):
        series = []
        for res in results:
            y = res.column(column)
            series.append(y)
            ax.plot(*envelope(res.t, y), **STYLE[res.controller])
        if ref is not None:
            value = getattr(results[0].scenario.reference, ref)
            ax.axhline(value, **REFERENCE_STYLE)
        scales = [float(np.percentile(np.abs(y), 99.5)) for y in series]
        if len(series) > 1 and min(scales) > 0 and max(scales) > 20 * min(scales):
            # series of very different size (a chattering cascade beside a smooth law): symlog
            # keeps both readable, linear up to the smaller one's scale
            ax.set_yscale("symlog", linthresh=10.0 ** np.ceil(np.log10(min(scales))))
            ylabel += " (symlog)"
        else:
            full = (min(float(y.min()) for y in series), max(float(y.max()) for y in series))
            lo, hi = _robust_limits(series)
            if full[0] < lo or full[1] > hi:
                ax.set_ylim(lo, hi)
                ax.text(0.99, 0.03, f"clipped; full range [{full[0]:.3g}, {full[1]:.3g}]",
                        transform=ax.transAxes, ha="right", va="bottom", fontsize=7,
                        color="0.35")
        zoomed = (column.startswith("tau") or column == "u") and _chatter_inset(ax, results, column)
        ax.set_ylabel(ylabel)
        ax.grid(True, lw=0.4, alpha=0.6)
        if len(panels) > 1:
            ax.set_title(f"({'abc'[k]})", loc="left", fontsize=9)
        ax.legend(loc="lower left" if zoomed else "best", fontsize=8, framealpha=0.85)
    axes[-1, 0].set_xlabel("time [s]")
    axes[-1, 0].set_xlim(results[0].t[0], max(r.t[-1] for r in results))
    fig.suptitle(f"Figure {number}. {caption}{title_suffix}", fontsize=10)
    # fixed margins in inches (tight_layout costs more than the drawing itself)
    fig.subplots_adjust(left=0.95 / 7.2, right=1 - 0.15 / 7.2, bottom=0.55 / height,
                        top=1 - 0.6 / height, hspace=0.3)
    return fig


def save_figures(results: Sequence[Result], out_dir: str, suffix: str = "",
                 title_suffix: str = "") -> Dict[int, str]:
    """Figures 2-5 as PNG files figN{suffix}.png in out_dir; returns their paths."""
    paths = {}
    for number, (stem, _, _) in FIGURES.items():
        fig = figure(number, results, title_suffix)
        path = os.path.join(out_dir, f"{stem}{suffix}.png")
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=130, format="png")
        plt.close(fig)
        paths[number] = path
    return paths
