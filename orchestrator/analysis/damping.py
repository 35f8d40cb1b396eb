"""Damping and run-up (paper section 3, Eq. 22, Fig. 9): the half-power damping ratio
(:func:`half_power_ratio`), the resonance peaks of a frequency-response curve with their damping
(:func:`half_power_damping`) and the 1x amplitude over a speed sweep (:func:`runup_curve`).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
import scipy.signal as ss

log = logging.getLogger(__package__)  # the package's logger, as before the split


def half_power_ratio(w_a: float, w_b: float, w_n: float) -> float:
    """Damping ratio from the half-power points: zeta = (w_b - w_a) / (2 w_n).

    For a lightly damped mode, |H| falls to |H|max / sqrt(2) at w_{a,b} ~ w_n (1 -+ zeta), so the
    bandwidth is 2 zeta w_n (Ewins, Modal Testing, 2nd ed. 2000, section 2.2 / 4.3; Inman,
    Engineering Vibration). The paper's Eq. 22 prints zeta = (w_b - w_a) / w_n, which is 2 zeta; its
    own numbers were computed with the standard formula: (318 - 250) / (2 x 280) = 0.1214 and
    (600 - 530) / (2 x 560) = 0.0625, the values it reports (and this project's default damping).
    Any frequency unit (Hz, rad/s, r/min): the ratio is dimensionless.

    >>> round(half_power_ratio(250.0, 318.0, 280.0), 4)
    0.1214
    """
    if not (w_n > 0 and w_b > w_a):
        raise ValueError(f"half-power points need w_b > w_a and w_n > 0, got w_a={w_a}, w_b={w_b}, w_n={w_n}")
    return (w_b - w_a) / (2.0 * w_n)


@dataclass(frozen=True)
class ResonancePeak:
    """A resonance read by the half-power method (frequencies in the unit of the input)."""

    frequency: float
    amplitude: float
    lower: float
    upper: float
    damping_ratio: float


def half_power_damping(frequency, amplitude, *, min_prominence: float = 0.05,
                       interpolate_peak: bool = True) -> list[ResonancePeak]:
    """Damping ratios of the resonance peaks of a frequency-response (amplitude) curve by the
    half-power bandwidth, zeta = (w_b - w_a) / (2 w_n) (:func:`half_power_ratio`; paper Eq. 22 with
    the factor 2 its numbers use).

    Peaks: local maxima with a prominence >= ``min_prominence`` x the largest amplitude. w_n and the
    peak amplitude come from a parabola through the peak sample and its neighbours
    (``interpolate_peak``), else the peak sample itself. w_a, w_b: the first crossings of
    amplitude = peak / sqrt(2) on either side, linearly interpolated between the bracketing samples.
    A peak whose curve does not drop below the half-power level on both sides before rising above the
    peak again (overlapping modes, or the curve ends) has no half-power bandwidth and is skipped.
    Any frequency unit; the amplitude is a magnitude (not a power).

    Returns the peaks in order of frequency; raises ValueError if none has both half-power points.
    """
    w = np.asarray(frequency, dtype=float)
    a = np.asarray(amplitude, dtype=float)
    if w.shape != a.shape or w.ndim != 1 or w.size < 3:
        raise ValueError(f"frequency and amplitude must be 1-D of the same length >= 3, got {w.shape}, {a.shape}")
    if not np.all(np.diff(w) > 0):
        raise ValueError("frequency must be strictly increasing")
    a_max = float(np.max(a))
    idx, _ = ss.find_peaks(a, prominence=min_prominence * a_max)
    out = []
    for i in idx:
        wn, an = w[i], a[i]
        if interpolate_peak:
            (w0, w1, w2), (y0, y1, y2) = w[i - 1:i + 2], a[i - 1:i + 2]
            cf = np.polyfit([w0 - w1, 0.0, w2 - w1], [y0, y1, y2], 2)
            if cf[0] < 0:
                dw = -cf[1] / (2 * cf[0])
                wn, an = w1 + dw, float(np.polyval(cf, dw))
        level = an / math.sqrt(2.0)
        lower = upper = None
        j = i
        while j > 0 and level < a[j - 1] <= an:
            j -= 1
        if j > 0 and a[j - 1] <= level:
            lower = w[j - 1] + (level - a[j - 1]) / (a[j] - a[j - 1]) * (w[j] - w[j - 1])
        j = i
        while j < w.size - 1 and level < a[j + 1] <= an:
            j += 1
        if j < w.size - 1 and a[j + 1] <= level:
            upper = w[j] + (a[j] - level) / (a[j] - a[j + 1]) * (w[j + 1] - w[j])
        if lower is None or upper is None:
            log.debug("peak at %g has no half-power point on %s side", wn, "the lower" if lower is None else "the upper")
            continue
        out.append(ResonancePeak(float(wn), float(an), float(lower), float(upper),
                                 half_power_ratio(lower, upper, wn)))
    if not out:
        raise ValueError("no resonance peak with a half-power point on both sides: extend the frequency "
                         "range or refine the sweep around the peaks")
    return out


def runup_curve(speeds, signals, dt, *, t0: float = 0.0, return_phase: bool = False):
    """Amplitude of the 1x (synchronous) component at each speed (the paper's Fig. 9 sweep).

    For speed Omega_k [rad/s] and its record s_k sampled every dt (t = t0 + j dt), least squares for

        s(t) = c + a cos(Omega t) + b sin(Omega t),   amplitude = sqrt(a^2 + b^2),
        phase phi = atan2(-b, a)   (s ~ c + A cos(Omega t + phi))

    This is the DFT at exactly Omega (no bin or window error) when the record holds whole
    revolutions; for other lengths the least-squares fit still removes the mean exactly and the
    leakage of other components is of order 1/(number of revolutions). Records must span at least
    one revolution; pass steady-state records (transient removed).

    Parameters
    ----------
    speeds : shaft speeds [rad/s], > 0.
    signals : one 1-D record per speed (a list, or a 2-D array with one row per speed).
    dt : sampling interval [s], one for all or one per speed.

    Returns amplitude array (and phase [rad] when ``return_phase``). Feed (speeds, amplitude) to
    :func:`half_power_damping` for the damping ratios of the resonances crossed.
    """
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    if len(signals) != speeds.size:
        raise ValueError(f"{len(signals)} signals for {speeds.size} speeds")
    dts = np.broadcast_to(np.asarray(dt, dtype=float), speeds.shape)
    amp = np.empty(speeds.size)
    ph = np.empty(speeds.size)
    for k, (om, s, h) in enumerate(zip(speeds, signals, dts)):
        s = np.asarray(s, dtype=float).ravel()
        if not (om > 0 and h > 0):
            raise ValueError(f"speed {om} rad/s and dt {h} s must be > 0 (record {k})")
        if s.size * h * om < 2 * math.pi * (1 - 1e-9):
            raise ValueError(f"record {k} spans {s.size * h * om / (2 * math.pi):.3g} revolutions; "
                             f"at least one is needed")
        t = t0 + h * np.arange(s.size)
        A = np.column_stack([np.ones_like(t), np.cos(om * t), np.sin(om * t)])
        c, a, b = np.linalg.lstsq(A, s, rcond=None)[0]
        amp[k] = math.hypot(a, b)
        ph[k] = math.atan2(-b, a)
    return (amp, ph) if return_phase else amp
