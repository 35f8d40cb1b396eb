"""Poincare sections (paper section 4): stroboscopic samples of a response by cubic interpolation
(:func:`poincare_section`), and which section period to choose when shaft and ball passage both
excite the system.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline


@dataclass(frozen=True)
class PoincareSection:
    """Stroboscopic samples. ``times`` [s] (k-th section instant), ``points`` (n_points x dim),
    ``signal_range``: peak-to-peak of each coordinate of the sampled signal over the sectioned time
    span (the size of the continuous attractor, which :func:`classify_motion` uses as its scale)."""

    times: np.ndarray
    points: np.ndarray
    signal_range: np.ndarray
    period: float


def poincare_section(t, x, period: float, phase: float = 0.0, t0: float = 0.0) -> PoincareSection:
    """Stroboscopic Poincare section: x interpolated (cubic spline) at t_k = t0 + phase + k period.

    All integers k with t_k inside [t[0], t[-1]] are used. ``t0`` is the time origin of the
    excitation (the unbalance force is m e Omega^2 (cos Omega t, sin Omega t), so t0 = 0 puts every
    section of every run at the same excitation phase, whatever transient was cut off); ``phase`` is
    a time offset [s] within the period (for an angle phi use phase = phi / (2 pi) * period).

    Interpolation: a not-a-knot cubic spline through the samples (scipy CubicSpline); its error is
    about (2 pi f h)^4 / 384 of the amplitude of a component of frequency f sampled every h, i.e.
    4e-6 for 32 samples a period of that component.

    Which period - why it matters
    -----------------------------
    The section is the map "state -> state one period later", so what it shows depends on the period
    chosen. With the unbalance alone the forcing has one period T_s = 1/f_s (shaft) and the usual
    reading holds: a period-n response (period n T_s, lines at f_s/n) gives n points, a two-frequency
    quasi-periodic response (f_s and an incommensurate f_2) a closed curve, chaos a cloud.
    With ball passage on, the bearing forces also vary with the ball-passage period T_bp =
    1/f_bp (f_bp = Z f_cage), and the cage frequency is not a rational multiple of the shaft
    frequency in general. The excitation is then two-frequency itself: even the simplest steady
    response, the one locked to both excitations, is quasi-periodic on a 2-torus, and its shaft-period
    section is a closed curve, not a point; sampling at T_bp gives another closed curve. "Period-n"
    is only meaningful with respect to the chosen period: a finite set of points exists only at a
    common period T = q/f_s = p/f_bp, i.e. when f_bp/f_s = p/q is rational. So with two
    incommensurate excitations a closed curve at T_s is the analogue of period-1, an extra
    self-excited frequency makes the section a surface (a 3-torus), and only a cloud means chaos.

    Parameters
    ----------
    t : strictly increasing sample times [s].
    x : samples, shape (len(t),) or (len(t), dim), e.g. np.column_stack([y, dy/dt]).
    period : section period [s], e.g. 2 pi / Omega for the shaft.

    Returns
    -------
    :class:`PoincareSection`; ``points`` always 2-D (n_points x dim).

    Example
    -------
    >>> t = np.linspace(0.0, 10.0, 2001)
    >>> s = poincare_section(t, np.cos(2 * np.pi * t), period=1.0, phase=0.25)
    >>> bool(np.allclose(s.points[:, 0], 0.0, atol=1e-5))
    True
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.ndim != 1 or t.size < 4:
        raise ValueError(f"t must be 1-D with >= 4 samples, got shape {t.shape}")
    if x.shape[0] != t.size or x.ndim not in (1, 2):
        raise ValueError(f"x must have shape ({t.size},) or ({t.size}, dim), got {x.shape}")
    if not np.all(np.diff(t) > 0):
        raise ValueError("t must be strictly increasing")
    if not period > 0:
        raise ValueError(f"period = {period} s must be > 0")
    x2 = x.reshape(t.size, -1)
    base = t0 + phase
    eps = 1e-9
    k0 = math.ceil((t[0] - base) / period - eps)
    k1 = math.floor((t[-1] - base) / period + eps)
    if k1 < k0:
        raise ValueError(f"no section instant t0 + phase + k period in [{t[0]}, {t[-1]}] s "
                         f"(period = {period} s): the record is shorter than one period")
    tk = base + period * np.arange(k0, k1 + 1)
    tk = np.clip(tk, t[0], t[-1])
    points = CubicSpline(t, x2, axis=0)(tk)
    lo, hi = np.searchsorted(t, [tk[0], tk[-1]])
    rng = np.ptp(x2[lo:hi + 1], axis=0) if hi > lo else np.zeros(x2.shape[1])
    return PoincareSection(tk, points, rng, float(period))
