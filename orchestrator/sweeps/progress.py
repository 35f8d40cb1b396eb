"""Progress of a running sweep: the state given to the progress callback (:class:`SweepProgress`),
the default reporter (:class:`LoggingProgress`, an INFO log line every few seconds) and the
book-keeping of one :func:`run_sweep` call (``_Run``: writes each finished point, counts, reports).
"""

from __future__ import annotations

import logging
import math
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

from .records import POINTS_DIR, PointRecord, SweepResult, _now, _write_point

log = logging.getLogger(__package__)  # one logger for the package


@dataclass(frozen=True)
class SweepProgress:
    """State of a running sweep, given to the progress callback after each finished point.

    ``done``/``failed``: points with an ok/failed file, including earlier runs; ``total``: points in
    the sweep; ``computed``: points finished in this run; ``elapsed_s``: since this run started;
    ``eta_s``: estimated time left, ``remaining * mean point wall time / workers`` (None before the
    first point); ``last``: the record of the point that just finished."""

    done: int
    failed: int
    total: int
    computed: int
    elapsed_s: float
    eta_s: float | None
    workers: int
    last: PointRecord | None = None

    @property
    def remaining(self) -> int:
        return self.total - self.done - self.failed


def _fmt_duration(s: float | None) -> str:
    if s is None:
        return "?"
    s = int(round(s))
    h, rem = divmod(s, 3600)
    m, sec = divmod(rem, 60)
    return f"{h}h{m:02d}m{sec:02d}s" if h else f"{m}m{sec:02d}s" if m else f"{sec}s"


class LoggingProgress:
    """Default progress reporter: an INFO log line at most every ``interval_s`` seconds and at the
    last point, e.g. ``sweep out: 120/300 done, 2 failed, elapsed 4m10s, about 6m15s left``."""

    def __init__(self, interval_s: float = 10.0, logger: logging.Logger = log, name: str = "sweep"):
        self.interval_s = interval_s
        self.logger = logger
        self.name = name
        self._last = -math.inf

    def __call__(self, p: SweepProgress) -> None:
        now = time.monotonic()
        if p.remaining and now - self._last < self.interval_s:
            return
        self._last = now
        self.logger.info("%s: %d/%d done, %d failed, elapsed %s, about %s left", self.name, p.done, p.total,
                         p.failed, _fmt_duration(p.elapsed_s), _fmt_duration(p.eta_s))


class _Run:
    """Book-keeping of one run_sweep call: writes finished points, counts, reports progress."""

    def __init__(self, out_dir: Path, state: SweepResult, todo: list, progress):
        self.out_dir = out_dir
        self.total = len(state)
        c = state.counts()
        retried = sum(1 for r in todo if r.status == "failed")
        self.done, self.failed = c["ok"], c["failed"] - retried
        self.todo = len(todo)
        self.computed = 0
        self.point_time = 0.0
        self.timed = 0
        self.workers = 1
        self.progress = progress
        self.t0 = time.monotonic()

    def start(self):
        self.t0 = time.monotonic()
        log.info("sweep %s: %d points, %d to compute on %d worker%s", self.out_dir, self.total, self.todo,
                 self.workers, "" if self.workers == 1 else "s")

    def finish(self, rec: PointRecord, out: dict) -> None:
        record = dict(out["record"], key=rec.key, point=rec.point, finished_utc=_now())
        path = self.out_dir / POINTS_DIR / f"{rec.key}.npz"
        try:
            _write_point(path, record, out["arrays"])
        except Exception as e:  # e.g. a result name numpy cannot store: record the failure instead
            record.update(status="failed", error={"type": type(e).__name__, "traceback": traceback.format_exc(),
                                                  "message": f"cannot write the point file: {e}"})
            _write_point(path, record, {})
        self.computed += 1
        if record["status"] == "ok":
            self.done += 1
        else:
            self.failed += 1
            err = record["error"]
            log.warning("sweep %s: point %s failed: %s: %s", self.out_dir, rec.point, err["type"], err["message"])
        if record.get("elapsed_s") is not None:
            self.point_time += record["elapsed_s"]
            self.timed += 1
        remaining = self.total - self.done - self.failed
        eta = remaining * (self.point_time / self.timed) / self.workers if self.timed else None
        last = PointRecord(rec.point, rec.key, record["status"], record["error"], record.get("elapsed_s"), path)
        self.progress(SweepProgress(self.done, self.failed, self.total, self.computed,
                                    time.monotonic() - self.t0, eta, self.workers, last))
