"""Thermal resistances and Nusselt correlations of the spindle-bearing unit (paper section 2.2.3).

SI units, temperatures in kelvin. Every function is vectorised over numpy arrays where that is
natural. Sources: the paper's Tables 2-4 (its refs. [38]-[45]), and textbooks where the paper's
printed formula is incomplete; each deviation from the printed text is stated in the docstring.

Conventions
-----------
* A resistance R [K/W] links two temperatures; a conductance is G = 1/R [W/K].
* Convection (Table 4 head): R = (1/A) * L / (k Nu), i.e. h = Nu k / L, with the characteristic
  length L of each correlation named in its docstring.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

ZERO_CELSIUS = 273.15
#: Standard gravity [m/s^2].
GRAVITY = 9.80665
#: Stefan-Boltzmann constant [W/(m^2 K^4)].
STEFAN_BOLTZMANN = 5.670374419e-8

#: Fit (contact) resistance inner ring - shaft [K/W], paper Table 3 (its refs. [39, 40]); taken per
#: bearing, so a set of n bearings in parallel has 0.02 / n.
FIT_RESISTANCE_INNER_RING_SHAFT = 0.02
#: Fit resistance outer ring - housing [K/W], paper Table 3; per bearing as above.
FIT_RESISTANCE_OUTER_RING_HOUSING = 0.1


def _is_scalar(x) -> bool:
    return type(x) is float or (isinstance(x, (float, int)) and not isinstance(x, bool))


def _where(cond, x, y):
    """np.where that stays a Python float for scalar conditions (fast path)."""
    if isinstance(cond, (bool, np.bool_)):
        return x if cond else y
    return np.where(cond, x, y)


def _log(x):
    return math.log(x) if _is_scalar(x) else np.log(x)


def _positive(name: str, value, allowed: str = "> 0"):
    if type(value) is float and 0.0 < value < math.inf:  # fast path
        return value
    if _is_scalar(value):
        if 0 < value < math.inf:
            return value
        raise ValueError(f"{name} = {value!r} is not allowed; allowed range: {allowed}")
    v = np.asarray(value, dtype=float)
    if not ((v > 0).all() and (v < math.inf).all()):
        bad = v[~((v > 0) & (v < math.inf))].ravel()[0]
        raise ValueError(f"{name} = {bad!r} is not allowed; allowed range: {allowed}")
    return v


def _non_negative(name: str, value):
    if type(value) is float and 0.0 <= value < math.inf:  # fast path
        return value
    if _is_scalar(value):
        if 0 <= value < math.inf:
            return value
        raise ValueError(f"{name} = {value!r} is not allowed; allowed range: >= 0 (finite)")
    v = np.asarray(value, dtype=float)
    if not ((v >= 0).all() and (v < math.inf).all()):
        bad = v[~((v >= 0) & (v < math.inf))].ravel()[0]
        raise ValueError(f"{name} = {bad!r} is not allowed; allowed range: >= 0 (finite)")
    return v


# --------------------------------------------------------------------------------------------
# Conduction (Table 2) and fits (Table 3)
# --------------------------------------------------------------------------------------------


def cylinder_shell_resistance(d_int, d_ext, conductivity, length):
    """Radial conduction through a cylindrical shell, R = ln(d_ext/d_int) / (2 pi k L) [K/W].

    Paper Table 2 (ref. [38]); Incropera & DeWitt, Eq. 3.28. Used for rings, housing and shaft.
    """
    d_int = _positive("d_int", d_int)
    d_ext = _positive("d_ext", d_ext)
    if bool(np.any(d_ext <= d_int)):
        raise ValueError(f"cylinder shell needs d_ext > d_int, got d_int={d_int}, d_ext={d_ext} m")
    k = _positive("conductivity", conductivity)
    length = _positive("length", length)
    return _log(d_ext / d_int) / (2.0 * math.pi * k * length)


def slab_resistance(thickness, conductivity, area):
    """Plane-wall conduction, R = Delta L / (k A) [K/W]. Paper Table 2 (ref. [39])."""
    thickness = _non_negative("thickness", thickness)
    return thickness / (_positive("conductivity", conductivity) * _positive("area", area))


def convection_resistance(length, area, conductivity, nusselt):
    """Convection, R = (1/A) L / (k Nu) [K/W] (paper Table 4 head, ref. [41])."""
    return _positive("length", length) / (
        _positive("area", area) * _positive("conductivity", conductivity)
        * _positive("nusselt", nusselt)
    )


# --------------------------------------------------------------------------------------------
# Hertzian contact resistance (Table 3)
# --------------------------------------------------------------------------------------------


def peclet_number(velocity, length, diffusivity):
    """Pe = u l / kappa [-]: surface speed through the contact, contact length, diffusivity."""
    return _non_negative("velocity", velocity) * _positive("length", length) / _positive(
        "diffusivity", diffusivity
    )


def moving_contact_resistance(a, b, conductivity, diffusivity, velocity):
    """Constriction resistance of one body at a rolling Hertz contact, high-Peclet limit [K/W].

    Implemented::

        R = (1/pi) (a/b)^(1/2) / (k a sqrt(Pe_a)),   Pe_a = u a / kappa
          = 1 / (pi k a sqrt(Pe_b)),                 Pe_b = u b / kappa

    with ``a`` the semi-axis across the rolling direction (the major one in a ball bearing), ``b``
    the semi-axis along it, ``u`` the speed at which the body's surface moves through the contact,
    ``k`` and ``kappa`` the body's conductivity and diffusivity.

    Source: paper Table 3 (ref. [38]) prints R = (1/pi)(a/b) 1/(k_D a sqrt(Pe)) without defining
    Pe. The form above is the one that follows from Jaeger's high-Peclet moving-source solution
    (each surface element is a semi-infinite solid heated for the transit time s/u, mean
    temperature over the ellipse): the exact coefficient is 4 2^(3/2) B(1/2, 7/4)/(3 pi^(5/2)) =
    0.310 (Archard's 0.31 for a circle), which the paper rounds to 1/pi = 0.318. With Pe defined on
    ``a`` this needs (a/b)^(1/2); the printed exponent 1 cannot reduce to that solution for any
    definition of Pe on a or b, so we take it as a typesetting loss.
    """
    a = _positive("a (contact semi-axis across rolling)", a)
    b = _positive("b (contact semi-axis along rolling)", b)
    k = _positive("conductivity", conductivity)
    pe_b = peclet_number(velocity, b, diffusivity)
    if _is_scalar(pe_b):
        return math.inf if pe_b == 0 else 1.0 / (math.pi * k * a * pe_b**0.5)
    with np.errstate(divide="ignore"):
        return 1.0 / (math.pi * k * a * np.sqrt(pe_b))


def static_contact_resistance(a, b, conductivity):
    """Constriction resistance of a stationary, uniformly heated ellipse on a half-space [K/W].

    R0 = 8 / (3 pi^2 k sqrt(a b)): Yovanovich's isoflux mean-temperature result for a circle,
    8/(3 pi^2 k a), carried to the ellipse by the sqrt(area) scaling of Muzychka & Yovanovich
    (ASME J. Tribol. 123 (2001) 475), which they show is weakly shape dependent. Used only as the
    low-speed floor of :func:`hertz_contact_resistance`.
    """
    a = _positive("a", a)
    b = _positive("b", b)
    return 8.0 / (3.0 * math.pi**2 * _positive("conductivity", conductivity) * (a * b) ** 0.5)


def hertz_contact_resistance(a, b, conductivity, diffusivity, velocity):
    """Ball-raceway contact resistance of one body [K/W], Table 3 with a finite standstill value.

    R = (R0^-2 + Rm^-2)^(-1/2), Rm from :func:`moving_contact_resistance` (paper Table 3), R0 from
    :func:`static_contact_resistance`. The blend (exponent 2, assumed, after the asymptotic
    blending of Muzychka & Yovanovich 2001) changes R by < 0.5 % at spindle speeds (Pe_b > 10) and
    keeps the network connected at zero speed, where Rm is infinite.
    """
    r0 = static_contact_resistance(a, b, conductivity)
    rm = moving_contact_resistance(a, b, conductivity, diffusivity, velocity)
    return (r0**-2 + rm**-2.0) ** -0.5


# --------------------------------------------------------------------------------------------
# Fluid properties
# --------------------------------------------------------------------------------------------

#: Dry air at atmospheric pressure, Incropera & DeWitt "Fundamentals of Heat and Mass Transfer",
#: Table A.4: T [K], c_p [J/(kg K)], mu [Pa s], k [W/(m K)]. Linear interpolation in T.
_AIR_TABLE = np.array(
    [
        # T,    cp,     mu,        k
        [250.0, 1006.0, 159.6e-7, 22.3e-3],
        [300.0, 1007.0, 184.6e-7, 26.3e-3],
        [350.0, 1009.0, 208.2e-7, 30.0e-3],
        [400.0, 1014.0, 230.1e-7, 33.8e-3],
        [450.0, 1021.0, 250.7e-7, 37.3e-3],
        [500.0, 1030.0, 270.1e-7, 40.7e-3],
    ]
)
AIR_T_MIN, AIR_T_MAX = float(_AIR_TABLE[0, 0]), float(_AIR_TABLE[-1, 0])
_AIR_ROWS = [tuple(map(float, row)) for row in _AIR_TABLE]  # scalar fast path
_AIR_STEP = 50.0  # K, uniform spacing of the table
_AIR_GAS_CONSTANT = 287.05  # J/(kg K)
_AIR_PRESSURE = 101325.0  # Pa


@dataclass(frozen=True)
class FluidProperties:
    """Fluid properties at one temperature (arrays allowed): density [kg/m^3], specific heat
    [J/(kg K)], dynamic viscosity [Pa s], conductivity [W/(m K)]; derived nu, alpha, Pr."""

    density: np.ndarray
    specific_heat: np.ndarray
    dynamic_viscosity: np.ndarray
    conductivity: np.ndarray

    @property
    def kinematic_viscosity(self):
        return self.dynamic_viscosity / self.density

    @property
    def diffusivity(self):
        return self.conductivity / (self.density * self.specific_heat)

    @property
    def prandtl(self):
        return self.dynamic_viscosity * self.specific_heat / self.conductivity


def air_properties(temperature) -> FluidProperties:
    """Air at 1 atm: density from the ideal gas law, c_p, mu, k interpolated in Incropera Table A.4.

    Valid 250-500 K (film temperatures of a machine-tool spindle); outside it raises ValueError.
    """
    if _is_scalar(temperature) and AIR_T_MIN <= temperature <= AIR_T_MAX:
        t = float(temperature)
        k = min(int((t - AIR_T_MIN) // _AIR_STEP), len(_AIR_ROWS) - 2)
        t0, *lo = _AIR_ROWS[k]
        _, *hi = _AIR_ROWS[k + 1]
        w = (t - t0) / _AIR_STEP
        cp, mu, kk = (x + w * (y - x) for x, y in zip(lo, hi))
        return FluidProperties(_AIR_PRESSURE / (_AIR_GAS_CONSTANT * t), cp, mu, kk)
    t = np.asarray(temperature, dtype=float)
    if not ((t >= AIR_T_MIN).all() and (t <= AIR_T_MAX).all()):
        bad = t[~((t >= AIR_T_MIN) & (t <= AIR_T_MAX))].ravel()[0]
        raise ValueError(
            f"air film temperature {bad:.2f} K ({bad - ZERO_CELSIUS:.1f} degC) is outside the air "
            f"property table; allowed range: [{AIR_T_MIN:.0f}, {AIR_T_MAX:.0f}] K"
        )
    tab = _AIR_TABLE
    return FluidProperties(
        density=_AIR_PRESSURE / (_AIR_GAS_CONSTANT * t),
        specific_heat=np.interp(t, tab[:, 0], tab[:, 1]),
        dynamic_viscosity=np.interp(t, tab[:, 0], tab[:, 2]),
        conductivity=np.interp(t, tab[:, 0], tab[:, 3]),
    )


# --------------------------------------------------------------------------------------------
# Dimensionless groups and Nusselt correlations (Table 4)
# --------------------------------------------------------------------------------------------


def ball_reynolds_number(density, ball_diameter, orbital_speed, pitch_diameter, dynamic_viscosity):
    """Re = rho D (omega_m d_m / 2) / eta: ball orbiting through the lubricant (Table 4, row 1)."""
    return (
        density * ball_diameter * abs(orbital_speed) * pitch_diameter / 2.0 / dynamic_viscosity
    )


def nusselt_ball_lubricant(reynolds, prandtl, viscosity_ratio=1.0):
    """Nu = 1.2 + 0.53 Re^0.64 Pr^0.3 (eta(T_ball)/eta(T_lub)), L = ball diameter D.

    As printed in the paper's Table 4 (ref. [42]); ``viscosity_ratio`` = eta(T_ball)/eta(T_lub).
    The printed form resembles the sphere correlation of Vliet & Leppert (1961),
    Nu = Pr^0.3 (eta/eta_wall)^0.25 (1.2 + 0.53 Re^0.54); we keep the paper's exponents.
    """
    re = _non_negative("reynolds", reynolds)
    pr = _positive("prandtl", prandtl)
    return 1.2 + 0.53 * re**0.64 * pr**0.3 * _positive("viscosity_ratio", viscosity_ratio)


def taylor_number(density, gap, inner_radius, speed, dynamic_viscosity):
    """Ta = (rho g (r_in omega) / mu) sqrt(g / r_in) [-], annulus with rotating inner wall.

    Table 4, row 2 (ref. [43]): ``gap`` g the radial gap, ``inner_radius`` r_in, ``speed`` omega.
    """
    g = _positive("gap", gap)
    r = _positive("inner_radius", inner_radius)
    return density * g * r * abs(speed) / dynamic_viscosity * (g / r) ** 0.5


#: Taylor-number limits of the three branches of Table 4, row 2.
TAYLOR_LAMINAR, TAYLOR_VORTEX = 41.0, 100.0


def nusselt_rotating_annulus(taylor, prandtl):
    """Nu of the lubricant in an annulus whose inner wall rotates (Table 4, row 2, ref. [43]).

    Nu = 2 (Ta < 41); 0.167 Ta^0.69 Pr^0.4 (41 <= Ta <= 100); 0.401 Ta^0.5 Pr^0.4 (Ta > 100),
    Ta from :func:`taylor_number` (the bracket printed in Table 4 is Ta itself). We use L = g (wall
    to mid-gap node), so the laminar Nu = 2 is exactly conduction across half the gap. The two upper
    branches meet at Ta = 100 (4.01 vs 4.01 Pr^0.4); at Ta = 41 the printed branches jump from 2 to
    2.16 Pr^0.4 (1.87 for air, ~24 for oil): kept as printed.
    """
    ta = _non_negative("taylor", taylor)
    pr = _positive("prandtl", prandtl)
    return _where(
        ta < TAYLOR_LAMINAR,
        2.0,
        _where(ta <= TAYLOR_VORTEX, 0.167 * ta**0.69 * pr**0.4, 0.401 * ta**0.5 * pr**0.4),
    )


def rotating_disk_reynolds(speed, radius, kinematic_viscosity):
    """Re = omega r^2 / nu of a rotating shaft end of radius r (Table 4, row 3)."""
    return abs(speed) * _positive("radius", radius) ** 2 / _positive(
        "kinematic_viscosity", kinematic_viscosity
    )


#: Reynolds-number limits of the laminar and turbulent branches of Table 4, row 3.
SHAFT_END_RE_LAMINAR, SHAFT_END_RE_TURBULENT = 2.5e5, 3.2e5


def nusselt_shaft_end(reynolds, prandtl):
    """Nu of a rotating shaft end (Table 4, row 3, ref. [44]), L = shaft radius r.

    Nu = 0.4 Re^0.5 Pr^(1/3) for Re <= 2.5e5, Nu = 0.238 Re^0.8 Pr^0.6 for Re >= 3.2e5, Re from
    :func:`rotating_disk_reynolds`. Table 4 leaves 2.5e5 < Re < 3.2e5 undefined: we interpolate
    log Nu linearly in log Re between the two branch end values, so Nu is continuous and increasing.
    (As printed the turbulent branch is ~27x the laminar one at the transition for air; a machine
    spindle of r < 0.1 m stays laminar below ~7000 rpm, so the default unit never reaches it.)
    """
    re = _non_negative("reynolds", reynolds)
    pr = _positive("prandtl", prandtl)
    re1, re2 = SHAFT_END_RE_LAMINAR, SHAFT_END_RE_TURBULENT
    nu1 = 0.4 * re1**0.5 * pr ** (1.0 / 3.0)  # laminar branch at its end
    nu2 = 0.238 * re2**0.8 * pr**0.6  # turbulent branch at its start
    # log-log line through (re1, nu1), (re2, nu2): Nu = nu1 (Re/re1)^m
    m = _log(nu2 / nu1) / math.log(re2 / re1)
    return _where(
        re <= re1,
        0.4 * re**0.5 * pr ** (1.0 / 3.0),
        _where(re >= re2, 0.238 * re**0.8 * pr**0.6, nu1 * (re / re1) ** m),
    )


def rayleigh_number(temperature_difference, length, film: FluidProperties, film_temperature):
    """Ra = g beta |dT| L^3 / (nu alpha), beta = 1/T_film (ideal gas)."""
    dt = abs(temperature_difference)
    return (
        GRAVITY / film_temperature * dt * _positive("length", length) ** 3
        / (film.kinematic_viscosity * film.diffusivity)
    )


def nusselt_vertical_plate(rayleigh, prandtl):
    """Free convection from a vertical face (paper Table 4, row 4, corrected).

    Nu = {0.825 + 0.387 Ra^(1/6) / [1 + (0.492/Pr)^(9/16)]^(8/27)}^2,
    L = height of the face. Paper Table 4, row 4 ("housing end face and ambient air", ref. [45]):
    the paper prints Re^(1/6) and no square; the formula is Churchill & Chu (1975), Int. J. Heat
    Mass Transfer 18, 1323, whose argument is Ra and whose bracket is squared (without the square,
    h of a 0.2 m face at 20 K excess would be ~0.8 W/(m^2 K), a sixth of the measured free
    convection value).
    """
    ra = _non_negative("rayleigh", rayleigh)
    pr = _positive("prandtl", prandtl)
    return (0.825 + 0.387 * ra ** (1 / 6) / (1.0 + (0.492 / pr) ** (9 / 16)) ** (8 / 27)) ** 2


def nusselt_horizontal_cylinder(rayleigh, prandtl):
    """Free convection from a horizontal cylinder, L = diameter (Churchill & Chu 1975, Int. J. Heat
    Mass Transfer 18, 1049): Nu = {0.60 + 0.387 Ra^(1/6) / [1 + (0.559/Pr)^(9/16)]^(8/27)}^2.

    Not in the paper's Table 4, which lists only the housing end face; used for the lateral
    surface of the housing and, combined with forced convection, for exposed shaft surfaces.
    """
    ra = _non_negative("rayleigh", rayleigh)
    pr = _positive("prandtl", prandtl)
    return (0.60 + 0.387 * ra ** (1 / 6) / (1.0 + (0.559 / pr) ** (9 / 16)) ** (8 / 27)) ** 2


def mixed_convection_nusselt(nu_forced, nu_natural):
    """Nu = (Nu_F^3 + Nu_N^3)^(1/3): Churchill's (1977) rule for assisting mixed convection."""
    return (nu_forced**3 + nu_natural**3) ** (1.0 / 3.0)


def radiation_coefficient(emissivity, surface_temperature, ambient_temperature):
    """Linearised grey-body radiation to large surroundings, h_r = eps sigma (Ts^2+Ta^2)(Ts+Ta)."""
    ts, ta = surface_temperature, ambient_temperature
    return emissivity * STEFAN_BOLTZMANN * (ts**2 + ta**2) * (ts + ta)
