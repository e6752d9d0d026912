"""The run loop's hooks: on_frame may pause, resume and quit a paced run."""

import json

from tpvrt.recorder import Recorder, read_columns
from tpvrt.run import RunOptions, fly, prepare


def test_on_frame_pauses_resumes_and_quits(tmp_path):
    opts = RunOptions("hover-steps", out=tmp_path / "run", plots=False, echo=None)
    sim, info = prepare(opts)
    calls = {"paused": 0}

    def on_frame(s, paused):
        if paused:
            calls["paused"] += 1
            calls.setdefault("paused_at", s.step_count)
            assert s.step_count == calls["paused_at"]      # no stepping while paused
            return "pause" if calls["paused"] >= 5 else None
        if s.step_count == 100 and not calls["paused"]:
            return "pause"
        if s.step_count == 300:
            return "quit"
        return None

    result = fly(sim, info, [Recorder(20.0)], opts, pace=10.0, on_frame=on_frame)
    assert calls["paused"] == 5 and calls["paused_at"] == 100
    assert result.exit_code == 0                  # a user's quit is not a signal
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["outcome"] == "interrupted" and "quit" in summary["reason"]
    assert summary["end_time_s"] == 3.0
    assert summary["pacing"]["paused_s"] > 0
    t = read_columns(tmp_path / "run" / "timeseries.csv")["time_s"]
    assert all(abs(b - a - 0.05) < 1e-9 for a, b in zip(t, t[1:]))   # simulated time continuous
