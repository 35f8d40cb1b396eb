"""Solid materials of the spindle-bearing unit (SI units).

Values are those of the paper's Table 5 where it gives them; the rest are marked "assumed" with the
reason. Thermal expansion coefficients are not in the paper: bearing steel (AISI 52100) 12.5e-6 1/K,
spindle steel 11.5e-6 1/K, grey-cast-iron housing 10.5e-6 1/K, silicon nitride 3.2e-6 1/K are
handbook values (SKF / Harris & Kotzalas, Table 'physical properties of bearing materials').

A configuration adds its own materials as ``[materials.NAME]`` tables (:data:`MATERIAL_KEYS`, units
in the key names); :func:`table_values` is the one checker of such tables (also used for lubricants
and bearing types), converting to SI and naming key, value and allowed range on error.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Material:
    """Isotropic solid.

    ``density`` [kg/m^3], ``youngs_modulus`` [Pa], ``poisson_ratio`` [-], ``specific_heat``
    [J/(kg K)], ``conductivity`` [W/(m K)], ``thermal_expansion`` [1/K].
    """

    name: str
    density: float
    youngs_modulus: float
    poisson_ratio: float
    specific_heat: float
    conductivity: float
    thermal_expansion: float

    def __post_init__(self):
        for field in ("density", "youngs_modulus", "specific_heat", "conductivity"):
            value = getattr(self, field)
            if not value > 0:
                raise ValueError(f"material {self.name!r}: {field} = {value} must be > 0")
        if not -1.0 < self.poisson_ratio < 0.5:
            raise ValueError(
                f"material {self.name!r}: poisson_ratio = {self.poisson_ratio} must be in (-1, 0.5)"
            )
        if self.thermal_expansion < 0:
            raise ValueError(
                f"material {self.name!r}: thermal_expansion = {self.thermal_expansion} must be >= 0"
            )

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + nu)) [Pa]."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))


#: Spindle shaft: density, specific heat, conductivity from Table 5; E = 206 GPa and nu = 0.3
#: assumed (alloy steel; the paper gives no modulus for the shaft).
SPINDLE_STEEL = Material("spindle_steel", 7860.0, 206e9, 0.3, 485.0, 42.3, 11.5e-6)
#: Bearing rings: all of Table 5 (density 7810, E 207 GPa, nu 0.3, c 450, k 40.1).
RING_STEEL = Material("ring_steel", 7810.0, 207e9, 0.3, 450.0, 40.1, 12.5e-6)
#: Balls: Table 5 gives density 7850, E 320 GPa, nu 0.26, c 800, k 11.6 (a hybrid-like modulus
#: with a steel density, taken as printed).
BALL_TABLE5 = Material("ball_table5", 7850.0, 320e9, 0.26, 800.0, 11.6, 12.5e-6)
#: AISI 52100 bearing steel (balls or rings), for all-steel bearings: E = 208 GPa, nu = 0.3,
#: rho = 7850 kg/m^3 (Harris & Kotzalas, table of bearing-steel properties); c = 460 J/(kg K) and
#: k = 42 W/(m K): handbook values of through-hardened 52100 (published values span 40-47 W/(m K));
#: alpha = 12.5e-6 1/K (SKF, materials for rolling bearings).
BALL_STEEL = Material("ball_steel", 7850.0, 208e9, 0.3, 460.0, 42.0, 12.5e-6)
#: Bearing-grade silicon nitride Si3N4 (hybrid bearings): E = 310 GPa, nu = 0.26, rho = 3200 kg/m^3
#: (Harris & Kotzalas, ceramic ball properties; SKF hybrid bearings quote E 310 GPa, rho 3.2 g/cm^3,
#: nu 0.26, the issue's ~0.27 is within the published spread); alpha = 3.2e-6 1/K (SKF: about a
#: quarter of steel's 12.5e-6); k = 30 W/(m K), c = 800 J/(kg K): typical datasheet values of hot
#: isostatically pressed Si3N4 (published ranges k 20-35 W/(m K), c 680-800 J/(kg K)).
BALL_SI3N4 = Material("ball_si3n4", 3200.0, 310e9, 0.26, 800.0, 30.0, 3.2e-6)
#: Housing ("bearing chamber"): density, specific heat, conductivity from Table 5; E = 120 GPa,
#: nu = 0.26 assumed (grey cast iron).
HOUSING_IRON = Material("housing_iron", 7300.0, 120e9, 0.26, 510.0, 45.0, 10.5e-6)

#: Built-in materials by name. ``steel_52100`` and ``si3n4`` are the short names a configuration may
#: use for :data:`BALL_STEEL` and :data:`BALL_SI3N4`; ``ball_table5`` is the paper's ball.
MATERIALS: dict[str, Material] = {
    **{m.name: m for m in (SPINDLE_STEEL, RING_STEEL, BALL_TABLE5, BALL_STEEL, BALL_SI3N4, HOUSING_IRON)},
    "steel_52100": BALL_STEEL,
    "si3n4": BALL_SI3N4,
}


def material_by_name(name: str, extra: Mapping[str, Material] | None = None) -> Material:
    """A material of ``extra`` (a configuration's ``[materials]``) or of :data:`MATERIALS`."""
    if extra and name in extra:
        return extra[name]
    try:
        return MATERIALS[name]
    except KeyError:
        allowed = sorted(MATERIALS) + sorted(extra or {})
        raise ValueError(f"unknown material {name!r}; allowed: {', '.join(allowed)}") from None


# --------------------------------------------------------------------------------------------------
# Tables of a TOML file (keys with unit suffixes) -> SI, shared by materials, lubricants, bearings
# --------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class TableKey:
    """One key of a data table: ``kind`` (float, int, str), SI = value * ``factor``, allowed
    ``lo``..``hi`` in the key's own unit (open ends by ``lo_open`` / ``hi_open``), ``unit`` for the
    messages, ``required`` (else ``default``, an SI value or None)."""

    kind: type
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    factor: float = 1.0
    unit: str = ""
    required: bool = True
    default: Any = None


def table_values(where: str, table: Any, keys: Mapping[str, TableKey]) -> dict[str, Any]:
    """Check ``table`` (one TOML table) against ``keys`` and return its values in SI (defaults
    filled in). Raises ValueError naming ``where.key``, the value and the allowed range."""
    if not isinstance(table, dict):
        raise ValueError(f"{where} must be a table, got {table!r}")
    unknown = sorted(set(table) - set(keys))
    if unknown:
        raise ValueError(f"unknown key {where}.{unknown[0]}; allowed keys: {', '.join(keys)}")
    out: dict[str, Any] = {}
    for key, spec in keys.items():
        name = f"{where}.{key}"
        if key not in table:
            if spec.required:
                raise ValueError(f"missing key {name}" + (f" [{spec.unit}]" if spec.unit else ""))
            out[key] = spec.default
            continue
        v = table[key]
        if spec.kind is str:
            if not isinstance(v, str) or not v:
                raise ValueError(f"{name} = {v!r}: must be a non-empty string")
            out[key] = v
            continue
        if spec.kind is int and (isinstance(v, bool) or not isinstance(v, int)):
            raise ValueError(f"{name} = {v!r}: must be an integer")
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"{name} = {v!r}: must be a finite number")
        lo_bad = spec.lo is not None and (v < spec.lo or (spec.lo_open and v == spec.lo))
        hi_bad = spec.hi is not None and (v > spec.hi or (spec.hi_open and v == spec.hi))
        if lo_bad or hi_bad:
            rng = (f"{'(' if spec.lo_open else '['}{spec.lo if spec.lo is not None else '-inf'}, "
                   f"{spec.hi if spec.hi is not None else 'inf'}{')' if spec.hi_open else ']'}")
            raise ValueError(f"{name} = {v!r} is out of range: allowed {rng}{' ' + spec.unit if spec.unit else ''}")
        if spec.kind is int:
            out[key] = v
        elif 0 < spec.factor < 1 and abs(1 / spec.factor - round(1 / spec.factor)) < 1e-6:
            out[key] = float(v) / round(1 / spec.factor)  # 18 mm -> 18/1000 = 0.018 exactly as 18e-3
        else:
            out[key] = float(v) * spec.factor
    return out


#: Keys of a ``[materials.NAME]`` table (units in the key names, converted to SI).
MATERIAL_KEYS: dict[str, TableKey] = {
    "density_kg_m3": TableKey(float, 100.0, 30000.0, unit="kg/m^3"),
    "youngs_modulus_GPa": TableKey(float, 0.1, 1500.0, factor=1e9, unit="GPa"),
    "poisson_ratio": TableKey(float, 0.0, 0.5, hi_open=True),
    "specific_heat_J_kgK": TableKey(float, 10.0, 5000.0, unit="J/(kg K)"),
    "conductivity_W_mK": TableKey(float, 0.01, 500.0, unit="W/(m K)"),
    "thermal_expansion_1_K": TableKey(float, 0.0, 1e-4, unit="1/K"),
    "source": TableKey(str, required=False, default=""),
}


def material_from_table(name: str, table: Any, where: str = "materials") -> Material:
    """A :class:`Material` from a ``[materials.NAME]`` table (keys: :data:`MATERIAL_KEYS`)."""
    v = table_values(f"{where}.{name}", table, MATERIAL_KEYS)
    return Material(name, v["density_kg_m3"], v["youngs_modulus_GPa"], v["poisson_ratio"],
                    v["specific_heat_J_kgK"], v["conductivity_W_mK"], v["thermal_expansion_1_K"])


def user_tables(tables: Any, where: str, builtins: Mapping[str, Any], kind: str, build) -> dict[str, Any]:
    """All ``[where.NAME]`` tables of a configuration, each made by ``build(name, table, where)``; a
    name may not shadow one of ``builtins`` (the built-in ``kind``s: "material", "lubricant")."""
    if not isinstance(tables, dict):
        raise ValueError(f"[{where}] must be a table of tables, got {tables!r}")
    out = {}
    for name, table in tables.items():
        if name in builtins:
            raise ValueError(f"{where}.{name}: {name!r} is a built-in {kind}; give yours another name")
        out[name] = build(name, table, where)
    return out


def materials_from_tables(tables: Any, where: str = "materials") -> dict[str, Material]:
    """All ``[materials.NAME]`` tables of a configuration; a name may not shadow a built-in one."""
    return user_tables(tables, where, MATERIALS, "material", material_from_table)
