"""Spectra (paper section 4): the window-corrected single-sided amplitude spectrum and its peaks
labelled as orders of the shaft / ball-passage frequency (:func:`amplitude_spectrum`,
:func:`dominant_frequencies`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import scipy.signal as ss

_WINDOW_ALIASES = {None: "boxcar", "none": "boxcar", "rect": "boxcar", "rectangular": "boxcar",
                   "hanning": "hann"}


def _window(window, n: int) -> np.ndarray:
    name = _WINDOW_ALIASES.get(window, window) if not isinstance(window, tuple) else window
    try:
        return ss.get_window(name, n, fftbins=True)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"window = {window!r} is not a window scipy.signal.get_window knows "
                         f"(e.g. 'hann', 'flattop', 'boxcar', ('kaiser', 8))") from exc


def amplitude_spectrum(x, dt: float, window="hann", resolution: float | None = None,
                       remove_mean: bool = True):
    """Single-sided amplitude spectrum: a sinusoid A cos(2 pi f t + phi) gives a peak of height A.

    With window w_k (k = 0..n-1) and X_m = sum_k w_k x_k exp(-2 pi i k m / N_fft) (zero-padded to
    N_fft >= n):

        a_m = 2 |X_m| / sum_k w_k     (m > 0, below Nyquist),    a_0 = |X_0| / sum_k w_k

    Dividing by the window's coherent gain sum_k w_k (instead of n) is what makes the peak equal to
    the amplitude for any window (e.g. Harris 1978, "On the use of windows for harmonic analysis
    with the DFT", Proc. IEEE 66, Table 1). The peak is exact when the tone falls on a bin; between
    bins the Hann window loses up to 15 % (scalloping) - use ``window="flattop"`` (loss < 0.1 %) to
    read amplitudes of tones at arbitrary frequencies, or ``"boxcar"`` for exactly periodic records.

    Parameters
    ----------
    x : 1-D array, the signal (any unit; the amplitude has the same unit).
    dt : sampling interval [s].
    window : a name or tuple for :func:`scipy.signal.get_window` (periodic form); ``None``/``"rect"``
        for none.
    resolution : wanted frequency spacing [Hz] of the output grid; the record is zero-padded to
        N_fft = ceil(1 / (resolution dt)) samples when that exceeds n. Zero-padding interpolates the
        spectrum (finer grid, better peak location); it does not separate tones closer than the
        window's main lobe (about 2 / (n dt) for Hann).
    remove_mean : subtract the mean first (the static deflection would otherwise leak through the
        window into the low bins).

    Returns
    -------
    (f [Hz], amplitude) of length N_fft // 2 + 1.

    Example
    -------
    >>> t = np.arange(4096) * 1e-3
    >>> f, a = amplitude_spectrum(2.0 * np.sin(2 * np.pi * 125.0 * t), 1e-3)
    >>> round(float(a.max()), 6), float(f[a.argmax()])
    (2.0, 125.0)
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size < 2:
        raise ValueError(f"amplitude_spectrum needs a 1-D signal of >= 2 samples, got shape {x.shape}")
    if not dt > 0:
        raise ValueError(f"dt = {dt} s must be > 0")
    if not np.all(np.isfinite(x)):
        raise ValueError("the signal contains NaN or inf")
    n = x.size
    if remove_mean:
        x = x - x.mean()
    w = _window(window, n)
    nfft = n
    if resolution is not None:
        if not resolution > 0:
            raise ValueError(f"resolution = {resolution} Hz must be > 0")
        nfft = max(n, int(math.ceil(1.0 / (resolution * dt) - 1e-9)))
    spec = np.fft.rfft(x * w, nfft)
    amp = 2.0 * np.abs(spec) / w.sum()
    amp[0] *= 0.5
    if nfft % 2 == 0:
        amp[-1] *= 0.5
    return np.fft.rfftfreq(nfft, dt), amp


@dataclass(frozen=True)
class SpectralPeak:
    """A spectrum peak. ``label``: e.g. "1x", "1/2x", "2/7x" (orders of the shaft frequency),
    "1xBP", "1/2xBP" (ball-passage orders), "1xBP-1x" (combination tones); None when no order with
    a small enough denominator lies within the tolerance. ``ratio`` = frequency / shaft frequency."""

    frequency: float
    amplitude: float
    label: str | None
    ratio: float
    order: Fraction | None = None
    base: str | None = None  # "shaft", "ball pass" or "combination"


def _order_label(fr: Fraction, suffix: str) -> str:
    return f"{fr.numerator}{suffix}" if fr.denominator == 1 else f"{fr.numerator}/{fr.denominator}{suffix}"


def _label_frequency(freq, shaft_hz, ball_pass_hz, max_denominator, tol_hz, max_combination):
    """Simplest order within ``tol_hz``: lowest complexity (denominator for a rational order,
    |m| + |n| for m BP + n shaft), then smallest error; shaft orders win ties."""
    cands = []  # (complexity, error, priority, label, order, base)
    for base, f0, suffix, prio in (("shaft", shaft_hz, "x", 0), ("ball pass", ball_pass_hz, "xBP", 1)):
        if f0 is None:
            continue
        r = freq / f0
        for q in range(1, max_denominator + 1):
            p = int(round(r * q))
            if p <= 0:
                continue
            err = abs(p / q * f0 - freq)
            if err <= tol_hz and math.gcd(p, q) == 1:
                fr = Fraction(p, q)
                cands.append((q, err, prio, _order_label(fr, suffix), fr, base))
                break
    if ball_pass_hz is not None:
        for m in range(1, max_combination + 1):
            for nn in range(-max_combination, max_combination + 1):
                if nn == 0:
                    continue
                fc = m * ball_pass_hz + nn * shaft_hz
                err = abs(fc - freq)
                if fc > 0 and err <= tol_hz:
                    lab = f"{m}xBP{'+' if nn > 0 else '-'}{abs(nn)}x"
                    cands.append((m + abs(nn), err, 2, lab, None, "combination"))
    if not cands:
        return None, None, None
    best = min(cands, key=lambda c: (c[0], c[1], c[2]))
    return best[3], best[4], best[5]


def dominant_frequencies(f, a, n: int, shaft_hz: float, ball_pass_hz: float | None = None, *,
                         max_denominator: int = 8, tolerance: float | None = None,
                         max_combination: int = 3, min_frequency: float = 0.0,
                         min_relative_amplitude: float = 0.0) -> list[SpectralPeak]:
    """The ``n`` largest peaks of an amplitude spectrum, labelled as orders of the excitations.

    A peak is a local maximum of ``a`` above ``min_frequency``; its frequency is refined by a
    parabola through the log-amplitudes of the peak bin and its neighbours (Gaussian interpolation,
    accurate to a few % of a bin for the Hann window). The label is the simplest order within
    ``tolerance``: p/q x (shaft_hz, q <= ``max_denominator``; a period-q motion has lines at
    multiples of f_s/q, the "frequency demultiplication" of the paper's section 4), p/q xBP
    (ball_pass_hz, when given), or m xBP +- k x (combination tones of the varying-compliance
    vibration, 1 <= m, |k| <= ``max_combination``). Simplest means the smallest denominator (or
    m + |k|), then the smallest error; shaft orders win ties.

    Parameters
    ----------
    f, a : frequency [Hz] and amplitude arrays, e.g. from :func:`amplitude_spectrum`.
    n : number of peaks to return (fewer if the spectrum has fewer peaks).
    shaft_hz : shaft rotation frequency [Hz].
    ball_pass_hz : ball-passage frequency [Hz] (number of balls x cage frequency), or None.
    tolerance : how far [Hz] a peak may be from an order and still take its label; default the
        grid spacing f[1] - f[0]. Keep it below half the spacing of the orders you want to tell apart
        (1/(q1 q2) x shaft_hz for p1/q1 vs p2/q2).
    min_relative_amplitude : drop peaks below this fraction of the largest. Window side lobes are
        local maxima too (Hann: <= 0.027 of their main lobe, spaced 1/(n dt) apart, and visible in a
        zero-padded spectrum); 0.03 removes them with the Hann window, at the cost of weak lines.

    Returns
    -------
    list of :class:`SpectralPeak`, largest amplitude first.

    Example
    -------
    >>> t = np.arange(8192) / 1000.0
    >>> x = np.cos(2 * np.pi * 40 * t) + 0.3 * np.cos(2 * np.pi * 20 * t)
    >>> [p.label for p in dominant_frequencies(*amplitude_spectrum(x, 1e-3), 2, shaft_hz=40.0)]
    ['1x', '1/2x']
    """
    f = np.asarray(f, dtype=float)
    a = np.asarray(a, dtype=float)
    if f.shape != a.shape or f.ndim != 1 or f.size < 3:
        raise ValueError(f"f and a must be 1-D arrays of the same length >= 3, got {f.shape} and {a.shape}")
    if not shaft_hz > 0:
        raise ValueError(f"shaft_hz = {shaft_hz} must be > 0")
    if ball_pass_hz is not None and not ball_pass_hz > 0:
        raise ValueError(f"ball_pass_hz = {ball_pass_hz} must be > 0 or None")
    df = f[1] - f[0]
    tol = df if tolerance is None else float(tolerance)
    idx, _ = ss.find_peaks(a)
    idx = idx[(f[idx] > min_frequency) & (a[idx] > min_relative_amplitude * np.max(a)) & (a[idx] > 0)]
    idx = idx[np.argsort(-a[idx])][: max(int(n), 0)]
    out = []
    for i in idx:
        fi = f[i]
        y0, y1, y2 = (np.log(max(a[j], 1e-300)) for j in (i - 1, i, i + 1))
        den = y0 - 2.0 * y1 + y2
        if den < 0:
            fi = f[i] + 0.5 * (y0 - y2) / den * df
        label, order, base = _label_frequency(fi, shaft_hz, ball_pass_hz, max_denominator, tol, max_combination)
        out.append(SpectralPeak(float(fi), float(a[i]), label, float(fi / shaft_hz), order, base))
    return out
