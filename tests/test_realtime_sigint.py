"""Ctrl-C during a paced `tpvrt run` (SIGINT to a subprocess) leaves a complete run folder."""

from __future__ import annotations

import csv
import importlib.util
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest



def run_has_pace_flag() -> bool:
    """True once `tpvrt run` takes --pace (the real-time loop is wired in)."""
    import argparse
    from tpvrt.cli import build_parser
    for action in build_parser()._actions:
        if isinstance(action, argparse._SubParsersAction) and "run" in action.choices:
            return "--pace" in action.choices["run"]._option_string_actions
    return False


pytestmark = [
    pytest.mark.skipif(
        importlib.util.find_spec("tpvrt.commands") is None,
        reason="needs `tpvrt run` (tpvrt/commands.py, the lead's closed loop) which does not exist yet",
    ),
    pytest.mark.skipif(
        importlib.util.find_spec("tpvrt.commands") is not None and not run_has_pace_flag(),
        reason="`tpvrt run` has no --pace yet: tpvrt.realtime is not wired into the run loop",
    ),
]


def find_one(root: Path, name: str) -> Path | None:
    found = sorted(root.rglob(name))
    assert len(found) <= 1, f"more than one {name} under {root}: {found}"
    return found[0] if found else None


def test_ctrl_c_during_a_paced_run_leaves_a_complete_run_folder(tmp_path):
    env = dict(os.environ)
    env.pop("RERUN", None)                        # let the run write its real recording
    env.setdefault("SDL_VIDEODRIVER", "dummy")
    env.setdefault("SDL_AUDIODRIVER", "dummy")
    env.setdefault("MPLBACKEND", "Agg")
    cmd = [sys.executable, "-m", "tpvrt.cli", "run", "depart-abort", "--pace", "1",
           "--duration", "30", "--out", str(tmp_path)]
    proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)
    # start-up (imports, scene loading) can take seconds on a busy machine: wait until the run
    # folder appears (sinks open at the start of the loop), then let the paced run go for 3 s
    t_wait = time.monotonic()
    while proc.poll() is None and not any(tmp_path.iterdir()) and time.monotonic() - t_wait < 60:
        time.sleep(0.1)
    time.sleep(3.0)
    assert proc.poll() is None, f"the run ended before the signal:\n{proc.communicate()}"
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, f"exit {proc.returncode}\nstdout:\n{out}\nstderr:\n{err}"

    timeseries = find_one(tmp_path, "timeseries.csv")
    summary_path = find_one(tmp_path, "summary.json")
    assert timeseries is not None and summary_path is not None, sorted(tmp_path.rglob("*"))
    with timeseries.open(newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) > 10
    times_s = [float(r["time_s"]) for r in rows]
    assert times_s == sorted(times_s) and 0.5 < times_s[-1] < 30.0   # stopped early, mid-run

    summary = json.loads(summary_path.read_text())
    assert summary["outcome"] == "interrupted"
    pacing = summary["pacing"]                    # Pacer.stats(), as tpvrt.realtime documents
    assert pacing["frames"] > 0 and pacing["lateness_p99_ms"] is not None

    recording = find_one(tmp_path, "recording.rrd")
    if recording is not None:
        from rerun.chunk import RrdReader
        chunks = list(RrdReader(recording).store().stream().to_chunks())   # has its footer
        assert chunks, "recording.rrd holds no chunks"
