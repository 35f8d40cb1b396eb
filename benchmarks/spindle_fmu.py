"""Wall time of 0.2 s of unbalance response of the spindle on linear supports: the model called
directly vs the SpindleFMU through fmpy, at several coupling intervals and retained-mode counts.

Run by hand:  python benchmarks/spindle_fmu.py   (prints ratios against the direct model measured in
the same run; no assertion)
"""

import math
import tempfile
import time

import numpy as np

from spindlecosim.fmus.build import build_fmus
from spindlecosim.models.spindle import NewmarkStepper, SpindleModel, static_deflection
from spindlecosim.orchestrator.config import load_config
from spindlecosim.orchestrator.cosim.host import FmuInstance

DURATION = 0.2


def direct(cfg, n_modes, dt):
    model = SpindleModel(cfg.spindle, n_modes)
    M, D, K = model.reduced_operators(cfg.speed)
    st = NewmarkStepper(M, D, K, dt, model.reduced.n_boundary)
    st.set_state(static_deflection(model, cfg.speed), np.zeros(model.reduced.size),
                 model.gravity_red + model.unbalance_red(0.0, cfg.speed))
    t0 = time.perf_counter()
    for k in range(1, int(round(DURATION / dt)) + 1):
        st.step(model.gravity_red + model.unbalance_red(k * dt, cfg.speed))
    return time.perf_counter() - t0


def through_fmu(path, n_modes, coupling, cfg):
    with FmuInstance(path, "spindle") as fmu:
        fmu.initialize({"retained_modes": n_modes})
        refs = fmu.refs(["nose.y", "nose.z"])
        n = int(round(DURATION / coupling))
        t0 = time.perf_counter()
        for k in range(n):
            fmu.do_step(k * coupling, coupling)
            fmu.get_reals(refs)
        return time.perf_counter() - t0


def main():
    cfg = load_config()
    rev = 2 * math.pi / cfg.speed
    dt = rev / cfg.steps_per_revolution
    with tempfile.TemporaryDirectory() as tmp:
        path = build_fmus(tmp)["SpindleFMU"]
        print(f"{DURATION} s of unbalance response at {cfg.speed * 30 / math.pi:.0f} rpm, internal step {dt:.3g} s")
        print(f"{'modes':>5} {'coupling/rev':>12} {'direct [s]':>11} {'FMU [s]':>9} {'FMU/direct':>10}")
        for n_modes in (4, 12, 30):
            base = direct(cfg, n_modes, dt)
            for per_rev in (128, 32, 8):
                t = through_fmu(path, n_modes, rev / per_rev, cfg)
                print(f"{n_modes:5d} {per_rev:12d} {base:11.3f} {t:9.3f} {t / base:10.2f}")


if __name__ == "__main__":
    main()
