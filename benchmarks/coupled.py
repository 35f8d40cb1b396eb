"""Wall seconds per simulated second of the coupled default system through the FMUs, next to the
monolithic reference (same equations, models/ in one process, Newton per step) measured in the same
run, with the share of time in FMI calls, and the coupling error against the monolithic solution.

Run by hand:  python benchmarks/coupled.py [duration_s]
"""

import math
import sys
import tempfile
import time

import numpy as np

from spindlecosim.fmus.build import build_fmus
from spindlecosim.orchestrator.config import load_config
from spindlecosim.orchestrator.cosim.runner import CouplingSettings, run_coupled
from spindlecosim.orchestrator.cosim.monolithic import run_monolithic


def main():
    duration = float(sys.argv[1]) if len(sys.argv) > 1 else 1.0
    with tempfile.TemporaryDirectory() as tmp:
        build_fmus(tmp)
        print(f"{'rpm':>5} {'thermal':>7} {'per rev':>7} {'co-sim s/s':>10} {'FMI share':>9} "
              f"{'mono s/s':>8} {'ratio':>6} {'rel RMS err':>11}")
        for rpm in (2000.0, 4000.0):
            cfg = load_config(overrides={"operating": {"speed_rpm": rpm, "thermal_effect": False}})
            t0 = time.perf_counter()
            t_m, q_m = run_monolithic(cfg, duration, 16)
            mono = (time.perf_counter() - t0) / duration
            for thermal in (False, True):
                c = cfg.with_operating(thermal_effect=thermal)
                for per_rev in (64, 32, 16, 8):
                    r = run_coupled(c, tmp, duration, CouplingSettings(fast_per_revolution=per_rev,
                                                                       output_per_revolution=min(per_rev, 16)))
                    wall = r.meta["timing"]["wall"] / duration
                    share = r.meta["timing"]["fmi"] / r.meta["timing"]["wall"]
                    err = float("nan")
                    if not thermal and per_rev >= 16:
                        y = r.series("spindle.nose.y")[1:]
                        every = 16 // min(per_rev, 16)
                        ym = q_m[every - 1::every, 1][: len(y)]
                        y = y[: len(ym)]
                        w = slice(len(y) // 2, None)
                        err = np.sqrt(np.mean((y[w] - ym[w]) ** 2)) / np.std(ym[w])
                    print(f"{rpm:5.0f} {str(thermal):>7} {per_rev:7d} {wall:10.3f} {share:9.2f} "
                          f"{mono:8.3f} {wall / mono:6.2f} {err:11.2e}")


if __name__ == "__main__":
    main()
