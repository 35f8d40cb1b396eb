"""Microseconds per fast coupling step of the coupled system (spindle + two bearing sets through the
FMUs, Gauss-Seidel, interface Jacobian), broken down into: the spindle FMU's internal steps, the
tangent update (the spindle's interface stiffness), the bearing physics (force and tangent of both
sets), variable traffic (the host's get/set calls, slave side included), the master's own work, and
the rest of the doStep calls (pythonfmu and fmpy call overhead, slave bookkeeping: "unattributed").
Then wall seconds per simulated second of the co-simulation next to the compiled monolithic
baseline (benchmarks/compiled_baseline.py, if present) at equal accuracy.

The regime is the ball-passage one (varying compliance): FMUs built from a configuration with
``[bearing_model] ball_passage = true`` and ``[simulation] steps_per_revolution = 256``, run with
``CouplingSettings(fast_per_revolution=128, output_per_revolution=16)`` (about 16 coupling steps a
ball-pass period, 2 spindle steps a coupling step).

Run by hand:
    python benchmarks/step_breakdown.py [--rpm 1000 2000 4000] [--revolutions 30] [--config FILE]
                                        [--tree DIR] [--no-baseline]
``SPINDLECOSIM_JIT=0`` runs the numpy kernels instead of the compiled ones. ``--tree DIR`` imports
spindlecosim from DIR instead (e.g. an older version exported with
``mkdir -p /tmp/old/spindlecosim && git archive HEAD | tar -x -C /tmp/old/spindlecosim``, then
``--tree /tmp/old``): the "before" column, measured by the same instrumentation. The pieces are
timed by wrapping the functions that do them (about 0.3 us a wrapped call, left in); the clean
total comes from a second, unwrapped run.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import time

VC_CONFIG = "[bearing_model]\nball_passage = true\n\n[simulation]\nsteps_per_revolution = 256\n"
FAST_PER_REV, OUTPUT_PER_REV = 128, 16


def _arguments():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--rpm", type=float, nargs="+", default=[1000.0, 2000.0, 4000.0])
    p.add_argument("--revolutions", type=float, default=30.0, help="timed revolutions per speed (after 5 of warm-up)")
    p.add_argument("--config", help="configuration file (default: the ball-passage one above, written to a temp folder)")
    p.add_argument("--tree", help="import spindlecosim from this folder (an older version: the 'before' numbers)")
    p.add_argument("--no-baseline", action="store_true", help="skip the compiled monolithic baseline")
    return p.parse_args()


class Timers:
    """Accumulated seconds and call counts of wrapped callables."""

    def __init__(self):
        self.seconds: dict[str, float] = {}
        self.calls: dict[str, int] = {}

    def timed(self, original, key: str):
        """``original`` with its seconds and calls counted under ``key``."""
        perf = time.perf_counter
        seconds, calls = self.seconds, self.calls
        seconds.setdefault(key, 0.0)
        calls.setdefault(key, 0)

        def timed(*args, **kwargs):
            t0 = perf()
            try:
                return original(*args, **kwargs)
            finally:
                seconds[key] += perf() - t0
                calls[key] += 1

        return timed

    def wrap(self, owner, attr: str, key: str):
        original = getattr(owner, attr)
        setattr(owner, attr, self.timed(original, key))
        return original

    def reset(self):
        for k in self.seconds:
            self.seconds[k] = 0.0
            self.calls[k] = 0


def instrument(timers: Timers):
    """Wrap the pieces (before any FMU is instantiated: the slaves import these names then)."""
    import spindlecosim.models.bearing as bearing_pkg
    from spindlecosim.models import spindle
    from spindlecosim.orchestrator.cosim import host

    timers.wrap(bearing_pkg, "dynamic_force", "bearing physics")
    stepper = spindle.NewmarkStepper
    if hasattr(stepper, "advance_interval"):  # the fast loop: tangent, steps and outputs in one call
        original = timers.wrap(stepper, "advance_interval", "spindle interval")
        timed = stepper.advance_interval

        def keep(self, *args, **kwargs):  # remember the live stepper and its arguments
            timers.last = (self, args, kwargs)
            return timed(self, *args, **kwargs)

        stepper.advance_interval = keep
        timers.original_interval = original
    else:  # before: one step() per internal step, set_interface refactoring on a changed tangent
        timers.wrap(stepper, "step", "spindle internal steps")
        timers.wrap(stepper, "set_interface", "tangent update")
    fi = host.FmuInstance
    for attr in ("get_group", "set_group", "get_reals", "set_reals"):
        if hasattr(fi, attr):
            timers.wrap(fi, attr, "variable traffic")
    timers.wrap(fi, "do_step", "doStep")
    unpacked = getattr(host, "_Unpacked", None)
    if unpacked is not None and hasattr(unpacked, "hold"):  # exchange_step calls the library's functions itself
        hold = unpacked.hold

        def timed_hold(self, library):
            hold(self, library)
            if self.calls is not None and not getattr(self, "timed", False):
                get, set_, step = self.calls
                self.calls = (timers.timed(get, "variable traffic"), timers.timed(set_, "variable traffic"),
                              timers.timed(step, "doStep"))
                self.timed = True

        unpacked.hold = timed_hold


def split_interval(timers: Timers, repeat: int = 2000):
    """(tangent update, whole interval) seconds per call, timed on the live stepper with the last
    arguments: the tangent update is the Woodbury factorisation the interval kernel starts with."""
    import copy

    import numpy as np
    from spindlecosim.models import spindle

    st, args, kwargs = timers.last
    st = copy.deepcopy(st)  # leave the run's stepper alone
    idx, kbs = np.asarray(args[6], dtype=np.int64), args[7]
    best_t = best_i = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(repeat):
            if spindle.JIT:
                spindle._woodbury_jit(st._einv, idx, kbs, float(st.scheme.alpha_f))
            else:
                st.set_interface_local(idx, kbs)
        best_t = min(best_t, (time.perf_counter() - t0) / repeat)
        t0 = time.perf_counter()
        for _ in range(repeat):
            timers.original_interval(st, *args, **kwargs)
        best_i = min(best_i, (time.perf_counter() - t0) / repeat)
    return best_t, best_i


def run_steps(cfg, paths, settings, revolutions, timers=None, blocks: int = 10):
    """Per-step seconds of the least disturbed of ``blocks`` blocks over ``revolutions`` (after 5 of
    warm-up; the machine is shared), the median block, the timers' counts in the fastest block,
    steps per block, nose RMS and the initialization seconds."""
    import numpy as np

    from spindlecosim.orchestrator.cosim.runner import build_master

    master, params = build_master(cfg, paths, settings)
    try:
        t0 = time.perf_counter()
        master.initialize(params)
        init = time.perf_counter() - t0
        fast = master.fast_step
        for _ in range(int(round(5 * 2 * math.pi / cfg.speed / fast))):
            master.step_fast()
        n = max(1, int(round(revolutions * 2 * math.pi / cfg.speed / fast / blocks)))
        walls, best = [], None
        for _ in range(blocks):
            if timers is not None:
                timers.reset()
            t0 = time.perf_counter()
            for _ in range(n):
                master.step_fast()
            wall = time.perf_counter() - t0
            walls.append(wall / n)
            if timers is not None and wall / n <= min(walls):
                best = (dict(timers.seconds), dict(timers.calls))
        _, values, _, _ = master.recording.arrays()
        y = values[:, master.record_names.index("spindle.nose.y")]
        rms = float(np.sqrt(np.mean(y[len(y) // 2:] ** 2)))
    finally:
        master.close()
    return min(walls), float(np.median(walls)), best, n, rms, init


def main():
    args = _arguments()
    if args.tree:
        sys.path.insert(0, os.path.abspath(args.tree))
    import spindlecosim

    timers = Timers()
    instrument(timers)  # before any FMU is loaded

    from spindlecosim.fmus.build import build_fmus
    from spindlecosim.orchestrator.config import load_config
    from spindlecosim.orchestrator.cosim.runner import CouplingSettings, fmu_paths

    jit = os.environ.get("SPINDLECOSIM_JIT", "1") != "0"
    print(f"spindlecosim from {os.path.dirname(spindlecosim.__file__)}; kernels: {'compiled (numba) if importable' if jit else 'numpy'}")
    with tempfile.TemporaryDirectory() as tmp:
        cfg_path = args.config
        if cfg_path is None:
            cfg_path = os.path.join(tmp, "vc.toml")
            with open(cfg_path, "w") as fh:
                fh.write(VC_CONFIG)
        t0 = time.perf_counter()
        build_fmus(tmp, cfg_path)
        print(f"FMUs built in {time.perf_counter() - t0:.1f} s")
        paths = fmu_paths(tmp)
        paths["thermal"] = None
        settings = CouplingSettings(fast_per_revolution=FAST_PER_REV, output_per_revolution=OUTPUT_PER_REV)
        pieces = ["spindle internal steps", "tangent update", "bearing physics", "variable traffic", "master",
                  "unattributed"]
        rows = {}
        for rpm in args.rpm:
            cfg = load_config(cfg_path, overrides={"operating": {"speed_rpm": rpm, "thermal_effect": False}})
            per_step, _, (s, c), n, rms, init = run_steps(cfg, paths, settings, args.revolutions, timers)
            if "spindle interval" in s:  # split the one-call interval into its tangent update and steps
                tangent, whole = split_interval(timers)
                k = c["spindle interval"]
                s["tangent update"] = s["spindle interval"] * tangent / whole
                s["spindle internal steps"] = s["spindle interval"] - s["tangent update"]
                c["tangent update"] = c["spindle internal steps"] = k
            physics = s["spindle internal steps"] + s["tangent update"] + s["bearing physics"]
            fmi = s["variable traffic"] + s["doStep"]
            us = {"spindle internal steps": s["spindle internal steps"], "tangent update": s["tangent update"],
                  "bearing physics": s["bearing physics"], "variable traffic": s["variable traffic"],
                  "master": per_step * n - fmi, "unattributed": s["doStep"] - physics}
            us = {k: 1e6 * v / n for k, v in us.items()}
            clean, median, _, _, rms_clean, init_clean = run_steps(cfg, paths, settings, args.revolutions)
            rows[rpm] = (us, 1e6 * per_step, 1e6 * clean, c, n, rms_clean, init_clean, 1e6 * median)
        print(f"\nus per coupling step, {FAST_PER_REV} coupling steps a revolution, 2 spindle steps each "
              "(the fastest of 10 blocks, wrapped run; total clean = unwrapped run: fastest and median block)")
        print(f"{'':24}" + "".join(f"{rpm:>10.0f}" for rpm in args.rpm))
        for k in pieces:
            print(f"{k:24}" + "".join(f"{rows[r][0][k]:10.1f}" for r in args.rpm))
        print(f"{'total (wrapped)':24}" + "".join(f"{rows[r][1]:10.1f}" for r in args.rpm))
        print(f"{'total clean (fastest)':24}" + "".join(f"{rows[r][2]:10.1f}" for r in args.rpm))
        print(f"{'total clean (median)':24}" + "".join(f"{rows[r][7]:10.1f}" for r in args.rpm))
        print(f"{'initialization [s]':24}" + "".join(f"{rows[r][6]:10.3f}" for r in args.rpm))
        r0 = rows[args.rpm[0]]
        print("calls per step: " + ", ".join(f"{k} {v / r0[4]:.1f}" for k, v in r0[3].items()))

        if args.no_baseline:
            return
        try:
            sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
            from compiled_baseline import compiled_wall_per_simulated_second
        except ImportError as exc:
            print(f"\n(compiled baseline not available: {exc})")
            return
        from spindlecosim.orchestrator.cosim.runner import run_coupled

        print("\nwall s per simulated s, co-simulation vs the compiled monolithic baseline")
        print(f"{'rpm':>6} {'co-sim':>8} {'compiled':>9} {'ratio':>6} {'nose RMS co-sim':>16} {'compiled':>10} {'diff':>7}")
        for rpm in args.rpm:
            cfg = load_config(cfg_path, overrides={"operating": {"speed_rpm": rpm, "thermal_effect": False}})
            duration = args.revolutions * 60.0 / rpm
            res = run_coupled(cfg, tmp, duration, settings, cfg_path=cfg_path)
            cosim = res.meta["timing"]["wall"] / duration
            y = list(res.series("spindle.nose.y")[1:])  # the baseline's samples start after t = 0
            rms_c = float(math.sqrt(sum(v * v for v in y[len(y) // 2:]) / len(y[len(y) // 2:])))
            wall_b, _, y_b = compiled_wall_per_simulated_second(cfg, duration, rates=settings.rates(cfg))
            y_b = list(y_b)
            rms_b = float(math.sqrt(sum(v * v for v in y_b[len(y_b) // 2:]) / len(y_b[len(y_b) // 2:])))
            diff = abs(rms_c - rms_b) / rms_b if rms_b == rms_b and rms_b else float("nan")
            print(f"{rpm:6.0f} {cosim:8.3f} {wall_b:9.3f} {cosim / wall_b:6.2f} {rms_c:16.4e} {rms_b:10.4e} {diff:7.2%}")


if __name__ == "__main__":
    main()
