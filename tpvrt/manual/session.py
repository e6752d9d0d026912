"""ManualInput + ManualBlender as the Simulation's manual hook.

`tpvrt.sim.Simulation.manual` is a callable (time_s, model_controls) -> (controls, authority),
called at the pilot rate. `ManualSession` is that callable: each call polls the input, blends,
and queues the input events; the run loop drains them between steps (log them, pause, quit):

    session = ManualSession(ManualInput(profile, ("col",)), ManualBlender(profile.fade_s))
    session.open()
    sim.manual = session
    ...after each step:  for time_s, ev in session.drain(): ...
                         session.show(sim.frame())       # keyboard window, when open
    session.close()
"""

from __future__ import annotations

from .input import InputEvent, ManualInput
from .takeover import ManualBlender


class ManualSession:
    def __init__(self, manual: ManualInput, blender: ManualBlender):
        self.manual, self.blender = manual, blender
        self._events: list[tuple[float, InputEvent]] = []
        self._last_authority = ("pilot",) * 4

    def open(self) -> list[InputEvent]:
        return self.manual.open()

    def close(self) -> None:
        self.manual.close()

    def __call__(self, time_s: float, model_controls):
        for ev in self.manual.poll(time_s):
            self._events.append((time_s, ev))
        controls, authority = self.blender.apply(model_controls, self.manual.state, time_s)
        self._last_authority = authority
        return list(controls), authority

    def poll_idle(self, time_s: float) -> list[tuple[float, InputEvent]]:
        """Poll while the simulation is not stepping (paused): events only, no blending."""
        self._events += [(time_s, ev) for ev in self.manual.poll(time_s)]
        return self.drain()

    def drain(self) -> list[tuple[float, InputEvent]]:
        """The (time_s, event) pairs since the last drain."""
        out, self._events = self._events, []
        return out

    def show(self, frame) -> bool:
        return self.manual.show(frame, getattr(frame, "authority", self._last_authority))
