"""Rotor checks a spindle designer asks first: natural frequencies, Campbell diagram, unbalance response.

Compute functions return plain results; ``plot_*`` functions draw them (so a result can be saved and
re-plotted without recomputing).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ...models.rotor import Rotor, campbell_diagram, modal_analysis
from ...models.spindle import SpindleModel
from ..config import SystemConfig


def spindle_on_linear_supports(cfg: SystemConfig, with_pulley: bool = True) -> SpindleModel:
    """The configured spindle on its linear supports, optionally without the pulley disk."""
    params = cfg.spindle
    if not with_pulley:
        params = replace(params, disk=replace(params.disk, mass=0.0, polar_inertia=0.0, diametral_inertia=0.0))
    return SpindleModel(params, cfg.retained_modes)


def natural_frequencies(cfg: SystemConfig, speed: float, n_modes: int = 8, with_pulley: bool = True,
                        damped: bool = False):
    """Lowest ``n_modes`` frequencies [Hz] with whirl labels and damping ratios on linear supports."""
    model = spindle_on_linear_supports(cfg, with_pulley)
    M, C, G, K = model.full_operators(speed)
    return modal_analysis(M, C if damped else 0.0 * C, G, K, speed, n_modes)


def campbell(cfg: SystemConfig, speeds, n_modes: int = 8, with_pulley: bool = True):
    model = spindle_on_linear_supports(cfg, with_pulley)
    r = model.rotor
    _, C, G, K = model.full_operators(0.0)
    return campbell_diagram(r.M, 0.0 * C, G, K, r.Mc, speeds, n_modes)


def plot_campbell(speeds, freqs, labels, path, title="Campbell diagram"):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rpm = np.asarray(speeds) * 30 / math.pi
    fig, ax = plt.subplots(figsize=(7, 5))
    colours = {"forward": "tab:red", "backward": "tab:blue", "axial": "tab:green", "planar": "tab:gray"}
    for k in range(freqs.shape[1]):
        for kind, colour in colours.items():
            mask = np.array([lab[k] == kind if k < len(lab) else False for lab in labels])
            if mask.any():
                ax.plot(rpm[mask], freqs[mask, k], ".", color=colour, ms=4,
                        label=kind if k == 0 or kind not in ax.get_legend_handles_labels()[1] else None)
    ax.plot(rpm, rpm / 60, "k--", lw=1, label="1x")
    ax.set_xlabel("speed [rpm]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title(title)
    handles, names = ax.get_legend_handles_labels()
    uniq = dict(zip(names, handles))
    ax.legend(uniq.values(), uniq.keys())
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
