"""Finite-element spindle: assembly, supports, loads, modal analysis and damping (paper section 2.1).

Equation of motion in the stationary frame (paper Eq. 1 and 20, SI units):

    M q'' + (C + Omega G) q' + (K + K_sup - Omega^2 M_c) q = F_gravity + F_unbalance(t) + F_bearing

with ``q`` the 5-DOF-a-node vector of :mod:`spindlecosim.models.beam`, ``C = alpha M + beta K_d`` the
Rayleigh damping of Eq. (21) and ``K_d`` the stiffness the damping ratios were measured on (shaft plus
the supports used in the fit, see :func:`rayleigh_coefficients`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from .beam import DOF_NAMES, DOF_PER_NODE, PHIY, PHIZ, UX, UY, UZ, ShaftElement, element_matrices

STANDARD_GRAVITY = 9.80665


@dataclass(frozen=True)
class RigidDisk:
    """Rigid disk (the pulley) at ``node``: ``mass`` [kg], ``polar_inertia`` and
    ``diametral_inertia`` [kg m^2], mass ``eccentricity`` [m] for the unbalance force."""

    node: int
    mass: float
    polar_inertia: float
    diametral_inertia: float
    eccentricity: float = 0.0

    def __post_init__(self):
        for name in ("mass", "polar_inertia", "diametral_inertia"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"disk {name} = {getattr(self, name)} must be >= 0")
        if not self.eccentricity >= 0:
            raise ValueError(f"disk eccentricity = {self.eccentricity} m must be >= 0")

    def matrices(self):
        """5x5 (M, G) of the disk on its node: M = diag(m, m, m, Id, Id), G[phi_y, phi_z] = Ip."""
        m = np.diag([self.mass, self.mass, self.mass, self.diametral_inertia, self.diametral_inertia])
        g = np.zeros((5, 5))
        g[PHIY, PHIZ] = self.polar_inertia
        g[PHIZ, PHIY] = -self.polar_inertia
        return m, g


@dataclass(frozen=True)
class LinearSupport:
    """Linear spring-damper to ground at ``node``: diagonal ``stiffness`` and ``damping`` over
    [x, y, z, phi_y, phi_z] in N/m (N m/rad) and N s/m (N m s/rad)."""

    node: int
    stiffness: tuple = (0.0, 0.0, 0.0, 0.0, 0.0)
    damping: tuple = (0.0, 0.0, 0.0, 0.0, 0.0)

    def __post_init__(self):
        if len(self.stiffness) != 5 or len(self.damping) != 5:
            raise ValueError("LinearSupport stiffness and damping need 5 entries [x, y, z, phi_y, phi_z]")
        if min(self.stiffness) < 0 or min(self.damping) < 0:
            raise ValueError(
                f"LinearSupport at node {self.node}: stiffness {self.stiffness} and damping "
                f"{self.damping} must be >= 0"
            )


class Rotor:
    """Assembled FE model of the spindle (shaft elements in series plus rigid disks).

    Global matrices ``M``, ``K``, ``G``, ``Mc`` are kept apart so one assembly serves every speed.
    Node ``i`` sits at ``node_positions[i]`` [m] from the first node (the spindle nose).
    """

    def __init__(self, elements, disks=(), shear: bool = True, centrifugal_softening: bool = False):
        self.elements = tuple(elements)
        if not self.elements:
            raise ValueError("a rotor needs at least one shaft element")
        self.disks = tuple(disks)
        self.centrifugal_softening = centrifugal_softening
        self.n_nodes = len(self.elements) + 1
        self.n_dof = DOF_PER_NODE * self.n_nodes
        for disk in self.disks:
            self.check_node(disk.node, "disk node")
        self.node_positions = np.concatenate([[0.0], np.cumsum([e.length for e in self.elements])])
        n = self.n_dof
        M = np.zeros((n, n))
        K = np.zeros((n, n))
        G = np.zeros((n, n))
        Mc = np.zeros((n, n))
        for i, element in enumerate(self.elements):
            me, ke, ge, mce = element_matrices(element, shear)
            s = slice(DOF_PER_NODE * i, DOF_PER_NODE * (i + 2))
            M[s, s] += me
            K[s, s] += ke
            G[s, s] += ge
            Mc[s, s] += mce
        for disk in self.disks:
            md, gd = disk.matrices()
            s = self.node_slice(disk.node)
            M[s, s] += md
            G[s, s] += gd
            Mc[s, s] += np.diag([0.0, disk.mass, disk.mass, 0.0, 0.0])
        if not centrifugal_softening:
            Mc[:] = 0.0
        self.M, self.K, self.G, self.Mc = M, K, G, Mc

    # -- indexing -----------------------------------------------------------------------------
    def check_node(self, node: int, what: str = "node") -> None:
        if not (isinstance(node, (int, np.integer)) and 0 <= node < self.n_nodes):
            raise ValueError(f"{what} = {node} is out of range: allowed 0 .. {self.n_nodes - 1}")

    def node_slice(self, node: int) -> slice:
        self.check_node(node)
        return slice(DOF_PER_NODE * node, DOF_PER_NODE * (node + 1))

    def dof(self, node: int, name: str) -> int:
        """Global index of DOF ``name`` (one of x, y, z, phi_y, phi_z) at ``node``."""
        self.check_node(node)
        return DOF_PER_NODE * node + DOF_NAMES.index(name)

    def node_dofs(self, nodes) -> np.ndarray:
        return np.concatenate([np.arange(DOF_PER_NODE * n, DOF_PER_NODE * (n + 1)) for n in nodes])

    # -- mass properties ------------------------------------------------------------------------
    @property
    def shaft_mass(self) -> float:
        return sum(e.mass for e in self.elements)

    @property
    def total_mass(self) -> float:
        return self.shaft_mass + sum(d.mass for d in self.disks)

    @property
    def shaft_polar_inertia(self) -> float:
        return sum(e.polar_inertia for e in self.elements)

    @property
    def centre_of_gravity(self) -> float:
        """Axial position of the centre of gravity of shaft and disks [m]."""
        moment = sum(e.mass * (x + 0.5 * e.length) for e, x in zip(self.elements, self.node_positions))
        moment += sum(d.mass * self.node_positions[d.node] for d in self.disks)
        return moment / self.total_mass

    # -- speed-dependent operators ----------------------------------------------------------------
    def stiffness_at(self, speed: float) -> np.ndarray:
        """K - Omega^2 Mc [N/m]."""
        return self.K - speed**2 * self.Mc

    # -- loads ----------------------------------------------------------------------------------
    def gravity_force(self, acceleration=(0.0, 0.0, -STANDARD_GRAVITY)) -> np.ndarray:
        """Consistent gravity load F = M r, r the rigid translation field of the acceleration."""
        r = np.zeros(self.n_dof)
        for k, idx in enumerate((UX, UY, UZ)):
            r[idx::DOF_PER_NODE] = acceleration[k]
        return self.M @ r

    def unbalance_force(self, time: float, speed: float) -> np.ndarray:
        """Unbalance of every disk: m e Omega^2 (cos Omega t, sin Omega t) on (y, z) (paper: F^p)."""
        f = np.zeros(self.n_dof)
        for disk in self.disks:
            amp = disk.mass * disk.eccentricity * speed**2
            f[self.dof(disk.node, "y")] += amp * math.cos(speed * time)
            f[self.dof(disk.node, "z")] += amp * math.sin(speed * time)
        return f

    def unbalance_amplitude_vector(self, speed: float) -> np.ndarray:
        """Complex amplitude U with F_unbalance = Re(U exp(i Omega t))."""
        u = np.zeros(self.n_dof, dtype=complex)
        for disk in self.disks:
            amp = disk.mass * disk.eccentricity * speed**2
            u[self.dof(disk.node, "y")] += amp
            u[self.dof(disk.node, "z")] += -1j * amp
        return u

    def support_matrices(self, supports) -> tuple[np.ndarray, np.ndarray]:
        """Global (K_sup, C_sup) of linear supports."""
        ks = np.zeros((self.n_dof, self.n_dof))
        cs = np.zeros((self.n_dof, self.n_dof))
        for sup in supports:
            s = self.node_slice(sup.node)
            ks[s, s] += np.diag(sup.stiffness)
            cs[s, s] += np.diag(sup.damping)
        return ks, cs


# -- damping -------------------------------------------------------------------------------------

def rayleigh_coefficients(omega1: float, omega2: float, zeta1: float, zeta2: float) -> tuple[float, float]:
    """Rayleigh coefficients (alpha, beta) with zeta(omega) = alpha/(2 omega) + beta omega/2 (Eq. 21).

    alpha = 2 (zeta2/omega2 - zeta1/omega1) / (1/omega2^2 - 1/omega1^2)
    beta  = 2 (zeta2 omega2 - zeta1 omega1) / (omega2^2 - omega1^2)
    """
    if not (omega1 > 0 and omega2 > 0) or math.isclose(omega1, omega2, rel_tol=1e-9):
        raise ValueError(f"Rayleigh fit needs two distinct positive frequencies, got {omega1}, {omega2} rad/s")
    alpha = 2.0 * (zeta2 / omega2 - zeta1 / omega1) / (1.0 / omega2**2 - 1.0 / omega1**2)
    beta = 2.0 * (zeta2 * omega2 - zeta1 * omega1) / (omega2**2 - omega1**2)
    if alpha < 0 or beta < 0:
        raise ValueError(
            f"Rayleigh fit of zeta1 = {zeta1} at {omega1 / (2 * math.pi):.1f} Hz and zeta2 = {zeta2} at "
            f"{omega2 / (2 * math.pi):.1f} Hz gives alpha = {alpha:.4g} 1/s, beta = {beta:.4g} s: a negative "
            "coefficient makes some modes unstable; allowed: zeta2/zeta1 between omega1/omega2 and omega2/omega1"
        )
    return alpha, beta


def distinct_bending_frequencies(K: np.ndarray, M: np.ndarray, rotor: Rotor, count: int = 2, rel_tol: float = 1e-3):
    """Lowest ``count`` distinct lateral natural frequencies [rad/s] of (K, M) at rest.

    The y and z planes give each bending frequency twice; axial modes are skipped.
    """
    w2, vecs = sla.eigh(K, M)
    lateral = np.zeros(rotor.n_dof, dtype=bool)
    lateral[UY::DOF_PER_NODE] = lateral[UZ::DOF_PER_NODE] = True
    lateral[PHIY::DOF_PER_NODE] = lateral[PHIZ::DOF_PER_NODE] = True
    out: list[float] = []
    for lam, v in zip(w2, vecs.T):
        if lam <= 1e-12 * w2[-1]:  # rigid-body modes (zero up to round-off)
            continue
        energy = v * (M @ v)
        if energy[lateral].sum() < 0.5 * energy.sum():
            continue
        w = math.sqrt(lam)
        if not out or w > out[-1] * (1 + rel_tol):
            out.append(w)
        if len(out) == count:
            break
    return out


@dataclass(frozen=True)
class RayleighDamping:
    """C = alpha M + beta K_d, fitted to two modes of the supported spindle (paper Eq. 21)."""

    alpha: float
    beta: float
    omega1: float
    omega2: float
    zeta1: float
    zeta2: float

    def matrix(self, M: np.ndarray, K_d: np.ndarray) -> np.ndarray:
        return self.alpha * M + self.beta * K_d


def fit_rayleigh_damping(rotor: Rotor, supports, zeta1: float, zeta2: float) -> RayleighDamping:
    """Fit alpha, beta to the first two distinct bending modes of the rotor on ``supports`` at rest."""
    ks, _ = rotor.support_matrices(supports)
    w1, w2 = distinct_bending_frequencies(rotor.K + ks, rotor.M, rotor, 2)
    alpha, beta = rayleigh_coefficients(w1, w2, zeta1, zeta2)
    return RayleighDamping(alpha, beta, w1, w2, zeta1, zeta2)


# -- modal analysis --------------------------------------------------------------------------------

@dataclass
class Modes:
    """Complex modes at one speed: ``frequency`` [Hz] (damped, |Im lambda|/2 pi), ``damping_ratio``,
    ``whirl`` ('forward', 'backward', 'planar' or 'axial'), ``shapes`` (n_dof x n_modes complex)."""

    speed: float
    eigenvalues: np.ndarray
    frequency: np.ndarray
    damping_ratio: np.ndarray
    whirl: list = field(default_factory=list)
    shapes: np.ndarray | None = None


def whirl_direction(shape: np.ndarray, axial_share: float = 0.5, planar_tol: float = 0.1,
                    length_scale: float = 0.1) -> str:
    """Classify a complex mode shape by the sense of its orbits (y -> z is forward for spin +x).

    With u_y = Re(a e^{i w t}), u_z = Re(b e^{i w t}) the forward circular part of an orbit is
    |a + i b| / 2 and the backward part |a - i b| / 2; tilts whirl with (phi_z, -phi_y) in place of
    (u_y, u_z). The sense is the sign of sum(|fwd|^2 - |bwd|^2) over nodes, tilts weighted by
    ``length_scale``^2 [m^2]. 'planar' when neither sense dominates (degenerate pairs at rest).
    """
    a = shape[UY::DOF_PER_NODE]
    b = shape[UZ::DOF_PER_NODE]
    ta = shape[PHIZ::DOF_PER_NODE]
    tb = -shape[PHIY::DOF_PER_NODE]
    ax = shape[UX::DOF_PER_NODE]
    fwd = np.sum(np.abs(a + 1j * b) ** 2) + length_scale**2 * np.sum(np.abs(ta + 1j * tb) ** 2)
    bwd = np.sum(np.abs(a - 1j * b) ** 2) + length_scale**2 * np.sum(np.abs(ta - 1j * tb) ** 2)
    lateral = 0.5 * (fwd + bwd)
    if np.sum(np.abs(ax) ** 2) > axial_share * (np.sum(np.abs(ax) ** 2) + lateral):
        return "axial"
    if abs(fwd - bwd) < planar_tol * (fwd + bwd):
        return "planar"
    return "forward" if fwd > bwd else "backward"


def modal_analysis(M, C, G, K, speed: float, n_modes: int | None = None) -> Modes:
    """Complex eigenanalysis of M q'' + (C + Omega G) q' + K q = 0 in first-order form.

    Returns modes with positive imaginary part sorted by frequency (overdamped ones dropped).
    """
    n = M.shape[0]
    D = C + speed * G
    Minv_K = np.linalg.solve(M, K)
    Minv_D = np.linalg.solve(M, D)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv_K, -Minv_D]])
    lam, vec = sla.eig(A)
    # oscillatory modes only: overdamped pairs (stiffness-proportional damping of the high modes)
    # get a tiny imaginary part from the gyroscopic coupling and are dropped by their damping ratio
    zeta_all = -lam.real / np.maximum(np.abs(lam), 1e-300)
    keep = (lam.imag > 0) & (zeta_all < 0.999)
    lam, vec = lam[keep], vec[:n, keep]
    order = np.argsort(lam.imag)
    lam, vec = lam[order], vec[:, order]
    if n_modes is not None:
        lam, vec = lam[:n_modes], vec[:, :n_modes]
    freq = lam.imag / (2 * math.pi)
    zeta = -lam.real / np.abs(lam)
    whirl = [whirl_direction(vec[:, k]) for k in range(vec.shape[1])]
    if speed == 0.0:  # forward and backward coincide at rest: any combination is a mode
        whirl = ["axial" if w == "axial" else "planar" for w in whirl]
    return Modes(speed, lam, freq, zeta, whirl, vec)


def campbell_diagram(M, C, G, K, Mc, speeds, n_modes: int = 8):
    """Frequencies [Hz] (n_speeds x n_modes) and whirl labels of the lowest modes over ``speeds``."""
    freqs = np.full((len(speeds), n_modes), np.nan)
    labels = []
    for i, w in enumerate(speeds):
        modes = modal_analysis(M, C, G, K - w**2 * Mc, w, n_modes)
        freqs[i, : len(modes.frequency)] = modes.frequency
        labels.append(modes.whirl)
    return freqs, labels


def unbalance_steady_state(M, C, G, K, U, speed: float) -> np.ndarray:
    """Complex steady-state amplitude X of the synchronous response to F = Re(U e^{i Omega t}).

    Solves (K - Omega^2 M + i Omega (C + Omega G)) X = U (K already includes -Omega^2 Mc).
    """
    Z = K - speed**2 * M + 1j * speed * (C + speed * G)
    return np.linalg.solve(Z, U)
