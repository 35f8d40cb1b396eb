"""Hertz point contact of a ball on a raceway (paper section 2.2.1, 2.2.5; Harris & Kotzalas).

All inputs and outputs are SI. The contact of two elastic bodies with principal relative radii
``Rx`` (rolling direction, the smaller one for a ball in a groove) and ``Ry`` (transverse) is an
ellipse with semi-major axis ``a`` (transverse) and semi-minor axis ``b`` (rolling direction):

    1/R  = 1/Rx + 1/Ry                         curvature sum (Harris' Sigma rho)
    E'   = 2 / ((1 - nu1^2)/E1 + (1 - nu2^2)/E2)   effective modulus (Hamrock & Dowson)
    a    = (6 k^2 Sigma Q R / (pi E'))^(1/3)
    b    = (6 Sigma Q R / (pi k E'))^(1/3)
    delta = F [ (9 / (2 Sigma R)) (Q / (pi k E'))^2 ]^(1/3)
    Q    = K delta^1.5,   K = pi k E' sqrt(2 Sigma R / (9 F^3))
    p_max = 3 Q / (2 pi a b)

with ``k = a/b`` the ellipticity, ``Sigma`` the complete elliptic integral of the second kind (the
paper's symbol, Eq. 9) and ``F`` the one of the first kind, both of modulus e^2 = 1 - 1/k^2.

``k``, ``Sigma`` and ``F`` come either from the exact transcendental equation (``method="exact"``,
solved with scipy) or from the closed-form approximations of Hamrock and Brewe:

* ``"brewe_hamrock_1977"`` (default; the form Harris & Kotzalas print):
  k = 1.0339 (Ry/Rx)^0.636, Sigma = 1.0003 + 0.5968 Rx/Ry, F = 1.5277 + 0.6023 ln(Ry/Rx)
  (Brewe & Hamrock, J. Lubr. Technol. 99 (1977) 485).
* ``"hamrock_brewe_1983"``: k = (Ry/Rx)^(2/pi), Sigma = 1 + (pi/2 - 1) Rx/Ry,
  F = pi/2 + (pi/2 - 1) ln(Ry/Rx) (Hamrock & Brewe, J. Lubr. Technol. 105 (1983) 171); exact for
  a circle.

The approximations are plain algebra, so every function of this module on that path accepts numpy
arrays, and complex arrays too: the bearing model differentiates them by complex step.

The two contacts of one ball act in series; with ``Q = K_i delta_i^1.5 = K_o delta_o^1.5`` the
total approach ``delta_i + delta_o`` obeys ``Q = K_n (delta_i + delta_o)^1.5`` with
``K_n = (K_i^(-2/3) + K_o^(-2/3))^(-3/2)`` (Harris & Kotzalas, the combined load-deflection constant
used by the paper's Eq. 18).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize, special

METHODS = ("brewe_hamrock_1977", "hamrock_brewe_1983", "exact")
DEFAULT_METHOD = "brewe_hamrock_1977"


def effective_modulus(e1: float, nu1: float, e2: float, nu2: float) -> float:
    """E' = 2 / ((1 - nu1^2)/E1 + (1 - nu2^2)/E2) [Pa] (Hamrock & Dowson)."""
    for name, value in (("E1", e1), ("E2", e2)):
        if not value > 0:
            raise ValueError(f"effective_modulus: {name} = {value} Pa must be > 0")
    return 2.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2)


def raceway_curvatures(ball_diameter, pitch_diameter, groove_coefficient, cos_alpha, race: str):
    """Principal relative curvatures (1/Rx, 1/Ry) [1/m] of a ball on a raceway (Harris & Kotzalas).

    gamma = D cos(alpha) / dm. Ball: rho_I1 = rho_I2 = 2/D. Inner raceway: rho_II1 =
    (2/D) gamma/(1 - gamma), rho_II2 = -1/(f D); outer raceway: rho_II1 = -(2/D) gamma/(1 + gamma),
    rho_II2 = -1/(f D). 1/Rx = rho_I1 + rho_II1 (rolling), 1/Ry = rho_I2 + rho_II2 (transverse).
    ``cos_alpha`` may be an array (real or complex).
    """
    d = ball_diameter
    g = d * cos_alpha / pitch_diameter
    if race == "inner":
        rho_x = 2.0 / d + (2.0 / d) * g / (1.0 - g)
    elif race == "outer":
        rho_x = 2.0 / d - (2.0 / d) * g / (1.0 + g)
    else:
        raise ValueError(f"race = {race!r}: allowed 'inner' or 'outer'")
    rho_y = 2.0 / d - 1.0 / (groove_coefficient * d)
    return rho_x, rho_y


def curvature_sum_and_difference(rho_x, rho_y):
    """Harris' curvature sum Sigma rho = 1/Rx + 1/Ry and difference F(rho) = (1/Rx - 1/Ry)/Sigma rho."""
    s = rho_x + rho_y
    return s, (rho_x - rho_y) / s


def _check_ratio(ratio):
    r = np.asarray(ratio)
    if np.iscomplexobj(r):
        return
    if np.any(~np.isfinite(r)) or np.any(r < 1.0 - 1e-12):
        bad = r[~(np.isfinite(r) & (r >= 1.0 - 1e-12))].ravel()[0]
        raise ValueError(f"radius ratio Ry/Rx = {bad} must be >= 1 (label the axes so that Rx <= Ry)")


def ellipticity_approx(ratio, method: str = DEFAULT_METHOD):
    """Ellipticity k = a/b from Ry/Rx (Brewe & Hamrock 1977 or Hamrock & Brewe 1983)."""
    if method == "brewe_hamrock_1977":
        return 1.0339 * ratio ** 0.636
    if method == "hamrock_brewe_1983":
        return ratio ** (2.0 / math.pi)
    raise ValueError(f"method = {method!r}: allowed {METHODS[:2]} for the approximations")


def elliptic_integral_second_kind_approx(ratio, method: str = DEFAULT_METHOD):
    """Sigma, the complete elliptic integral of the second kind (paper Eq. 9 symbol), from Ry/Rx."""
    if method == "brewe_hamrock_1977":
        return 1.0003 + 0.5968 / ratio
    if method == "hamrock_brewe_1983":
        return 1.0 + (math.pi / 2.0 - 1.0) / ratio
    raise ValueError(f"method = {method!r}: allowed {METHODS[:2]} for the approximations")


def elliptic_integral_first_kind_approx(ratio, method: str = DEFAULT_METHOD):
    """F, the complete elliptic integral of the first kind, from Ry/Rx."""
    if method == "brewe_hamrock_1977":
        return 1.5277 + 0.6023 * np.log(ratio)
    if method == "hamrock_brewe_1983":
        return math.pi / 2.0 + (math.pi / 2.0 - 1.0) * np.log(ratio)
    raise ValueError(f"method = {method!r}: allowed {METHODS[:2]} for the approximations")


def _exact_one(ratio: float) -> tuple[float, float, float]:
    """Solve Ry/Rx = (k^2 Sigma(e) - F(e)) / (F(e) - Sigma(e)), e^2 = 1 - 1/k^2, for k."""
    if ratio <= 1.0 + 1e-12:
        return 1.0, math.pi / 2.0, math.pi / 2.0

    def ratio_of(k):
        m = 1.0 - 1.0 / (k * k)
        ek, fk = special.ellipe(m), special.ellipk(m)
        return (k * k * ek - fk) / (fk - ek)

    hi = 2.0 * max(2.0, 1.1 * ratio ** 0.64)
    while ratio_of(hi) < ratio:
        hi *= 2.0
    k = optimize.brentq(lambda kk: ratio_of(kk) - ratio, 1.0 + 1e-9, hi, xtol=1e-14, rtol=1e-14)
    m = 1.0 - 1.0 / (k * k)
    return k, float(special.ellipe(m)), float(special.ellipk(m))


def ellipticity_and_integrals(ratio, method: str = DEFAULT_METHOD):
    """(k, Sigma, F) for the radius ratio Ry/Rx >= 1 by ``method`` (see module docstring)."""
    if method not in METHODS:
        raise ValueError(f"method = {method!r}: allowed {METHODS}")
    _check_ratio(ratio)
    if method == "exact":
        r = np.asarray(ratio, dtype=float)
        out = np.array([_exact_one(float(x)) for x in r.ravel()]).reshape(r.shape + (3,))
        return out[..., 0], out[..., 1], out[..., 2]
    return (ellipticity_approx(ratio, method), elliptic_integral_second_kind_approx(ratio, method),
            elliptic_integral_first_kind_approx(ratio, method))


@dataclass(frozen=True)
class HertzContact:
    """One elliptical point contact. ``rx``, ``ry`` [m] principal relative radii (rx <= ry),
    ``e_eff`` = E' [Pa], ``k`` = a/b, ``sigma`` and ``f`` the elliptic integrals."""

    rx: float
    ry: float
    e_eff: float
    k: float
    sigma: float
    f: float

    @property
    def r(self) -> float:
        """Curvature-sum radius R = 1/(1/Rx + 1/Ry) [m]."""
        return 1.0 / (1.0 / self.rx + 1.0 / self.ry)

    @property
    def stiffness_constant(self) -> float:
        """K [N/m^1.5] of Q = K delta^1.5: K = pi k E' sqrt(2 Sigma R / (9 F^3))."""
        return load_deflection_constant_from(self.k, self.sigma, self.f, self.r, self.e_eff)

    def load(self, delta):
        """Q = K max(delta, 0)^1.5 [N]."""
        d = np.maximum(np.asarray(delta, dtype=float), 0.0)
        return self.stiffness_constant * d ** 1.5

    def deflection(self, load):
        """delta = F [(9/(2 Sigma R)) (Q/(pi k E'))^2]^(1/3) [m]."""
        q = np.asarray(load, dtype=float)
        base = (9.0 / (2.0 * self.sigma * self.r)) * (q / (math.pi * self.k * self.e_eff)) ** 2
        return self.f * base ** (1.0 / 3.0)

    def semi_axes(self, load):
        """(a, b) [m]: semi-major (transverse) and semi-minor (rolling direction) axes."""
        return contact_semi_axes(load, self.k, self.sigma, self.r, self.e_eff)

    def max_pressure(self, load):
        """p_max = 3 Q / (2 pi a b) [Pa]."""
        a, b = self.semi_axes(load)
        q = np.asarray(load, dtype=float)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(q > 0, 3.0 * q / (2.0 * math.pi * a * b), 0.0)


def load_deflection_constant_from(k, sigma, f, r, e_eff):
    """K = pi k E' sqrt(2 Sigma R / (9 F^3)) [N/m^1.5] (Hamrock & Dowson; complex-safe)."""
    return math.pi * k * e_eff * np.sqrt(2.0 * sigma * r / (9.0 * f ** 3))


def contact_semi_axes(load, k, sigma, r, e_eff):
    """a = (6 k^2 Sigma Q R/(pi E'))^(1/3), b = (6 Sigma Q R/(pi k E'))^(1/3) [m]; Q >= 0."""
    q = np.maximum(np.real(load), 0.0) if np.iscomplexobj(load) else np.maximum(load, 0.0)
    base = 6.0 * sigma * q * r / (math.pi * e_eff)
    return np.cbrt(base * k * k), np.cbrt(base / k)


def point_contact(rho_x: float, rho_y: float, e_eff: float, method: str = DEFAULT_METHOD) -> HertzContact:
    """Contact from the principal relative curvatures 1/Rx >= 1/Ry > 0 [1/m]."""
    if not (rho_y > 0 and rho_x >= rho_y * (1 - 1e-12)):
        raise ValueError(
            f"point_contact: need curvatures 1/Rx >= 1/Ry > 0, got 1/Rx = {rho_x} 1/m, 1/Ry = {rho_y} 1/m"
        )
    k, sigma, f = ellipticity_and_integrals(rho_x / rho_y, method)
    return HertzContact(1.0 / rho_x, 1.0 / rho_y, e_eff, float(k), float(sigma), float(f))


def ball_on_flat(ball_diameter: float, e_eff: float, method: str = DEFAULT_METHOD) -> HertzContact:
    """A ball of diameter D on a flat: Rx = Ry = D/2 (circular contact)."""
    return point_contact(2.0 / ball_diameter, 2.0 / ball_diameter, e_eff, method)


def ball_raceway_contact(ball_diameter: float, pitch_diameter: float, groove_coefficient: float,
                         contact_angle: float, e_eff: float, race: str,
                         method: str = DEFAULT_METHOD) -> HertzContact:
    """Ball on the inner or outer raceway groove of an angular-contact bearing at ``contact_angle`` [rad]."""
    if not 0.5 < groove_coefficient:
        raise ValueError(f"groove_coefficient f = {groove_coefficient} must be > 0.5 (groove radius / ball diameter)")
    rho_x, rho_y = raceway_curvatures(ball_diameter, pitch_diameter, groove_coefficient,
                                      math.cos(contact_angle), race)
    return point_contact(rho_x, rho_y, e_eff, method)


def raceway_constant(ball_diameter, pitch_diameter, groove_coefficient, cos_alpha, e_eff, race: str,
                     method: str = DEFAULT_METHOD):
    """Vectorised (and complex-safe for the approximations) K [N/m^1.5], k, Sigma, R of a ball-raceway
    contact for an array of cos(contact angle). Returns (K, k, sigma, r)."""
    rho_x, rho_y = raceway_curvatures(ball_diameter, pitch_diameter, groove_coefficient, cos_alpha, race)
    ratio = rho_x / rho_y
    if method == "exact":
        k, sigma, f = ellipticity_and_integrals(ratio, method)
    else:
        k = ellipticity_approx(ratio, method)
        sigma = elliptic_integral_second_kind_approx(ratio, method)
        f = elliptic_integral_first_kind_approx(ratio, method)
    r = 1.0 / (rho_x + rho_y)
    return load_deflection_constant_from(k, sigma, f, r, e_eff), k, sigma, r


def combined_constant(k_inner, k_outer):
    """K_n = (K_i^(-2/3) + K_o^(-2/3))^(-3/2) [N/m^1.5]: inner and outer contact in series."""
    return (k_inner ** (-2.0 / 3.0) + k_outer ** (-2.0 / 3.0)) ** (-1.5)
