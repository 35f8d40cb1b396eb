"""SpindleSystem FMU: the composed system as one co-simulation FMU.

Its resources hold the subsystem FMUs (SpindleFMU, BearingFMU and, when built, ThermalFMU) and its
slave runs the project's own master over them (spindlecosim.orchestrator.cosim), with the same
coupling as ``spindle-cosim run``: ``fmpy simulate SpindleSystem.fmu`` gives the CLI's answer. Each
doStep advances the master by whole fast coupling intervals (the communication step must be a
multiple of the fast interval, one revolution / fast_per_revolution).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from spindlecosim.fmus._base import Boolean, DocumentedSlave, Integer, Real, String
from spindlecosim.orchestrator.config import load_config
from spindlecosim.orchestrator.cosim.connections import DOF_NAMES, FORCE_NAMES
from spindlecosim.orchestrator.cosim.runner import CouplingSettings, build_master, fmu_paths

DOF_UNITS = ("m", "m", "m", "rad", "rad")
FORCE_UNITS = ("N", "N", "N", "N.m", "N.m")


class SpindleSystem(DocumentedSlave):
    author = "spindle-cosim"
    description = "Spindle-bearing system with thermal effects: master over the spindle, bearing and thermal FMUs"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.cfg = load_config(self.config_path())
        cfg = self.cfg
        from pythonfmu.default_experiment import DefaultExperiment

        # one output per revolution at the configured speed (Poincare sampling), 16 revolutions (the
        # communication step must be a whole number of fast intervals, so the stop time is too)
        revolution = 2 * math.pi / cfg.speed
        self.default_experiment = DefaultExperiment(start_time=0.0, stop_time=16 * revolution, step_size=revolution)
        self.parameter("speed", cfg.speed, "rad/s", "spindle speed")
        self.parameter("eccentricity", cfg.eccentricity, "m", "pulley mass eccentricity")
        self.parameter("preload", cfg.preload, "N", "axial preload of each bearing set")
        self.parameter("thermal_effect", cfg.thermal_effect, "", "true: coupled thermal network; false: reference temperature everywhere", Boolean)
        self.parameter("fast_per_revolution", 16, "", "fast (spindle <-> bearing) coupling intervals per revolution", Integer)
        self.parameter("slow_interval", 1.0, "s", "slow (bearing <-> thermal) coupling interval")
        self.parameter("interface", "jacobian", "", "bearing force in the spindle step: 'jacobian' (F0 - K (q - q0)) or 'zoh'", String)
        self.parameter("scheme", "gauss-seidel", "", "'gauss-seidel' or 'jacobi'", String)
        self.nose_out = np.zeros(10)
        for i, (d, u) in enumerate(zip(DOF_NAMES, DOF_UNITS)):
            self.output_element(f"nose.{d}", self.nose_out, i, u, f"spindle nose {d}")
            self.output_element(f"nose.v_{d}", self.nose_out, 5 + i, u + "/s", f"spindle nose velocity of {d}")
        self.set_names = [s.name for s in cfg.bearing_sets]
        self.force_out = np.zeros((len(self.set_names), 5))
        for k, s in enumerate(self.set_names):
            for i, (f, u) in enumerate(zip(FORCE_NAMES, FORCE_UNITS)):
                self.output_element(f"{s}.{f}", self.force_out, (k, i), u, f"{f} of bearing set {s!r} on the shaft")
        self.temperature_names = ("rear_housing_surface", "front_outer_ring", "rear_outer_ring", "front_inner_ring", "rear_inner_ring")
        self.temperature_out = np.full(len(self.temperature_names), cfg.ambient_temperature)
        for i, name in enumerate(self.temperature_names):
            self.output_element(f"T.{name}", self.temperature_out, i, "K",
                                f"temperature {name} (ambient when the thermal effect is off)")
        self.master = None

    def exit_initialization_mode(self):
        try:
            cfg = self.cfg.with_operating(speed=float(self.speed), eccentricity=float(self.eccentricity),
                                          preload=float(self.preload), thermal_effect=bool(self.thermal_effect))
            self.settings = CouplingSettings(fast_per_revolution=int(self.fast_per_revolution),
                                             slow_interval=float(self.slow_interval), scheme=str(self.scheme),
                                             interface=str(self.interface), output_per_revolution=1)
            paths = fmu_paths(Path(self.resources) / "fmus")
            if not paths["thermal"].is_file():
                paths["thermal"] = None
            self.master, params = build_master(cfg, paths, self.settings)
            self.master.initialize(params)
            self._publish()
        except Exception as exc:
            self.report_failure(0.0, exc)
            raise

    def do_step(self, current_time, step_size):
        try:
            n = step_size / self.master.fast_step
            steps = int(round(n))
            if steps < 1 or abs(n - steps) > 1e-6 * max(1.0, n):
                raise ValueError(f"communication step {step_size:.9g} s must be a whole multiple of the fast "
                                 f"coupling interval {self.master.fast_step:.9g} s")
            for _ in range(steps):
                self.master.step_fast()
            self._publish()
        except Exception as exc:
            self.report_failure(current_time, exc)
            raise
        return True

    def _publish(self):
        b = self.master.buffers["spindle"]
        names = self.master.out_names["spindle"]
        for i, d in enumerate(DOF_NAMES):
            self.nose_out[i] = b[names.index(f"nose.{d}")]
            self.nose_out[5 + i] = b[names.index(f"nose.v_{d}")]
        for k, s in enumerate(self.set_names):
            bs, ns = self.master.buffers[s], self.master.out_names[s]
            for i, f in enumerate(FORCE_NAMES):
                self.force_out[k, i] = bs[ns.index(f)]
        if "thermal" in self.master.instances:
            bt, nt = self.master.buffers["thermal"], self.master.out_names["thermal"]
            for i, name in enumerate(self.temperature_names):
                if f"T.{name}" in nt:
                    self.temperature_out[i] = bt[nt.index(f"T.{name}")]

    def terminate(self):
        if self.master is not None:
            self.master.close()
            self.master = None
        super().terminate()
