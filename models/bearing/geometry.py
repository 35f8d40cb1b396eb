"""Bearing geometry and what is fixed before any solve: the errors of the bearing model, the
:class:`BearingGeometry` of one bearing and the shipped :data:`BEARINGS`, the ISO 76 static load
rating, the thermal :class:`Expansions` (paper Eq. 3, 4) and the centrifugal growth of the inner ring
seat (paper Eq. 5). Conventions: see :mod:`spindlecosim.models.bearing`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..materials import BALL_TABLE5, RING_STEEL, Material
from . import contact as hertz

DEG = math.pi / 180.0


class BearingConvergenceError(RuntimeError):
    """The quasi-static solve did not converge; ``result`` holds the state reached."""

    def __init__(self, message, result=None):
        super().__init__(message)
        self.result = result


def _range_error(owner: str, name: str, value, allowed: str, unit: str = "") -> ValueError:
    return ValueError(f"{owner}: {name} = {value!r}{' ' + unit if unit else ''} is out of range: allowed {allowed}")


# --------------------------------------------------------------------------------------------------
# Geometry
# --------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class BearingGeometry:
    """One angular-contact ball bearing (SI: metres, radians, newtons).

    ``bore`` d, ``outer_diameter`` D_out, ``width``, ``pitch_diameter`` dm, ``ball_diameter`` D,
    ``n_balls`` Z, groove curvature coefficients ``fi``, ``fo`` (groove radius / D), free contact
    angle ``contact_angle`` alpha0, ball and ring materials, ``static_load_rating`` C0 (None: use
    :func:`static_load_rating_iso76`).
    """

    name: str
    bore: float
    outer_diameter: float
    width: float
    pitch_diameter: float
    ball_diameter: float
    n_balls: int
    fi: float
    fo: float
    contact_angle: float
    ball_material: Material = BALL_TABLE5
    ring_material: Material = RING_STEEL
    static_load_rating: float | None = None

    def __post_init__(self):
        own = f"BearingGeometry {self.name!r}"
        for nm in ("bore", "outer_diameter", "width", "pitch_diameter", "ball_diameter", "fi", "fo",
                   "contact_angle"):
            v = getattr(self, nm)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"{own}: {nm} = {v!r} must be a finite number")
        if not self.bore > 0:
            raise _range_error(own, "bore", self.bore, "(0, inf)", "m")
        if not self.outer_diameter > self.bore:
            raise _range_error(own, "outer_diameter", self.outer_diameter, f"({self.bore}, inf) (> bore)", "m")
        if not self.width > 0:
            raise _range_error(own, "width", self.width, "(0, inf)", "m")
        if not self.bore < self.pitch_diameter < self.outer_diameter:
            raise _range_error(own, "pitch_diameter", self.pitch_diameter,
                               f"({self.bore}, {self.outer_diameter}) (between bore and outer diameter)", "m")
        section = 0.5 * (self.outer_diameter - self.bore)
        if not 0 < self.ball_diameter < section:
            raise _range_error(own, "ball_diameter", self.ball_diameter, f"(0, {section:g}) (radial section)", "m")
        if isinstance(self.n_balls, bool) or not isinstance(self.n_balls, int) or self.n_balls < 3:
            raise _range_error(own, "n_balls", self.n_balls, "integers >= 3")
        z_max = int(math.pi / math.asin(min(1.0, self.ball_diameter / self.pitch_diameter)))
        if self.n_balls > z_max:
            raise _range_error(own, "n_balls", self.n_balls,
                               f"[3, {z_max}] (balls of {self.ball_diameter} m must fit on the pitch circle)")
        for nm in ("fi", "fo"):
            v = getattr(self, nm)
            if not 0.5 < v <= 0.6:
                raise _range_error(own, nm, v, "(0.5, 0.6] (groove radius / ball diameter)")
        if not 0.0 <= self.contact_angle < 60 * DEG:
            raise _range_error(own, "contact_angle", self.contact_angle, "[0, 1.047) rad (0 to 60 deg)", "rad")
        if self.static_load_rating is not None and not self.static_load_rating > 0:
            raise _range_error(own, "static_load_rating", self.static_load_rating, "(0, inf) or None", "N")

    @property
    def total_curvature(self) -> float:
        """B = fi + fo - 1 [-]; B D is the unloaded distance of the groove curvature centres."""
        return self.fi + self.fo - 1.0

    @property
    def inner_groove_radius_locus(self) -> float:
        """R_i = dm/2 + (fi - 0.5) D cos a0 [m], radius of the inner groove curvature centres."""
        return 0.5 * self.pitch_diameter + (self.fi - 0.5) * self.ball_diameter * math.cos(self.contact_angle)

    @property
    def ball_mass(self) -> float:
        """m = rho pi D^3 / 6 [kg]."""
        return self.ball_material.density * math.pi * self.ball_diameter ** 3 / 6.0

    @property
    def ball_inertia(self) -> float:
        """J = m D^2 / 10 [kg m^2] (solid sphere)."""
        return self.ball_mass * self.ball_diameter ** 2 / 10.0

    def effective_modulus(self) -> float:
        """E' of ball against ring [Pa]."""
        b, r = self.ball_material, self.ring_material
        return hertz.effective_modulus(b.youngs_modulus, b.poisson_ratio, r.youngs_modulus, r.poisson_ratio)


#: Shipped bearings. Sources next to each number; "assumed" says why.
BEARINGS: dict[str, BearingGeometry] = {
    "7013C": BearingGeometry(
        name="7013C",
        bore=65e-3,                # paper Table 5 (bearing inner diameter 65 mm)
        outer_diameter=100e-3,     # paper Table 5 (bearing outer diameter 100 mm)
        width=18e-3,               # ISO 15 dimension series 10 (70xx): 65 x 100 x 18 mm
        pitch_diameter=82.5e-3,    # assumed: mean of bore and outer diameter (paper gives no dm)
        ball_diameter=11.5e-3,     # paper Table 5 (ball diameter 11.5 mm)
        n_balls=19,                # paper Table 5 (number of balls 19)
        fi=0.523, fo=0.523,        # paper Table 5 "relative radius of curvature 0.523", both grooves
        contact_angle=15 * DEG,    # paper Table 5 (initial contact angle 15 deg); "C" = 15 deg
        ball_material=BALL_TABLE5,  # paper Table 5 ball: E 320 GPa, nu 0.26, rho 7850
        ring_material=RING_STEEL,   # paper Table 5 rings: E 207 GPa, nu 0.3, rho 7810
    ),
    "7014C": BearingGeometry(
        name="7014C",
        bore=70e-3,                # ISO 15 series 10: 70 x 110 x 20 mm
        outer_diameter=110e-3,     # ISO 15 series 10
        width=20e-3,               # ISO 15 series 10
        pitch_diameter=90e-3,      # assumed: mean of bore and outer diameter
        ball_diameter=12.7e-3,     # assumed: 7013C ball / radial section (11.5/17.5) x 20 mm = 13.1 mm,
                                   # rounded to the standard 1/2 in grade ball
        n_balls=19,                # assumed: 7013C pitch-circle fill Z D/(pi dm) = 0.843 -> 18.8 -> 19
        fi=0.523, fo=0.523,        # assumed: same maker and series as the paper's 7013C
        contact_angle=15 * DEG,    # "C" suffix = 15 deg (catalogue convention)
        ball_material=BALL_TABLE5,  # assumed: the paper's Table 5 ball material for all its bearings
        ring_material=RING_STEEL,
    ),
    "7016C": BearingGeometry(
        name="7016C",
        bore=80e-3,                # ISO 15 series 10: 80 x 125 x 22 mm
        outer_diameter=125e-3,     # ISO 15 series 10
        width=22e-3,               # ISO 15 series 10
        pitch_diameter=102.5e-3,   # assumed: mean of bore and outer diameter
        ball_diameter=14.288e-3,   # assumed: (11.5/17.5) x 22.5 mm = 14.8 mm, rounded down to the
                                   # standard 9/16 in ball
        n_balls=19,                # assumed: fill 0.843 of the pitch circle -> 19.0
        fi=0.523, fo=0.523,        # assumed: as 7013C
        contact_angle=15 * DEG,    # "C" suffix = 15 deg
        ball_material=BALL_TABLE5,
        ring_material=RING_STEEL,
    ),
}


def bearing_by_name(name: str) -> BearingGeometry:
    """A shipped bearing of :data:`BEARINGS`; any other bearing: build a :class:`BearingGeometry`."""
    try:
        return BEARINGS[name]
    except KeyError:
        raise ValueError(
            f"unknown bearing {name!r}; shipped: {', '.join(sorted(BEARINGS))} "
            f"(give any other bearing as a BearingGeometry)"
        ) from None


_ISO76_Y0 = ((15.0, 0.46), (20.0, 0.42), (25.0, 0.38), (30.0, 0.33), (35.0, 0.29), (40.0, 0.26), (45.0, 0.22))


def static_axial_factor_y0(contact_angle: float) -> float:
    """Y0 of ISO 76 for single-row angular-contact ball bearings (X0 = 0.5), interpolated in alpha0."""
    a = np.clip(contact_angle / DEG, 15.0, 45.0)
    xs, ys = zip(*_ISO76_Y0)
    return float(np.interp(a, xs, ys))


@functools.lru_cache(maxsize=64)
def static_load_rating_iso76(geometry: BearingGeometry) -> float:
    """C0 [N] by the ISO 76 definition: the radial load giving 4200 MPa at the centre of the most
    loaded contact, with Q_max = 5 C0 / (Z cos a0) (Stribeck) and all-steel moduli (E = 207 GPa,
    nu = 0.3) as the standard assumes, evaluated for this geometry's grooves with :mod:`.contact`."""
    g = geometry
    e_eff = hertz.effective_modulus(207e9, 0.3, 207e9, 0.3)
    q_max = np.inf
    for race, f in (("inner", g.fi), ("outer", g.fo)):
        c = hertz.ball_raceway_contact(g.ball_diameter, g.pitch_diameter, f, g.contact_angle, e_eff, race)
        # p = 3Q/(2 pi a b) and a b ~ Q^(2/3): p = p1 Q^(1/3)
        p1 = float(c.max_pressure(1.0))
        q_max = min(q_max, (4200e6 / p1) ** 3)
    return q_max * g.n_balls * math.cos(g.contact_angle) / 5.0


def static_load_rating(geometry: BearingGeometry) -> float:
    """C0 [N]: the catalogue value if the geometry has one, else :func:`static_load_rating_iso76`."""
    if geometry.static_load_rating is not None:
        return geometry.static_load_rating
    return static_load_rating_iso76(geometry)


# --------------------------------------------------------------------------------------------------
# Operating inputs: thermal expansions (paper Eq. 3, 4), centrifugal growth (Eq. 5)
# --------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Expansions:
    """Thermal expansions [m] as they enter paper Eq. 3 and 4: ``ball`` = eps_b, growth of the ball
    radius; ``inner_ring`` = eps_ir and ``outer_ring`` = eps_or, radial growth of the raceways."""

    ball: float = 0.0
    inner_ring: float = 0.0
    outer_ring: float = 0.0

    def __post_init__(self):
        for nm in ("ball", "inner_ring", "outer_ring"):
            v = getattr(self, nm)
            if not math.isfinite(v) or abs(v) > 1e-3:
                raise _range_error("Expansions", nm, v, "[-1e-3, 1e-3] m (thermal growth, finite)", "m")


NO_EXPANSION = Expansions()


def centrifugal_expansion(speed: float, pitch_diameter: float, shaft_bore: float, material: Material) -> float:
    """u_cent = rho omega^2 dm [D_i^2 (3 + nu) + dm^2 (1 - nu)] / (32 E) [m] (paper Eq. 5): radial
    growth at radius dm/2 of a spinning disk of bore D_i."""
    return (material.density * speed * speed * pitch_diameter
            * (shaft_bore ** 2 * (3.0 + material.poisson_ratio) + pitch_diameter ** 2 * (1.0 - material.poisson_ratio))
            / (32.0 * material.youngs_modulus))
