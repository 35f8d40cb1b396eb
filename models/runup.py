"""Speed transients of the reduced spindle: time integration under a speed profile Omega(t).

Every other model of the project runs at one constant speed. Here the speed is a function of time
(paper Fig. 9: the rig's run-up, from which Eq. 22's damping ratios come by the half-power method),
on the configuration's linear supports or on the nonlinear bearing sets.

Equation of motion (reduced coordinates, Craig-Bampton; :class:`..spindle.SpindleModel`)::

    M q'' + (C + Omega(t) G) q' + (K0 - Omega(t)^2 Mc) q = F_g + F_u(t) + sum_s B_s^T F_s(B_s q, t)

with ``D(Omega) = C + Omega G`` exactly as :meth:`SpindleModel.reduced_operators` builds it (G the
reduced gyroscopic matrix, obtained as ``D(1) - D(0)`` (evaluated at a larger speed: :func:`speed_operators`);
``Mc`` = ``K(0) - K(1)``, zero unless
centrifugal softening is on). Both are affine/quadratic in Omega: :func:`speed_operators` checks it.

Unbalance of a rigid disk under a varying speed
-----------------------------------------------
The pulley's mass centre sits at the eccentricity e from the shaft axis at the rotation angle
phi(t) = integral_0^t Omega dt (phi = Omega t at constant speed, the convention of
:meth:`SpindleModel.unbalance_red`). Its position relative to the geometric centre is
e (cos phi, sin phi) in (y, z); the inertial (d'Alembert) force it puts on the shaft node is
-m d^2/dt^2 of it::

    F_y = m e (Omega^2 cos phi + Omega' sin phi)
    F_z = m e (Omega^2 sin phi - Omega' cos phi)

the centripetal term plus the tangential term of the angular acceleration Omega' = dOmega/dt, the
forcing of the classical problem of passage through a critical speed (Ishida & Yamamoto, Linear and
Nonlinear Rotordynamics, 2nd ed., Wiley-VCH 2012, chapter "Nonstationary vibration during passage
through critical speed"; Genta, Dynamics of Rotating Systems, Springer 2005, the section on
acceleration through the critical speed of the Jeffcott rotor). At constant speed it is exactly
today's unbalance force. Left out (stated, not modelled): the torque needed for Omega' (no torsional
DOF) and the Omega' I_p tilt-stiffness term of a spinning disk whose spin accelerates
(Lalanne & Ferraris, Rotordynamics Prediction in Engineering, 1998): relative to the bending
stiffness it is of order Omega' I_p / (I_d omega_n^2), below 1e-5 for run-ups of this spindle.

Integrator (why this variant)
-----------------------------
The generalised-alpha method of :class:`..spindle.GeneralizedAlpha` at a fixed step, written for
operators that differ between t_n and t_{n+1} (D_n, K_n at Omega_n, D_{n+1}, K_{n+1} at
Omega_{n+1}); with ``GeneralizedAlpha.operators(M, D_{n+1}, K_{n+1}, dt)`` = (K_eff, A, B, C)::

    K_eff(Omega_{n+1}) q_{n+1} = (1-af) f_{n+1} + af f_n + A q_n + B v_n + C a_n
                                 + af (K_{n+1} - K_n) q_n + af (D_{n+1} - D_n) v_n

(the last two terms: the equation at t_{n+1-af} weights D v and K q of each end with its own
speed). The operators are linear in (M, D, K), so their Omega-parts are precomputed once and every
term above is exact at the current speed: no gyroscopic term is lagged on the right-hand side
(that would make the scheme explicit in a term that grows with speed and lose the unconditional
stability the spindle FMU relies on). Only the *factorisation* of K_eff is frozen: it is inverted at
a reference speed Omega_ref and, while the speed differs from it, the exact K_eff(Omega_{n+1}) is
solved by defect correction q <- q + K_eff(Omega_ref)^-1 (r - K_eff(Omega_{n+1}) q) to round-off. Its
contraction is about |Omega_{n+1} - Omega_ref| dt ||G|| / ||M||, so K_eff is refactored when
``|Omega_{n+1} - Omega_ref| dt > refactor_tolerance`` (default 1e-3: 3-4 corrections at most), when
the speed has settled at a new constant value (a dwell of a stepped run-up: then no correction at
all) or when the correction does not converge. At constant speed there is no correction at all and the
result equals today's integrators (NewmarkStepper, CoupledSpindle) to round-off.

With bearing sets each step is solved by Newton's method with the bearings' analytic tangent
(as :class:`..coupled.CoupledSpindle`), on the exact K_eff(Omega_{n+1}) + (1-af) K_b.

Bearing sets under a varying speed
----------------------------------
A set's :class:`..bearing.DynamicState` holds a quasi-static operating point (cage speed, ball
centrifugal forces and gyroscopic moments, contact angles) at one speed. It is re-prepared (the
quasi-static problem solved again at the current speed) whenever the speed differs from the one it
was prepared at by more than ``max(reprepare_relative * Omega_prep, reprepare_absolute)``
(default: 1 % or 20 rpm, whichever is larger); in between, the force uses the state of the last
preparation. Ball positions stay continuous: the cage angle is taken as
(omega_cage / Omega_prep) phi(t), i.e. the state is evaluated at the time phi(t) / Omega_prep
(= t at constant speed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
import scipy.linalg as sla

from .bearing import dynamic_force
from .spindle import GeneralizedAlpha, SpindleModel

RPM = 2.0 * math.pi / 60.0


# --------------------------------------------------------------------------------------------------
# Speed profiles
# --------------------------------------------------------------------------------------------------

class SpeedProfile:
    """A piecewise-linear speed profile Omega(t) [rad/s] through the points (``times``, ``speeds``).

    ``times`` [s] strictly increasing, ``speeds`` [rad/s] finite and >= 0. Before the first point and
    after the last the speed is held. :meth:`angle` is the exact integral of the piecewise-linear
    speed (phi(0) = 0 at t = 0), :meth:`acceleration` its slope (right-hand slope at a corner).
    """

    def __init__(self, times, speeds):
        t = np.asarray(times, dtype=float).ravel()
        w = np.asarray(speeds, dtype=float).ravel()
        if t.shape != w.shape or t.size < 1:
            raise ValueError(f"speed profile: times and speeds need the same length >= 1, got {t.size}, {w.size}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(w))):
            raise ValueError("speed profile: times and speeds must be finite")
        if t.size > 1 and not np.all(np.diff(t) > 0):
            k = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
            raise ValueError(f"speed profile: time[{k}] = {t[k]:g} s is not greater than time[{k - 1}] = {t[k - 1]:g} s; "
                             "allowed: strictly increasing times")
        if np.any(w < 0):
            k = int(np.flatnonzero(w < 0)[0])
            raise ValueError(f"speed profile: speed[{k}] = {w[k]:g} rad/s is out of range: allowed >= 0")
        self.times, self.speeds = t, w
        # angle at each point: trapezoids from t = 0 (held speed before the first point)
        seg = np.concatenate([[0.0], 0.5 * (w[1:] + w[:-1]) * np.diff(t)])
        self._phi = np.cumsum(seg) + w[0] * t[0]  # phi(t_0) = w_0 t_0 (held since t = 0)

    @classmethod
    def constant(cls, speed: float) -> "SpeedProfile":
        return cls([0.0], [speed])

    @property
    def duration(self) -> float:
        return float(self.times[-1])

    @property
    def max_speed(self) -> float:
        return float(np.max(self.speeds))

    def _segment(self, t: float) -> int:
        return int(np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, max(self.times.size - 2, 0)))

    def speed(self, t: float) -> float:
        return float(np.interp(t, self.times, self.speeds))

    def acceleration(self, t: float) -> float:
        if self.times.size < 2 or t < self.times[0] or t >= self.times[-1]:
            return 0.0
        k = self._segment(t)
        return float((self.speeds[k + 1] - self.speeds[k]) / (self.times[k + 1] - self.times[k]))

    def angle(self, t: float) -> float:
        t0, w = self.times, self.speeds
        if t <= t0[0]:
            return float(w[0] * t)
        if t >= t0[-1]:
            return float(self._phi[-1] + w[-1] * (t - t0[-1]))
        k = self._segment(t)
        h = t - t0[k]
        slope = (w[k + 1] - w[k]) / (t0[k + 1] - t0[k])
        return float(self._phi[k] + w[k] * h + 0.5 * slope * h * h)


class CallableProfile:
    """Omega(t) given by a function [rad/s]; the acceleration by ``acceleration`` if given, else a
    central difference; the angle by 3-point Gauss-Legendre quadrature, accumulated over the
    increasing times at which it is asked (exact for speeds up to degree 5 in t)."""

    _GL = (np.array([-math.sqrt(0.6), 0.0, math.sqrt(0.6)]), np.array([5.0, 8.0, 5.0]) / 9.0)

    def __init__(self, speed: Callable[[float], float], duration: float,
                 acceleration: Callable[[float], float] | None = None, max_speed: float | None = None):
        self._speed, self._acc = speed, acceleration
        self.duration = float(duration)
        self._t, self._phi = 0.0, 0.0
        if max_speed is None:
            max_speed = max(float(speed(t)) for t in np.linspace(0.0, self.duration, 1001))
        self.max_speed = float(max_speed)

    def speed(self, t: float) -> float:
        return float(self._speed(t))

    def acceleration(self, t: float) -> float:
        if self._acc is not None:
            return float(self._acc(t))
        h = 1e-6 * max(1.0, abs(t))
        return float((self._speed(t + h) - self._speed(t - h)) / (2 * h))

    def _integral(self, a: float, b: float) -> float:
        x, wts = self._GL
        mid, half = 0.5 * (a + b), 0.5 * (b - a)
        return half * sum(wi * float(self._speed(mid + half * xi)) for xi, wi in zip(x, wts))

    def angle(self, t: float) -> float:
        if t < self._t:  # asked backwards: start again from 0
            self._t, self._phi = 0.0, 0.0
        self._phi += self._integral(self._t, t)
        self._t = t
        return self._phi


def as_profile(profile, duration: float | None = None):
    """A :class:`SpeedProfile` from a (times, speeds) pair, a :class:`CallableProfile` from a
    function (``duration`` needed), or the profile itself."""
    if hasattr(profile, "speed") and hasattr(profile, "angle"):
        return profile
    if callable(profile):
        if duration is None:
            raise ValueError("a callable speed profile needs its duration [s]")
        return CallableProfile(profile, duration)
    times, speeds = profile
    return SpeedProfile(times, speeds)


# --------------------------------------------------------------------------------------------------
# Operators
# --------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class SpeedOperators:
    """Reduced operators split by their speed dependence: M, D(Omega) = C + Omega G,
    K(Omega) = K0 - Omega^2 Mc (read from :meth:`SpindleModel.reduced_operators` at 0 and 1 rad/s)."""

    M: np.ndarray
    C: np.ndarray
    G: np.ndarray
    K0: np.ndarray
    Mc: np.ndarray

    def D(self, speed: float) -> np.ndarray:
        return self.C + speed * self.G

    def K(self, speed: float) -> np.ndarray:
        return self.K0 - speed**2 * self.Mc


def speed_operators(model: SpindleModel, scale: float = 1000.0) -> SpeedOperators:
    """G = (D(s) - D(0)) / s and Mc = (K(0) - K(s)) / s^2 of ``model.reduced_operators`` at
    s = ``scale`` rad/s (s = 1 would be D(1) - D(0); a speed of the order of the operating ones keeps
    the difference of K, ~1e10 N/m against Mc ~ 10 kg, clear of cancellation). D is affine and K
    quadratic in Omega: tests/test_runup.py checks both at other speeds."""
    M, C, K0 = model.reduced_operators(0.0)
    _, Ds, Ks = model.reduced_operators(scale)
    return SpeedOperators(M, C, (Ds - C) / scale, K0, (K0 - Ks) / scale**2)


def unbalance_force(model: SpindleModel, angle: float, speed: float, acceleration: float,
                    out: np.ndarray | None = None) -> np.ndarray:
    """Reduced unbalance force of the pulley at rotation angle ``angle`` [rad], speed [rad/s] and
    angular acceleration [rad/s^2]: m e (Omega^2 cos phi + Omega' sin phi, Omega^2 sin phi -
    Omega' cos phi) on the pulley's (y, z) (module docstring)."""
    if out is None:
        out = np.zeros(model.reduced.size)
    d = model.params.disk
    me = d.mass * d.eccentricity
    i = model.interface_index(d.node).start
    c, s = math.cos(angle), math.sin(angle)
    out[i + 1] = me * (speed * speed * c + acceleration * s)
    out[i + 2] = me * (speed * speed * s - acceleration * c)
    return out


# --------------------------------------------------------------------------------------------------
# The integrator
# --------------------------------------------------------------------------------------------------

#: when a bearing set's quasi-static state is solved again as the speed moves (here and in the bearing
#: FMU): a change of more than max(RESOLVE_RELATIVE x the solved speed, RESOLVE_ABSOLUTE)
RESOLVE_RELATIVE = 0.01
RESOLVE_ABSOLUTE = 20.0 * RPM  # rad/s


def mid_step_speed(speed: float, previous_speed: float, previous_time: float, time: float,
                   step: float) -> tuple[float, float]:
    """(Omega_m, Omega') over a step [time, time + step] of a host that gives the speed at the start
    of each step: Omega' = (speed - previous_speed) / (time - previous_time), the slope of the last
    two inputs [rad/s^2] (0 without a previous one), and Omega_m = speed + Omega' step / 2 [rad/s],
    the mid-step speed, which integrates a piecewise-linear schedule exactly (the spindle and the
    bearing FMUs)."""
    dt = time - previous_time
    acc = (speed - previous_speed) / dt if dt > 0 else 0.0
    if acc == 0.0:
        return speed, 0.0
    return speed + 0.5 * acc * step, acc


def needs_resolve(speed: float, solved_speed: float, relative: float = RESOLVE_RELATIVE,
                  absolute: float = RESOLVE_ABSOLUTE) -> bool:
    """True when ``speed`` [rad/s] has moved from ``solved_speed`` by more than
    max(relative x |solved_speed|, absolute) (both 0: at any change)."""
    return speed != solved_speed and abs(speed - solved_speed) > max(relative * abs(solved_speed), absolute)


@dataclass
class RunupAttachment:
    """A bearing set on the reduced coordinates ``index`` whose dynamic state is re-prepared by
    ``prepare(speed [rad/s]) -> DynamicState``."""

    prepare: Callable
    index: slice
    name: str = ""
    state: object = None
    speed: float = float("nan")  # the speed the state was prepared at [rad/s]
    preparations: int = 0
    cage_angle0: float = 0.0  # cage angle [rad] and shaft angle [rad] when the state was prepared
    shaft_angle0: float = 0.0

    def cage_angle(self, shaft_angle: float) -> float:
        """Cage angle [rad] at the shaft angle phi: continuous across re-preparations, turning at the
        prepared state's cage speed / shaft speed ratio since the last one."""
        if self.state is None or not self.speed > 0:
            return self.cage_angle0
        return self.cage_angle0 + self.state.cage_speed / self.speed * (shaft_angle - self.shaft_angle0)

    def prepare_at(self, speed: float, shaft_angle: float = 0.0):
        theta = self.cage_angle(shaft_angle)
        self.state = self.prepare(speed)
        self.speed = float(speed)
        self.cage_angle0, self.shaft_angle0 = theta, float(shaft_angle)
        self.preparations += 1


class RunupSpindle:
    """Generalised-alpha integration of the reduced spindle under a speed profile (module docstring).

    ``model``: the :class:`SpindleModel` (its ``linear_supports_active`` decides whether the linear
    supports act); ``profile``: :class:`SpeedProfile`, :class:`CallableProfile`, a (times, speeds)
    pair or a function of t [rad/s]; ``dt``: the fixed step [s]; ``attachments``: bearing sets
    (:class:`RunupAttachment`), none for the linear supports alone.
    """

    def __init__(self, model: SpindleModel, profile, dt: float, attachments=(), rho_inf: float = 0.8,
                 refactor_tolerance: float = 1e-3, reprepare_relative: float = RESOLVE_RELATIVE,
                 reprepare_absolute: float = RESOLVE_ABSOLUTE, tol: float = 1e-12, max_iterations: int = 30,
                 duration: float | None = None):
        if not (dt > 0 and math.isfinite(dt)):
            raise ValueError(f"time step = {dt} s must be > 0")
        if not refactor_tolerance > 0:
            raise ValueError(f"refactor_tolerance = {refactor_tolerance}: allowed > 0")
        if not (reprepare_relative >= 0 and reprepare_absolute >= 0):
            raise ValueError("reprepare_relative and reprepare_absolute must be >= 0")
        self.model = model
        self.profile = as_profile(profile, duration)
        self.dt = float(dt)
        self.attachments = list(attachments)
        self.scheme = GeneralizedAlpha(rho_inf)
        self.refactor_tolerance = refactor_tolerance
        self.reprepare_relative, self.reprepare_absolute = reprepare_relative, reprepare_absolute
        self.tol, self.max_iterations = tol, max_iterations
        self.ops = ops = speed_operators(model)
        n = ops.M.shape[0]
        z = np.zeros((n, n))
        op = self.scheme.operators
        # the operators are linear in (M, D, K): their parts, once
        base = op(ops.M, ops.C, ops.K0, dt)
        gyro = op(z, ops.G, z, dt)
        cent = op(z, z, ops.Mc, dt)  # multiplies -Omega^2
        self.c0, self.c1, self.c2 = base[4], base[5], base[6]
        self._keff = (base[0], gyro[0], cent[0])
        self._abc = tuple(np.ascontiguousarray(np.hstack(p[1:4])) for p in (base, gyro, cent))
        self.n = n
        self.q = np.zeros(n)
        self.v = np.zeros(n)
        self.a = np.zeros(n)
        self.time = 0.0
        self.f_now = np.zeros(n)  # external + bearing force at the current time
        self._fu = np.zeros(n)
        self._ref_speed = None
        self._einv = None
        self.refactorizations = 0
        self.corrections = 0
        self.newton_iterations = 0
        w0 = self.profile.speed(0.0)
        for att in self.attachments:
            if att.state is None:
                att.prepare_at(w0)

    # -- pieces -------------------------------------------------------------------------------
    def speed(self, t: float) -> float:
        return self.profile.speed(t)

    def k_eff(self, speed: float) -> np.ndarray:
        b, g, c = self._keff
        return b + speed * g - speed * speed * c

    def external_force(self, t: float) -> np.ndarray:
        p = self.profile
        return self.model.gravity_red + unbalance_force(self.model, p.angle(t), p.speed(t), p.acceleration(t), self._fu)

    def _bearing_time(self, att: RunupAttachment, t: float) -> float:
        """The time at which the attachment's state puts its balls where the cage is now (the cage
        angle is continuous across re-preparations)."""
        if att.speed > 0 and att.state.cage_speed != 0:
            return att.cage_angle(self.profile.angle(t)) / att.state.cage_speed
        return t

    def bearing_forces(self, q: np.ndarray, t: float, tangent: bool = True):
        f = np.zeros(self.n)
        k = np.zeros((self.n, self.n)) if tangent else None
        for att in self.attachments:
            fs, ks = dynamic_force(att.state, q[att.index], self._bearing_time(att, t), tangent)
            f[att.index] += fs
            if tangent:
                k[att.index, att.index] += ks
        return f, k

    def _reprepare(self, speed: float, t: float) -> None:
        for att in self.attachments:
            if needs_resolve(speed, att.speed, self.reprepare_relative, self.reprepare_absolute):
                att.prepare_at(speed, self.profile.angle(t))

    def _factor(self, speed: float) -> None:
        self._einv = np.linalg.inv(self.k_eff(speed))
        self._ref_speed = speed
        self.refactorizations += 1

    # -- state --------------------------------------------------------------------------------
    def set_state(self, q, v, time: float = 0.0, acceleration=None):
        """q, v at ``time``; the acceleration follows from the equation of motion unless given."""
        self.q = np.array(q, dtype=float)
        self.v = np.array(v, dtype=float)
        self.time = float(time)
        w = self.speed(time)
        fb, _ = self.bearing_forces(self.q, time, tangent=False)
        self.f_now = self.external_force(time) + fb
        if acceleration is not None:
            self.a = np.array(acceleration, dtype=float)
        else:
            self.a = np.linalg.solve(self.ops.M, self.f_now - self.ops.D(w) @ self.v - self.ops.K(w) @ self.q)

    def static_start(self):
        """At rest in the static deflection under gravity at the profile's first speed (linear
        supports), or, with bearing sets, the co-simulation's start (each set linearised about its
        operating point, :meth:`CoupledSpindle.linearised_static_start`); the acceleration from the
        equation of motion with the unbalance acting. Returns q."""
        w = self.speed(0.0)
        K = self.ops.K(w)
        if not self.attachments:
            q = np.linalg.solve(K, self.model.gravity_red)
            self.set_state(q, np.zeros(self.n), 0.0)
            return q
        q_lin = np.zeros(self.n)
        for att in self.attachments:
            q_lin[att.index] = att.state.q0
        fb, kb = self.bearing_forces(q_lin, 0.0)
        q = np.linalg.solve(K + kb, self.model.gravity_red + fb + kb @ q_lin)
        a = np.linalg.solve(self.ops.M, self.external_force(0.0) + fb - kb @ (q - q_lin) - K @ q)
        self.set_state(q, np.zeros(self.n), 0.0, a)
        return q

    # -- stepping -----------------------------------------------------------------------------
    def _rhs(self, w0: float, w1: float, f1: np.ndarray) -> np.ndarray:
        af = self.scheme.alpha_f
        x = np.concatenate([self.q, self.v, self.a])
        ab, ag, ac = self._abc
        rhs = (1 - af) * f1 + af * self.f_now + ab @ x
        if w1 != 0.0:
            rhs += w1 * (ag @ x) - (w1 * w1) * (ac @ x)
        if w1 != w0:  # the ends of the step at their own speeds
            ops = self.ops
            rhs += af * ((w0 * w0 - w1 * w1) * (ops.Mc @ self.q) + (w1 - w0) * (ops.G @ self.v))
        return rhs

    def _solve_linear(self, w0: float, w1: float, rhs: np.ndarray) -> np.ndarray:
        if (self._einv is None or abs(w1 - self._ref_speed) * self.dt > self.refactor_tolerance
                or (w1 == w0 and w1 != self._ref_speed)):  # a new constant speed: factor it once
            self._factor(w1)
        q = self._einv @ rhs
        if w1 == self._ref_speed:
            return q
        K = self.k_eff(w1)
        for _ in range(self.max_iterations):
            dq = self._einv @ (rhs - K @ q)
            q += dq
            self.corrections += 1
            if np.max(np.abs(dq)) <= self.tol * max(1e-300, np.max(np.abs(q))):
                return q
        self._factor(w1)  # did not converge: solve at the current speed
        return self._einv @ rhs

    def step(self) -> np.ndarray:
        """One step of size dt; returns the reduced coordinates at its end."""
        dt, af = self.dt, self.scheme.alpha_f
        t0, t1 = self.time, self.time + dt
        w0, w1 = self.speed(t0), self.speed(t1)
        if self.attachments:
            self._reprepare(w1, t1)
        f1 = self.external_force(t1).copy()
        rhs = self._rhs(w0, w1, f1)
        q, v, a = self.q, self.v, self.a
        if not self.attachments:
            q_new = self._solve_linear(w0, w1, rhs)
            fb = 0.0
        else:
            K_eff = self.k_eff(w1)
            q_new = q + dt * v
            for it in range(self.max_iterations):
                fb, kb = self.bearing_forces(q_new, t1)
                r = K_eff @ q_new - rhs - (1 - af) * fb
                dq = sla.solve(K_eff + (1 - af) * kb, -r, assume_a="gen", check_finite=False)
                q_new = q_new + dq
                if np.max(np.abs(dq)) <= self.tol * max(1e-6, np.max(np.abs(q_new))):
                    break
            else:
                raise RuntimeError(f"Newton did not converge at t = {t1:.9g} s (last correction "
                                   f"{np.max(np.abs(dq)):.3g} m)")
            self.newton_iterations += it + 1
        a_new = self.c0 * (q_new - q) - self.c1 * v - self.c2 * a
        self.v = self.scheme.velocity(q_new, q, v, a, a_new, dt)
        self.q, self.a = q_new, a_new
        self.f_now = f1 + fb
        self.time = t1
        return q_new

    def run(self, n_steps: int, record_index=None, every: int = 1):
        """Advance ``n_steps``; returns (times, records): the coordinates ``record_index`` (all if
        None) after every ``every``-th step."""
        idx = slice(None) if record_index is None else record_index
        times, out = [], []
        for k in range(1, int(n_steps) + 1):
            q = self.step()
            if k % every == 0:
                times.append(self.time)
                out.append(q[idx].copy())
        return np.array(times), np.array(out)


def linear_supports_runup(model: SpindleModel, profile, dt: float, **kwargs) -> RunupSpindle:
    """The spindle on the linear supports of its parameters (they must be active)."""
    if not model.params.linear_supports_active:
        raise ValueError("linear_supports_runup: the model's linear_supports_active is False; "
                         "allowed: a SpindleModel with linear_supports_active=True")
    return RunupSpindle(model, profile, dt, (), **kwargs)


def steady_unbalance_amplitude(model: SpindleModel, speed: float, dof: int) -> complex:
    """Complex steady-state amplitude of reduced coordinate ``dof`` under the unbalance at constant
    ``speed`` (linear supports): (K - Omega^2 M + i Omega D) X = m e Omega^2 (e_y - i e_z) - the
    frequency-domain reference of a run-up's dwell."""
    M, D, K = model.reduced_operators(speed)
    d = model.params.disk
    i = model.interface_index(d.node).start
    U = np.zeros(M.shape[0], dtype=complex)
    me = d.mass * d.eccentricity * speed**2
    U[i + 1], U[i + 2] = me, -1j * me
    return complex(np.linalg.solve(K - speed**2 * M + 1j * speed * D, U)[dof])
