"""Thermal expansions of the bearing sets and named outputs of the network (paper Eq. 12, Eq. 3-4).

:class:`ThermalExpansion` is what the bearing model takes (ball and raceway growth per set, [m]);
:meth:`.unit.SpindleThermalNetwork.thermal_expansions` computes it from the node temperatures.
:func:`thermal_outputs` collects the named results of one state (temperatures, the rear housing
measurement point of the paper's Fig. 10, expansions, heat balance).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .unit_geometry import ThermalInputs

if TYPE_CHECKING:  # annotation only: unit imports this module
    from .unit import SpindleThermalNetwork


@dataclass(frozen=True)
class ThermalExpansion:
    """Thermal growth of one bearing set [m], in the form the bearing model takes (Eq. 3, 4).

    ``eps_b``: growth of the ball radius, (D/2) alpha_ball (T_ball - T_ref), as Eq. 3 subtracts it
    from (f - 0.5) D (and as ``bearing.Expansions.ball`` defines it); ``eps_ir`` / ``eps_or``:
    radial growth of the inner / outer raceway (Eq. 4). :meth:`as_bearing_kwargs` gives them under
    the bearing model's names.
    """

    eps_b: float
    eps_ir: float
    eps_or: float

    @property
    def ball_diameter_growth(self) -> float:
        """D alpha_ball (T_ball - T_ref) = 2 eps_b [m]."""
        return 2.0 * self.eps_b

    @property
    def delta_t(self) -> float:
        """Paper Eq. 12 as printed, delta_t = eps_b + (eps_in - eps_out) / 2 [m], for information.

        Eq. 12 mixes conventions (it is consistent if every eps there is a diametral growth); the
        physical growth of the radial interference is :attr:`radial_interference`."""
        return self.eps_b + 0.5 * (self.eps_ir - self.eps_or)

    @property
    def radial_interference(self) -> float:
        """Growth of the ball's radial interference between the raceways [m]:
        D alpha_b dT_ball + eps_ir - eps_or (ball diameter plus inner minus outer raceway radius)."""
        return self.ball_diameter_growth + self.eps_ir - self.eps_or

    def as_bearing_kwargs(self) -> dict[str, float]:
        """{"ball", "inner_ring", "outer_ring"}: keyword arguments of ``bearing.Expansions``."""
        return {"ball": self.eps_b, "inner_ring": self.eps_ir, "outer_ring": self.eps_or}


@dataclass(frozen=True)
class ThermalOutputs:
    """Named results at one state: node temperatures [K], rear housing node and surface
    temperature [K] (the paper's measurement point, Fig. 10), expansions per set [m], heat [W]."""

    time: float
    temperatures: dict[str, float]
    rear_housing_temperature: float
    rear_housing_surface_temperature: float
    expansions: dict[str, ThermalExpansion]
    heat_input: float
    heat_to_ambient: float


def thermal_outputs(network: SpindleThermalNetwork, temperatures, inputs: ThermalInputs,
                    time: float = 0.0) -> ThermalOutputs:
    t = np.asarray(temperatures, dtype=float)
    return ThermalOutputs(
        time=time,
        temperatures=dict(zip(network.node_names, map(float, t))),
        rear_housing_temperature=float(t[network.index("rear.housing")]),
        rear_housing_surface_temperature=network.housing_surface_temperature(t, inputs, "rear"),
        expansions=network.thermal_expansions(t),
        heat_input=float(np.sum(network.heat_vector(inputs))),
        heat_to_ambient=network.heat_to_ambient(t, inputs),
    )
