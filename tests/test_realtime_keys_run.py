"""Keys on a real pseudo-terminal drive a paced `tpvrt run`: pause, step, resume, quit."""

from __future__ import annotations

import json
import os
import pty
import subprocess
import sys
import time

import pytest

from test_realtime_sigint import pytestmark  # noqa: F401  (same skips: needs `tpvrt run --pace`)


def read_available(fd: int, into: bytearray, wait_s: float) -> None:
    import select
    t_end = time.monotonic() + wait_s
    while (left := t_end - time.monotonic()) > 0:
        ready, _, _ = select.select([fd], [], [], left)
        if ready:
            try:
                into += os.read(fd, 4096)
            except OSError:
                return


def test_pause_step_resume_quit_from_the_terminal(tmp_path):
    master, slave = pty.openpty()
    env = dict(os.environ, SDL_VIDEODRIVER="dummy", SDL_AUDIODRIVER="dummy", MPLBACKEND="Agg",
               RERUN="off")
    proc = subprocess.Popen(
        [sys.executable, "-m", "tpvrt.cli", "run", "depart-abort", "--pace", "1", "--duration", "30",
         "--no-plots", "--out", str(tmp_path)],
        stdin=slave, stdout=slave, stderr=slave, env=env)
    os.close(slave)
    screen = bytearray()
    try:
        t_wait = time.monotonic()
        while proc.poll() is None and not any(tmp_path.iterdir()) and time.monotonic() - t_wait < 60:
            read_available(master, screen, 0.1)
        read_available(master, screen, 1.0)
        os.write(master, b"p")                         # pause for about 2 s
        read_available(master, screen, 2.0)
        for _ in range(3):                             # three single steps, typed by a human
            os.write(master, b"s")
            read_available(master, screen, 0.25)
        os.write(master, b"r")                         # resume, run a little, quit
        read_available(master, screen, 1.0)
        os.write(master, b"q")
        t_wait = time.monotonic()
        while proc.poll() is None and time.monotonic() - t_wait < 60:
            read_available(master, screen, 0.2)
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)
    assert proc.wait() == 0, screen.decode(errors="replace")[-2000:]
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["outcome"] == "interrupted" and "quit" in summary["reason"]
    pacing = summary["pacing"]
    assert pacing["paused_s"] >= 1.5                   # about 2.5 s paused, shared machine
    assert pacing["frames"] - pacing["paced_frames"] == 3   # the single steps were not paced
    # simulated time kept going where it stopped: about 1 s + 1 s of running, not the pause
    assert pacing["sim_s"] == pytest.approx(pacing["frames"] * pacing["frame_dt_s"])
    assert pacing["sim_s"] < pacing["wall_s"] - 1.5
