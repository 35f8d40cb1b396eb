"""Geometry, materials and heat inputs of the spindle-bearing unit's thermal network
(paper section 2.2.3; shaft of Table 1, bearings and materials of Table 5).

SI units (lengths in m, angles in rad, heat in W, temperatures in K). :func:`default_thermal_unit`
is the paper's spindle with the source of every number; :class:`ThermalInputs` is the operating
point the network of :mod:`.unit` is evaluated at.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..lubricant import LUBRICANTS, Lubricant
from ..materials import BALL_TABLE5, HOUSING_IRON, RING_STEEL, SPINDLE_STEEL, Material
from . import heat_transfer as ht
from .heat_transfer import ZERO_CELSIUS
from .network import _require


# ============================================================================================
# Geometry and parameters
# ============================================================================================


@dataclass(frozen=True)
class BearingThermalGeometry:
    """Angular contact ball bearing as the thermal network needs it (lengths in m, angle in rad).

    ``groove_curvature`` f = r/D is used only for the nominal Hertz contact semi-axes.
    """

    name: str
    bore: float
    outer_diameter: float
    pitch_diameter: float
    ball_diameter: float
    ball_count: int
    width: float
    contact_angle: float
    groove_curvature: float = 0.523

    def __post_init__(self):
        n = f"bearing {self.name!r}"
        for f in ("bore", "outer_diameter", "pitch_diameter", "ball_diameter", "width"):
            v = getattr(self, f)
            _require(math.isfinite(v) and v > 0, f"{n}: {f}", v, "> 0 m")
        _require(
            isinstance(self.ball_count, (int, np.integer)) and self.ball_count >= 3,
            f"{n}: ball_count", self.ball_count, "integer >= 3",
        )
        _require(0 <= self.contact_angle < math.pi / 2, f"{n}: contact_angle", self.contact_angle,
                 "[0, pi/2) rad")
        _require(0.5 < self.groove_curvature < 1.0, f"{n}: groove_curvature",
                 self.groove_curvature, "(0.5, 1)")
        dri, dro = self.inner_raceway_diameter, self.outer_raceway_diameter
        _require(self.bore < dri, f"{n}: bore", self.bore,
                 f"< inner raceway diameter d_m - D cos(alpha) = {dri:.4g} m")
        _require(dro < self.outer_diameter, f"{n}: outer_diameter", self.outer_diameter,
                 f"> outer raceway diameter d_m + D cos(alpha) = {dro:.4g} m")

    @property
    def gamma(self) -> float:
        """gamma = D cos(alpha) / d_m."""
        return self.ball_diameter * math.cos(self.contact_angle) / self.pitch_diameter

    @property
    def inner_raceway_diameter(self) -> float:
        """d_m - D cos(alpha): contact diameter of the inner raceway [m]."""
        return self.pitch_diameter - self.ball_diameter * math.cos(self.contact_angle)

    @property
    def outer_raceway_diameter(self) -> float:
        """d_m + D cos(alpha): contact diameter of the outer raceway [m]."""
        return self.pitch_diameter + self.ball_diameter * math.cos(self.contact_angle)


def nominal_contact_semi_axes(
    bearing: BearingThermalGeometry, ball_load: float, ring: Material, ball: Material
) -> tuple[float, float, float, float]:
    """Hertz semi-axes (a_i, b_i, a_o, b_o) [m] for a ball load Q [N] on both raceways.

    Brewe & Hamrock (1977) approximations (as Harris & Kotzalas print them):
    k = 1.0339 (Ry/Rx)^0.636, E_ell = 1.0003 + 0.5968 Rx/Ry, a = (6 k^2 E_ell Q R'/(pi E'))^(1/3),
    b = (6 E_ell Q R'/(pi k E'))^(1/3); a across the rolling direction. For the network's default
    only: the bearing model passes the actual semi-axes through :class:`BearingSetHeat`. (Same
    numbers as the default path of ``models/bearing/contact.py``, checked to 6 digits for both default bearings.)
    """
    _require(ball_load > 0, "ball_load", ball_load, "> 0 N")
    e_eff = 2.0 / ((1 - ring.poisson_ratio**2) / ring.youngs_modulus
                   + (1 - ball.poisson_ratio**2) / ball.youngs_modulus)
    d, f, g = bearing.ball_diameter, bearing.groove_curvature, bearing.gamma
    out = []
    for sign in (-1.0, 1.0):  # inner (1 - gamma), outer (1 + gamma)
        inv_rx = 2.0 / d / (1.0 + sign * g)
        inv_ry = 2.0 / d * (2.0 * f - 1.0) / (2.0 * f)
        r_eff = 1.0 / (inv_rx + inv_ry)
        ratio = inv_rx / inv_ry  # Ry / Rx
        k = 1.0339 * ratio**0.636
        ell = 1.0003 + 0.5968 / ratio
        a = (6.0 * k**2 * ell * ball_load * r_eff / (math.pi * e_eff)) ** (1.0 / 3.0)
        b = (6.0 * ell * ball_load * r_eff / (math.pi * k * e_eff)) ** (1.0 / 3.0)
        out += [a, b]
    return tuple(out)


@dataclass(frozen=True)
class BearingSetThermal:
    """A set of ``count`` identical bearings in tandem centred at axial position ``position`` [m].

    ``semi_axes`` = (a_i, b_i, a_o, b_o) [m], nominal Hertz semi-axes used when the heat inputs do
    not carry the bearing model's own.
    """

    bearing: BearingThermalGeometry
    count: int
    position: float
    semi_axes: tuple[float, float, float, float]

    def __post_init__(self):
        _require(isinstance(self.count, (int, np.integer)) and self.count >= 1,
                 f"{self.bearing.name} set: count", self.count, "integer >= 1")
        _require(len(self.semi_axes) == 4 and all(s > 0 for s in self.semi_axes),
                 f"{self.bearing.name} set: semi_axes", self.semi_axes, "four values > 0 m")

    @property
    def width(self) -> float:
        return self.count * self.bearing.width

    @property
    def start(self) -> float:
        return self.position - 0.5 * self.width

    @property
    def end(self) -> float:
        return self.position + 0.5 * self.width


@dataclass(frozen=True)
class ThermalUnitGeometry:
    """Spindle-bearing unit: shaft profile, two bearing sets, housing, materials, lubricant.

    ``shaft_segments``: ((length, d_in, d_out), ...) [m] from x = 0 (paper Table 1 layout).
    The housing is a tube of outer diameter ``housing_outer_diameter`` from ``housing_start`` to
    ``housing_end``; its bore is each set's bearing outer diameter over that set's zone and
    ``housing_span_bore`` between the sets. ``lubricant_fill`` is the lubricant's share of the
    bearing free volume (capacity of the lubricant node); ``lubricant_flow_capacity_rate``
    [W/K] = m_dot c_p of a circulating lubricant leaving at the lubricant-node temperature (0 for
    grease); ``housing_emissivity`` adds linearised radiation from the housing (0 = off, as in the
    paper). ``reference_temperature`` [K] is the assembly temperature of the expansions.
    """

    front: BearingSetThermal
    rear: BearingSetThermal
    shaft_segments: tuple[tuple[float, float, float], ...]
    housing_outer_diameter: float
    housing_start: float
    housing_end: float
    housing_span_bore: float
    shaft_material: Material = SPINDLE_STEEL
    ring_material: Material = RING_STEEL
    ball_material: Material = BALL_TABLE5
    housing_material: Material = HOUSING_IRON
    lubricant: Lubricant = field(default_factory=lambda: LUBRICANTS["ISO_VG32"])
    lubricant_fill: float = 0.3
    lubricant_flow_capacity_rate: float = 0.0
    housing_emissivity: float = 0.0
    reference_temperature: float = ZERO_CELSIUS + 25.0

    def __post_init__(self):
        segs = np.asarray(self.shaft_segments, dtype=float)
        _require(segs.ndim == 2 and segs.shape[1] == 3 and len(segs) >= 1, "shaft_segments",
                 self.shaft_segments, "sequence of (length, d_in, d_out)")
        _require(bool(np.all(segs[:, 0] > 0)), "shaft segment length", segs[:, 0].tolist(), "> 0 m")
        _require(bool(np.all((segs[:, 1] >= 0) & (segs[:, 2] > segs[:, 1]))),
                 "shaft segment diameters", segs[:, 1:].tolist(), "0 <= d_in < d_out")
        length = float(segs[:, 0].sum())
        f, r = self.front, self.rear
        _require(0 < f.start and f.end < r.start and r.end < length, "bearing set positions",
                 (f.position, r.position),
                 f"front then rear set, not overlapping, inside the shaft (0, {length:.4g}) m")
        _require(self.housing_start <= f.start and self.housing_start > 0, "housing_start",
                 self.housing_start, f"(0, front set start {f.start:.4g}] m")
        _require(r.end <= self.housing_end < length, "housing_end", self.housing_end,
                 f"[rear set end {r.end:.4g}, shaft length {length:.4g}) m")
        for s, name in ((f, "front"), (r, "rear")):
            lo, hi = _segment_range(segs, s.start, s.end)
            seat = segs[lo:hi, 2]
            _require(bool(np.allclose(seat, s.bearing.bore, rtol=0, atol=1e-6)),
                     f"{name} set: shaft diameter under the set", seat.tolist(),
                     f"equal to the bearing bore {s.bearing.bore:.4g} m")
        max_od = max(f.bearing.outer_diameter, r.bearing.outer_diameter)
        _require(self.housing_outer_diameter > max_od, "housing_outer_diameter",
                 self.housing_outer_diameter, f"> largest bearing outer diameter {max_od:.4g} m")
        lo, hi = _segment_range(segs, f.end, r.start)
        span_od = float(segs[lo:hi, 2].max())
        _require(span_od < self.housing_span_bore < self.housing_outer_diameter,
                 "housing_span_bore", self.housing_span_bore,
                 f"({span_od:.4g} m shaft diameter in the span, housing OD)")
        _require(0 < self.lubricant_fill <= 1, "lubricant_fill", self.lubricant_fill, "(0, 1]")
        _require(self.lubricant_flow_capacity_rate >= 0, "lubricant_flow_capacity_rate",
                 self.lubricant_flow_capacity_rate, ">= 0 W/K")
        _require(0 <= self.housing_emissivity <= 1, "housing_emissivity", self.housing_emissivity,
                 "[0, 1]")
        _require(ht.AIR_T_MIN <= self.reference_temperature <= ht.AIR_T_MAX,
                 "reference_temperature", self.reference_temperature,
                 f"[{ht.AIR_T_MIN:.0f}, {ht.AIR_T_MAX:.0f}] K")

    @property
    def shaft_length(self) -> float:
        return float(sum(s[0] for s in self.shaft_segments))


def _segment_range(segs: np.ndarray, x0: float, x1: float) -> tuple[int, int]:
    """Indices [lo, hi) of the shaft segments overlapping (x0, x1)."""
    edges = np.concatenate([[0.0], np.cumsum(segs[:, 0])])
    lo = int(np.searchsorted(edges, x0, side="right") - 1)
    hi = int(np.searchsorted(edges, x1, side="left"))
    return max(lo, 0), min(hi, len(segs))


def default_thermal_unit() -> ThermalUnitGeometry:
    """The paper's spindle: front 2 x 7016C on the 80 mm seat, rear 3 x 7013C on the 65 mm seat.

    Sources of every number:
    * shaft: the 13 elements of paper Table 1 (length, inner/outer diameter), x = 0 at element 1.
    * 7013C: paper Table 5 (65/100 mm, 19 balls of 11.5 mm, 15 deg, f = 0.523); width 18 mm from
      the NSK catalogue; pitch diameter (65 + 100)/2 (assumed: the catalogue gives none). The
      paper's text names 7014C for the rear set, but its Table 5, its experiment (rear bearing NSK 7013C)
      and the 65 mm seat of Table 1 all say 7013C.
    * 7016C: 80/125/22 mm (NSK catalogue); 16 balls of 14.288 mm (9/16 in) (assumed: typical
      internal design of this size, not published); pitch (80 + 125)/2; 15 deg ("C"); f = 0.523 as
      Table 5 (assumed: same series).
    * positions: each set starts at a Table 1 node and extends rearward on its seat: front pair
      x = 180...224 mm (first 80 mm element), rear triple x = 550...604 mm (65 mm elements); the
      centre distance 375 mm is the paper's "about 370 mm".
    * housing: 200 mm outer diameter (assumed: a cast-iron headstock wall of ~37 mm round the
      125 mm front bearing seat); from x = 160 to 624 mm, i.e. 20 mm end covers beyond each set
      (assumed); span bore 125 mm (assumed: bored through from the front seat).
    * nominal contact semi-axes: Hertz at a ball load from a 500 N axial preload per set (the
      preload of the paper's Figs. 12 and 14) shared by the bearings of the set,
      Q = F / (n Z sin alpha).
    * lubricant ISO VG32 (lubricant.py default); lubricant fill 30 % of the free volume (assumed:
      usual spindle grease fill of 20-35 %); no circulating oil; no radiation (paper has none);
      reference (assembly) temperature 25 degC (the paper's laboratory, 24-26 degC).
    * materials: shaft SPINDLE_STEEL, rings RING_STEEL, balls BALL_TABLE5, housing HOUSING_IRON
      (materials.py, paper Table 5).
    """
    mm = 1e-3
    alpha = math.radians(15.0)
    b7016 = BearingThermalGeometry("7016C", 80 * mm, 125 * mm, 102.5 * mm, 14.288 * mm, 16,
                                   22 * mm, alpha, 0.523)
    b7013 = BearingThermalGeometry("7013C", 65 * mm, 100 * mm, 82.5 * mm, 11.5 * mm, 19,
                                   18 * mm, alpha, 0.523)
    preload = 500.0

    def make_set(b, n, x_start):
        q = preload / (n * b.ball_count * math.sin(b.contact_angle))
        axes = nominal_contact_semi_axes(b, q, RING_STEEL, BALL_TABLE5)
        return BearingSetThermal(b, n, x_start + 0.5 * n * b.width, axes)

    table1 = (
        (50, 50, 150), (30, 40, 120), (40, 40, 130), (60, 40, 100), (110, 50, 80), (120, 50, 80),
        (100, 50, 80), (40, 40, 65), (40, 40, 65), (40, 40, 65), (40, 40, 65), (60, 40, 65),
        (50, 40, 65),
    )
    return ThermalUnitGeometry(
        front=make_set(b7016, 2, 180 * mm),
        rear=make_set(b7013, 3, 550 * mm),
        shaft_segments=tuple((l * mm, di * mm, do * mm) for l, di, do in table1),
        housing_outer_diameter=200 * mm,
        housing_start=160 * mm,
        housing_end=624 * mm,
        housing_span_bore=125 * mm,
    )


# ============================================================================================
# Inputs
# ============================================================================================


@dataclass(frozen=True)
class BearingSetHeat:
    """Heat generated in one bearing set [W] (whole set, all its bearings).

    ``inner_contact`` (P_i of Eq. 8) and ``spin`` (P_s of Eq. 9) both enter the inner-contact node
    (spin friction acts at the ball-inner raceway contact under outer-raceway control);
    ``outer_contact`` (P_o of Eq. 8) enters the outer-contact node. ``semi_axes`` = (a_i, b_i,
    a_o, b_o) [m] from the bearing model, or None to use the set's nominal ones.
    """

    inner_contact: float = 0.0
    outer_contact: float = 0.0
    spin: float = 0.0
    semi_axes: tuple[float, float, float, float] | None = None

    def __post_init__(self):
        for f in ("inner_contact", "outer_contact", "spin"):
            v = getattr(self, f)
            _require(math.isfinite(v) and v >= 0, f"heat {f}", v, ">= 0 W (finite)")
        if self.semi_axes is not None:
            _require(len(self.semi_axes) == 4 and all(math.isfinite(s) and s > 0
                                                      for s in self.semi_axes),
                     "semi_axes", self.semi_axes, "four values > 0 m")

    @property
    def total(self) -> float:
        return self.inner_contact + self.outer_contact + self.spin

    @classmethod
    def from_total(cls, total: float, bearing: BearingThermalGeometry, spin_fraction: float = 0.1):
        """Split a total loss [W]: ``spin_fraction`` as spin heat, the rest by Eq. 8,
        P_i / P_o = d_o / d_i (raceway contact diameters). For warm-up studies without the
        bearing model; spin_fraction = 0.1 is assumed."""
        _require(math.isfinite(total) and total >= 0, "total heat", total, ">= 0 W")
        _require(0 <= spin_fraction <= 1, "spin_fraction", spin_fraction, "[0, 1]")
        di, do = bearing.inner_raceway_diameter, bearing.outer_raceway_diameter
        rest = total * (1.0 - spin_fraction)
        return cls(inner_contact=rest * do / (di + do), outer_contact=rest * di / (di + do),
                   spin=total * spin_fraction)


@dataclass(frozen=True)
class ThermalInputs:
    """Operating point over a step: heat per set, shaft speed [rad/s] (>= 0), ambient [K]."""

    front: BearingSetHeat
    rear: BearingSetHeat
    speed: float
    ambient_temperature: float

    def __post_init__(self):
        _require(math.isfinite(self.speed) and self.speed >= 0, "speed", self.speed,
                 ">= 0 rad/s (give the magnitude)")
        _require(ht.AIR_T_MIN <= self.ambient_temperature <= ht.AIR_T_MAX, "ambient_temperature",
                 self.ambient_temperature, f"[{ht.AIR_T_MIN:.0f}, {ht.AIR_T_MAX:.0f}] K")
