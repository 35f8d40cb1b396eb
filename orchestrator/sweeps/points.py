"""Points of a sweep: validation (:func:`validate_points`), stable keys (:func:`point_key`, the
name of each point's file) and Cartesian grids (:func:`grid`).

A point is a dict of parameter values, each a finite number, a bool or a string; every point of a
sweep has the same parameters, one kind per parameter, and no two points are equal.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import numbers
from collections.abc import Iterable, Mapping

import numpy as np


def _scalar(name, value, where: str):
    """``value`` as a Python bool, int, float or str; ValueError naming ``where``/``name`` otherwise."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, str):
        return str(value)
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        v = float(value)
        if not math.isfinite(v):
            raise ValueError(f"{where}: {name} = {value!r} is not allowed: numeric values must be finite")
        return v + 0.0  # -0.0 -> 0.0, one key for one value
    raise ValueError(f"{where}: {name} = {value!r} ({type(value).__name__}) is not allowed: a parameter value "
                     "must be a finite number, a bool or a string")


def _round(v):
    """A float grid value to 12 significant digits: np.linspace/arange noise (1999.9999999999998)
    becomes the value meant (2000.0), so point keys, file names and tables carry round numbers."""
    if isinstance(v, float) and v != 0.0:
        return float(f"{v:.12g}") + 0.0
    return v


def _kind(v) -> str:
    return "bool" if isinstance(v, bool) else "string" if isinstance(v, str) else "number"


def _canonical(point: Mapping) -> str:
    """Canonical JSON of a (validated) point: sorted keys, numbers as floats (1500 == 1500.0)."""
    norm = {k: (float(v) if _kind(v) == "number" else v) for k, v in point.items()}
    return json.dumps(norm, sort_keys=True, separators=(",", ":"), allow_nan=False)


def point_key(point: Mapping) -> str:
    """Stable key of a point (16 hex digits of the SHA-256 of its canonical JSON): the name of its
    file. Independent of key order, of int/float (``1500`` and ``1500.0`` are one point) and of
    numpy scalar types; the same on every machine and Python version."""
    point = {str(k): _scalar(k, v, "point") for k, v in point.items()}
    return hashlib.sha256(_canonical(point).encode()).hexdigest()[:16]


def validate_points(points) -> list[dict]:
    """Check ``points`` before a long run and return them as plain Python dicts.

    ``points`` must be a non-empty list (or other sequence) of dicts with identical string keys,
    each value a finite number, a bool or a string, of one kind per parameter across points, and no
    two points equal. numpy scalars become Python scalars. Raises ValueError (TypeError for a
    non-dict) naming the point index, the parameter, the value and what is allowed.
    """
    if isinstance(points, (Mapping, str, bytes)) or not isinstance(points, Iterable):
        raise TypeError(f"points must be a list of dicts, got {type(points).__name__}; "
                        "use grid(...) to build one, or [point] for a single point")
    points = list(points)
    if not points:
        raise ValueError("points is empty: a sweep needs at least one point")
    out: list[dict] = []
    names = kinds = None
    seen: dict[str, int] = {}
    for i, p in enumerate(points):
        if not isinstance(p, Mapping):
            raise TypeError(f"point {i} is a {type(p).__name__} ({p!r}), not a dict of parameter values")
        if not p:
            raise ValueError(f"point {i} is empty: give at least one parameter")
        for k in p:
            if not isinstance(k, str) or not k:
                raise ValueError(f"point {i}: parameter name {k!r} is not allowed: names must be non-empty strings")
        q = {k: _scalar(k, v, f"point {i}") for k, v in p.items()}
        if names is None:
            names = list(q)
            kinds = {k: _kind(v) for k, v in q.items()}
        elif set(q) != set(names):
            missing = [k for k in names if k not in q]
            extra = [k for k in q if k not in names]
            raise ValueError(f"point {i} has parameters {sorted(q)} but point 0 has {sorted(names)}"
                             + (f"; missing {missing}" if missing else "") + (f"; extra {extra}" if extra else "")
                             + ": every point must have the same parameters")
        for k, v in q.items():
            if _kind(v) != kinds[k]:
                raise ValueError(f"point {i}: {k} = {v!r} is a {_kind(v)} but {k} is a {kinds[k]} in point 0: "
                                 "a parameter must have one kind (number, bool or string) in every point")
        key = point_key(q)
        if key in seen:
            raise ValueError(f"points {seen[key]} and {i} are the same point ({q}): each point must be unique")
        seen[key] = i
        out.append({k: q[k] for k in names})  # one key order for all points
    return out


def grid(**axes) -> list[dict]:
    """Cartesian product of parameter axes, as a list of points in a stable order: the first axis
    varies slowest, the last fastest (like nested for-loops written in argument order).

    Each axis is a sequence of values (list, tuple, numpy array) or a single value, which is held
    fixed. Example::

        grid(speed_rpm=np.linspace(1000, 4000, 150), thermal=[False, True])
        # [{'speed_rpm': 1000.0, 'thermal': False}, {'speed_rpm': 1000.0, 'thermal': True}, ...]

    Grids add like lists: ``grid(a=[1, 2], b=0.0) + grid(a=[5], b=[1.0, 2.0])``.
    """
    if not axes:
        raise ValueError("grid() needs at least one axis, e.g. grid(speed_rpm=[1000.0, 2000.0])")
    values = {}
    for name, ax in axes.items():
        if isinstance(ax, (str, bytes)) or np.ndim(ax) == 0:
            ax = [ax]
        elif isinstance(ax, np.ndarray) and ax.ndim > 1:
            raise ValueError(f"grid axis {name} has shape {ax.shape}: give a 1-D sequence of values")
        vals = [_round(_scalar(name, v, f"grid axis {name}")) for v in ax]
        if not vals:
            raise ValueError(f"grid axis {name} is empty: give at least one value")
        if len({_canonical({name: v}) for v in vals}) != len(vals):
            raise ValueError(f"grid axis {name} has repeated values {vals}: each value must appear once")
        values[name] = vals
    names = list(values)
    return [dict(zip(names, combo)) for combo in itertools.product(*values.values())]
