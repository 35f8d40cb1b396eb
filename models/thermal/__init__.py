"""Transient thermal network of the spindle-bearing unit (paper section 2.2.3, Eq. 11-12, Fig. 5).

The model is split by concern; every name is re-exported here, so ``from spindlecosim.models
import thermal`` and ``thermal.<name>`` work as for the former single module:

================  ==========================================================================
module            contents
================  ==========================================================================
heat_transfer     resistances: conduction (Table 2), fits and Hertz contacts (Table 3);
                  Nusselt correlations (Table 4); air properties
network           the generic network of Eq. 11 (``ThermalNetwork``), its time stepping
                  (``ThermalState``, ``initial_state``, ``step``, ``ThermalHistory``,
                  ``simulate``), ``steady_state``, ``time_to_fraction``; ``AMBIENT``
unit_geometry     the spindle-bearing unit's geometry (``BearingThermalGeometry``,
                  ``nominal_contact_semi_axes``, ``BearingSetThermal``,
                  ``ThermalUnitGeometry``, ``default_thermal_unit``) and its heat inputs
                  (``BearingSetHeat``, ``ThermalInputs``)
expansion         thermal expansions for the bearing model (``ThermalExpansion``, Eq. 12 and
                  Eq. 3-4), ``ThermalOutputs``, ``thermal_outputs``
unit              the unit's network (``SpindleThermalNetwork``: node list, capacities,
                  conductance laws; ``build_thermal_network``); ``SET_NAMES``, ``SET_NODES``
figure            drawing of the network (``plot_network``, ``write_network_figure``)
================  ==========================================================================

Each module imports only modules above it in the table, so there are no import cycles
(``expansion`` names ``unit.SpindleThermalNetwork`` in an annotation only).
SI units; temperatures in kelvin (``ZERO_CELSIUS`` = 273.15 K).

Example::

    import math
    from spindlecosim.models import thermal
    net = thermal.build_thermal_network(thermal.default_thermal_unit())
    inp = thermal.ThermalInputs(
        front=thermal.BearingSetHeat.from_total(30.0, net.geometry.front.bearing),
        rear=thermal.BearingSetHeat.from_total(30.0, net.geometry.rear.bearing),
        speed=2000 * 2 * math.pi / 60, ambient_temperature=298.15)
    T = thermal.steady_state(net, inp)                 # [K], one per node
    out = thermal.thermal_outputs(net, T, inp)         # named temperatures, expansions
    hist = thermal.simulate(net, inp, 7200.0, 10.0)    # 2 h warm-up from ambient, BDF2

Figure of the network: ``python -m spindlecosim.models.thermal docs/thermal_network.png``.
"""

from __future__ import annotations

from . import heat_transfer
from .expansion import ThermalExpansion, ThermalOutputs, thermal_outputs
from .figure import plot_network, write_network_figure
from .heat_transfer import ZERO_CELSIUS
from .network import (
    AMBIENT,
    METHODS,
    ThermalHistory,
    ThermalNetwork,
    ThermalState,
    initial_state,
    simulate,
    steady_state,
    step,
    time_to_fraction,
)
from .unit import SET_NAMES, SET_NODES, SpindleThermalNetwork, build_thermal_network
from .unit_geometry import (
    BearingSetHeat,
    BearingSetThermal,
    BearingThermalGeometry,
    ThermalInputs,
    ThermalUnitGeometry,
    default_thermal_unit,
    nominal_contact_semi_axes,
)

# private helpers of the former single module, kept importable from here
from .network import _BDF2_MAX_RATIO, _require  # noqa: F401
from .unit import _default_layout, _overlaps, _piecewise_resistance  # noqa: F401
from .unit_geometry import _segment_range  # noqa: F401

__all__ = [
    "AMBIENT",
    "METHODS",
    "SET_NAMES",
    "SET_NODES",
    "ZERO_CELSIUS",
    "BearingSetHeat",
    "BearingSetThermal",
    "BearingThermalGeometry",
    "SpindleThermalNetwork",
    "ThermalExpansion",
    "ThermalHistory",
    "ThermalInputs",
    "ThermalNetwork",
    "ThermalOutputs",
    "ThermalState",
    "ThermalUnitGeometry",
    "build_thermal_network",
    "default_thermal_unit",
    "heat_transfer",
    "initial_state",
    "nominal_contact_semi_axes",
    "plot_network",
    "simulate",
    "steady_state",
    "step",
    "thermal_outputs",
    "time_to_fraction",
    "write_network_figure",
]
