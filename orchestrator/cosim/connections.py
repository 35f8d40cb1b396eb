"""The connection table of the coupled system, as data: output -> input, with its rate.

``fast`` connections are exchanged every fast coupling interval (spindle <-> bearing sets);
``slow`` connections every slow interval, with the source averaged over that interval (bearing
losses -> thermal network, thermal expansions -> bearing sets). A user who swaps an FMU for another
with the same variable names keeps the table; one with other names edits it.
"""

from __future__ import annotations

from dataclasses import dataclass

FORCE_NAMES = ("F_x", "F_y", "F_z", "M_y", "M_z")
DOF_NAMES = ("x", "y", "z", "phi_y", "phi_z")


@dataclass(frozen=True)
class Connection:
    source: str  # "instance.variable"
    target: str  # "instance.variable"
    rate: str = "fast"  # "fast" or "slow"
    average: bool = False  # slow connections: average the source over the slow interval

    def split(self, which: str) -> tuple[str, str]:
        text = self.source if which == "source" else self.target
        instance, _, variable = text.partition(".")
        return instance, variable


def default_connections(set_names=("front", "rear"), thermal: bool = True) -> list[Connection]:
    """Spindle <-> bearing sets (displacements, velocities, forces, tangent stiffness), bearing losses
    -> thermal network (averaged), thermal expansions -> bearing sets."""
    table: list[Connection] = []
    for s in set_names:
        for d in DOF_NAMES:  # (the bearing's velocity inputs stay unconnected: the contact model has no damping)
            table.append(Connection(f"spindle.{s}.{d}", f"{s}.q_{d}"))
        for f in FORCE_NAMES:
            table.append(Connection(f"{s}.{f}", f"spindle.{s}.{f}"))
        for i in range(1, 6):
            for j in range(1, 6):
                table.append(Connection(f"{s}.K_{i}_{j}", f"spindle.{s}.K_{i}_{j}"))
        for d in DOF_NAMES:
            table.append(Connection(f"{s}.q_ref_{d}", f"spindle.{s}.q0_{d}"))
        if thermal:
            for part in ("inner", "outer", "spin"):
                table.append(Connection(f"{s}.heat_{part}", f"thermal.{s}.heat_{part}", "slow", True))
            for eps in ("eps_ball", "eps_inner", "eps_outer"):
                table.append(Connection(f"thermal.{s}.{eps}", f"{s}.{eps}", "slow"))
            table.append(Connection(f"thermal.{s}.T_lubricant", f"{s}.lubricant_temperature", "slow"))
    return table
