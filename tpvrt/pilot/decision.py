"""Pilot decision-making (seed section V.A): watch the active segment's cue and move on when its
test passes; the task ends after the last segment."""

from __future__ import annotations

from dataclasses import dataclass

from ..task.scene import Decision, Segment
from ..task.vocabulary import CUES

_OPS = {">=": lambda a, b: a >= b, "<=": lambda a, b: a <= b,
        ">": lambda a, b: a > b, "<": lambda a, b: a < b}


@dataclass
class Transition:
    time_s: float
    from_index: int
    to_index: int | None        # None: the task is complete
    reason: str                 # the decision that fired, with the cue's value


class DecisionMaker:
    def __init__(self, segments: list[Segment]):
        self.segments = segments
        self.index = 0
        self.segment_start_s = 0.0
        self._held_since: float | None = None
        self.frozen = False          # analysis runs: stay in the active segment, test nothing

    @property
    def segment(self) -> Segment:
        return self.segments[self.index]

    def test(self, decision: Decision, cues) -> tuple[bool, float]:
        value = getattr(cues, CUES[decision.cue][1])
        return _OPS[decision.op](value, decision.value), value

    def update(self, time_s: float, cues) -> Transition | None:
        """Test the active segment's decision; return a Transition when it fires."""
        if self.frozen:
            return None
        d = self.segment.decision
        elapsed = time_s - self.segment_start_s
        if elapsed < d.after_s:
            self._held_since = None
            return None
        ok, value = self.test(d, cues)
        if not ok:
            self._held_since = None
            return None
        if d.for_s > 0:
            if self._held_since is None:
                self._held_since = time_s
            if time_s - self._held_since < d.for_s - 1e-9:
                return None
        self._held_since = None
        frm = self.index
        reason = f"{d.describe()} (cue {value / d.unit_factor:.4g} {d.unit} at t = {time_s:.2f} s)"
        if self.index + 1 >= len(self.segments):
            return Transition(time_s, frm, None, reason)
        self.index += 1
        self.segment_start_s = time_s
        return Transition(time_s, frm, self.index, reason)
