"""Figure of a thermal network (``docs/thermal_network.png``): nodes with capacity and
temperature, edges with their resistance at one state.

Command line: ``python -m spindlecosim.models.thermal docs/thermal_network.png`` (the path is taken
relative to the current directory).
"""

from __future__ import annotations

import logging
import math
from pathlib import Path

import numpy as np

from .heat_transfer import ZERO_CELSIUS
from .network import ThermalNetwork, steady_state
from .unit import build_thermal_network
from .unit_geometry import BearingSetHeat, ThermalInputs

log = logging.getLogger(__name__)


def plot_network(network: ThermalNetwork, temperatures, inputs, path, title: str | None = None):
    """Draw the network at a state and save it as PNG: nodes as circles labelled with capacity
    [J/K] and temperature [degC], edges labelled with their resistance [K/W] at that state."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle

    t = np.asarray(temperatures, dtype=float)
    g = network.conductances(t, inputs)
    pos = network.layout
    if pos is None:
        ang = np.linspace(0, 2 * np.pi, network.size, endpoint=False)
        pos = {n: (5 + 4 * math.cos(a), 3 + 3 * math.sin(a))
               for n, a in zip(network.node_names, ang)}
    fig = Figure(figsize=(16, 14))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    ys = [p[1] for p in pos.values()]
    xs = [p[0] for p in pos.values()]
    amb_y_top, amb_y_bot = max(ys) + 1.5, min(ys) - 1.5
    amb_groups: dict[int, list[int]] = {}
    for e, (i, j) in enumerate(network.edge_nodes):
        if j < 0:
            amb_groups.setdefault(i, []).append(e)
            continue
        (x0, y0), (x1, y1) = pos[network.node_names[i]], pos[network.node_names[j]]
        ax.plot([x0, x1], [y0, y1], "-", color="0.35", lw=1.2, zorder=1)
        label = f"{1 / g[e]:.3g}" if g[e] > 0 else "open"
        ax.text(0.5 * (x0 + x1), 0.5 * (y0 + y1), label, fontsize=8, ha="center", va="center",
                zorder=3, bbox=dict(boxstyle="round,pad=0.15", fc="lightyellow", ec="0.7", lw=0.5))
    for i, es in amb_groups.items():
        es = [e for e in es if g[e] > 0]  # open edges (e.g. no oil flow) are not drawn
        if not es:
            continue
        x0, y0 = pos[network.node_names[i]]
        ya = amb_y_top if y0 > 1.0 else amb_y_bot
        lines = [f"{network.edge_names[e].split(':')[-1].strip()}: {1 / g[e]:.3g}" for e in es]
        ax.plot([x0, x0], [y0, ya], "-", color="tab:blue", lw=1.0, zorder=1)
        ax.plot([x0], [ya], marker="v" if ya < y0 else "^", ms=12, color="tab:blue", zorder=2)
        ax.text(x0, ya + (0.45 if ya > y0 else -0.45), "ambient\n" + "\n".join(lines),
                fontsize=7, ha="center", va="bottom" if ya > y0 else "top", color="tab:blue")
    for i, name in enumerate(network.node_names):
        x, y = pos[name]
        massless = network.capacities[i] == 0
        ax.add_patch(Circle((x, y), 0.42, fc="white" if massless else "mistyrose",
                            ec="tab:red", lw=1.4, zorder=4))
        cap = "C = 0 (massless)" if massless else f"C = {network.capacities[i]:.3g} J/K"
        ax.text(x, y, name.split(".")[-1].replace("_", "\n"), fontsize=7, ha="center",
                va="center", zorder=5, weight="bold")
        info = f"{cap}\nT = {t[i] - ZERO_CELSIUS:.1f} degC"
        beside = not name.endswith(("lubricant", ".shaft"))  # the shaft row carries edge labels
        if name.startswith("front.") and beside:
            ax.text(x - 0.55, y, info, fontsize=7, ha="right", va="center", zorder=5)
        elif name.startswith("rear.") and beside:
            ax.text(x + 0.55, y, info, fontsize=7, ha="left", va="center", zorder=5)
        else:
            ax.text(x, y - 0.55, info, fontsize=7, ha="center", va="top", zorder=5)
    for pname in ("front", "rear"):
        if f"{pname}.shaft" in pos:
            x, _ = pos[f"{pname}.shaft"]
            ax.text(x, amb_y_bot + 0.2, f"{pname} bearing set", fontsize=10, ha="center",
                    va="center", style="italic")
    ax.set_xlim(min(xs) - 2.5, max(xs) + 2.5)
    ax.set_ylim(amb_y_bot - 2.0, amb_y_top + 2.0)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(title or "Thermal network (edge labels: resistance in K/W at this state)")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    log.info("wrote thermal network figure %s", path)
    return path


def write_network_figure(path="docs/thermal_network.png", speed_rpm: float = 2000.0,
                         heat_per_set: float = 30.0,
                         ambient_temperature: float = ZERO_CELSIUS + 25.0):
    """Draw the default unit at its steady state (``heat_per_set`` W per set split by
    :meth:`BearingSetHeat.from_total`, ``speed_rpm``) to ``path``."""
    net = build_thermal_network()
    geo = net.geometry
    inp = ThermalInputs(BearingSetHeat.from_total(heat_per_set, geo.front.bearing),
                        BearingSetHeat.from_total(heat_per_set, geo.rear.bearing),
                        speed_rpm * 2 * math.pi / 60, ambient_temperature)
    t = steady_state(net, inp)
    return plot_network(net, t, inp, path, title=(
        f"Spindle thermal network, default unit, steady state at {speed_rpm:.0f} rpm, "
        f"{heat_per_set:.0f} W per bearing set, "
        f"ambient {ambient_temperature - ZERO_CELSIUS:.0f} degC"
        "  (edge labels: resistance in K/W)"))
