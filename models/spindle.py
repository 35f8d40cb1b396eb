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
    ``step(f_next)`` advances one step of size ``dt`` with the external force ``f_next`` at its end.
    """

    def __init__(self, M, D, K, dt: float, n_boundary: int, rho_inf: float = 0.8):
        if not dt > 0:
            raise ValueError(f"internal step = {dt} s must be > 0")
        self.M, self.D, self.K, self.dt = M, D, K, dt
        self.nb = n_boundary
        self.scheme = GeneralizedAlpha(rho_inf)
        self.base_eff, self.A, self.B, self.C, self.c0, self.c1, self.c2 = self.scheme.operators(M, D, K, dt)
        self._Kb = None
        self._inv = np.linalg.inv(self.base_eff)
        n = M.shape[0]
        self.q = np.zeros(n)
        self.v = np.zeros(n)
        self.a = np.zeros(n)
        self.f = np.zeros(n)  # external force at the current time
        self.b = np.zeros(n_boundary)
        self.Kb = np.zeros((n_boundary, n_boundary))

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
        """Bearing force b - K_b q_b for the next steps; refactors only when K_b changes."""
        self.b = np.asarray(b, dtype=float)
        self.set_interface_stiffness(Kb)
        self.Kb = np.zeros((self.nb, self.nb)) if self._Kb is None else self._Kb

    def set_interface_stiffness(self, Kb):
        if Kb is None or not np.any(Kb):
            if self._Kb is not None:
                self._inv = np.linalg.inv(self.base_eff)
                self._Kb = None
            return
        if self._Kb is not None and np.array_equal(Kb, self._Kb):
            return
        eff = self.base_eff.copy()
        nb = Kb.shape[0]
        eff[:nb, :nb] += (1 - self.scheme.alpha_f) * Kb
        # explicit inverse of the small (~30 x 30) effective matrix: every internal step is then one
        # matrix-vector product; it is refreshed once per coupling interval when K_b changes
        self._inv = np.linalg.inv(eff)
        self._Kb = np.array(Kb, copy=True)

    def step(self, f_next: np.ndarray):
        """Advance one step; ``f_next`` is the external force (without the interface force) at the end."""
        af = self.scheme.alpha_f
        q, v, a = self.q, self.v, self.a
        rhs = (1 - af) * f_next + af * self.f + self.A @ q + self.B @ v + self.C @ a
        nb = self.nb
        rhs[:nb] += self.b - af * (self.Kb @ q[:nb])
        q_new = self._inv @ rhs
        a_new = self.c0 * (q_new - q) - self.c1 * v - self.c2 * a
        self.v = self.scheme.velocity(q_new, q, v, a, a_new, self.dt)
        self.q, self.a = q_new, a_new
        self.f = np.array(f_next, copy=True)
        return q_new


def static_deflection(model: SpindleModel, speed: float = 0.0) -> np.ndarray:
    """Reduced static deflection under gravity on the linear supports."""
    _, _, K = model.reduced_operators(speed)
    return np.linalg.solve(K, model.gravity_red)
