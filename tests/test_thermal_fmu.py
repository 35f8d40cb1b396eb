"""The thermal FMU: validation, equality with the model called directly, big steps, state."""

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from spindlecosim.models import thermal
from spindlecosim.orchestrator.config import system
from spindlecosim.orchestrator.config import load_config
from spindlecosim.orchestrator.cosim.host import FmuInstance

HEAT = {"front.heat_inner": 12.0, "front.heat_outer": 9.0, "front.heat_spin": 2.0,
        "rear.heat_inner": 15.0, "rear.heat_outer": 11.0, "rear.heat_spin": 3.0}


def model_inputs(cfg):
    return thermal.ThermalInputs(thermal.BearingSetHeat(12.0, 9.0, 2.0), thermal.BearingSetHeat(15.0, 11.0, 3.0),
                                 cfg.speed, cfg.ambient_temperature)


def run_fmu(path, step, n, **params):
    with FmuInstance(path, "thermal") as fmu:
        fmu.initialize(params)
        fmu.set(HEAT)
        names = ["T.rear.housing", "T.front.ball", "T.rear_housing_surface", "rear.eps_ball", "front.eps_outer"]
        refs = fmu.refs(names)
        for k in range(n):
            fmu.do_step(k * step, step)
        return dict(zip(names, fmu.get_reals(refs)))


def test_thermal_fmu_validates_without_problems(built_fmus):
    assert validate_fmu(str(built_fmus["ThermalFMU"])) == []


def test_thermal_fmu_equals_the_model_called_directly(built_fmus):
    cfg = load_config()
    net = system.thermal_network(cfg)
    inputs = model_inputs(cfg)
    state = thermal.initial_state(net, cfg.ambient_temperature)
    for _ in range(60):
        state = thermal.step(net, state, inputs, 10.0, method="bdf2")
    got = run_fmu(built_fmus["ThermalFMU"], 10.0, 60)
    assert got["T.rear.housing"] == pytest.approx(state.temperatures[net.index("rear.housing")], rel=1e-12)
    assert got["T.front.ball"] == pytest.approx(state.temperatures[net.index("front.ball")], rel=1e-12)
    exp = net.thermal_expansions(state.temperatures)
    assert got["rear.eps_ball"] == pytest.approx(exp["rear"].eps_b, rel=1e-10)
    assert got["T.front.ball"] > cfg.ambient_temperature + 1.0  # it did warm up


def test_one_huge_implicit_step_lands_on_the_steady_state(built_fmus):
    cfg = load_config()
    net = system.thermal_network(cfg)
    steady = thermal.steady_state(net, model_inputs(cfg))
    # backward Euler leaves tau / (tau + dt) of the initial deviation; tau ~ 3.5 h, so dt = 1e10 s
    # leaves ~1e-6 of the ~20 K rise
    got = run_fmu(built_fmus["ThermalFMU"], 1e10, 1, max_internal_step=1e10, method="be")
    assert got["T.rear.housing"] == pytest.approx(steady[net.index("rear.housing")], abs=1e-4)


def test_large_fmu_steps_equal_many_small_ones_within_the_integrator_error(built_fmus):
    coarse = run_fmu(built_fmus["ThermalFMU"], 600.0, 6, max_internal_step=600.0)
    fine = run_fmu(built_fmus["ThermalFMU"], 60.0, 60, max_internal_step=60.0)
    rise = fine["T.rear.housing"] - 298.15
    assert rise > 0.5
    # BDF2: error ~ (dt)^2; 600 s steps on a network whose fast modes are minutes: < 2 % of the rise
    assert abs(coarse["T.rear.housing"] - fine["T.rear.housing"]) < 0.02 * rise


def test_thermal_fmu_state_restore(built_fmus):
    with FmuInstance(built_fmus["ThermalFMU"], "thermal") as fmu:
        fmu.initialize()
        fmu.set(HEAT)
        refs = fmu.refs(["T.rear.ball", "rear.eps_inner"])
        for k in range(5):
            fmu.do_step(k * 30.0, 30.0)
        saved = fmu.get_state()
        for k in range(5, 9):
            fmu.do_step(k * 30.0, 30.0)
        first = fmu.get_reals(refs)
        fmu.set_state(saved)
        for k in range(5, 9):
            fmu.do_step(k * 30.0, 30.0)
        assert fmu.get_reals(refs) == first
