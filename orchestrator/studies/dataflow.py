"""The co-simulation's data flow, drawn from the connection table (never by hand): one box per FMU
instance, one arrow per (source, target, rate) group of connections, labelled with what it carries
and how many values. ``docs/dataflow.png`` is made by :func:`write_dataflow_figure`."""

from __future__ import annotations

import re
from collections import defaultdict
from pathlib import Path

from ..cosim.connections import Connection, default_connections

#: where each instance is drawn (axes fraction); other instances go on a row below
_PLACES = {"spindle": (0.5, 0.82), "front": (0.18, 0.45), "rear": (0.82, 0.45), "thermal": (0.5, 0.1)}
_ROLES = {"spindle": "SpindleFMU\nTimoshenko FE, reduced", "front": "BearingFMU\nfront set",
          "rear": "BearingFMU\nrear set", "thermal": "ThermalFMU\nthermal network"}


def _family(variable: str) -> str:
    """What a variable is, for the label: 'K_3_4' -> 'tangent K', 'F_x' and 'M_y' -> 'F, M', ..."""
    head = re.split(r"[._]", variable)[0] or variable
    return {"F": "F, M", "M": "F, M", "K": "tangent K", "q": "q", "q0": "q0 (operating point)",
            "eps": "expansions", "heat": "losses", "lubricant": "T lubricant"}.get(head, head)


def connection_groups(table: list[Connection]) -> dict[tuple[str, str, str], list[str]]:
    """{(source instance, target instance, rate): [target variable, ...]} of a connection table."""
    groups: dict[tuple[str, str, str], list[str]] = defaultdict(list)
    for c in table:
        (src, _), (dst, var) = c.split("source"), c.split("target")
        var = var.rsplit(".", 1)[-1]  # the spindle's and thermal network's inputs are "<set>.<variable>"
        groups[(src, dst, c.rate)].append(var)
    return dict(groups)


def _label(variables: list[str]) -> str:
    fams: dict[str, int] = defaultdict(int)
    for v in variables:
        fams[_family(v)] += 1
    return ", ".join(f"{f} ({n})" for f, n in fams.items())


def plot_dataflow(table: list[Connection], path, title: str = "Data flow of the coupled system"):
    """Draw ``table`` to ``path`` (PNG): solid arrows for the fast loop (every coupling interval),
    dashed for the slow loop (averaged over the slow interval)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyArrowPatch

    from ..atomic import atomic_path

    groups = connection_groups(table)
    names = sorted({k[0] for k in groups} | {k[1] for k in groups})
    extra = [n for n in names if n not in _PLACES]
    places = dict(_PLACES)
    for i, n in enumerate(extra):
        places[n] = ((i + 1) / (len(extra) + 1), 0.02)
    fig, ax = plt.subplots(figsize=(10, 7))
    ax.set_axis_off()
    for n in names:
        x, y = places[n]
        ax.text(x, y, f"{n}\n{_ROLES.get(n, '')}".strip(), ha="center", va="center", fontsize=10,
                bbox=dict(boxstyle="round,pad=0.6", fc="#eef3fb" if n != "thermal" else "#fbeeee", ec="0.3"))
    for (src, dst, rate), variables in sorted(groups.items()):
        (x0, y0), (x1, y1) = places[src], places[dst]
        bend = 0.22  # the same sign both ways: A -> B and B -> A bow to opposite sides
        ax.add_patch(FancyArrowPatch((x0, y0), (x1, y1), connectionstyle=f"arc3,rad={bend}",
                                     arrowstyle="-|>", mutation_scale=16, shrinkA=38, shrinkB=38,
                                     linestyle="-" if rate == "fast" else "--",
                                     color="#1f5fa8" if rate == "fast" else "#b03a2e", lw=1.4))
        mx, my = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
        dx, dy = y1 - y0, x0 - x1  # normal to the chord, on the side of the bend
        ax.text(mx + 0.5 * bend * dx, my + 0.5 * bend * dy, _label(variables), fontsize=7.5, ha="center",
                va="center", color="#1f5fa8" if rate == "fast" else "#b03a2e",
                bbox=dict(fc="white", ec="none", alpha=0.85, pad=1))
    n_fast = sum(len(v) for k, v in groups.items() if k[2] == "fast")
    n_slow = sum(len(v) for k, v in groups.items() if k[2] == "slow")
    ax.set_title(f"{title}\nsolid: fast loop, every coupling interval ({n_fast} values); dashed: slow loop, "
                 f"averaged ({n_slow} values)", fontsize=10)
    try:
        return atomic_path(path, lambda tmp: fig.savefig(tmp, dpi=120, format="png"))
    finally:
        plt.close(fig)


def write_dataflow_figure(path="docs/dataflow.png"):
    """The default system's data flow (front and rear sets, thermal effect on)."""
    return plot_dataflow(default_connections(), path)
