"""Real-time machinery for the run loop: pacer, multi-rate schedule, keys, status line, clean stops.

- `Pacer` (pacer.py): absolute deadlines on a monotonic clock at a pace factor, sleep + short spin,
  a catch-up bound, pause/resume, and `stats()` for summary.json ("pacing"); `parse_pace(text)`
  for the `--pace` flag ("max" -> None).
- `Schedule` / `Decimator` (schedule.py): which physics frames each slower block fires on.
- `KeyInput` (keys.py): pause/step/resume/quit keys; does nothing when stdin is not a TTY.
- `StatusLine`, `StatusSink`, `format_status` (status.py): the live status line.
- `StopSignals` (stop.py): SIGINT/SIGTERM -> flag checked at frame boundaries, exit codes 130/143.

How the run loop uses them together (one thread; every block is called by the loop itself)::

    pacer = Pacer(parse_pace(args.pace), 1.0 / rate_hz,
                  on_warning=lambda msg: [s.event(sim.time_s, msg) for s in sinks])
    sched = Schedule(rate_hz, {s.name: s.rate_hz for s in sinks})   # StatusSink(pacer=pacer) is one
    with StopSignals() as stop, KeyInput() as keys:   # keys: does nothing when stdin is no TTY
        steps = 0                                # single steps asked for ("sss" = 3)
        while not sim.done and not stop.requested:
            for cmd in keys.poll(timeout_s=0.05 if pacer.paused and not steps else 0.0):
                if cmd is KeyCommand.QUIT: stop.request("quit key")
                elif cmd is KeyCommand.TOGGLE_PAUSE: pacer.toggle_pause()
                elif cmd is KeyCommand.RESUME: pacer.resume()
                elif cmd is KeyCommand.STEP: pacer.pause(); steps += 1
            if stop.requested or (pacer.paused and not steps):
                continue                         # paused: poll() above idled 50 ms
            steps = max(0, steps - 1)
            pacer.wait_next()                    # until frame n's absolute deadline (no wait if paused)
            sim.step(); n = sim.step_count
            for s in sinks:
                if sched.is_due(s.name, n): s.write(sim.frame())
    # after the loop (also after a signal): close every sink, then
    summary["pacing"] = pacer.stats()
    summary["outcome"] = "interrupted" if stop.interrupted else sim.outcome.status
    return stop.exit_code or normal_exit_code   # 130 SIGINT, 143 SIGTERM

Write frame 0 (the initial state) to every sink before the loop: every Decimator fires on frame 0.
`wait_next()` before the step (as above) and `wait()` after it are the same call; waiting first
sends each frame to live sinks just after its wall time, never ahead of it.
"""

from .keys import HELP_TEXT, KeyCommand, KeyInput, command_for_key
from .pacer import Pacer, parse_pace
from .schedule import Decimator, Schedule
from .status import StatusLine, StatusSink, format_status
from .stop import StopSignals

__all__ = [
    "Pacer", "parse_pace", "Decimator", "Schedule", "KeyInput", "KeyCommand", "command_for_key", "HELP_TEXT",
    "StatusLine", "StatusSink", "format_status", "StopSignals",
]
