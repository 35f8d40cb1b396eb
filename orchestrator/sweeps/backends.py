"""Where the points are computed: the point function run on one point (in a worker), and the
three executors that :func:`run_sweep` hands the points to.

The worker entries (``_evaluate_pickled`` for the local pool, ``_evaluate`` for Dask) are
module-level functions of this module, so the workers import them by module path when they
unpickle a task.

Executors
---------
``"local"`` (default)
    a :class:`concurrent.futures.ProcessPoolExecutor` on the local cores, started with ``spawn``
    (the same on Linux, macOS and Windows, and safe with threads and loaded FMUs in the parent).
    The point function and ``params`` are pickled to the workers, so the function must be defined
    at module level in an importable module (not a lambda, not a nested function), and the
    settings it needs (configuration path, FMU folder, durations) go in ``params``, a dict of
    JSON-able values. A script that calls ``run_sweep`` needs the usual
    ``if __name__ == "__main__":`` guard. A worker process that dies (segfault in native code,
    out-of-memory kill) does not stop the sweep: the points that were in flight are re-run one at a
    time at the end, and the one that kills its worker again is recorded as failed
    (``WorkerCrashed``). The other way round, a worker whose sweep process is killed (``kill -9``)
    exits too (:func:`_exit_with_parent`), and with it the multiprocessing resource tracker.
``"serial"``
    in this process, one point after another: for debugging (breakpoints, pdb, print) and for point
    functions that cannot be pickled.
``"dask"``
    a Dask distributed cluster: the existing one at ``scheduler_address`` (``"tcp://host:8786"``),
    or a ``LocalCluster(n_workers=workers, threads_per_worker=1, processes=True)`` started for the
    sweep and closed after it when ``scheduler_address`` is None. Results come back to this process,
    which writes the files, so only this process needs to see ``out_dir``. Each worker needs:

    - the same Python environment: ``spindlecosim`` installed (``pip install .``, same version) with
      its dependencies (numpy, scipy, fmpy, pythonfmu), and the module that defines the point
      function importable there (Dask pickles module-level functions by reference);
    - whatever files ``params`` names, at a path that is valid *on the worker*: FMUs, for example,
      either built once into a shared folder (``spindle-cosim build`` to NFS) or built by the point
      function on first use into a worker-local folder (``fmus.build.build_fmus``; give each worker
      process its own folder, e.g. under ``tempfile.gettempdir()`` with the pid, since two
      processes building into one folder at once collide).

    Requires ``dask[distributed]``. A task whose worker dies is re-run by Dask elsewhere; after
    Dask's ``allowed-failures`` it is recorded as failed (``KilledWorker``).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import functools
import logging
import os
import pickle
import socket
import time
import traceback
from collections import deque
from collections.abc import Mapping

import numpy as np

from .progress import _Run
from .records import PointRecord

log = logging.getLogger(__package__)  # one logger for the package


# --------------------------------------------------------------------------------------------------
# running one point (in a worker)


def _function_name(fn) -> str:
    base = fn.func if isinstance(fn, functools.partial) else fn
    name = f"{getattr(base, '__module__', '?')}:{getattr(base, '__qualname__', type(base).__name__)}"
    return f"functools.partial({name})" if isinstance(fn, functools.partial) else name


def _result_arrays(result) -> dict:
    if not isinstance(result, Mapping):
        raise TypeError(f"the point function returned a {type(result).__name__}; it must return a dict "
                        "of numpy arrays, numbers, bools or strings")
    out = {}
    for name, value in result.items():
        if not isinstance(name, str) or not name or name.startswith("__"):
            raise ValueError(f"result name {name!r} is not allowed: names are non-empty strings not "
                             "starting with '__'")
        a = np.asarray(value)
        if a.dtype == object:
            raise TypeError(f"result {name!r} = {type(value).__name__} cannot be stored: values must be "
                            "numpy arrays, numbers, bools or strings, or lists of them of one shape")
        out[name] = a
    return out


def _evaluate(fn, point: dict, params: dict) -> dict:
    """Run the point function on one point; exceptions become a failed record (KeyboardInterrupt and
    SystemExit pass through). Returns ``{"record": ..., "arrays": ...}``."""
    t0 = time.perf_counter()
    try:
        arrays = _result_arrays(fn(dict(point), **params))
        status, error = "ok", None
    except Exception as e:
        arrays, status = {}, "failed"
        error = {"type": type(e).__name__, "message": str(e), "traceback": traceback.format_exc()}
    record = {"point": point, "status": status, "error": error, "elapsed_s": time.perf_counter() - t0,
              "host": socket.gethostname(), "pid": os.getpid()}
    return {"record": record, "arrays": arrays}


@functools.lru_cache(maxsize=4)
def _unpickle_payload(payload: bytes):
    return pickle.loads(payload)


def _evaluate_pickled(payload: bytes, point: dict) -> dict:
    """Worker entry of the local executor: ``payload`` is ``pickle((fn, params))``, unpickled here so
    that an import error of the point function's module is reported per point, not as a dead pool."""
    try:
        fn, params = _unpickle_payload(payload)
    except Exception as e:
        error = {"type": type(e).__name__, "traceback": traceback.format_exc(),
                 "message": f"cannot unpickle the point function in the worker: {e}"}
        return {"record": {"point": point, "status": "failed", "error": error, "elapsed_s": 0.0,
                           "host": socket.gethostname(), "pid": os.getpid()}, "arrays": {}}
    return _evaluate(fn, point, params)


def _failure(point: dict, exc: BaseException, message: str | None = None, tb: str | None = None,
             kind: str | None = None) -> dict:
    error = {"type": kind or type(exc).__name__, "message": message or str(exc),
             "traceback": tb if tb is not None else "".join(traceback.format_exception(exc))}
    return {"record": {"point": point, "status": "failed", "error": error, "elapsed_s": None,
                       "host": None, "pid": None}, "arrays": {}}


# --------------------------------------------------------------------------------------------------
# executors: serial is run_sweep's own loop; the local process pool and Dask are here


def _cpu_count() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - macOS, Windows
        return os.cpu_count() or 1


WATCHDOG_INTERVAL_S = 0.25  # how often a worker checks that the sweep process is still alive


def _exit_with_parent(parent_pid: int) -> None:
    """Worker initializer of the local pool: the worker ends when the sweep process that started it
    is gone (``kill -9``, out-of-memory kill), instead of living on as an orphan. On Linux the kernel
    sends SIGKILL at once (``PR_SET_PDEATHSIG``); everywhere, a daemon thread checks every
    ``WATCHDOG_INTERVAL_S`` that the parent pid is unchanged and calls ``os._exit`` otherwise. A
    worker never writes point files (the sweep process does), so ending it loses nothing."""
    import sys
    import threading

    if sys.platform.startswith("linux"):
        with contextlib.suppress(Exception):
            import ctypes
            import signal

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG = 1
    if os.getppid() != parent_pid:  # the parent died before the line above
        os._exit(1)

    def watch():
        while True:
            time.sleep(WATCHDOG_INTERVAL_S)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, name="sweep-parent-watchdog", daemon=True).start()


def _new_pool(n: int) -> cf.ProcessPoolExecutor:
    import multiprocessing

    return cf.ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"),
                                  initializer=_exit_with_parent, initargs=(os.getpid(),))


def _kill_pool(pool: cf.ProcessPoolExecutor) -> None:
    """Stop a pool now, running points included (they are recomputed on resume)."""
    terminate = getattr(pool, "terminate_workers", None)  # Python >= 3.14
    if terminate is not None:
        terminate()
    else:
        for p in list((getattr(pool, "_processes", None) or {}).values()):
            with contextlib.suppress(Exception):
                p.terminate()
    pool.shutdown(wait=True, cancel_futures=True)


def _run_local(run: _Run, payload: bytes, todo: list, n: int) -> None:
    pending = deque(todo)
    suspects: list[PointRecord] = []  # in flight when a worker died: re-run alone at the end
    pool = _new_pool(n)
    in_flight: dict[cf.Future, PointRecord] = {}
    try:
        while pending or in_flight:
            broken = False
            while pending and len(in_flight) < n + 1:  # one queued ahead keeps the workers busy
                try:
                    fut = pool.submit(_evaluate_pickled, payload, pending[0].point)
                except cf.process.BrokenProcessPool:
                    broken = True
                    break
                in_flight[fut] = pending.popleft()
            if not broken:
                done, _ = cf.wait(in_flight, return_when=cf.FIRST_COMPLETED)
                broken = any(isinstance(f.exception(), cf.process.BrokenProcessPool) for f in done)
            if broken:
                cf.wait(in_flight)  # a dead worker breaks the pool: every future ends now
                done = list(in_flight)
            for fut in done:
                rec = in_flight.pop(fut)
                exc = fut.exception()
                if isinstance(exc, cf.process.BrokenProcessPool):
                    suspects.append(rec)
                elif exc is not None:
                    if isinstance(exc, KeyboardInterrupt):
                        raise exc
                    run.finish(rec, _failure(rec.point, exc))  # e.g. a result that cannot be pickled back
                else:
                    run.finish(rec, fut.result())
            if broken:
                log.warning("sweep %s: a worker process died; %d points in flight will be re-run one at a time "
                            "at the end", run.out_dir, len(suspects))
                pool.shutdown(wait=True, cancel_futures=True)
                pool = _new_pool(n)
        pool.shutdown(wait=True)
        pool = None
        for rec in suspects:
            pool = pool or _new_pool(1)
            fut = pool.submit(_evaluate_pickled, payload, rec.point)
            cf.wait([fut])
            exc = fut.exception()
            if isinstance(exc, cf.process.BrokenProcessPool):
                run.finish(rec, _failure(rec.point, exc, kind="WorkerCrashed", tb="", message=(
                    "the worker process died while computing this point alone (a crash in native code, "
                    "os._exit, or a kill, e.g. out of memory)")))
                pool.shutdown(wait=True)
                pool = None
            elif exc is not None:
                if isinstance(exc, KeyboardInterrupt):
                    raise exc
                run.finish(rec, _failure(rec.point, exc))
            else:
                run.finish(rec, fut.result())
        if pool is not None:
            pool.shutdown(wait=True)
            pool = None
    except BaseException:
        if pool is not None:
            for fut, rec in list(in_flight.items()):  # nothing lost: save what already came back
                if fut.done() and not fut.cancelled() and fut.exception() is None:
                    with contextlib.suppress(Exception):
                        run.finish(rec, fut.result())
            _kill_pool(pool)
        raise


def _run_dask(run: _Run, point_function, params: dict, todo: list, workers: int | None,
              scheduler_address: str | None) -> None:
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError as e:
        raise ImportError(f"executor='dask' needs dask.distributed ({e}): pip install 'dask[distributed]'") from None
    cluster = None
    with contextlib.ExitStack() as stack:
        if scheduler_address is None:
            cluster = stack.enter_context(LocalCluster(n_workers=min(workers or _cpu_count(), len(todo)),
                                                       threads_per_worker=1, processes=True,
                                                       dashboard_address=None))
            client = stack.enter_context(Client(cluster))
        else:
            client = stack.enter_context(Client(scheduler_address))
        run.workers = max(1, sum(client.nthreads().values()))
        run.start()
        token = os.urandom(4).hex()
        futures = {client.submit(_evaluate, point_function, rec.point, params, pure=False,
                                 key=f"sweep-point-{rec.key}-{token}"): rec for rec in todo}
        try:
            for fut in as_completed(futures):
                rec = futures[fut]
                try:
                    out = fut.result()
                except Exception as e:  # KilledWorker, or the function not importable on a worker
                    out = _failure(rec.point, e)
                fut.release()
                run.finish(rec, out)
        except BaseException:
            client.cancel(list(futures))
            raise
