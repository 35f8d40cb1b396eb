"""Unit conversion at the user's edge.

Configuration keys carry their unit as a suffix (``length_mm``, ``speed_rpm``, ``preload_N``); the
loader converts every value once, here, into SI. Nothing inside ``models/`` sees anything but SI.
"""

from __future__ import annotations

import math

#: suffix -> (factor, offset): SI = value * factor + offset
UNIT_SUFFIXES: dict[str, tuple[float, float]] = {
    "m": (1.0, 0.0),
    "mm": (1e-3, 0.0),
    "um": (1e-6, 0.0),
    "rpm": (2.0 * math.pi / 60.0, 0.0),
    "rad_s": (1.0, 0.0),
    "Hz": (1.0, 0.0),
    "s": (1.0, 0.0),
    "ms": (1e-3, 0.0),
    "min": (60.0, 0.0),
    "kg": (1.0, 0.0),
    "kg_m2": (1.0, 0.0),
    "kg_m3": (1.0, 0.0),
    "N": (1.0, 0.0),
    "N_m": (1.0, 0.0),
    "N_s_m": (1.0, 0.0),
    "Nm_rad": (1.0, 0.0),
    "Pa": (1.0, 0.0),
    "GPa": (1e9, 0.0),
    "degC": (1.0, 273.15),
    "K": (1.0, 0.0),
    "deg": (math.pi / 180.0, 0.0),
    "W": (1.0, 0.0),
    "J_kgK": (1.0, 0.0),
    "W_mK": (1.0, 0.0),
    "W_m2K": (1.0, 0.0),
    "1_K": (1.0, 0.0),
    "m_s2": (1.0, 0.0),
    "cSt": (1e-6, 0.0),
    "1": (1.0, 0.0),
}


def to_si(value: float, unit: str) -> float:
    """Convert ``value`` given in ``unit`` (a key of :data:`UNIT_SUFFIXES`) to SI."""
    factor, offset = UNIT_SUFFIXES[unit]
    return value * factor + offset


def from_si(value: float, unit: str) -> float:
    """Convert an SI ``value`` to ``unit`` (inverse of :func:`to_si`)."""
    factor, offset = UNIT_SUFFIXES[unit]
    return (value - offset) / factor


def rpm_to_rad_s(speed_rpm: float) -> float:
    return to_si(speed_rpm, "rpm")


def rad_s_to_rpm(speed_rad_s: float) -> float:
    return from_si(speed_rad_s, "rpm")
