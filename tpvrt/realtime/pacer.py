"""The pacer: ties simulated time to the wall clock at a pace factor, and measures how well.

Frame n (counted from `start()`) is due at the absolute wall deadline
``anchor_wall + (n - anchor_frame) * frame_dt_s / pace`` on a monotonic clock, so sleeping never
accumulates drift. `wait()` sleeps most of the way to the deadline and spins the last `spin_s`
(the OS wakes a sleeper late by tens of microseconds to milliseconds; a spin is exact).

Catch-up bound (overrun policy): a late frame is not dropped; the following frames run without
waiting until the schedule is met again, so the simulation briefly runs faster than the pace. It
never gains more than `max_catchup_frames` frames (that many frame_dt_s of simulated time) on the
wall clock this way: when a frame ends more than `max_catchup_frames` frame periods past its
deadline, the schedule is re-anchored at that moment instead of bursting, and the wall time given
up is counted as `slip_ms`. Persistent overrun (at least `warn_fraction` of the frames of the last
second of frames late) is reported through `on_warning(message)`, at most once per
`warn_interval_s` of wall time.

Pause keeps simulated time continuous: frames stepped while paused are not paced, and `resume()`
re-anchors so the next frame is due one period after the resume, with no burst for the pause.
`pace=None` means unpaced ("max"): `wait()` returns at once and only the achieved pace is measured.
"""

from __future__ import annotations

import time
from array import array
from collections import deque
from typing import Any, Callable

import numpy as np

from ..errors import ConfigError


def parse_pace(text: str) -> float | None:
    """A `--pace` flag value: a positive number (1 real time, 0.5 slow motion, 4 faster) or
    "max" (unpaced, returned as None). Anything else is a ConfigError naming the flag."""
    if text.strip().lower() == "max":
        return None
    try:
        pace = float(text)
    except ValueError:
        pace = float("nan")
    if not 0.0 < pace < float("inf"):
        raise ConfigError("--pace", None, None, f"expected a positive number or 'max', got {text!r}")
    return pace


class Pacer:
    """Holds a fixed-step loop to the wall clock. Call `start()` just before the first step and
    `wait()` once after every step; `stats()` gives the pacing figures for summary.json."""

    def __init__(
        self,
        pace: float | None,
        frame_dt_s: float,
        *,
        clock: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
        spin_s: float = 0.001,
        max_catchup_frames: int = 5,
        on_warning: Callable[[str], None] | None = None,
        warn_fraction: float = 0.5,
        warn_interval_s: float = 10.0,
    ):
        if pace is not None and not pace > 0.0:
            raise ValueError(f"pace must be > 0 or None (max), got {pace!r}")
        if not frame_dt_s > 0.0:
            raise ValueError(f"frame_dt_s must be > 0, got {frame_dt_s!r}")
        if max_catchup_frames < 0:
            raise ValueError("max_catchup_frames must be >= 0")
        self.pace = pace
        self.frame_dt_s = float(frame_dt_s)
        self.spin_s = float(spin_s)
        self.max_catchup_frames = int(max_catchup_frames)
        self.on_warning = on_warning
        self.warn_fraction = float(warn_fraction)
        self.warn_interval_s = float(warn_interval_s)
        self._clock = clock
        self._sleep = sleep

        self.frames = 0                  # frames finished (waited for) since start
        self.paced_frames = 0            # of those, frames paced while running (not paused)
        self.overruns = 0                # frames that ended after their deadline
        self.reanchors = 0               # times the catch-up bound re-anchored the schedule
        self.overrun_warnings = 0
        self.slip_s = 0.0                # wall time given up by re-anchoring
        self.paused_s = 0.0              # wall time spent paused
        self.last_lateness_s = 0.0
        self._lateness_s = array("d")   # every paced frame's lateness (8 bytes a frame)
        self._t0: float | None = None
        self._last_wake: float | None = None
        self._anchor_wall = 0.0
        self._anchor_frame = 0
        self._pause_start: float | None = None
        # the last second of frames: (wake time, overran?) for the persistent-overrun check
        window = max(2, round(1.0 / self._wall_dt_s)) if pace else 2
        self._window: deque[tuple[float, bool]] = deque(maxlen=window)
        self._window_overruns = 0
        self._last_warning_wall: float | None = None

    # -- schedule -------------------------------------------------------------------------------
    @property
    def _wall_dt_s(self) -> float:
        return self.frame_dt_s / self.pace if self.pace else 0.0

    @property
    def started(self) -> bool:
        return self._t0 is not None

    @property
    def paused(self) -> bool:
        return self._pause_start is not None

    @property
    def sim_time_s(self) -> float:
        """Simulated time of the frames finished so far (frames * frame_dt_s)."""
        return self.frames * self.frame_dt_s

    def start(self) -> None:
        """Anchor the schedule now: frame 1 is due one wall period from this call."""
        now = self._clock()
        self._t0 = self._last_wake = now
        self._anchor_wall, self._anchor_frame = now, self.frames

    def _reanchor(self, now: float) -> None:
        self._anchor_wall, self._anchor_frame = now, self.frames

    def wait(self) -> float:
        """Block until the frame just stepped is due; return its lateness in seconds (0 when
        unpaced or paused). Call once per physics step, after the step and the sinks."""
        if self._t0 is None:
            self.start()
        self.frames += 1
        if self.pace is None or self.paused:
            self._last_wake = self._clock()
            self.last_lateness_s = 0.0
            return 0.0

        deadline = self._anchor_wall + (self.frames - self._anchor_frame) * self._wall_dt_s
        now = self._clock()
        overran = now > deadline
        if overran:
            lateness = now - deadline
            self.overruns += 1
            if lateness > self.max_catchup_frames * self._wall_dt_s:
                self.slip_s += lateness
                self.reanchors += 1
                self._reanchor(now)
            wake = now
        else:
            remaining = deadline - now
            if remaining > self.spin_s:
                self._sleep(remaining - self.spin_s)
            wake = self._clock()
            while wake < deadline:
                wake = self._clock()
            lateness = wake - deadline

        self.paced_frames += 1
        self.last_lateness_s = lateness
        self._lateness_s.append(lateness)
        self._last_wake = wake
        self._track_overrun(wake, overran)
        return lateness

    def wait_next(self) -> float:
        """The same call as `wait()`, named for loops that wait *before* each step: frame n is
        then stepped (and sent to live sinks) just after its deadline, never ahead of the wall."""
        return self.wait()

    # -- persistent overrun ---------------------------------------------------------------------
    def _track_overrun(self, wake: float, overran: bool) -> None:
        if len(self._window) == self._window.maxlen and self._window[0][1]:
            self._window_overruns -= 1
        self._window.append((wake, overran))
        self._window_overruns += overran
        if len(self._window) < self._window.maxlen:
            return
        fraction = self._window_overruns / len(self._window)
        if fraction < self.warn_fraction:
            return
        if self._last_warning_wall is not None and wake - self._last_warning_wall < self.warn_interval_s:
            return
        self._last_warning_wall = wake
        self.overrun_warnings += 1
        if self.on_warning is not None:
            recent = self.recent_pace
            self.on_warning(
                f"pacer: {fraction:.0%} of the last {len(self._window)} frames overran at pace "
                f"{self.pace:g}; the loop keeps up with about pace {recent:.2f}"
            )

    @property
    def recent_pace(self) -> float | None:
        """Achieved pace over the last second of paced frames, or None before there are two."""
        if len(self._window) < 2:
            return None
        span_wall_s = self._window[-1][0] - self._window[0][0]
        if span_wall_s <= 0.0:
            return None
        return (len(self._window) - 1) * self.frame_dt_s / span_wall_s

    # -- pause ----------------------------------------------------------------------------------
    def pause(self) -> None:
        """Stop pacing; frames stepped while paused (single steps) are not paced."""
        if self._t0 is None:
            self.start()
        if not self.paused:
            self._pause_start = self._clock()

    def resume(self) -> None:
        """Pace again from now: the next frame is due one wall period from this call."""
        if self.paused:
            now = self._clock()
            self.paused_s += now - self._pause_start
            self._pause_start = None
            self._reanchor(now)
            self._window.clear()
            self._window_overruns = 0

    def toggle_pause(self) -> None:
        self.resume() if self.paused else self.pause()

    # -- figures --------------------------------------------------------------------------------
    def stats(self) -> dict[str, Any]:
        """Pacing figures for summary.json (plain floats/ints/None; times in ms unless named _s).

        drift_ms: wall time spent running minus simulated time (paced frames) / pace, at the last
        frame boundary; positive means simulated time fell behind the wall clock (slip plus the
        last frame's lateness). achieved_pace: simulated seconds per running wall second."""
        last = self._last_wake if self._last_wake is not None else self._t0
        paused_now = (last - self._pause_start) if self.paused and last is not None else 0.0
        running_wall_s = (last - self._t0 - self.paused_s - max(0.0, paused_now)) if self._t0 is not None else 0.0
        if self.pace is None:
            sim_running_s = self.frames * self.frame_dt_s
        else:
            sim_running_s = self.paced_frames * self.frame_dt_s
        lateness_ms = np.frombuffer(self._lateness_s, dtype=np.float64) * 1e3
        has_lateness = self.pace is not None and lateness_ms.size > 0

        def pct(q: float) -> float | None:
            return float(np.percentile(lateness_ms, q)) if has_lateness else None

        return {
            "pace": "max" if self.pace is None else float(self.pace),
            "frame_dt_s": self.frame_dt_s,
            "frames": self.frames,
            "paced_frames": self.paced_frames,
            "overruns": self.overruns,
            "lateness_p50_ms": pct(50),
            "lateness_p99_ms": pct(99),
            "lateness_max_ms": float(lateness_ms.max()) if has_lateness else None,
            "drift_ms": (running_wall_s - sim_running_s / self.pace) * 1e3 if self.pace else None,
            "achieved_pace": sim_running_s / running_wall_s if running_wall_s > 0.0 else None,
            "max_catchup_frames": self.max_catchup_frames,
            "reanchors": self.reanchors,
            "slip_ms": self.slip_s * 1e3,
            "overrun_warnings": self.overrun_warnings,
            "paused_s": self.paused_s,
            "wall_s": (last - self._t0) if self._t0 is not None else 0.0,
            "sim_s": self.sim_time_s,
        }
