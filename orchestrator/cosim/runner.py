"""The coupled system as a co-simulation: instances, parameters and the master, from a configuration.

``run_coupled`` is what ``spindle-cosim run`` and the composed-system FMU call.
"""

from __future__ import annotations

import logging
import math
import time as wallclock
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config import SystemConfig
from .connections import DOF_NAMES, FORCE_NAMES, Connection, default_connections
from .host import FmuError, FmuInstance
from .master import DivergenceError, Master
from .results import RunResult

log = logging.getLogger(__name__)

NOSE = [f"spindle.nose.{d}" for d in DOF_NAMES] + [f"spindle.nose.v_{d}" for d in DOF_NAMES]


@dataclass(frozen=True)
class CouplingSettings:
    """Fast interval as a fraction of a revolution (Poincare samples fall on coupling points),
    slow interval [s], ordering and interface treatment."""

    fast_per_revolution: int = 16
    slow_interval: float = 1.0
    scheme: str = "gauss-seidel"
    interface: str = "jacobian"  # "jacobian": F0 - K (q - q0) inside the spindle step; "zoh": F0 held
    output_per_revolution: int = 16

    def __post_init__(self):
        if self.fast_per_revolution < 1:
            raise ValueError(f"fast_per_revolution = {self.fast_per_revolution}: allowed integers >= 1")
        if self.interface not in ("jacobian", "zoh"):
            raise ValueError(f"interface = {self.interface!r}: allowed 'jacobian' or 'zoh'")
        if not self.slow_interval > 0:
            raise ValueError(f"slow_interval = {self.slow_interval} s must be > 0")
        if self.output_per_revolution < 1 or self.fast_per_revolution % self.output_per_revolution:
            raise ValueError(f"output_per_revolution = {self.output_per_revolution} must divide "
                             f"fast_per_revolution = {self.fast_per_revolution}")


def fmu_paths(fmu_dir: str | Path) -> dict[str, Path]:
    fmu_dir = Path(fmu_dir)
    return {"spindle": fmu_dir / "SpindleFMU.fmu", "bearing": fmu_dir / "BearingFMU.fmu",
            "thermal": fmu_dir / "ThermalFMU.fmu"}


def ensure_fmus(cfg_path, fmu_dir: str | Path, thermal: bool) -> dict[str, Path]:
    """Build the FMUs into ``fmu_dir`` if any is missing or if they were built from another
    configuration file or another version of the code (their FINGERPRINT differs)."""
    from ...fmus.build import FINGERPRINT_FILE, build_fmus, fingerprint

    paths = fmu_paths(fmu_dir)
    needed = ["spindle", "bearing"] + (["thermal"] if thermal else [])
    stamp = Path(fmu_dir) / FINGERPRINT_FILE
    current = fingerprint(cfg_path)
    if not all(paths[n].is_file() for n in needed) or not stamp.is_file() or stamp.read_text().strip() != current:
        log.info("building FMUs into %s (missing, or built from another configuration or code)", fmu_dir)
        build_fmus(fmu_dir, cfg_path)
    return paths


def build_master(cfg: SystemConfig, paths: dict, settings: CouplingSettings, record_extra=(),
                 unzip_root: Path | None = None) -> tuple[Master, dict]:
    """Instances, connection table, parameters and master for the configured system."""
    speed = cfg.speed
    if not speed > 0:
        raise ValueError(f"operating.speed_rpm = {speed * 30 / math.pi}: a coupled run needs a speed > 0")
    thermal = cfg.thermal_effect and paths.get("thermal") is not None and Path(paths["thermal"]).is_file()
    sets = [s.name for s in cfg.bearing_sets]
    instances = {"spindle": FmuInstance(paths["spindle"], "spindle")}
    for s in sets:
        instances[s] = FmuInstance(paths["bearing"], s)
    if thermal:
        instances["thermal"] = FmuInstance(paths["thermal"], "thermal")
    table = default_connections(sets, thermal)
    if settings.interface == "zoh":
        table = [c for c in table if ".K_" not in c.source and ".q_ref_" not in c.source]
    rev = 2 * math.pi / speed
    fast = rev / settings.fast_per_revolution
    slow_every = max(1, int(round(settings.slow_interval / fast))) if thermal else 0
    record = list(NOSE) + [f"{s}.{f}" for s in sets for f in FORCE_NAMES] + list(record_extra)
    if thermal:
        record += [f"{s}.heat_total" for s in sets]
        record += ["thermal.T.rear_housing_surface"] + [f"thermal.T.{s}.{part}" for s in sets
                                                        for part in ("inner_ring", "ball", "outer_ring")]
    master = Master(instances, table, fast_order=sets + ["spindle"], slow_order=["thermal"] if thermal else [],
                    fast_step=fast, slow_every=slow_every, scheme=settings.scheme, record=record,
                    output_every=settings.fast_per_revolution // settings.output_per_revolution,
                    strobe_every=settings.fast_per_revolution)
    return master, instance_parameters(cfg, settings, thermal)


def instance_parameters(cfg: SystemConfig, settings: CouplingSettings, thermal: bool) -> dict:
    """{instance: {variable: value}} set on each instance in initialization mode (also written into
    the SSP package by :mod:`.ssp`)."""
    speed = cfg.speed
    params = {"spindle": {"speed": speed, "eccentricity": cfg.eccentricity, "linear_supports": False,
                          "retained_modes": cfg.retained_modes, "reference_inputs": settings.interface == "jacobian",
                          "steps_per_revolution": cfg.steps_per_revolution}}
    for s in (b.name for b in cfg.bearing_sets):
        params[s] = {"set_name": s, "preload": cfg.preload, "speed": speed,
                     "lubricant_temperature": cfg.ambient_temperature}
    if thermal:
        params["thermal"] = {"initial_temperature": cfg.ambient_temperature, "speed": speed,
                             "ambient_temperature": cfg.ambient_temperature}
    return params


def run_coupled(cfg: SystemConfig, fmu_dir, duration: float, settings: CouplingSettings = CouplingSettings(),
                result_path: str | Path | None = None, progress=None, cfg_path=None) -> RunResult:
    """Co-simulate ``duration`` seconds; the result is written to ``result_path`` (also when the run
    stops early: Ctrl-C, an FMU error or divergence, with ``meta['status']`` saying why)."""
    if not duration > 0:
        raise ValueError(f"duration = {duration} s must be > 0")
    paths = ensure_fmus(cfg_path, fmu_dir, cfg.thermal_effect)
    master, params = build_master(cfg, paths, settings)
    status, error = "completed", None
    start = wallclock.perf_counter()
    try:
        master.initialize(params)
        master.run(duration, progress)
    except KeyboardInterrupt:
        status = "interrupted"
    except (FmuError, DivergenceError) as exc:
        status, error = "failed", str(exc)
    finally:
        wall = wallclock.perf_counter() - start
        master.close()
    t, v, ts, vs = master.recording.arrays()
    units = {}
    for name in master.record_names:
        inst, _, var = name.partition(".")
        units[name] = _unit(master, inst, var)
    result = RunResult(master.record_names, t, v, ts, vs, units, {
        "status": status, "error": error, "config": cfg.raw, "duration": duration,
        "simulated_until": master.time, "wall_seconds": wall, "settings": settings.__dict__,
        "fast_step": master.fast_step, "speed_rad_s": cfg.speed, "timing": master.timing,
    })
    if result_path is not None:
        result.save(result_path)
    if status == "failed":
        raise RuntimeError(f"coupled run failed at t = {master.time:.6g} s (partial result "
                           f"{'written to ' + str(result_path) if result_path else 'kept'}): {error}")
    if status == "interrupted":
        exc = KeyboardInterrupt(f"interrupted at t = {master.time:.6g} s; partial result in {result_path}")
        exc.result = result  # the partial result, for the caller's figures
        raise exc
    return result


def run_window(cfg: SystemConfig, paths: dict, settings: CouplingSettings, revolutions: float,
               bearing_inputs: dict | None = None) -> RunResult:
    """A dynamic window: a fresh fast co-simulation (spindle + bearing sets, no thermal FMU) of
    ``revolutions`` revolutions, the bearings given ``bearing_inputs`` {set: {eps_ball, ...,
    lubricant_temperature}} (the thermal state they carry). Used by the warm-up mode, the sweeps and
    the report."""
    master, params = build_master(cfg.with_operating(thermal_effect=False), {**paths, "thermal": None}, settings)
    for name, values in (bearing_inputs or {}).items():
        params[name].update(values)
    try:
        master.initialize(params)
        master.run(revolutions * 2 * math.pi / cfg.speed)
    finally:
        master.close()
    t, v, ts, vs = master.recording.arrays()
    units = {n: _unit(master, *n.split(".", 1)) for n in master.record_names}
    return RunResult(master.record_names, t, v, ts, vs, units, {"speed_rad_s": cfg.speed, "fast_step": master.fast_step})


def _unit(master: Master, inst: str, var: str) -> str:
    v = master.instances[inst].variables.get(var)
    if v is None:
        return ""
    desc = v.description or ""
    return desc[1:desc.index("]")] if desc.startswith("[") and "]" in desc else (getattr(v, "unit", "") or "")
