"""Progress display: a tqdm bar on a terminal, nothing of it in a pipe or a file (no carriage
returns), and the bar's line ended before the final ``status:`` line."""

from __future__ import annotations

import fcntl
import io
import os
import pty
import struct
import subprocess
import sys
import termios
from pathlib import Path

import pytest

from spindlecosim.orchestrator.sweeps import SweepProgress, TqdmProgress

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="pty checked on Linux")

ROOT = Path(__file__).parents[1]


def _run_cmd(built_fmus, tmp_path):
    return [sys.executable, "-m", "spindlecosim.orchestrator.cli", "run", "--thermal", "off", "--duration", "0.06",
            "--fmus", str(built_fmus["SpindleFMU"].parent), "--out", str(tmp_path / "out")]


def _in_terminal(cmd, cwd) -> tuple[int, bytes]:
    """Run ``cmd`` with stdout and stderr on a pseudo-terminal of 100 columns; returns (rc, output)."""
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 30, 100, 0, 0))
    proc = subprocess.Popen(cmd, cwd=cwd, stdin=subprocess.DEVNULL, stdout=slave, stderr=slave, close_fds=True)
    os.close(slave)
    out = b""
    while True:
        try:
            chunk = os.read(master, 65536)
        except OSError:  # EIO: the other end is closed
            break
        if not chunk:
            break
        out += chunk
    os.close(master)
    return proc.wait(timeout=120), out


def test_run_progress_writes_no_carriage_returns_into_a_pipe(built_fmus, tmp_path):
    proc = subprocess.run(_run_cmd(built_fmus, tmp_path), cwd=tmp_path, capture_output=True, timeout=300)
    assert proc.returncode == 0, proc.stderr.decode()
    assert b"\r" not in proc.stderr and b"\r" not in proc.stdout
    assert b"co-simulation:" not in proc.stderr  # the bar is off, not printed once
    assert proc.stdout.startswith(b"status: completed")


def test_run_progress_is_a_bar_on_a_terminal_ended_before_the_status_line(built_fmus, tmp_path):
    rc, out = _in_terminal(_run_cmd(built_fmus, tmp_path), tmp_path)
    assert rc == 0, out.decode(errors="replace")
    bar, _, rest = out.partition(b"status: completed")
    assert rest, out
    assert b"\rco-simulation: 100.0 %" in bar
    assert bar.endswith(b"\n")  # the status line starts on a line of its own


_SWEEP = """
import logging, sys
sys.path[:0] = [{tests!r}, {root!r}]
from test_sweep import logistic_tail
from spindlecosim.orchestrator.sweeps import grid, run_sweep
if __name__ == "__main__":
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    res = run_sweep(logistic_tail, grid(r=[2.6, 2.8, 3.2, 3.3]), {out!r}, params={{"sleep_s": 0.05}}, workers=2)
    print("status:", res.counts())
"""


def test_sweep_progress_is_log_lines_in_a_pipe_and_a_bar_on_a_terminal(tmp_path):
    script = tmp_path / "sweep.py"
    script.write_text(_SWEEP.format(tests=str(Path(__file__).parent), root=str(ROOT), out=str(tmp_path / "a")))
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, timeout=120)
    assert proc.returncode == 0, proc.stderr.decode()
    assert b"\r" not in proc.stderr
    assert b"4/4 done, 0 failed, elapsed" in proc.stderr  # LoggingProgress, with the time left
    script.write_text(_SWEEP.format(tests=str(Path(__file__).parent), root=str(ROOT), out=str(tmp_path / "b")))
    rc, out = _in_terminal([sys.executable, str(script)], tmp_path)
    assert rc == 0, out.decode(errors="replace")
    bar, _, rest = out.partition(b"status: {'ok': 4")
    assert rest, out
    assert b"4/4 points, 0 failed, elapsed" in bar and b"about 0s left" in bar
    assert b"done, 0 failed" not in bar  # no LoggingProgress lines under the bar
    assert bar.endswith(b"\n")


def test_tqdm_progress_shows_counts_and_the_sweeps_time_left():
    f = io.StringIO()
    with TqdmProgress(name="sweep s", file=f, disable=False) as bar:
        bar.open(10, 2)
        bar(SweepProgress(done=3, failed=0, total=10, computed=1, elapsed_s=5.0, eta_s=35.0, workers=1))
        bar(SweepProgress(done=3, failed=1, total=10, computed=2, elapsed_s=10.0, eta_s=3725.0, workers=1))
    text = f.getvalue()
    assert text.endswith("\n")
    last = text.rstrip("\n").split("\r")[-1]
    assert last.startswith("sweep s: 4/10 points, 1 failed, elapsed 10s, about 1h02m05s left |")
    quiet = io.StringIO()  # not a terminal, disable=None: nothing at all
    with TqdmProgress(file=quiet) as bar:
        bar(SweepProgress(done=1, failed=0, total=2, computed=1, elapsed_s=1.0, eta_s=1.0, workers=1))
    assert quiet.getvalue() == ""
