"""Friction heat of a set at its quasi-static state (paper Eq. 7-10; Harris & Kotzalas / Palmgren):
:func:`friction_heat` and its :class:`FrictionHeat`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..lubricant import Lubricant
from .geometry import _range_error, static_axial_factor_y0, static_load_rating
from .quasistatic import SetResult


# --------------------------------------------------------------------------------------------------
# Friction heat (paper Eq. 7-10)
# --------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class FrictionHeat:
    """Heat of a whole set [W] and the torques of ONE bearing [N m] (paper Eq. 7-10).

    ``inner``/``outer``: Palmgren torque share at the inner/outer contacts (Eq. 8); ``spin_inner``,
    ``spin_outer``: spin loss (Eq. 9); ``spin`` their sum; ``total`` (Eq. 10). The thermal network's
    inner-contact source is ``inner + spin_inner``, its outer-contact source ``outer + spin_outer``.
    """

    inner: float
    outer: float
    spin_inner: float
    spin_outer: float
    spin: float
    total: float
    viscous_torque: float
    load_torque: float
    f1: float
    p0: float
    p1: float


def friction_heat(result: SetResult, lubricant: Lubricant, lubricant_temperature: float, *,
                  f0: float = 2.0, friction_coefficient: float | None = None) -> FrictionHeat:
    """Friction heat of a set at its quasi-static state (paper Eq. 7-10; Harris & Kotzalas / Palmgren).

    Per bearing: M = M_v + M_l (Eq. 7). M_v = 1e-7 f0 (nu n)^(2/3) dm^3 for nu n >= 2000, else
    160e-7 f0 dm^3 (N mm with nu in cSt, n in rpm, dm in mm; converted here), nu from ``lubricant``
    at ``lubricant_temperature`` [K]. f0 = 2 assumed (Harris & Kotzalas, single-row angular-contact
    bearing, grease or oil mist). M_l = f1 P1 dm, f1 = 0.001 (P0/C0)^0.33, P0 = max(X0 Fr + Y0 Fa, Fr)
    (ISO 76, X0 = 0.5), P1 = max(Fa - 0.1 Fr, Fr) (Harris & Kotzalas, single-row angular contact),
    Fa, Fr of one bearing from the ball loads. Eq. 8 splits M by the rolling speeds: the ball's roll
    speed times D/D_i is the inner ring's speed relative to the cage, so P_i = M (omega - omega_m),
    P_o = M omega_m and P_i + P_o = M omega (Palmgren's total). Spin (Eq. 9): P_s = |omega_s| 3 mu Q
    a Sigma / 8 at each contact. Total (Eq. 10): P_i + P_o + spin.
    """
    bset = result.bearing_set
    g = bset.bearing
    mu = bset.friction_coefficient if friction_coefficient is None else friction_coefficient
    if not f0 > 0:
        raise _range_error("friction_heat", "f0", f0, "(0, inf)")
    omega = abs(result.speed)
    n_rpm = omega * 60.0 / (2.0 * math.pi)
    nu_cst = float(lubricant.kinematic_viscosity(lubricant_temperature)) * 1e6
    dm_mm = g.pitch_diameter * 1e3
    nun = nu_cst * n_rpm
    mv_nmm = 1e-7 * f0 * nun ** (2.0 / 3.0) * dm_mm ** 3 if nun >= 2000.0 else 160e-7 * f0 * dm_mm ** 3
    fa, fr = result.per_bearing_loads()
    p0 = max(0.5 * fr + static_axial_factor_y0(g.contact_angle) * fa, fr)
    c0 = static_load_rating(g)
    f1 = 0.001 * (p0 / c0) ** 0.33 if p0 > 0 else 0.0
    p1 = max(fa - 0.1 * fr, fr)
    ml_nmm = f1 * p1 * dm_mm
    m_nm = (mv_nmm + ml_nmm) * 1e-3
    loaded = result.loaded
    wm = np.abs(result.omega_m)
    wm_mean = float(np.mean(wm[loaded])) if np.any(loaded) else float(np.mean(wm))
    n = bset.count
    p_i = n * m_nm * max(omega - wm_mean, 0.0)
    p_o = n * m_nm * wm_mean
    ms_i = 3.0 * mu * result.q_i * result.a_i * result.sigma_i / 8.0
    ms_o = 3.0 * mu * result.q_o * result.a_o * result.sigma_o / 8.0
    ps_i = n * float(np.sum(np.abs(result.omega_spin_i) * ms_i))
    ps_o = n * float(np.sum(np.abs(result.omega_spin_o) * ms_o))
    return FrictionHeat(inner=p_i, outer=p_o, spin_inner=ps_i, spin_outer=ps_o, spin=ps_i + ps_o,
                        total=p_i + p_o + ps_i + ps_o, viscous_torque=mv_nmm * 1e-3, load_torque=ml_nmm * 1e-3,
                        f1=f1, p0=p0, p1=p1)
