"""Real-time machinery for the run loop: pacer, multi-rate schedule, keys, status line, clean stops.

- `Pacer` (pacer.py): absolute deadlines on a monotonic clock at a pace factor, sleep + short spin,
  a catch-up bound, pause/resume, and `stats()` for summary.json ("pacing").
- `Schedule` / `Decimator` (schedule.py): which physics frames each slower block fires on.
- `KeyInput` (keys.py): pause/step/resume/quit keys; does nothing when stdin is not a TTY.
- `StatusLine`, `StatusSink`, `format_status` (status.py): the live status line.
- `StopSignals` (stop.py): SIGINT/SIGTERM -> flag checked at frame boundaries, exit codes 130/143.

How the run loop uses them together (one thread; every block is called by the loop itself)::

    pacer = Pacer(pace, dt_s, on_warning=lambda msg: [s.event(sim.time_s, msg) for s in sinks])
    sched = Schedule(1.0 / dt_s, {s.name: s.rate_hz for s in sinks})   # StatusSink(pacer=pacer) is one
    with StopSignals() as stop, KeyInput() as keys:
        step_once, n = False, 0
        pacer.start()
        while not stop.requested and not done:
            for cmd in keys.poll(timeout_s=0.05 if pacer.paused and not step_once else 0.0):
                if cmd is KeyCommand.QUIT: stop.request("quit key")
                elif cmd is KeyCommand.TOGGLE_PAUSE: pacer.toggle_pause()
                elif cmd is KeyCommand.RESUME: pacer.resume()
                elif cmd is KeyCommand.STEP: pacer.pause(); step_once = True
            if pacer.paused and not step_once:
                continue                         # idle: keys.poll above waited 50 ms
            step_once = False
            frame = sim.step(); n += 1           # physics (pilot/task may use their own Decimator)
            for s in sinks:
                if sched.is_due(s.name, n): s.write(frame)
            pacer.wait()                         # sleeps to frame n's absolute deadline
    # after the loop (also after a signal): close every sink, then
    summary["pacing"] = pacer.stats()
    summary["outcome"] = "interrupted" if stop.interrupted else outcome
    return stop.exit_code                        # 130 SIGINT, 143 SIGTERM, 0 otherwise

Write frame 0 (the initial state) to every sink before the loop: every Decimator fires on frame 0.
"""

from .keys import HELP_TEXT, KeyCommand, KeyInput, command_for_key
from .pacer import Pacer
from .schedule import Decimator, Schedule
from .status import StatusLine, StatusSink, format_status
from .stop import StopSignals

__all__ = [
    "Pacer", "Decimator", "Schedule", "KeyInput", "KeyCommand", "command_for_key", "HELP_TEXT",
    "StatusLine", "StatusSink", "format_status", "StopSignals",
]
