"""The spindle subsystem: FE rotor + Rayleigh damping + Craig-Bampton reduction + time stepping.

This is what the spindle FMU wraps and what the monolithic reference integrates. The linear part is
integrated by the generalised-alpha method (Chung & Hulbert 1993; rho_inf = 1 is the Newmark
average-acceleration rule): unconditionally stable and second-order accurate, so the step is
limited by accuracy and by the coupling, not by the highest retained frequency; rho_inf < 1 damps
the stiff, overdamped high modes that stiffness-proportional damping creates and that the
trapezoidal rule would keep ringing (|amplification| -> 1).

Bearing forces enter on the interface DOFs. Inside a step they can be treated as

    f_b(q) = F0 - K_b (q_b - q0)                (interface-Jacobian coupling)

with F0 the force at the reference displacement q0 and K_b the bearing tangent stiffness; K_b = 0
gives plain zero-order hold.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from .beam import DOF_PER_NODE, ShaftElement
from .reduction import ReducedModel, craig_bampton
from .rotor import RayleighDamping, RigidDisk, Rotor, STANDARD_GRAVITY, fit_rayleigh_damping, rayleigh_coefficients
from ._jit import JIT, njit as _njit


@dataclass(frozen=True)
class SpindleParameters:
    """Everything that defines the spindle subsystem, in SI units.

    ``bearing_nodes``: nodes of the bearing sets (front first); ``nose_node``: the spindle nose
    (cutting end); ``supports``: linear supports used for the damping fit and, when
    ``linear_supports_active``, in the dynamics too (the standalone rotor check);
    ``zeta``: the two measured damping ratios (paper Eq. 22: 0.1214, 0.0625);
    ``damping_frequencies``: the two frequencies [rad/s] they were measured at (Eq. 21), or None to
    fit them to the first two bending modes of the rotor on ``supports``.
    """

    elements: tuple
    disk: RigidDisk
    nose_node: int
    bearing_nodes: tuple
    supports: tuple
    zeta: tuple = (0.1214, 0.0625)
    damping_frequencies: tuple | None = None
    shear: bool = True
    centrifugal_softening: bool = False
    gravity: tuple = (0.0, 0.0, -STANDARD_GRAVITY)
    linear_supports_active: bool = True

    @property
    def interface_nodes(self) -> tuple:
        """Nodes kept physical: bearing sets, pulley, nose (in that order, without repeats)."""
        return tuple(dict.fromkeys((*self.bearing_nodes, self.disk.node, self.nose_node)))


@dataclass
class SpindleModel:
    """Full and reduced operators of the spindle at one speed."""

    params: SpindleParameters
    n_modes: int
    rotor: Rotor = field(init=False)
    damping: RayleighDamping = field(init=False)
    reduced: ReducedModel = field(init=False)

    def __post_init__(self):
        p = self.params
        self.rotor = Rotor(p.elements, (p.disk,), p.shear, p.centrifugal_softening)
        for n in p.bearing_nodes:
            self.rotor.check_node(n, "bearing node")
        self.rotor.check_node(p.nose_node, "nose node")
        if p.damping_frequencies is None:
            self.damping = fit_rayleigh_damping(self.rotor, p.supports, *p.zeta)
        else:
            w1, w2 = p.damping_frequencies
            self.damping = RayleighDamping(*rayleigh_coefficients(w1, w2, *p.zeta), w1, w2, *p.zeta)
        self.support_K, self.support_C = self.rotor.support_matrices(p.supports)
        self.reduced = craig_bampton(self.rotor, p.interface_nodes, self.n_modes)
        # damping on the stiffness the ratios were fitted on (shaft + supports)
        self.C_full = self.damping.matrix(self.rotor.M, self.rotor.K + self.support_K)
        red = self.reduced
        self.C_red = red.reduce_matrix(self.C_full)
        active = 1.0 if p.linear_supports_active else 0.0
        self.Ksup_red = active * red.reduce_matrix(self.support_K)
        self.Csup_red = active * red.reduce_matrix(self.support_C)
        self.gravity_red = red.reduce_force(self.rotor.gravity_force(p.gravity))

    # -- operators ---------------------------------------------------------------------------
    def full_operators(self, speed: float, with_supports: bool = True):
        """(M, C, G, K) of the full model; K includes -Omega^2 Mc and optionally the supports."""
        r = self.rotor
        K = r.stiffness_at(speed) + (self.support_K if with_supports else 0.0)
        C = self.C_full + (self.support_C if with_supports else 0.0)
        return r.M, C, r.G, K

    def reduced_operators(self, speed: float):
        """(M, D, K) of the reduced model at ``speed``: D = C + Omega G (+ supports)."""
        red = self.reduced
        D = self.C_red + self.Csup_red + speed * red.G
        K = red.K - speed**2 * red.Mc + self.Ksup_red
        return red.M, D, K

    def interface_index(self, node: int) -> slice:
        """Slice of the reduced coordinates holding the 5 DOFs of interface ``node``."""
        k = self.reduced.interface_nodes.index(node)
        return slice(DOF_PER_NODE * k, DOF_PER_NODE * (k + 1))

    def unbalance_red(self, time: float, speed: float, out: np.ndarray | None = None) -> np.ndarray:
        """Reduced unbalance force (the pulley node is physical, so it lands on its DOFs); ``out``
        (zeros elsewhere) is filled in place when given."""
        if out is None:
            out = np.zeros(self.reduced.size)
        d = self.params.disk
        amp = d.mass * d.eccentricity * speed**2
        i = self.interface_index(d.node).start
        out[i + 1] = amp * math.cos(speed * time)
        out[i + 2] = amp * math.sin(speed * time)
        return out


@dataclass(frozen=True)
class GeneralizedAlpha:
    """Coefficients of the generalised-alpha method (Chung & Hulbert 1993) for a spectral radius
    ``rho_inf`` at infinite frequency: second order for any rho_inf in [0, 1]; rho_inf = 1 is the
    average-acceleration (trapezoidal) Newmark rule, rho_inf < 1 damps the unresolved high modes.

    alpha_m = (2 rho - 1)/(rho + 1), alpha_f = rho/(rho + 1), gamma = 1/2 - alpha_m + alpha_f,
    beta = (1 - alpha_m + alpha_f)^2 / 4; the equation of motion holds at t_{n+1-alpha}:
    (1-am) M a1 + am M a0 + (1-af)(D v1 + K q1) + af (D v0 + K q0) = (1-af) f1 + af f0.
    """

    rho_inf: float = 0.8

    def __post_init__(self):
        if not 0.0 <= self.rho_inf <= 1.0:
            raise ValueError(f"rho_inf = {self.rho_inf}: allowed [0, 1]")

    @property
    def alpha_m(self):
        return (2 * self.rho_inf - 1) / (self.rho_inf + 1)

    @property
    def alpha_f(self):
        return self.rho_inf / (self.rho_inf + 1)

    @property
    def gamma(self):
        return 0.5 - self.alpha_m + self.alpha_f

    @property
    def beta(self):
        return 0.25 * (1 - self.alpha_m + self.alpha_f) ** 2

    def operators(self, M, D, K, dt):
        """(K_eff, A, B, C, c0, c1, c2): K_eff q1 = (1-af) f1 + af f0 + A q0 + B v0 + C a0, and
        a1 = c0 (q1 - q0) - c1 v0 - c2 a0."""
        am, af, g, b = self.alpha_m, self.alpha_f, self.gamma, self.beta
        c0, c1, c2 = 1 / (b * dt**2), 1 / (b * dt), 1 / (2 * b) - 1
        K_eff = (1 - am) * c0 * M + (1 - af) * g * dt * c0 * D + (1 - af) * K
        A = (1 - am) * c0 * M + (1 - af) * g * dt * c0 * D - af * K
        B = (1 - am) * c1 * M - (1 - af) * (1 - g * dt * c1) * D - af * D
        C = ((1 - am) * c2 - am) * M - (1 - af) * dt * (1 - g - g * c2) * D
        return K_eff, A, B, C, c0, c1, c2

    def velocity(self, q1, q0, v0, a0, a1, dt):
        return v0 + dt * ((1 - self.gamma) * a0 + self.gamma * a1)


class NewmarkStepper:
    """Generalised-alpha integration (average acceleration for rho_inf = 1) of
    M a + D v + K q = f_ext(t) + b - K_b q_b on the reduced model.

    ``b - K_b q_b`` is the bearing force linearised inside a coupling interval (interface-Jacobian
    coupling: ``b = F0 + K_b q0``) on the leading boundary coordinates; K_b = 0 is zero-order hold.
    ``step(f_next)`` advances one step of size ``dt`` with the external force ``f_next`` at its end;
    ``advance_rotating`` takes several steps under a constant plus a rotating force (the spindle
    FMU's coupling interval) in one call.

    A changing K_b never refactors the effective matrix: it acts only on the few coordinates ``idx``
    where it is non-zero (the bearing sets' DOFs), so with E the constant effective matrix (inverted
    once), S = (1 - alpha_f) K_b[idx, idx], W = E^-1[:, idx] and G = E^-1[idx, idx],

        (E + U S U^T)^-1 r = x - W H x[idx],   x = E^-1 r,   H = S (I + G S)^-1

    (Woodbury's identity in the form that needs no inverse of S: K_b may be singular, e.g. the zero
    axial row and column of a constant-force set). Per coupling interval: one solve of size len(idx).
    """

    def __init__(self, M, D, K, dt: float, n_boundary: int, rho_inf: float = 0.8):
        if not dt > 0:
            raise ValueError(f"internal step = {dt} s must be > 0")
        self.M, self.D, self.K, self.dt = M, D, K, dt
        self.nb = n_boundary
        self.scheme = GeneralizedAlpha(rho_inf)
        self.base_eff, self.A, self.B, self.C, self.c0, self.c1, self.c2 = self.scheme.operators(M, D, K, dt)
        self._Kb = None
        self._einv = np.ascontiguousarray(np.linalg.inv(self.base_eff))  # the constant part, once
        n = M.shape[0]
        self._abc = np.ascontiguousarray(np.hstack([self.A, self.B, self.C]))
        self._coef = np.array([self.scheme.alpha_f, self.c0, self.c1, self.c2, self.scheme.gamma, dt])
        self.q = np.zeros(n)
        self.v = np.zeros(n)
        self.a = np.zeros(n)
        self.f = np.zeros(n)  # external force at the current time
        self._bfull = np.zeros(n)  # b on the first nb coordinates, zeros elsewhere
        self.b = self._bfull[:n_boundary]
        self._idx = np.zeros(0, dtype=np.int64)
        self._Kbs = np.zeros((0, 0))
        self._W = np.zeros((n, 0))
        self._H = np.zeros((0, 0))
        self._rot = None

    @property
    def Kb(self) -> np.ndarray:
        """K_b on the boundary coordinates (n_b x n_b) as currently applied."""
        Kb = np.zeros((self.nb, self.nb))
        Kb[np.ix_(self._idx, self._idx)] = self._Kbs
        return Kb

    def set_state(self, q, v, f):
        """Set displacement, velocity and the external force now; the acceleration follows from the
        equation of motion (with the current interface force)."""
        self.q = np.array(q, dtype=float)
        self.v = np.array(v, dtype=float)
        self.f = np.array(f, dtype=float)
        self.a = np.linalg.solve(self.M, self._total_force(self.f, self.q) - self.D @ self.v - self.K @ self.q)

    def _total_force(self, f, q):
        out = f.copy()
        nb = self.nb
        out[:nb] += self.b - self.Kb @ q[:nb]
        return out

    def set_interface(self, Kb, b):
        """Bearing force b - K_b q_b for the next steps (K_b: n_b x n_b on the boundary coordinates)."""
        self._bfull[:] = 0.0
        self._bfull[: self.nb] = b
        self.set_interface_stiffness(Kb)

    def set_interface_stiffness(self, Kb):
        """K_b for the next steps: the Woodbury factors on the coordinates where it is non-zero."""
        if Kb is None or not np.any(Kb):
            self._Kb = None
            self._idx = np.zeros(0, dtype=np.int64)
            self._Kbs = np.zeros((0, 0))
            self._W = np.zeros((self.M.shape[0], 0))
            self._H = np.zeros((0, 0))
            return
        if self._Kb is not None and np.array_equal(Kb, self._Kb):
            return
        Kb = np.array(Kb, dtype=float, copy=True)
        nz = Kb != 0
        idx = np.flatnonzero(nz.any(axis=0) | nz.any(axis=1)).astype(np.int64)
        self.set_interface_local(idx, Kb[np.ix_(idx, idx)])
        self._Kb = Kb

    def set_interface_local(self, idx, Kbs, b_local=None):
        """K_b given on the boundary coordinates ``idx`` only (``Kbs``: len(idx) squared, may be
        singular), and optionally b there (zeros elsewhere): the fast path of a coupling interval."""
        idx = np.asarray(idx, dtype=np.int64)
        self._idx = idx
        self._Kbs = np.ascontiguousarray(Kbs, dtype=float)
        if JIT:
            self._W, self._H = _woodbury_jit(self._einv, idx, self._Kbs, float(self.scheme.alpha_f))
        else:
            S = (1 - self.scheme.alpha_f) * self._Kbs
            G = self._einv[np.ix_(idx, idx)]
            self._W = self._einv[:, idx]
            self._H = np.linalg.solve((np.eye(idx.size) + G @ S).T, S.T).T
        if b_local is not None:
            self._bfull[:] = 0.0
            self._bfull[idx] = b_local
        self._Kb = None

    def step(self, f_next: np.ndarray):
        """Advance one step; ``f_next`` is the external force (without the interface force) at the end."""
        f_next = np.asarray(f_next, dtype=float)
        if JIT:
            _steps_jit(1, 0.0, f_next, np.zeros(0, dtype=np.int64), 0.0, 0.0, 0.0, self.q, self.v, self.a, self.f,
                       self._abc, self._einv, self._W, self._H, self._idx, self._Kbs, self._bfull, self._coef)
            return self.q.copy()
        af = self.scheme.alpha_f
        q, v, a = self.q, self.v, self.a
        rhs = (1 - af) * f_next + af * self.f + self._abc @ np.concatenate([q, v, a])
        idx = self._idx
        rhs += self._bfull
        rhs[idx] -= af * (self._Kbs @ q[idx])
        q_new = self._einv @ rhs
        if idx.size:
            q_new -= self._W @ (self._H @ q_new[idx])
        a_new = self.c0 * (q_new - q) - self.c1 * v - self.c2 * a
        self.v[:] = self.scheme.velocity(q_new, q, v, a, a_new, self.dt)
        self.q[:], self.a[:] = q_new, a_new
        self.f[:] = f_next
        return self.q.copy()

    def advance_interval(self, n_steps: int, t_start: float, f_static, dof: int, amplitude: float, speed: float,
                         idx, Kbs, force_local, q0_local=None, out_index=None, disp_out=None, vel_out=None,
                         phase: float = 0.0) -> float:
        """One coupling interval in one call (the spindle FMU's doStep): the interface K_b = ``Kbs`` on
        the coordinates ``idx`` with b = ``force_local`` + Kbs q0 (q0 = ``q0_local``, or q[idx] now if
        None), the external force now (f_static plus the rotating force at ``t_start``),
        :meth:`advance_rotating`, and q[out_index], v[out_index] into ``disp_out``, ``vel_out`` (flat,
        optional). The rotating force is amplitude (cos, sin)(speed t + ``phase``) [rad] (phase 0: the
        constant-speed unbalance; a speed schedule passes phi - speed t - delta, see the spindle FMU).
        Returns q . q (not finite: the state is not)."""
        if out_index is None:
            out_index, disp_out, vel_out = _NO_INDEX, _NO_VALUES, _NO_VALUES
        if JIT:
            if idx is not self._idx:
                idx = np.asarray(idx, dtype=np.int64)
                m = idx.size
                self._W, self._H = np.empty((self.M.shape[0], m)), np.empty((m, m))
            rot = self._rot
            if rot is None or rot[0] != dof:
                rot = self._rot = np.array([dof], dtype=np.int64)
            self._idx, self._Kbs, self._Kb = idx, Kbs, None
            use_q0 = q0_local is not None
            return _interval_jit(n_steps, t_start, f_static, rot, amplitude, speed, float(phase), self.q, self.v,
                                 self.a, self.f,
                                 self._abc, self._einv, self._W, self._H, idx, Kbs, self._bfull, self._coef,
                                 force_local, q0_local if use_q0 else force_local, use_q0, out_index, disp_out, vel_out)
        q0 = self.q[idx] if q0_local is None else q0_local
        self.set_interface_local(idx, Kbs, force_local + Kbs @ q0)
        self.f[:] = f_static
        self.f[dof] += amplitude * math.cos(speed * t_start + phase)
        self.f[dof + 1] += amplitude * math.sin(speed * t_start + phase)
        self.advance_rotating(n_steps, t_start, f_static, dof, amplitude, speed, phase)
        if out_index.size:
            disp_out[:] = self.q[out_index]
            vel_out[:] = self.v[out_index]
        return float(self.q @ self.q)

    def advance_rotating(self, n_steps: int, t_start: float, f_static, dof: int, amplitude: float, speed: float,
                         phase: float = 0.0):
        """``n_steps`` steps under f_static + a rotating force of ``amplitude`` on DOFs (dof, dof + 1):
        amplitude (cos, sin)(speed t + phase) (the pulley unbalance), t = t_start + k dt."""
        if JIT:
            _steps_jit(int(n_steps), float(t_start), f_static, np.array([dof], dtype=np.int64), float(amplitude),
                       float(speed), float(phase), self.q, self.v, self.a, self.f, self._abc, self._einv, self._W, self._H,
                       self._idx, self._Kbs, self._bfull, self._coef)
            return self.q
        f = np.array(f_static, dtype=float)
        for k in range(1, int(n_steps) + 1):
            t = t_start + k * self.dt
            f[dof] = f_static[dof] + amplitude * math.cos(speed * t + phase)
            f[dof + 1] = f_static[dof + 1] + amplitude * math.sin(speed * t + phase)
            self.step(f)
        return self.q


# -- compiled kernels (numba, when importable; SPINDLECOSIM_JIT=0 selects the numpy code above) -----

_NO_INDEX = np.zeros(0, dtype=np.int64)
_NO_VALUES = np.zeros(0)


@_njit(fast=True)
def _woodbury_into(einv, idx, kbs, af, W, H):
    """W = E^-1[:, idx], H = S (I + G S)^-1 with S = (1 - af) kbs, G = E^-1[idx, idx]."""
    n, m = einv.shape[0], idx.size
    for i in range(n):
        for j in range(m):
            W[i, j] = einv[i, idx[j]]
    # M^T H^T = S^T with M = I + G S: Gaussian elimination with partial pivoting
    G = np.empty((m, m))
    S = np.empty((m, m))
    Mt = np.empty((m, m))
    X = np.empty((m, m))
    for i in range(m):
        for j in range(m):
            G[i, j] = einv[idx[i], idx[j]]
            S[i, j] = (1 - af) * kbs[i, j]
    for i in range(m):
        for j in range(m):
            X[i, j] = S[j, i]
            acc = 0.0
            for k in range(m):
                acc += G[j, k] * S[k, i]
            Mt[i, j] = acc + (1.0 if i == j else 0.0)
    for c in range(m):
        p = c
        big = abs(Mt[c, c])
        for r in range(c + 1, m):
            if abs(Mt[r, c]) > big:
                big, p = abs(Mt[r, c]), r
        if p != c:
            for k in range(m):
                Mt[c, k], Mt[p, k] = Mt[p, k], Mt[c, k]
                X[c, k], X[p, k] = X[p, k], X[c, k]
        piv = Mt[c, c]
        for r in range(c + 1, m):
            fac = Mt[r, c] / piv
            if fac != 0.0:
                for k in range(c, m):
                    Mt[r, k] -= fac * Mt[c, k]
                for k in range(m):
                    X[r, k] -= fac * X[c, k]
    for c in range(m - 1, -1, -1):
        for k in range(m):
            acc = X[c, k]
            for j in range(c + 1, m):
                acc -= Mt[c, j] * X[j, k]
            X[c, k] = acc / Mt[c, c]
    for i in range(m):
        for j in range(m):
            H[i, j] = X[j, i]

@_njit
def _woodbury_jit(einv, idx, kbs, af):
    W = np.empty((einv.shape[0], idx.size))
    H = np.empty((idx.size, idx.size))
    _woodbury_into(einv, idx, kbs, af, W, H)
    return W, H

@_njit(fast=True)
def _steps_jit(n_steps, t_start, f_static, rot, amp, speed, phase, q, v, a, f, abc, einv, W, H, idx, kbs, bfull, coef):
    af, c0, c1, c2, g, dt = coef[0], coef[1], coef[2], coef[3], coef[4], coef[5]
    n = q.size
    m = idx.size
    y = np.empty(3 * n)  # [q, v, a]: one contiguous operand for the [A B C] product
    rhs = np.empty(n)
    qn = np.empty(n)
    fn = np.empty(n)
    qb = np.empty(m)
    yb = np.empty(m)
    for k in range(1, n_steps + 1):
        for i in range(n):
            fn[i] = f_static[i]
            y[i] = q[i]
            y[n + i] = v[i]
            y[2 * n + i] = a[i]
        if rot.size:  # the rotating force at the end of the step
            t = t_start + k * dt
            fn[rot[0]] = f_static[rot[0]] + amp * math.cos(speed * t + phase)
            fn[rot[0] + 1] = f_static[rot[0] + 1] + amp * math.sin(speed * t + phase)
        for i in range(n):
            s = 0.0
            for j in range(3 * n):
                s += abc[i, j] * y[j]
            rhs[i] = (1 - af) * fn[i] + af * f[i] + s + bfull[i]
        for j in range(m):
            qb[j] = q[idx[j]]
        for i in range(m):
            s = 0.0
            for j in range(m):
                s += kbs[i, j] * qb[j]
            rhs[idx[i]] -= af * s
        for i in range(n):
            s = 0.0
            for j in range(n):
                s += einv[i, j] * rhs[j]
            qn[i] = s
        if m:
            for j in range(m):
                qb[j] = qn[idx[j]]
            for i in range(m):
                s = 0.0
                for j in range(m):
                    s += H[i, j] * qb[j]
                yb[i] = s
            for i in range(n):
                s = 0.0
                for j in range(m):
                    s += W[i, j] * yb[j]
                qn[i] -= s
        for i in range(n):
            an = c0 * (qn[i] - q[i]) - c1 * v[i] - c2 * a[i]
            v[i] = v[i] + dt * ((1 - g) * a[i] + g * an)
            a[i] = an
            q[i] = qn[i]
            f[i] = fn[i]

@_njit(fast=True)
def _interval_jit(n_steps, t_start, f_static, rot, amp, speed, phase, q, v, a, f, abc, einv, W, H, idx, kbs, bfull, coef,
             force_local, q0_local, use_q0, out_index, disp_out, vel_out):
    """A coupling interval: b = F + K q0 on idx, the Woodbury factors, the external force now,
    n_steps steps, the outputs q[out_index], v[out_index]; returns q . q (finite check)."""
    m = idx.size
    for i in range(bfull.size):
        bfull[i] = 0.0
    for i in range(m):
        s = force_local[i]
        for j in range(m):
            s += kbs[i, j] * (q0_local[j] if use_q0 else q[idx[j]])
        bfull[idx[i]] = s
    _woodbury_into(einv, idx, kbs, coef[0], W, H)
    for i in range(f.size):
        f[i] = f_static[i]
    f[rot[0]] += amp * math.cos(speed * t_start + phase)
    f[rot[0] + 1] += amp * math.sin(speed * t_start + phase)
    _steps_jit(n_steps, t_start, f_static, rot, amp, speed, phase, q, v, a, f, abc, einv, W, H, idx, kbs, bfull, coef)
    for i in range(out_index.size):
        disp_out[i] = q[out_index[i]]
        vel_out[i] = v[out_index[i]]
    s = 0.0
    for i in range(q.size):
        s += q[i] * q[i]
    return s


def warm_up() -> float:
    """Compile (or load from the cache) the stepping kernels now, not in the first step; returns the
    seconds it took (0 without numba)."""
    if not JIT:
        return 0.0
    import time

    t0 = time.perf_counter()
    st = NewmarkStepper(np.eye(2), np.zeros((2, 2)), np.eye(2), 0.1, 2)
    one = np.ones(2)
    st.advance_interval(1, 0.0, one, 0, 0.0, 1.0, np.array([0], dtype=np.int64), np.ones((1, 1)), np.ones(1),
                        None, np.array([0], dtype=np.int64), np.zeros(1), np.zeros(1))
    st.step(one)
    st.set_interface_local(np.array([0], dtype=np.int64), np.ones((1, 1)))
    return time.perf_counter() - t0


def static_deflection(model: SpindleModel, speed: float = 0.0) -> np.ndarray:
    """Reduced static deflection under gravity on the linear supports."""
    _, _, K = model.reduced_operators(speed)
    return np.linalg.solve(K, model.gravity_red)
