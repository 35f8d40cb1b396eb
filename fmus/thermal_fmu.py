"""Thermal FMU: the transient thermal network of the spindle-bearing unit (spindlecosim.models.thermal).

Inputs: the heat of each bearing set at its inner contacts (Palmgren share), outer contacts and
spin (inner contact) [W], the speed and the ambient temperature. Each doStep integrates the stiff
network implicitly (BDF2 started by backward Euler, or backward Euler; conductances updated by
Picard iteration), in substeps of at most ``max_internal_step``; a doStep that would need more than
MAX_UNIFORM_SUBSTEPS of them grows its substeps geometrically (bounded work for any step length), so
a step far longer than the thermal time constants lands on the steady state. Outputs: every node temperature, the rear housing surface
temperature (the paper's measurement point, Fig. 10), and per set the thermal expansions the bearing
model takes (eps_b ball radius, eps_ir inner raceway, eps_or outer raceway) and the lubricant
temperature for its viscosity.
"""

from __future__ import annotations

import math


try:  # inside an FMU (resources/ on sys.path): keep the host's own spindlecosim, see fmus/_host_path.py
    import _spindlecosim_host_path  # noqa: F401
except ImportError:  # imported by the build, outside an FMU
    pass

import numpy as np

from spindlecosim.fmus._base import POSITIVE, DocumentedSlave, String
from spindlecosim.models import thermal
from spindlecosim.orchestrator.config import system
from spindlecosim.orchestrator.config import load_config
from spindlecosim.orchestrator.config.schema import si_range

SETS = ("front", "rear")
#: a doStep needing more substeps of max_internal_step than this grows its substeps geometrically
MAX_UNIFORM_SUBSTEPS = 1000
SUBSTEP_GROWTH = 1.2  # largest ratio of successive substeps (BDF2 accepts up to 1 + sqrt(2))
SUBSTEP_FRACTION = 0.05  # a grown substep is at most this fraction of the time elapsed in the doStep


class ThermalFMU(DocumentedSlave):
    author = "spindle-cosim"
    description = "Transient thermal network of the spindle-bearing unit (paper section 2.2.3, Eq. 11-12)"
    state_attributes = ("temperatures", "previous_temperatures", "previous_dt", "time")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.cfg = load_config(self.config_path())
        cfg = self.cfg
        self.parameter("initial_temperature", cfg.ambient_temperature, "K", "uniform temperature of every node at t = 0",
                       bounds=POSITIVE)
        self.parameter("max_internal_step", 10.0, "s", "largest implicit substep inside one doStep", bounds=POSITIVE)
        self.parameter("method", "bdf2", "", "'bdf2' (second order, backward-Euler start) or 'be' (backward Euler, paper Eq. 11)", String)
        self.heat_in = np.zeros((len(SETS), 3))
        for k, s in enumerate(SETS):
            self.input_element(f"{s}.heat_inner", self.heat_in, (k, 0), "W", f"Palmgren friction power at the inner contacts of set {s!r}")
            self.input_element(f"{s}.heat_outer", self.heat_in, (k, 1), "W", f"friction power at the outer contacts of set {s!r}")
            self.input_element(f"{s}.heat_spin", self.heat_in, (k, 2), "W", f"spin friction power of set {s!r} (enters at the inner contact)")
        self.input("speed", cfg.speed, "rad/s", "shaft speed (convection)", bounds=si_range("operating", "speed_rpm"))
        self.input("ambient_temperature", cfg.ambient_temperature, "K", "ambient air temperature", bounds=POSITIVE)
        self.network = system.thermal_network(cfg)
        names = self.network.node_names
        self.temperature_out = np.full(len(names) + 1, cfg.ambient_temperature)
        for i, name in enumerate(names):
            self.output_element(f"T.{name}", self.temperature_out, i, "K", f"temperature of node {name}")
        self.output_element("T.rear_housing_surface", self.temperature_out, len(names), "K",
                            "outer-surface temperature of the rear housing (the paper's measurement point)")
        self.expansion_out = np.zeros((len(SETS), 4))
        for k, s in enumerate(SETS):
            self.output_element(f"{s}.eps_ball", self.expansion_out, (k, 0), "m", f"ball radius growth eps_b of set {s!r} (Eq. 3)")
            self.output_element(f"{s}.eps_inner", self.expansion_out, (k, 1), "m", f"inner raceway radial growth eps_ir of set {s!r} (Eq. 4)")
            self.output_element(f"{s}.eps_outer", self.expansion_out, (k, 2), "m", f"outer raceway radial growth eps_or of set {s!r} (Eq. 4)")
            self.output_element(f"{s}.T_lubricant", self.expansion_out, (k, 3), "K", f"lubricant temperature of set {s!r}")
        self.output("heat_to_ambient", "W", "heat leaving the unit to ambient")
        self.temperatures = np.zeros(len(names))
        self.previous_temperatures = None
        self.previous_dt = None
        self.time = 0.0

    def _inputs(self):
        heat = {s: thermal.BearingSetHeat(float(self.heat_in[k, 0]), float(self.heat_in[k, 1]), float(self.heat_in[k, 2]))
                for k, s in enumerate(SETS)}
        return thermal.ThermalInputs(heat["front"], heat["rear"], abs(float(self.speed)), float(self.ambient_temperature))

    def exit_initialization_mode(self):
        try:
            self.temperatures = np.full(len(self.network.node_names), float(self.initial_temperature))
            self._publish(self._inputs())
        except Exception as exc:
            self.report_failure(0.0, exc)
            raise

    def do_step(self, current_time, step_size):
        try:
            inputs = self._inputs()
            h = float(self.max_internal_step)
            n = max(1, int(math.ceil(step_size / h - 1e-12)))
            state = thermal.ThermalState(current_time, self.temperatures.copy(),
                                         None if self.previous_temperatures is None else np.array(self.previous_temperatures),
                                         self.previous_dt)
            if n <= MAX_UNIFORM_SUBSTEPS:
                dt = step_size / n
                for _ in range(n):
                    state = thermal.step(self.network, state, inputs, dt, method=str(self.method))
            else:
                # a step of more than MAX_UNIFORM_SUBSTEPS substeps (1e10 s would be 1e9 solves):
                # substeps of max_internal_step at first, then growing with the time elapsed in this
                # step (by at most SUBSTEP_GROWTH each: BDF2 stays valid), as the transient decays
                # onto the steady state - a few hundred solves for any step length
                elapsed, dt = 0.0, h
                while step_size - elapsed > 1e-12 * step_size:
                    dt = max(h, min(dt * SUBSTEP_GROWTH, SUBSTEP_FRACTION * elapsed))
                    remaining = step_size - elapsed
                    if remaining <= 1.5 * dt:  # land on the communication point without a sliver
                        dt = remaining if remaining <= dt * SUBSTEP_GROWTH else remaining / 2
                    state = thermal.step(self.network, state, inputs, dt, method=str(self.method))
                    elapsed += dt
            self.temperatures = state.temperatures
            self.previous_temperatures = state.previous_temperatures
            self.previous_dt = state.previous_dt
            self.time = current_time + step_size
            self._publish(inputs)
        except Exception as exc:
            self.report_failure(current_time, exc)
            raise
        return True

    def after_state_restored(self):
        if self.previous_temperatures is not None:
            self.previous_temperatures = np.array(self.previous_temperatures, dtype=float)
        self._publish(self._inputs())

    def _publish(self, inputs):
        t = self.temperatures
        n = len(t)
        self.temperature_out[:n] = t
        self.temperature_out[n] = self.network.housing_surface_temperature(t, inputs, "rear")
        exp = self.network.thermal_expansions(t)
        for k, s in enumerate(SETS):
            e = exp[s]
            self.expansion_out[k, :3] = (e.eps_b, e.eps_ir, e.eps_or)
            self.expansion_out[k, 3] = t[self.network.index(f"{s}.lubricant")]
        self.heat_to_ambient = float(self.network.heat_to_ambient(t, inputs))
