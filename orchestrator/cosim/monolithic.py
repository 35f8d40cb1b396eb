"""The monolithic reference: the same equations as the co-simulation, solved in one process with the
models/ functions and no FMI (spindlecosim.models.coupled). Used to verify the coupling and as the
baseline of the benchmarks."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ...models.coupled import BearingAttachment, CoupledSpindle, revolution_step
from ...models.spindle import SpindleModel
from ..config import system
from ..config import SystemConfig


def coupled_model(cfg: SystemConfig, expansions=None) -> CoupledSpindle:
    """Reduced spindle + the configured bearing sets at their quasi-static operating points."""
    expansions = expansions or {}
    model = SpindleModel(replace(cfg.spindle, linear_supports_active=False), cfg.retained_modes)
    attachments = []
    for s in cfg.bearing_sets:
        kwargs = {"expansions": expansions[s.name]} if s.name in expansions else {}
        res = system.operating_point(cfg, s.name, **kwargs)
        attachments.append(BearingAttachment(system.dynamic_state(cfg, res), model.interface_index(s.node)))
    return CoupledSpindle(model, cfg.speed, attachments, revolution_step(cfg.speed, cfg.steps_per_revolution),
                          rho_inf=cfg.rho_inf)


def run_monolithic(cfg: SystemConfig, duration: float, samples_per_revolution: int = 32, expansions=None):
    """Integrate ``duration`` s from the co-simulation's start (static deflection with the bearings
    linearised about q = 0). Returns (time [s], nose DOFs [n x 5]) sampled ``samples_per_revolution``
    times a revolution (the co-simulation's output instants)."""
    cs = coupled_model(cfg, expansions)
    if cfg.steps_per_revolution % samples_per_revolution:
        raise ValueError(f"samples_per_revolution = {samples_per_revolution} must divide "
                         f"simulation.steps_per_revolution = {cfg.steps_per_revolution}")
    cs.linearised_static_start()
    nose = cs.model.interface_index(cfg.spindle.nose_node)
    n = int(round(duration / cs.dt))
    out = cs.run(n, nose)
    every = cfg.steps_per_revolution // samples_per_revolution
    t = cs.dt * np.arange(1, n + 1)
    return t[every - 1::every], out[every - 1::every]
