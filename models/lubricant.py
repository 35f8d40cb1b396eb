"""Lubricant properties as functions of temperature (SI units, temperatures in kelvin).

The kinematic viscosity follows the Walther / ASTM D341 law

    log10(log10(nu_cSt + 0.7)) = A - B * log10(T)

fitted exactly through the two catalogue viscosities at 40 degC and 100 degC. The paper (section
2.2.2, Fig. 5) updates viscosity with temperature in its thermal loop; it does not name its lubricant,
so the shipped default is a spindle oil of ISO viscosity grade 32 (assumed: a common base-oil grade
for greased and oil-air lubricated spindle bearings; catalogue values nu40 = 32 cSt, nu100 = 5.4 cSt).

Density decreases linearly with temperature (ASTM D1250-style expansion coefficient); specific heat
and conductivity are taken constant over the working range, which is accurate to a few percent
between 20 and 120 degC for mineral oils.

Other lubricants (a configuration's ``[lubricants.NAME]``, :data:`LUBRICANT_KEYS`): an ISO VG grade
(ISO 3448: the grade is the kinematic viscosity at 40 degC in cSt) with a viscosity index, whose
100 degC viscosity follows from ASTM D2270 (:func:`nu100_from_viscosity_index`), or a measured
two-point law (viscosities at two temperatures, :meth:`Lubricant.from_two_points`). Either way the
temperature law is Walther's through the two points.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .materials import TableKey, table_values, user_tables

ZERO_CELSIUS = 273.15


@dataclass(frozen=True)
class Lubricant:
    """A named lubricant with its viscosity-temperature law.

    Attributes (SI): ``nu40`` and ``nu100`` kinematic viscosity at 40 and 100 degC [m^2/s];
    ``density15`` at 15 degC [kg/m^3]; ``density_expansion`` [1/K]; ``specific_heat`` [J/(kg K)];
    ``conductivity`` [W/(m K)]; ``t_min``/``t_max`` validity range of the law [K].
    """

    name: str
    nu40: float
    nu100: float
    density15: float = 870.0
    density_expansion: float = 6.3e-4
    specific_heat: float = 1950.0
    conductivity: float = 0.13
    t_min: float = ZERO_CELSIUS - 20.0
    t_max: float = ZERO_CELSIUS + 160.0

    def __post_init__(self):
        if not (self.nu40 > self.nu100 > 0):
            raise ValueError(
                f"lubricant {self.name!r}: need nu40 > nu100 > 0, got nu40={self.nu40} m^2/s, "
                f"nu100={self.nu100} m^2/s"
            )

    @classmethod
    def from_two_points(cls, name: str, t1: float, nu1: float, t2: float, nu2: float, **kw) -> "Lubricant":
        """The Walther (ASTM D341) law through nu(t1) = nu1 and nu(t2) = nu2 (T [K], nu [m^2/s]),
        stored as its values at 40 and 100 degC (the law has two constants, so this is exact)."""
        if not (t1 < t2 and nu1 > nu2 > 0):
            raise ValueError(f"lubricant {name!r}: need t1 < t2 and nu(t1) > nu(t2) > 0, got t1={t1} K, "
                             f"nu1={nu1} m^2/s, t2={t2} K, nu2={nu2} m^2/s")
        w1, w2 = (math.log10(math.log10(v * 1e6 + 0.7)) for v in (nu1, nu2))
        b = (w1 - w2) / (math.log10(t2) - math.log10(t1))
        a = w1 + b * math.log10(t1)
        nu40, nu100 = ((10.0 ** (10.0 ** (a - b * math.log10(ZERO_CELSIUS + tc))) - 0.7) * 1e-6 for tc in (40.0, 100.0))
        return cls(name, nu40=nu40, nu100=nu100, **kw)

    def _walther_constants(self) -> tuple[float, float]:
        t1, t2 = ZERO_CELSIUS + 40.0, ZERO_CELSIUS + 100.0
        w1 = math.log10(math.log10(self.nu40 * 1e6 + 0.7))
        w2 = math.log10(math.log10(self.nu100 * 1e6 + 0.7))
        b = (w1 - w2) / (math.log10(t2) - math.log10(t1))
        a = w1 + b * math.log10(t1)
        return a, b

    def check_temperature(self, temperature):
        t = np.asarray(temperature, dtype=float)
        if np.any(~np.isfinite(t)) or np.any(t < self.t_min) or np.any(t > self.t_max):
            bad = t[(~np.isfinite(t)) | (t < self.t_min) | (t > self.t_max)].ravel()[0]
            raise ValueError(
                f"lubricant {self.name!r}: temperature {bad - ZERO_CELSIUS:.1f} degC is outside the "
                f"range of its viscosity law [{self.t_min - ZERO_CELSIUS:.0f}, "
                f"{self.t_max - ZERO_CELSIUS:.0f}] degC"
            )

    def kinematic_viscosity(self, temperature):
        """Kinematic viscosity nu(T) [m^2/s] by the Walther (ASTM D341) law; T in kelvin."""
        self.check_temperature(temperature)
        a, b = self._walther_constants()
        t = np.asarray(temperature, dtype=float)
        nu_cst = 10.0 ** (10.0 ** (a - b * np.log10(t))) - 0.7
        return nu_cst * 1e-6

    def density(self, temperature):
        """Density rho(T) [kg/m^3], linear thermal expansion from 15 degC."""
        t = np.asarray(temperature, dtype=float)
        return self.density15 * (1.0 - self.density_expansion * (t - (ZERO_CELSIUS + 15.0)))

    def dynamic_viscosity(self, temperature):
        """Dynamic viscosity eta(T) = rho(T) nu(T) [Pa s]."""
        return self.density(temperature) * self.kinematic_viscosity(temperature)

    def thermal_diffusivity(self, temperature):
        """Thermal diffusivity k / (rho c) [m^2/s]."""
        return self.conductivity / (self.density(temperature) * self.specific_heat)

    def prandtl_number(self, temperature):
        """Pr = eta c / k [-]."""
        return self.dynamic_viscosity(temperature) * self.specific_heat / self.conductivity


#: Shipped lubricants, by name. Catalogue viscosities (ISO 3448 grades at 40 degC, typical VI ~100
#: mineral oils at 100 degC).
LUBRICANTS: dict[str, Lubricant] = {
    "ISO_VG32": Lubricant("ISO_VG32", nu40=32e-6, nu100=5.4e-6),
    "ISO_VG22": Lubricant("ISO_VG22", nu40=22e-6, nu100=4.3e-6),
    "ISO_VG68": Lubricant("ISO_VG68", nu40=68e-6, nu100=8.7e-6),
}


def lubricant_by_name(name: str, extra: Mapping[str, Lubricant] | None = None) -> Lubricant:
    """A lubricant of ``extra`` (a configuration's ``[lubricants]``) or of :data:`LUBRICANTS`."""
    if extra and name in extra:
        return extra[name]
    try:
        return LUBRICANTS[name]
    except KeyError:
        allowed = sorted(LUBRICANTS) + sorted(extra or {})
        raise ValueError(f"unknown lubricant {name!r}; allowed: {', '.join(allowed)}") from None


# --------------------------------------------------------------------------------------------------
# ISO VG grades and the viscosity index (ISO 3448, ASTM D2270)
# --------------------------------------------------------------------------------------------------

#: ISO 3448 viscosity grades: mid-point kinematic viscosity at 40 degC [cSt] (limits +-10 %).
ISO_VG_GRADES = (2, 3, 5, 7, 10, 15, 22, 32, 46, 68, 100, 150, 220, 320, 460, 680, 1000, 1500)

#: ASTM D2270-10 Table 1, every 0.5 cSt of the 100 degC viscosity Y from 2 to 20 cSt: L and H [cSt],
#: the 40 degC viscosities of the VI = 0 and VI = 100 reference oils with that Y (values as tabulated
#: in the standard; transcribed from the full 0.1-cSt table of CalebBell/chemicals, viscosity.py).
#: Linear interpolation between these rows is within 0.5 % of the full table.
_D2270_Y = tuple(2.0 + 0.5 * k for k in range(37))
_D2270_L = (7.994, 11.45, 15.49, 20.09, 25.32, 31.96, 40.23, 49.09, 57.97, 67.12, 78.0, 88.85, 100.0,
            111.5, 123.3, 135.3, 147.7, 160.6, 173.9, 187.6, 201.9, 216.6, 231.9, 247.4, 263.3, 279.6,
            296.5, 313.9, 331.9, 350.3, 369.4, 388.9, 408.6, 429.0, 449.9, 471.3, 493.2)
_D2270_H = (6.394, 9.063, 12.15, 15.66, 19.56, 23.81, 28.49, 33.34, 38.19, 43.18, 48.57, 53.98, 59.6,
            65.32, 71.1, 76.91, 82.87, 88.95, 95.19, 101.5, 108.0, 114.7, 121.5, 128.4, 135.4, 142.4,
            149.7, 157.0, 164.6, 172.3, 180.2, 188.1, 196.2, 204.3, 212.7, 221.1, 229.5)


def viscosity_index(nu40: float, nu100: float) -> float:
    """Viscosity index VI of an oil with kinematic viscosities ``nu40``, ``nu100`` [m^2/s] (ASTM
    D2270 / ISO 2909): U = nu40, L, H from the table at Y = nu100 (cSt); VI = 100 (L - U)/(L - H) for
    U >= H, else VI = (10^N - 1)/0.00715 + 100 with N = (log H - log U)/log Y. Tabulated Y: 2-20 cSt."""
    u, y = nu40 * 1e6, nu100 * 1e6
    if not _D2270_Y[0] <= y <= _D2270_Y[-1]:
        raise ValueError(f"viscosity index: nu100 = {y:.4g} cSt is outside the table [2, 20] cSt")
    lo, hi = float(np.interp(y, _D2270_Y, _D2270_L)), float(np.interp(y, _D2270_Y, _D2270_H))
    if u >= hi:
        return 100.0 * (lo - u) / (lo - hi)
    n = (math.log10(hi) - math.log10(u)) / math.log10(y)
    return (10.0 ** n - 1.0) / 0.00715 + 100.0


def nu100_from_viscosity_index(nu40: float, vi: float) -> float:
    """The 100 degC kinematic viscosity [m^2/s] of an oil with ``nu40`` [m^2/s] and viscosity index
    ``vi``: the inverse of :func:`viscosity_index` (VI falls monotonically with falling nu100 at fixed
    nu40), found by bisection on the ASTM D2270 table range."""
    lo, hi = _D2270_Y[0] * 1e-6, _D2270_Y[-1] * 1e-6
    f_lo, f_hi = viscosity_index(nu40, lo) - vi, viscosity_index(nu40, hi) - vi
    if f_lo * f_hi > 0:
        raise ValueError(f"no oil with nu40 = {nu40 * 1e6:.4g} cSt and VI = {vi:g} has nu100 in the ASTM D2270 "
                         f"table (2-20 cSt): VI spans {viscosity_index(nu40, hi):.0f} .. {viscosity_index(nu40, lo):.0f}")
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        f_mid = viscosity_index(nu40, mid) - vi
        if f_mid * f_lo > 0:
            lo, f_lo = mid, f_mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def iso_vg_lubricant(name: str, grade: int, vi: float = 100.0, **kw) -> Lubricant:
    """A lubricant of ISO 3448 grade ``grade`` (nu40 = grade cSt) and viscosity index ``vi``
    (ASTM D2270 gives nu100), with the Walther law through both."""
    if grade not in ISO_VG_GRADES:
        raise ValueError(f"ISO VG grade {grade!r} is not an ISO 3448 grade; allowed: {list(ISO_VG_GRADES)}")
    nu40 = grade * 1e-6
    return Lubricant(name, nu40=nu40, nu100=nu100_from_viscosity_index(nu40, vi), **kw)


#: Keys of a ``[lubricants.NAME]`` table: either ``iso_vg`` (+ ``viscosity_index``) or the two points
#: ``temperature1_degC``, ``viscosity1_cSt``, ``temperature2_degC``, ``viscosity2_cSt``.
LUBRICANT_KEYS: dict[str, TableKey] = {
    "iso_vg": TableKey(int, 2, 1500, required=False),
    "viscosity_index": TableKey(float, -50.0, 300.0, required=False, default=100.0),
    "temperature1_degC": TableKey(float, -20.0, 160.0, required=False),
    "viscosity1_cSt": TableKey(float, 1.0, 1e5, lo_open=True, factor=1e-6, unit="cSt", required=False),
    "temperature2_degC": TableKey(float, -20.0, 160.0, required=False),
    "viscosity2_cSt": TableKey(float, 1.0, 1e5, lo_open=True, factor=1e-6, unit="cSt", required=False),
    "density15_kg_m3": TableKey(float, 500.0, 2000.0, unit="kg/m^3", required=False, default=870.0),
    "specific_heat_J_kgK": TableKey(float, 500.0, 5000.0, unit="J/(kg K)", required=False, default=1950.0),
    "conductivity_W_mK": TableKey(float, 0.01, 1.0, unit="W/(m K)", required=False, default=0.13),
    "source": TableKey(str, required=False, default=""),
}
_TWO_POINT = ("temperature1_degC", "viscosity1_cSt", "temperature2_degC", "viscosity2_cSt")


def lubricant_from_table(name: str, table: Any, where: str = "lubricants") -> Lubricant:
    """A :class:`Lubricant` from a ``[lubricants.NAME]`` table (:data:`LUBRICANT_KEYS`)."""
    own = f"{where}.{name}"
    v = table_values(own, table, LUBRICANT_KEYS)
    kw = dict(density15=v["density15_kg_m3"], specific_heat=v["specific_heat_J_kgK"], conductivity=v["conductivity_W_mK"])
    given = [k for k in _TWO_POINT if v[k] is not None]
    if (v["iso_vg"] is None) == (not given) or (given and len(given) < 4):
        raise ValueError(f"{own}: give either iso_vg (and viscosity_index) or all of {', '.join(_TWO_POINT)}")
    try:
        if v["iso_vg"] is not None:
            return iso_vg_lubricant(name, v["iso_vg"], v["viscosity_index"], **kw)
        t1, t2 = (ZERO_CELSIUS + v[k] for k in ("temperature1_degC", "temperature2_degC"))
        return Lubricant.from_two_points(name, t1, v["viscosity1_cSt"], t2, v["viscosity2_cSt"], **kw)
    except ValueError as exc:
        raise ValueError(f"{own}: {exc}") from None


def lubricants_from_tables(tables: Any, where: str = "lubricants") -> dict[str, Lubricant]:
    """All ``[lubricants.NAME]`` tables of a configuration; a name may not shadow a built-in one."""
    return user_tables(tables, where, LUBRICANTS, "lubricant", lubricant_from_table)
