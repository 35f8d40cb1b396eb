"""Measured rig data beside the simulation (paper Figs. 10 and 11: housing temperature and radial
response of the spindle nose against operating time).

A measured file is a CSV whose header names every column with its unit as a suffix, exactly like
the configuration keys (``time_min``, ``housing_temperature_degC``, ``amplitude_um``): the first
column is x, the second y, further columns are kept. Values are converted to SI once, when the file
is read; every check (unit suffixes, numbers, row count, increasing x) happens there, before any
plotting, and fails with :class:`MeasuredDataError` naming the file, the line and the problem.

:func:`compare` interpolates the simulated curve (linearly) at the measured x, only inside the
simulated range, and reports the error ``simulated - measured``. :func:`plot_comparison` and
:func:`write_comparison_csv` convert back to user units for display only.

Example::

    from spindlecosim.orchestrator.studies import measured
    m = measured.read_measured_csv("rig/housing_1500rpm.csv")   # time_min, housing_temperature_degC
    c = measured.compare(m, result.times, result.rear_housing_surface, sim_x_unit="s", sim_y_unit="K")
    print(c.summary())
    measured.plot_comparison(c, "out/fig10_vs_rig.png", "rear housing, 1500 r/min")
    measured.write_comparison_csv(c, "out/fig10_vs_rig.csv")
"""

from __future__ import annotations

import csv
import io
import logging
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..config.units import UNIT_SUFFIXES
from ..atomic import atomic_path

log = logging.getLogger(__name__)

#: kind of quantity -> its SI unit (as a suffix)
SI_UNIT: dict[str, str] = {
    "time": "s",
    "angular speed": "rad_s",
    "temperature": "K",
    "length": "m",
    "dimensionless": "1",
}

#: accepted column suffix -> kind of quantity. Factors and offsets are the project's own
#: (:data:`.units.UNIT_SUFFIXES`), with hours added for long warm-up records.
UNIT_KIND: dict[str, str] = {
    "s": "time", "ms": "time", "min": "time", "h": "time",
    "rpm": "angular speed", "rad_s": "angular speed",
    "degC": "temperature", "K": "temperature",
    "m": "length", "mm": "length", "um": "length",
    "1": "dimensionless",
}

#: suffix -> (factor, offset): SI = value * factor + offset
_CONVERSION: dict[str, tuple[float, float]] = {u: UNIT_SUFFIXES[u] for u in UNIT_KIND if u in UNIT_SUFFIXES}
_CONVERSION["h"] = (3600.0, 0.0)

#: how a unit is printed on an axis
_DISPLAY = {"um": "µm", "degC": "°C", "rad_s": "rad/s", "1": "-"}

#: words in a column name that hint at its kind (for the suggestion in an error message)
_KIND_HINTS = (
    ("temp", "temperature"), ("time", "time"), ("speed", "angular speed"), ("rpm", "angular speed"),
    ("disp", "length"), ("amplitude", "length"), ("response", "length"), ("radial", "length"),
    ("deflection", "length"), ("runout", "length"),
)


class MeasuredDataError(ValueError):
    """A measured file that cannot be used; the message names the file, the line and the problem."""

    def __init__(self, path, message: str, line: int | None = None):
        self.path = Path(path)
        self.line = line
        where = f"{self.path}, line {line}" if line is not None else f"{self.path}"
        super().__init__(f"{where}: {message}")


class ComparisonError(ValueError):
    """Measured and simulated data that cannot be compared (different kinds of quantity, no overlap,
    a malformed simulated curve) or an output unit of the wrong kind."""


# --------------------------------------------------------------------------------------------------
# Units
# --------------------------------------------------------------------------------------------------

def _accepted() -> str:
    return ", ".join(UNIT_KIND)


def _units_of_kind(kind: str) -> list[str]:
    return [u for u, k in UNIT_KIND.items() if k == kind]


def _suggestion(name: str) -> str:
    """'write it as temperature_degC or temperature_K' for a column called 'temperature'."""
    low = name.lower()
    for word, kind in _KIND_HINTS:
        if word in low:
            options = [f"{name}_{u}" for u in _units_of_kind(kind)]
            return "write it as " + (" or ".join(options) if len(options) <= 2
                                     else ", ".join(options[:-1]) + " or " + options[-1])
    return f"add a unit suffix, e.g. {name}_s or {name}_degC (accepted suffixes: {_accepted()})"


def split_unit(column: str) -> tuple[str, str]:
    """``'housing_temperature_degC'`` -> ``('housing_temperature', 'degC')``; ``'speed_rad_s'`` ->
    ``('speed', 'rad_s')`` (the longest accepted suffix wins). Raises ``KeyError`` with the reason if
    the column has no accepted suffix."""
    parts = column.split("_")
    for n in (2, 1):
        if len(parts) > n:
            unit = "_".join(parts[-n:])
            if unit in UNIT_KIND:
                return "_".join(parts[:-n]), unit
    raise KeyError(column)


def to_si(values, unit: str) -> np.ndarray:
    """Values in ``unit`` (an accepted suffix) -> SI (s, rad/s, K, m)."""
    factor, offset = _CONVERSION[unit]
    return np.asarray(values, dtype=float) * factor + offset


def from_si(values, unit: str) -> np.ndarray:
    """SI values -> ``unit`` (inverse of :func:`to_si`)."""
    factor, offset = _CONVERSION[unit]
    return (np.asarray(values, dtype=float) - offset) / factor


def difference_from_si(values, unit: str) -> np.ndarray:
    """A difference (an error) in SI -> ``unit``: the factor only, never the offset (1 K of error
    is 1 degC of error, not -272.15 degC)."""
    return np.asarray(values, dtype=float) / _CONVERSION[unit][0]


def difference_unit(unit: str) -> str:
    """Suffix for a difference of quantities in ``unit``: 'K' for degC, else ``unit`` itself."""
    return "K" if unit == "degC" else unit


def _a(kind: str) -> str:
    """'a time', 'an angular speed'."""
    return ("an " if kind[0] in "aeiou" else "a ") + kind


def _display(unit: str) -> str:
    return _DISPLAY.get(unit, unit)


# --------------------------------------------------------------------------------------------------
# Reading
# --------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class MeasuredSeries:
    """One measured curve, in SI.

    ``x_name``/``y_name`` are the quantity names without the unit (``'time'``,
    ``'housing_temperature'``), ``x_unit``/``y_unit`` the units as given in the file (``'min'``,
    ``'degC'``), ``x``/``y`` the values in SI (s, rad/s, K, m). ``extra`` holds any further columns by
    their full header (``'speed_rpm'``) in SI. ``lines`` is the file line of each row.
    """

    x_name: str
    x: np.ndarray
    y_name: str
    y: np.ndarray
    x_unit: str
    y_unit: str
    source: Path
    extra: dict = field(default_factory=dict)
    extra_units: dict = field(default_factory=dict)
    lines: tuple = ()

    @property
    def x_kind(self) -> str:
        return UNIT_KIND[self.x_unit]

    @property
    def y_kind(self) -> str:
        return UNIT_KIND[self.y_unit]

    @property
    def columns(self) -> tuple:
        """Column headers as in the file."""
        return (f"{self.x_name}_{self.x_unit}", f"{self.y_name}_{self.y_unit}") + tuple(self.extra)

    def __len__(self) -> int:
        return int(self.x.size)


def _data_lines(path: Path, text: str):
    """(line number, text) of every line that is neither blank nor a '#' comment."""
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if stripped and not stripped.startswith("#"):
            yield number, line


def _parse_header(path: Path, number: int, line: str) -> list[tuple[str, str, str]]:
    fields = [f.strip() for f in next(csv.reader([line]))]
    if len(fields) == 1:
        for sep, name in ((";", "semicolons"), ("\t", "tabs")):
            if sep in fields[0]:
                raise MeasuredDataError(path, f"the header is separated by {name}; use commas "
                                              f"(e.g. time_min,housing_temperature_degC)", number)
        raise MeasuredDataError(path, f"the header has one column ({fields[0]!r}); at least two are needed: "
                                      "x first, then y (e.g. time_min,housing_temperature_degC)", number)
    columns, seen = [], set()
    for k, name in enumerate(fields, start=1):
        if not name:
            raise MeasuredDataError(path, f"column {k} of the header is empty; name every column with its "
                                          f"unit as a suffix (e.g. time_min)", number)
        if name in seen:
            raise MeasuredDataError(path, f"column {name!r} appears twice in the header", number)
        seen.add(name)
        try:
            quantity, unit = split_unit(name)
        except KeyError:
            quantity, sep, unit = name.rpartition("_")
            if not sep or not quantity or any(word in unit.lower() for word, _ in _KIND_HINTS):
                raise MeasuredDataError(path, f"unit-less column {name!r}: {_suggestion(name)}", number) from None
            near = [u for u in UNIT_KIND if u.lower() == unit.lower()]
            hint = f"did you mean {quantity}_{near[0]}? " if near else ""
            raise MeasuredDataError(path, f"unknown unit {unit!r} in column {name!r}: {hint}accepted unit "
                                          f"suffixes are {_accepted()}", number) from None
        if not quantity:
            raise MeasuredDataError(path, f"column {name!r} is a unit without a quantity name; write it as "
                                          f"e.g. {'time' if UNIT_KIND[unit] == 'time' else 'value'}_{unit}",
                                    number)
        columns.append((name, quantity, unit))
    return columns


def read_measured_csv(path) -> MeasuredSeries:
    """Read a measured curve from a CSV with unit-suffixed headers and convert it to SI.

    Blank lines and lines starting with '#' are skipped anywhere. Raises :class:`MeasuredDataError`
    (a ``ValueError``) for: a missing or empty file; a header column without an accepted unit suffix
    or with an unknown unit; a row with the wrong number of fields; a value that is not a finite
    number; fewer than two rows; x (the first column) not strictly increasing.

    >>> m = read_measured_csv("housing.csv")   # doctest: +SKIP
    >>> m.x_unit, m.x[:2]                       # minutes in the file, seconds here
    ('min', array([  0., 600.]))
    """
    path = Path(path)
    if not path.exists():
        raise MeasuredDataError(path, "file not found")
    if path.is_dir():
        raise MeasuredDataError(path, "is a folder, not a CSV file")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise MeasuredDataError(path, f"not a UTF-8 text file ({exc.reason} at byte {exc.start})") from None
    except OSError as exc:
        raise MeasuredDataError(path, f"cannot be read: {exc.strerror}") from None
    lines = list(_data_lines(path, text))
    if not lines:
        raise MeasuredDataError(path, "the file is empty (no header, no data); expected a header such as "
                                      "time_min,housing_temperature_degC and at least 2 rows")
    header_line, header = lines[0]
    columns = _parse_header(path, header_line, header)
    n_col = len(columns)
    rows, row_lines = [], []
    for number, line in lines[1:]:
        fields = [f.strip() for f in next(csv.reader([line]))]
        if len(fields) != n_col:
            raise MeasuredDataError(path, f"{len(fields)} values, but the header has {n_col} columns "
                                          f"({', '.join(c[0] for c in columns)})", number)
        row = []
        for (name, _, _), value in zip(columns, fields):
            if not value:
                raise MeasuredDataError(path, f"column {name!r} is empty", number)
            try:
                v = float(value)
            except ValueError:
                raise MeasuredDataError(path, f"column {name!r}: {value!r} is not a number", number) from None
            if not math.isfinite(v):
                raise MeasuredDataError(path, f"column {name!r}: {value!r} is not a finite number", number)
            row.append(v)
        rows.append(row)
        row_lines.append(number)
    if len(rows) < 2:
        raise MeasuredDataError(path, f"{len(rows)} data row{'s' if len(rows) != 1 else ''} after the header; "
                                      "at least 2 are needed", header_line)
    data = np.array(rows, dtype=float)
    xname = columns[0][0]
    for k in range(1, data.shape[0]):
        if not data[k, 0] > data[k - 1, 0]:
            raise MeasuredDataError(path, f"{xname} = {_fmt(data[k, 0])} is not greater than "
                                          f"{_fmt(data[k - 1, 0])} on line {row_lines[k - 1]}; the first "
                                          f"column (x) must be strictly increasing", row_lines[k])
    (_, xq, xu), (_, yq, yu) = columns[0], columns[1]
    extra = {name: to_si(data[:, j], unit) for j, (name, _, unit) in enumerate(columns) if j >= 2}
    extra_units = {name: unit for j, (name, _, unit) in enumerate(columns) if j >= 2}
    series = MeasuredSeries(xq, to_si(data[:, 0], xu), yq, to_si(data[:, 1], yu), xu, yu, path,
                            extra, extra_units, tuple(row_lines))
    log.info("read %d rows of %s against %s from %s", len(series), series.columns[1], series.columns[0], path)
    return series


def _fmt(v: float) -> str:
    return f"{v:.10g}"


# --------------------------------------------------------------------------------------------------
# Comparison
# --------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Comparison:
    """The simulated curve at the measured points, in SI.

    ``compared`` is a boolean mask over the measured points: True inside the simulated x range. At
    those points ``simulated`` holds the linearly interpolated simulation and ``error`` =
    simulated - measured; outside they are NaN (never extrapolated). ``rms_error`` and
    ``max_abs_error`` are in the SI unit of y (K, m, ...). ``mean_relative_error`` is
    mean(|error| / |measured|) on the SI scale (absolute temperature in K, so 1.5 K at 300 K is
    0.005), over the compared points whose measured value is not zero; NaN if there are none.
    """

    measured: MeasuredSeries
    sim_x: np.ndarray
    sim_y: np.ndarray
    compared: np.ndarray
    simulated: np.ndarray
    error: np.ndarray
    rms_error: float
    max_abs_error: float
    mean_relative_error: float
    n_compared: int

    @property
    def n_not_compared(self) -> int:
        return len(self.measured) - self.n_compared

    @property
    def not_compared_lines(self) -> tuple:
        """File lines of the measured points outside the simulated range."""
        return tuple(ln for ln, c in zip(self.measured.lines, self.compared) if not c)

    @property
    def compared_error(self) -> np.ndarray:
        return self.error[self.compared]

    def summary(self) -> str:
        m = self.measured
        du = difference_unit(m.y_unit)
        e = difference_from_si([self.rms_error, self.max_abs_error], du)
        text = (f"{m.y_name} ({m.source.name}): {self.n_compared} of {len(m)} points compared, "
                f"RMS error {e[0]:.4g} {du}, max |error| {e[1]:.4g} {du}, "
                f"mean relative error {100 * self.mean_relative_error:.3g} %")
        if self.n_not_compared:
            text += f"; outside the simulated range (not compared): lines {_line_list(self.not_compared_lines)}"
        return text


def _line_list(lines) -> str:
    lines = list(lines)
    return ", ".join(map(str, lines)) if len(lines) <= 12 else ", ".join(map(str, lines[:12])) + ", ..."


def _check_unit(unit: str, kind: str, what: str) -> None:
    if unit not in UNIT_KIND:
        raise ComparisonError(f"{what}: unknown unit {unit!r}; accepted: {_accepted()}")
    if UNIT_KIND[unit] != kind:
        raise ComparisonError(f"{what} is in {unit!r}, {_a(UNIT_KIND[unit])} unit, but the measured values are "
                              f"{_a(kind)} (use one of {', '.join(_units_of_kind(kind))})")


def compare(measured: MeasuredSeries, sim_x, sim_y, *, sim_x_unit: str, sim_y_unit: str) -> Comparison:
    """The simulated curve (``sim_x`` in ``sim_x_unit``, ``sim_y`` in ``sim_y_unit``, e.g.
    ``sim_x_unit="s", sim_y_unit="K"`` for a :class:`.warmup.WarmupResult`) against the measured points.

    The units must be of the same kind as the measured columns (time with time, temperature with
    temperature, ...), else :class:`ComparisonError`. ``sim_x`` must be finite and strictly
    increasing. Measured points outside [sim_x[0], sim_x[-1]] are not compared (see
    :attr:`Comparison.compared`); if none is inside, :class:`ComparisonError`.
    """
    _check_unit(sim_x_unit, measured.x_kind, f"simulated x ({measured.x_name})")
    _check_unit(sim_y_unit, measured.y_kind, f"simulated y ({measured.y_name})")
    sx = np.asarray(sim_x, dtype=float)
    sy = np.asarray(sim_y, dtype=float)
    if sx.ndim != 1 or sy.shape != sx.shape:
        raise ComparisonError(f"simulated x and y must be 1-D of the same length, got shapes {sx.shape} and {sy.shape}")
    if sx.size < 2:
        raise ComparisonError(f"the simulated curve has {sx.size} point(s); at least 2 are needed")
    if not (np.all(np.isfinite(sx)) and np.all(np.isfinite(sy))):
        k = int(np.nonzero(~(np.isfinite(sx) & np.isfinite(sy)))[0][0])
        raise ComparisonError(f"the simulated curve is not finite at index {k} (x = {sx[k]}, y = {sy[k]})")
    steps = np.diff(sx)
    if not np.all(steps > 0):
        k = int(np.nonzero(~(steps > 0))[0][0])
        raise ComparisonError(f"simulated x must be strictly increasing; x[{k + 1}] = {sx[k + 1]} after x[{k}] = {sx[k]}")
    sx, sy = to_si(sx, sim_x_unit), to_si(sy, sim_y_unit)
    mx, my = measured.x, measured.y
    # a tolerance of round-off size, so that 120 min and 7200 s count as the same end point
    tol = 1e-9 * max(sx[-1] - sx[0], abs(sx[0]), abs(sx[-1]))
    inside = (mx >= sx[0] - tol) & (mx <= sx[-1] + tol)
    n = int(inside.sum())
    unit = SI_UNIT[measured.x_kind]
    if n == 0:
        raise ComparisonError(f"no measured point of {measured.source} lies inside the simulated range "
                              f"{sx[0]:.6g} .. {sx[-1]:.6g} {unit} (measured {mx[0]:.6g} .. {mx[-1]:.6g} {unit})")
    simulated = np.full(mx.shape, np.nan)
    simulated[inside] = np.interp(np.clip(mx[inside], sx[0], sx[-1]), sx, sy)
    error = simulated - my
    e = error[inside]
    meas = my[inside]
    nonzero = meas != 0.0
    rel = float(np.mean(np.abs(e[nonzero]) / np.abs(meas[nonzero]))) if nonzero.any() else float("nan")
    result = Comparison(measured, sx, sy, inside, simulated, error, float(np.sqrt(np.mean(e ** 2))),
                        float(np.max(np.abs(e))), rel, n)
    if result.n_not_compared:
        log.info("%s: %d measured point(s) outside the simulated range %.6g .. %.6g %s are not compared",
                 measured.source, result.n_not_compared, sx[0], sx[-1], unit)
    return result


# --------------------------------------------------------------------------------------------------
# Output
# --------------------------------------------------------------------------------------------------

def _atomic_write(path: Path, write) -> Path:
    """``write(temp_path)`` into a temporary file next to ``path``, then rename it over ``path``."""
    return atomic_path(path, write)


def _out_unit(unit: str | None, given: str, kind: str, what: str) -> str:
    if unit is None:
        return given
    if unit not in UNIT_KIND:
        raise ComparisonError(f"{what} = {unit!r} is not an accepted unit; accepted: {_accepted()}")
    if UNIT_KIND[unit] != kind:
        raise ComparisonError(f"{what} = {unit!r} is {_a(UNIT_KIND[unit])} unit, but the values are {_a(kind)}; "
                              f"use one of {', '.join(_units_of_kind(kind))}")
    return unit


def plot_comparison(comparison: Comparison, path, title: str, x_unit_out: str | None = "min",
                    y_unit_out: str | None = "degC") -> Path:
    """Two panels, written atomically to ``path`` (PNG, PDF, SVG by its suffix): top the measured
    points (markers; hollow grey where not compared) and the simulated curve (line); bottom the error
    simulated - measured with its RMS. ``x_unit_out``/``y_unit_out`` are display units (``None``:
    as in the measured file); e.g. ``y_unit_out="um"`` for the radial response of Fig. 11."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    c, m = comparison, comparison.measured
    xu = _out_unit(x_unit_out, m.x_unit, m.x_kind, "x_unit_out")
    yu = _out_unit(y_unit_out, m.y_unit, m.y_kind, "y_unit_out")
    du = difference_unit(yu)
    mx, my = from_si(m.x, xu), from_si(m.y, yu)
    sx, sy = from_si(c.sim_x, xu), from_si(c.sim_y, yu)
    err = difference_from_si(c.error, du)

    fig = Figure(figsize=(8.0, 6.5), layout="constrained")
    FigureCanvasAgg(fig)
    top, bottom = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": (2.2, 1.0)})
    top.plot(sx, sy, "-", color="tab:blue", lw=1.6, label="simulation")
    top.plot(mx[c.compared], my[c.compared], "o", color="tab:red", ms=5, label=f"measured ({m.source.name})")
    if c.n_not_compared:
        top.plot(mx[~c.compared], my[~c.compared], "o", color="0.5", mfc="none", ms=5,
                 label="measured, outside simulated range (not compared)")
    top.set_ylabel(f"{m.y_name.replace('_', ' ')} [{_display(yu)}]")
    top.set_title(title)
    top.grid(alpha=0.3)
    top.legend(fontsize=8)
    bottom.axhline(0.0, color="k", lw=0.8)
    bottom.plot(mx[c.compared], err[c.compared], "o-", color="tab:red", ms=4, lw=0.8)
    rms, peak = difference_from_si([c.rms_error, c.max_abs_error], du)
    bottom.set_title(f"error: RMS = {rms:.3g} {_display(du)},  max |error| = {peak:.3g} {_display(du)},  "
                     f"{c.n_compared} of {len(m)} points compared", fontsize=9)
    bottom.set_xlabel(f"{m.x_name.replace('_', ' ')} [{_display(xu)}]")
    bottom.set_ylabel(f"sim - meas [{_display(du)}]")
    bottom.grid(alpha=0.3)
    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    return _atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=120, format=fmt))


def write_comparison_csv(comparison: Comparison, path, x_unit_out: str | None = None,
                         y_unit_out: str | None = None) -> Path:
    """CSV of the compared points, written atomically (temporary file, then ``os.replace``).

    Columns (units as suffixes; ``None``: the measured file's units): x, measured y, simulated y,
    error (difference unit: K for degC), e.g. ``time_min, housing_temperature_measured_degC,
    housing_temperature_simulated_degC, housing_temperature_error_K``. Summary statistics and the
    lines not compared are '#' comments, so the file reads back with :func:`read_measured_csv`
    (x and measured y as its first two columns).
    """
    c, m = comparison, comparison.measured
    xu = _out_unit(x_unit_out, m.x_unit, m.x_kind, "x_unit_out")
    yu = _out_unit(y_unit_out, m.y_unit, m.y_kind, "y_unit_out")
    du = difference_unit(yu)
    x = from_si(m.x[c.compared], xu)
    ym = from_si(m.y[c.compared], yu)
    ys = from_si(c.simulated[c.compared], yu)
    e = difference_from_si(c.error[c.compared], du)
    rms, peak = difference_from_si([c.rms_error, c.max_abs_error], du)
    text = io.StringIO()
    text.write(f"# measured: {m.source}\n")
    text.write(f"# compared points: {c.n_compared} of {len(m)}; error = simulated - measured\n")
    text.write(f"# rms_error_{du} = {rms:.10g}\n# max_abs_error_{du} = {peak:.10g}\n")
    text.write(f"# mean_relative_error_1 = {c.mean_relative_error:.10g} (|error| / |measured|, SI scale)\n")
    if c.n_not_compared:
        text.write(f"# not compared (outside the simulated range): lines {', '.join(map(str, c.not_compared_lines))}"
                   f" of {m.source.name}\n")
    w = csv.writer(text, lineterminator="\n")
    w.writerow([f"{m.x_name}_{xu}", f"{m.y_name}_measured_{yu}", f"{m.y_name}_simulated_{yu}",
                f"{m.y_name}_error_{du}"])
    for row in zip(x, ym, ys, e):
        w.writerow([f"{v:.12g}" for v in row])

    def write(tmp: Path):
        with open(tmp, "x", encoding="utf-8", newline="") as f:
            f.write(text.getvalue())

    return _atomic_write(Path(path), write)
