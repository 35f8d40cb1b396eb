"""Self-describing result files: one ``.npz`` per run with values, units, configuration and versions.

Written atomically (a temporary file in the same folder, then renamed), so an interrupted run never
leaves a half-written result; a run stopped early (Ctrl-C, an FMU failure, divergence) is written
with ``status`` saying why.
"""

from __future__ import annotations

import json
import platform
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..atomic import atomic_path


def versions() -> dict:
    import fmpy
    import scipy

    import spindlecosim

    try:
        import pythonfmu

        pfmu = pythonfmu.__version__
    except Exception:  # pragma: no cover
        pfmu = "unknown"
    return {"spindlecosim": spindlecosim.__version__, "numpy": np.__version__, "scipy": scipy.__version__,
            "fmpy": fmpy.__version__, "pythonfmu": pfmu, "python": platform.python_version()}


@dataclass
class RunResult:
    """Time series ``values[k, j]`` of ``names[j]`` at ``time[k]``; once-per-revolution samples
    ``strobe_values`` at ``strobe_time``; ``units`` by name; ``meta`` (configuration text, settings,
    versions, status, timing)."""

    names: list
    time: np.ndarray
    values: np.ndarray
    strobe_time: np.ndarray
    strobe_values: np.ndarray
    units: dict = field(default_factory=dict)
    meta: dict = field(default_factory=dict)

    def series(self, name: str) -> np.ndarray:
        try:
            return self.values[:, self.names.index(name)]
        except ValueError:
            raise KeyError(f"no variable {name!r} in the result; it has {', '.join(self.names)}") from None

    def strobe(self, name: str) -> np.ndarray:
        return self.strobe_values[:, self.names.index(name)]

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        meta = dict(self.meta)
        meta.setdefault("versions", versions())
        atomic_path(path, lambda tmp: np.savez_compressed(
            tmp, time=self.time, values=self.values, strobe_time=self.strobe_time, strobe_values=self.strobe_values,
            names=np.array(self.names, dtype=str), units=json.dumps(self.units), meta=json.dumps(meta, default=str)))
        return path


def load_result(path: str | Path) -> RunResult:
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"result file {str(path)!r} does not exist")
    with np.load(path, allow_pickle=False) as z:
        return RunResult(list(z["names"]), z["time"], z["values"], z["strobe_time"], z["strobe_values"],
                         json.loads(str(z["units"])), json.loads(str(z["meta"])))
