"""Progress of a running sweep: the state given to the progress callback (:class:`SweepProgress`),
the default reporters (:class:`TqdmProgress`, a tqdm bar when stderr is a terminal;
:class:`LoggingProgress`, an INFO log line every few seconds otherwise, e.g. into a file) and the
book-keeping of one :func:`run_sweep` call (``_Run``: writes each finished point, counts, reports).
"""

from __future__ import annotations

import logging
import math
import sys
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


class TqdmProgress:
    """Progress bar on stderr (tqdm): points finished (ok or failed) of the total, failed, elapsed
    and the sweep's own time-left estimate (:attr:`SweepProgress.eta_s`, which counts the workers),
    e.g. ``sweep out: 120/300 points, 2 failed, elapsed 4m10s, about 6m15s left |####    |``.
    Quiet when stderr is not a terminal (tqdm's ``disable=None``), so a pipe or a log file gets no
    carriage returns; the default of :func:`run_sweep` uses :class:`LoggingProgress` there instead.
    While the bar is open, log records of the root logger's console handlers are printed above it
    (tqdm's ``logging_redirect_tqdm``), so warnings do not break the bar line."""

    def __init__(self, name: str = "sweep", file=None, disable: bool | None = None):
        self.name = name
        self.file = file
        self.disable = disable
        self._bar = None
        self._redirect = None

    def open(self, total: int, finished: int = 0) -> None:
        """Show the bar now (``finished``: points with a file before this run); else it opens at the
        first finished point."""
        from tqdm import tqdm
        from tqdm.contrib.logging import logging_redirect_tqdm

        if self._bar is not None:
            return
        self._bar = tqdm(total=total, initial=finished, desc=self.name, file=self.file or sys.stderr,
                         disable=self.disable, unit="point", dynamic_ncols=True, leave=True,
                         bar_format="{desc}: {n_fmt}/{total_fmt} points{postfix} |{bar}|")  # postfix: ", ..."
        if not self._bar.disable:
            self._redirect = logging_redirect_tqdm()
            self._redirect.__enter__()

    def __call__(self, p: SweepProgress) -> None:
        if self._bar is None:
            self.open(p.total, p.done + p.failed - 1)
        self._bar.set_postfix_str(f"{p.failed} failed, elapsed {_fmt_duration(p.elapsed_s)}, about "
                                  f"{_fmt_duration(p.eta_s)} left", refresh=False)
        self._bar.update(p.done + p.failed - self._bar.n)

    def close(self) -> None:
        """End the bar's line (a newline after it); idempotent."""
        if self._redirect is not None:
            self._redirect.__exit__(None, None, None)
            self._redirect = None
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _default_progress(out_dir: Path):
    """:class:`TqdmProgress` when stderr is a terminal (named by the folder's last part, so that the
    counts fit the line; the start log line names the whole path), else :class:`LoggingProgress`."""
    isatty = getattr(sys.stderr, "isatty", None)
    try:
        tty = bool(isatty and isatty())
    except ValueError:  # closed stream
        tty = False
    return TqdmProgress(name=f"sweep {out_dir.name}") if tty else LoggingProgress(name=f"sweep {out_dir}")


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
