"""The spindle-bearing unit's thermal network (paper section 2.2.3, Fig. 4 and 5, Tables 2-4).

:class:`SpindleThermalNetwork` is the generic :class:`.network.ThermalNetwork` of a
:class:`.unit_geometry.ThermalUnitGeometry`: capacities from the geometry, constant conductances
(conduction, fits) evaluated once, and the speed- and temperature-dependent ones (Hertz contacts,
lubricant and air convection, from :mod:`.heat_transfer`) re-evaluated at every Picard iterate.

Node list (20 nodes + ambient). For each bearing set P in (front, rear)::

    P.shaft          shaft under the set (seat zone)
    P.inner_ring     inner rings of the set, lumped
    P.inner_contact  ball-inner raceway contacts (massless; inner-contact and spin heat enter here)
    P.ball           the balls of the set
    P.outer_contact  ball-outer raceway contacts (massless; outer-contact heat enters here)
    P.outer_ring     outer rings of the set
    P.housing        housing zone around the set (incl. its end cover)
    P.lubricant      lubricant/air in the free space of the bearings

and, shared: ``shaft_front_end`` and ``shaft_rear_end`` (shaft overhangs, exposed to air),
``shaft_mid`` and ``housing_mid`` (the span between the sets). These are the paper's 9 nodes per
cross-section (its Fig. 4: shaft, inner ring, inner contact, ball, outer contact, outer ring,
housing, lubricant, ambient), plus axial conduction along shaft and housing joining the sets.
"""

from __future__ import annotations

import math

import numpy as np

from . import heat_transfer as ht
from .expansion import ThermalExpansion
from .heat_transfer import ZERO_CELSIUS
from .network import AMBIENT, ThermalNetwork, _require
from .unit_geometry import ThermalInputs, ThermalUnitGeometry, _segment_range, default_thermal_unit

SET_NAMES = ("front", "rear")
SET_NODES = (
    "shaft", "inner_ring", "inner_contact", "ball", "outer_contact", "outer_ring", "housing",
    "lubricant",
)


# ============================================================================================
# Spindle-bearing unit network
# ============================================================================================


def _piecewise_resistance(breaks: np.ndarray, areas: np.ndarray, k: float, x0: float, x1: float):
    """Axial conduction sum over pieces of overlap / (k A) between x0 < x1 (Table 2 slabs)."""
    lo, hi = breaks[:-1], breaks[1:]
    overlap = np.clip(np.minimum(hi, x1) - np.maximum(lo, x0), 0.0, None)
    return float(np.sum(overlap / (k * areas)))


def _overlaps(breaks: np.ndarray, x0: float, x1: float) -> np.ndarray:
    return np.clip(np.minimum(breaks[1:], x1) - np.maximum(breaks[:-1], x0), 0.0, None)


def _default_layout() -> dict[str, tuple[float, float]]:
    """Drawing positions: axial position left to right, radial layer bottom (shaft) to top."""
    dy = 1.7
    pos = {"shaft_front_end": (0.0, 0.0), "shaft_mid": (7.0, 0.0), "housing_mid": (7.0, 6 * dy),
           "shaft_rear_end": (14.0, 0.0)}
    for pname, x, side in (("front", 3.0, 1.0), ("rear", 11.0, -1.0)):
        for y, node in enumerate(SET_NODES[:-1]):
            pos[f"{pname}.{node}"] = (x, y * dy)
        pos[f"{pname}.lubricant"] = (x + side * 1.9, 3 * dy)
    return pos


class SpindleThermalNetwork(ThermalNetwork):
    """The network of a :class:`ThermalUnitGeometry` (node list in the module docstring)."""

    def __init__(self, geometry: ThermalUnitGeometry):
        self.geometry = geo = geometry
        segs = np.asarray(geo.shaft_segments, dtype=float)
        sb = np.concatenate([[0.0], np.cumsum(segs[:, 0])])  # shaft breaks
        s_area = math.pi / 4 * (segs[:, 2] ** 2 - segs[:, 1] ** 2)
        ks, kr, kb, kh = (geo.shaft_material.conductivity, geo.ring_material.conductivity,
                          geo.ball_material.conductivity, geo.housing_material.conductivity)
        rho_c = lambda m: m.density * m.specific_heat  # noqa: E731
        f, r = geo.front, geo.rear
        L = geo.shaft_length
        dh = geo.housing_outer_diameter
        h0, h1 = geo.housing_start, geo.housing_end

        # shaft zones and their capacities / centres
        zones = {"shaft_front_end": (0.0, f.start), "front.shaft": (f.start, f.end),
                 "shaft_mid": (f.end, r.start), "rear.shaft": (r.start, r.end),
                 "shaft_rear_end": (r.end, L)}
        cap: dict[str, float] = {}
        centre: dict[str, float] = {}
        for name, (x0, x1) in zones.items():
            cap[name] = float(np.sum(_overlaps(sb, x0, x1) * s_area)) * rho_c(geo.shaft_material)
            centre[name] = 0.5 * (x0 + x1)

        # housing zones: bore profile front OD | span bore | rear OD
        hb = np.array([h0, f.end, r.start, h1])
        h_bore = np.array([f.bearing.outer_diameter, geo.housing_span_bore,
                           r.bearing.outer_diameter])
        h_area = math.pi / 4 * (dh**2 - h_bore**2)
        h_zone = {"front.housing": 0, "housing_mid": 1, "rear.housing": 2}
        for name, z in h_zone.items():
            cap[name] = float(h_area[z] * (hb[z + 1] - hb[z])) * rho_c(geo.housing_material)
            centre[name] = 0.5 * (hb[z] + hb[z + 1])

        edges: list[tuple[str, str, str]] = []
        g_const: list[float] = []

        def add(a, b, name, g=np.nan):
            edges.append((a, b, name))
            g_const.append(g)
            return len(edges) - 1

        def add_r(a, b, name, resistance):
            return add(a, b, name, 1.0 / resistance)

        # axial conduction, shaft and housing (Table 2 slabs, integrated over the profile)
        chain = ["shaft_front_end", "front.shaft", "shaft_mid", "rear.shaft", "shaft_rear_end"]
        for a, b in zip(chain[:-1], chain[1:]):
            add_r(a, b, f"{a}-{b} (axial)",
                  _piecewise_resistance(sb, s_area, ks, centre[a], centre[b]))
        hchain = ["front.housing", "housing_mid", "rear.housing"]
        for a, b in zip(hchain[:-1], hchain[1:]):
            add_r(a, b, f"{a}-{b} (axial)",
                  _piecewise_resistance(hb, h_area, kh, centre[a], centre[b]))

        # per set
        self._sets = []
        for pname, s in (("front", f), ("rear", r)):
            bg = s.bearing
            n, z, w, d, dball = s.count, bg.ball_count, s.width, bg.bore, bg.ball_diameter
            dri, dro, do = bg.inner_raceway_diameter, bg.outer_raceway_diameter, bg.outer_diameter
            lo, hi = _segment_range(segs, s.start, s.end)
            d_sb = float(np.max(segs[lo:hi, 1]))
            d_sm, d_irm, d_orm = 0.5 * (d_sb + d), 0.5 * (d + dri), 0.5 * (dro + do)
            d_hm = 0.5 * (do + dh)
            p = lambda node: f"{pname}.{node}"  # noqa: E731
            v_ir = math.pi / 4 * (dri**2 - d**2) * w
            v_or = math.pi / 4 * (do**2 - dro**2) * w
            v_balls = n * z * math.pi / 6 * dball**3
            v_free = math.pi / 4 * (dro**2 - dri**2) * w - v_balls
            lub = geo.lubricant
            cap[p("inner_ring")] = v_ir * rho_c(geo.ring_material)
            cap[p("outer_ring")] = v_or * rho_c(geo.ring_material)
            cap[p("ball")] = v_balls * rho_c(geo.ball_material)
            cap[p("lubricant")] = (geo.lubricant_fill * v_free * lub.specific_heat
                                   * float(lub.density(ZERO_CELSIUS + 40.0)))
            cap[p("inner_contact")] = 0.0
            cap[p("outer_contact")] = 0.0

            nc = float(n * z)  # contacts in parallel per raceway
            # ball, contact to centre: Table 2 slab, Delta L = D/2 over the ball's cross-section
            # pi D^2 / 4 (assumed; the contact constriction itself is in the Hertz term)
            r_ball = float(ht.slab_resistance(dball / 2, kb, math.pi * dball**2 / 4))
            idx = {}
            # shaft - inner ring: shaft half shell + fit (Table 3, per bearing) + ring half shell
            add_r(p("shaft"), p("inner_ring"), f"{pname}: shaft-inner ring (fit)",
                  float(ht.cylinder_shell_resistance(d_sm, d, ks, w)
                        + ht.FIT_RESISTANCE_INNER_RING_SHAFT / n
                        + ht.cylinder_shell_resistance(d, d_irm, kr, w)))
            idx["ir_ic"] = add(p("inner_ring"), p("inner_contact"),
                               f"{pname}: inner ring-inner contact (Hertz)")
            idx["ic_b"] = add(p("inner_contact"), p("ball"), f"{pname}: inner contact-ball (Hertz)")
            idx["b_oc"] = add(p("ball"), p("outer_contact"), f"{pname}: ball-outer contact (Hertz)")
            idx["oc_or"] = add(p("outer_contact"), p("outer_ring"),
                               f"{pname}: outer contact-outer ring (Hertz)")
            add_r(p("outer_ring"), p("housing"), f"{pname}: outer ring-housing (fit)",
                  float(ht.cylinder_shell_resistance(d_orm, do, kr, w)
                        + ht.FIT_RESISTANCE_OUTER_RING_HOUSING / n
                        + ht.cylinder_shell_resistance(do, d_hm, kh, w)))
            idx["ir_l"] = add(p("inner_ring"), p("lubricant"), f"{pname}: inner ring-lubricant")
            idx["b_l"] = add(p("ball"), p("lubricant"), f"{pname}: ball-lubricant")
            idx["or_l"] = add(p("outer_ring"), p("lubricant"), f"{pname}: outer ring-lubricant")
            add(p("lubricant"), AMBIENT, f"{pname}: lubricant flow",
                geo.lubricant_flow_capacity_rate)
            idx["h_lat"] = add(p("housing"), AMBIENT, f"{pname}: housing lateral-ambient")
            idx["h_end"] = add(p("housing"), AMBIENT, f"{pname}: housing end face-ambient")
            self._sets.append(dict(
                name=pname, set=s, nc=nc, r_ball=r_ball, idx=idx,
                r_ir_out=float(ht.cylinder_shell_resistance(d_irm, dri, kr, w)),
                r_or_in=float(ht.cylinder_shell_resistance(dro, d_orm, kr, w)),
                k_ring=kr, k_ball=kb, kappa_ring=kr / rho_c(geo.ring_material),
                kappa_ball=kb / rho_c(geo.ball_material),
                # lubricant annulus between the raceway diameters (rings as plain cylinders)
                gap=dro / 2 - dri / 2, r_in=dri / 2, a_ir=math.pi * dri * w, a_or=math.pi * dro * w,
                a_balls=nc * math.pi * dball**2, ball_d=dball, pitch_d=bg.pitch_diameter,
                # cage speed omega_m = omega (1 - gamma)/2; rolling speed of both surfaces
                # through the contacts u = omega d_m (1 - gamma^2)/4 (inner ring rotating)
                omega_m_factor=0.5 * (1.0 - bg.gamma),
                u_factor=bg.pitch_diameter * (1.0 - bg.gamma**2) / 4.0,
            ))
        self._i_hmid_lat = add("housing_mid", AMBIENT, "housing mid lateral-ambient")

        # housing zones (front, mid, rear) to ambient: half-shell conduction + lateral free
        # convection; the two outer zones also through their end cover (slab + Table 4 row 4)
        l_zone = np.diff(hb)
        d_zone_mid = 0.5 * (h_bore + dh)  # node radius of each housing zone
        self._i_h_lat = [self._sets[0]["idx"]["h_lat"], self._i_hmid_lat,
                         self._sets[1]["idx"]["h_lat"]]
        self._r_h_lat_cond = np.asarray(
            ht.cylinder_shell_resistance(d_zone_mid, dh, kh, l_zone)).tolist()
        self._a_h_lat = (math.pi * dh * l_zone).tolist()
        self._i_h_end = [sd["idx"]["h_end"] for sd in self._sets]
        d_cover = []
        for x_end in (h0, h1):  # the cover closes round the shaft diameter at its position
            k_seg = min(int(np.searchsorted(sb, x_end, side="right") - 1), len(segs) - 1)
            d_cover.append(segs[k_seg, 2])
        a_end = math.pi / 4 * (dh**2 - np.array(d_cover) ** 2)
        self._a_h_end = a_end.tolist()
        self._r_h_end_cond = np.asarray(
            ht.slab_resistance(l_zone[[0, 2]] / 2, kh, a_end)).tolist()

        # shaft mid - housing mid through the enclosed air annulus (Taylor correlation, Table 4)
        self._i_annulus = add("shaft_mid", "housing_mid", "shaft mid-housing mid (air annulus)")
        ov = _overlaps(sb, f.end, r.start)
        m = ov > 0
        d_bore = geo.housing_span_bore
        self._ann = [(float((d_bore - d) / 2), float(d / 2), float(math.pi * d * l),
                      float(math.pi * d_bore * l)) for d, l in zip(segs[m, 2], ov[m])]

        # shaft ends to ambient: exposed lateral surfaces outside the housing and the end faces
        ends = []  # (edge, node name, [(radius, area, vertical face?), ...])
        for name, (x0, x1), k_face in (("shaft_front_end", (0.0, h0), 0),
                                       ("shaft_rear_end", (h1, L), len(segs) - 1)):
            ov = _overlaps(sb, x0, x1)
            surfaces = [(float(d / 2), float(math.pi * d * l), False)
                        for d, l in zip(segs[ov > 0, 2], ov[ov > 0])]
            surfaces.append((float(segs[k_face, 2] / 2), float(
                math.pi / 4 * (segs[k_face, 2] ** 2 - segs[k_face, 1] ** 2)), True))
            ends.append((add(name, AMBIENT, f"{name}-ambient (rotating shaft)"), name, surfaces))

        names = (["shaft_front_end"] + [f"front.{x}" for x in SET_NODES] + ["shaft_mid",
                 "housing_mid"] + [f"rear.{x}" for x in SET_NODES] + ["shaft_rear_end"])
        self._g_const = np.array(g_const)
        layout = _default_layout()
        super().__init__(names, [cap[x] for x in names], edges, self._conductance_fn,
                         self._heat_fn, layout, check=self._check_fn)
        for sd in self._sets:
            pn = sd["name"]
            for key, node in (("i_lub", "lubricant"), ("i_ball", "ball"), ("i_housing", "housing"),
                              ("i_shaft", "shaft"), ("i_ir", "inner_ring"), ("i_or", "outer_ring"),
                              ("i_ic", "inner_contact"), ("i_oc", "outer_contact")):
                sd[key] = self.index(f"{pn}.{node}")
        self._i_smid, self._i_hmid = self.index("shaft_mid"), self.index("housing_mid")
        self._i_housings = np.array([self.index(x) for x in ("front.housing", "housing_mid",
                                                             "rear.housing")])
        self._ends = [(e, self.index(name), surf) for e, name, surf in ends]
        self._i_lub_ball = np.array([sd[k] for sd in self._sets for k in ("i_lub", "i_ball")])

    # -- heat --------------------------------------------------------------------------------
    def _heat_fn(self, inputs: ThermalInputs) -> np.ndarray:
        q = np.zeros(self.size)
        for sd, h in zip(self._sets, (inputs.front, inputs.rear)):
            q[sd["i_ic"]] += h.inner_contact + h.spin
            q[sd["i_oc"]] += h.outer_contact
        return q

    # -- temperature checks --------------------------------------------------------------------
    def _check_fn(self, temperatures):
        """ValueError if a lubricant-wetted node (lubricant, ball) leaves the lubricant law's range
        (lubricant.check_temperature), or an air film leaves the air property table."""
        lub = self.geometry.lubricant
        tl = temperatures[self._i_lub_ball]
        if not (np.all(tl >= lub.t_min) and np.all(tl <= lub.t_max)):
            for i in self._i_lub_ball:
                try:
                    lub.check_temperature(temperatures[i])
                except ValueError as exc:
                    raise ValueError(f"node {self.node_names[i]!r}: {exc}") from None
        lo, hi = ht.AIR_T_MIN, ht.AIR_T_MAX  # keeps every air film (T + T_amb)/2 in the table
        if not (np.all(temperatures >= lo) and np.all(temperatures <= hi)):
            bad = ~((temperatures >= lo) & (temperatures <= hi))
            i = int(np.flatnonzero(bad)[0])
            raise ValueError(f"node {self.node_names[i]!r}: temperature {temperatures[i]:.2f} K is "
                             f"outside the model's range; allowed range: [{lo:.0f}, {hi:.0f}] K "
                             "(air property table)")

    # -- conductances --------------------------------------------------------------------------
    def _conductance_fn(self, T: np.ndarray, inputs: ThermalInputs) -> np.ndarray:
        """Conductance of every edge at temperatures T and the inputs' speed (Python floats in
        the hot path: it runs a few times per time step)."""
        geo = self.geometry
        g = self._g_const.copy()
        omega = float(inputs.speed)
        t_amb = float(inputs.ambient_temperature)
        lub = geo.lubricant
        k_l, cp_l = lub.conductivity, lub.specific_heat
        # properties at temperatures clamped into the laws' ranges: only intermediate Picard
        # iterates can be outside; converged temperatures are checked by _check_fn
        t_lb = np.clip(T[self._i_lub_ball], lub.t_min, lub.t_max)
        mu_lb = lub.dynamic_viscosity(t_lb).tolist()  # (lubricant, ball) per set
        rho_l = lub.density(t_lb[0::2]).tolist()
        tl = np.clip(T, ht.AIR_T_MIN, ht.AIR_T_MAX).tolist()  # so every air film is in range
        hz = ht.hertz_contact_resistance
        for k, (sd, heat) in enumerate(zip(self._sets, (inputs.front, inputs.rear))):
            idx, nc = sd["idx"], sd["nc"]
            ai, bi, ao, bo = heat.semi_axes if heat.semi_axes is not None else sd["set"].semi_axes
            u = omega * sd["u_factor"]  # both surfaces pass through the contacts at this speed
            kr, kapr, kb, kapb = sd["k_ring"], sd["kappa_ring"], sd["k_ball"], sd["kappa_ball"]
            g[idx["ir_ic"]] = 1.0 / (sd["r_ir_out"] + hz(ai, bi, kr, kapr, u) / nc)
            g[idx["ic_b"]] = nc / (hz(ai, bi, kb, kapb, u) + sd["r_ball"])
            g[idx["b_oc"]] = nc / (hz(ao, bo, kb, kapb, u) + sd["r_ball"])
            g[idx["oc_or"]] = 1.0 / (hz(ao, bo, kr, kapr, u) / nc + sd["r_or_in"])
            # lubricant at its temperature, ball wall at the ball temperature (Fig. 5 loop)
            rho, mu, mu_ball = rho_l[k], mu_lb[2 * k], mu_lb[2 * k + 1]
            pr = mu * cp_l / k_l
            ta = ht.taylor_number(rho, sd["gap"], sd["r_in"], omega, mu)
            h_ann = ht.nusselt_rotating_annulus(ta, pr) * k_l / sd["gap"]
            g[idx["ir_l"]] = h_ann * sd["a_ir"]
            g[idx["or_l"]] = h_ann * sd["a_or"]
            re = ht.ball_reynolds_number(rho, sd["ball_d"], omega * sd["omega_m_factor"],
                                         sd["pitch_d"], mu)
            g[idx["b_l"]] = (ht.nusselt_ball_lubricant(re, pr, mu_ball / mu) * k_l / sd["ball_d"]
                             * sd["a_balls"])
        # housing zones (front, mid, rear): free convection (+ radiation) at the node temperature
        eps = geo.housing_emissivity
        for z, i in enumerate(self._i_housings.tolist()):
            h_lat, h_end = self._housing_coefficients(tl[i], t_amb, eps)
            g[self._i_h_lat[z]] = 1.0 / (self._r_h_lat_cond[z] + 1.0 / (h_lat * self._a_h_lat[z]))
            if z != 1:
                e = z // 2
                g[self._i_h_end[e]] = 1.0 / (self._r_h_end_cond[e]
                                             + 1.0 / (h_end * self._a_h_end[e]))
        # enclosed air annulus shaft_mid - housing_mid (series: shaft wall, mid-gap, housing wall)
        air = ht.air_properties(0.5 * (tl[self._i_smid] + tl[self._i_hmid]))
        g_ann = 0.0
        for gap, r_in, a_s, a_h in self._ann:
            ta = ht.taylor_number(air.density, gap, r_in, omega, air.dynamic_viscosity)
            h = ht.nusselt_rotating_annulus(ta, air.prandtl) * air.conductivity / gap
            g_ann += 1.0 / (1.0 / (h * a_s) + 1.0 / (h * a_h))
        g[self._i_annulus] = g_ann
        # shaft ends: rotating shaft end (forced, Table 4 row 3) mixed with free convection
        for i_edge, i_node, surfaces in self._ends:
            ts = tl[i_node]
            tf = 0.5 * (ts + t_amb)
            air = ht.air_properties(tf)
            pr, k_a = air.prandtl, air.conductivity
            g_end = 0.0
            for rad, area, vertical in surfaces:
                re = ht.rotating_disk_reynolds(omega, rad, air.kinematic_viscosity)
                h_f = ht.nusselt_shaft_end(re, pr) * k_a / rad
                ra = ht.rayleigh_number(ts - t_amb, 2.0 * rad, air, tf)
                nu_n = (ht.nusselt_vertical_plate(ra, pr) if vertical
                        else ht.nusselt_horizontal_cylinder(ra, pr))
                # Churchill's rule on Nu at a common length is the same rule on h
                g_end += ht.mixed_convection_nusselt(h_f, nu_n * k_a / (2.0 * rad)) * area
            g[i_edge] = g_end
        return g

    def _housing_coefficients(self, t_surface: float, t_amb: float, eps: float):
        """(h_lateral, h_end_face) [W/(m^2 K)] of the housing: Churchill-Chu horizontal cylinder
        (L = housing OD) and vertical plate (Table 4 row 4, L = housing OD), plus radiation."""
        dh = self.geometry.housing_outer_diameter
        tf = 0.5 * (t_surface + t_amb)
        air = ht.air_properties(tf)
        ra = ht.rayleigh_number(t_surface - t_amb, dh, air, tf)
        hr = ht.radiation_coefficient(eps, t_surface, t_amb) if eps > 0 else 0.0
        h_lat = ht.nusselt_horizontal_cylinder(ra, air.prandtl) * air.conductivity / dh + hr
        h_end = ht.nusselt_vertical_plate(ra, air.prandtl) * air.conductivity / dh + hr
        return h_lat, h_end

    # -- outputs -------------------------------------------------------------------------------
    def thermal_expansions(self, temperatures, reference_temperature: float | None = None
                           ) -> dict[str, ThermalExpansion]:
        """Thermal growth per set [m] (see :class:`ThermalExpansion`).

        eps_b = (D/2) alpha_b (T_ball - T_ref), ball radius (as the bearing model takes it). Rings
        follow their seats (our simplification, valid while the fits stay tight; the paper cites
        Stein & Tu [46] and [47] without the formulas): the inner-ring bore grows with the shaft
        seat and the ring wall with the ring, eps_ir = alpha_s dT_shaft d/2 + alpha_r dT_ir (d_i - d)/2; the
        outer-ring OD follows the housing bore and the ring wall grows inward,
        eps_or = alpha_h dT_housing D_o/2 - alpha_r dT_or (D_o - d_o)/2.
        """
        t = np.asarray(temperatures, dtype=float)
        geo = self.geometry
        t_ref = (geo.reference_temperature if reference_temperature is None
                 else reference_temperature)
        a_s, a_r, a_b, a_h = (geo.shaft_material.thermal_expansion,
                              geo.ring_material.thermal_expansion,
                              geo.ball_material.thermal_expansion,
                              geo.housing_material.thermal_expansion)
        out = {}
        for sd in self._sets:
            bg = sd["set"].bearing
            dt_ = lambda key: float(t[sd[key]] - t_ref)  # noqa: E731
            out[sd["name"]] = ThermalExpansion(
                eps_b=0.5 * bg.ball_diameter * a_b * dt_("i_ball"),
                eps_ir=a_s * dt_("i_shaft") * bg.bore / 2
                + a_r * dt_("i_ir") * (bg.inner_raceway_diameter - bg.bore) / 2,
                eps_or=a_h * dt_("i_housing") * bg.outer_diameter / 2
                - a_r * dt_("i_or") * (bg.outer_diameter - bg.outer_raceway_diameter) / 2,
            )
        return out

    def housing_surface_temperature(self, temperatures, inputs, set_name: str = "rear") -> float:
        """Outer-surface temperature of a set's housing zone [K] (what an IR camera sees):
        T_s = T_amb + (T_node - T_amb) R_conv / (R_cond + R_conv) on the lateral path."""
        _require(set_name in SET_NAMES, "set_name", set_name, f"one of {SET_NAMES}")
        z = 0 if set_name == "front" else 2
        th = float(np.asarray(temperatures, dtype=float)[self._i_housings[z]])
        t_amb = float(inputs.ambient_temperature)
        h_lat, _ = self._housing_coefficients(th, t_amb, self.geometry.housing_emissivity)
        r_conv = 1.0 / (h_lat * self._a_h_lat[z])
        return t_amb + (th - t_amb) * r_conv / (self._r_h_lat_cond[z] + r_conv)


def build_thermal_network(geometry: ThermalUnitGeometry | None = None) -> SpindleThermalNetwork:
    """Network of ``geometry`` (default: :func:`default_thermal_unit`)."""
    return SpindleThermalNetwork(geometry if geometry is not None else default_thermal_unit())
