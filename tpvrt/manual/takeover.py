"""Per-axis authority: each control axis is flown by the pilot model or by hand, and switching
either way is bumpless.

Each frame `ManualBlender.apply(model_controls, manual_state, time_s)` takes the pilot model's
controls (lon, lat, col, ped) and the manual input, and returns the controls to send to the FCS
plus the authority per axis ("pilot" | "manual").

How switching stays bumpless (the control is continuous at the switch):
- Takeover, "offset" mode (default for cyclic and pedals, and always for the keyboard): the pilot
  model's output at that instant becomes the trim the stick moves about,
  control = model_at_takeover + (stick - stick_at_takeover). A centred stick holds the model's trim.
- Takeover, "fade" mode (default for a collective lever, whose absolute position matters): the
  control moves linearly from the model's output to the lever's value over fade_s.
- Release (toggle, or the stick unplugged): authority is the pilot model's at once, and the control
  fades linearly from the last manual value to the model's output over release_s.
So the step at a switch is bounded by the model's or the stick's own per-frame change plus
|manual - model| * dt / fade_s.
A source change while manual (keyboard <-> joystick) re-bases the offset, also bumpless.
Call `reset()` when the run restarts (time goes back to the start).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..vehicle.fcs import CONTROL_LIMITS


@dataclass(frozen=True)
class ManualState:
    """The manual side of one frame, per axis (lon, lat, col, ped)."""
    values: tuple[float | None, ...]   # manual control value incl. user trim; None: no source
    manual: tuple[bool, ...]           # the user wants this axis manual
    takeover: tuple[str, ...] = ("offset", "offset", "fade", "offset")
    source: tuple[str | None, ...] = (None, None, None, None)   # "joystick" | "keyboard" | None

    @classmethod
    def none(cls) -> ManualState:
        return cls((None,) * 4, (False,) * 4)


class _Axis:
    """Switching state of one axis."""

    def __init__(self):
        self.manual = False
        self.mode = "offset"            # takeover mode in use
        self.offset = 0.0
        self.fade_from = 0.0
        self.fade_start_s = 0.0
        self.releasing = False          # pilot authority, still fading in from the manual value
        self.source: str | None = None
        self.last = None                # last output


class ManualBlender:
    """Final controls and authority from the pilot model's and the manual controls, per axis."""

    def __init__(self, fade_s: float = 0.5, release_s: float | None = None):
        self.fade_s = float(fade_s)
        self.release_s = float(fade_s if release_s is None else release_s)
        self.axes = [_Axis() for _ in range(4)]
        self.switches: list[tuple[float, int, str]] = []   # (time_s, axis, "manual"|"pilot")

    def reset(self) -> None:
        """Forget all switching state: every axis back to the pilot model, no fades."""
        self.axes = [_Axis() for _ in range(4)]

    @property
    def authority(self) -> tuple[str, ...]:
        return tuple("manual" if a.manual else "pilot" for a in self.axes)

    def apply(self, model_controls, manual_state: ManualState, time_s: float):
        """(controls, authority) for this frame: controls a 4-tuple (lon, lat, col, ped) within
        the FCS limits, authority a 4-tuple of "pilot" | "manual"."""
        out = []
        for i, ax in enumerate(self.axes):
            model = float(model_controls[i])
            value = manual_state.values[i]
            want = bool(manual_state.manual[i]) and value is not None
            pilot_out = self._pilot_output(ax, model, time_s)
            if want and not ax.manual:                       # takeover
                ax.manual, ax.releasing = True, False
                ax.mode, ax.source = manual_state.takeover[i], manual_state.source[i]
                ax.offset = pilot_out - value
                ax.fade_from, ax.fade_start_s = pilot_out, time_s
                self.switches.append((time_s, i, "manual"))
            elif want and manual_state.source[i] != ax.source:   # new source: re-base
                ax.mode, ax.source = "offset", manual_state.source[i]
                ax.offset = (ax.last if ax.last is not None else model) - value
            elif not want and ax.manual:                     # release
                ax.manual, ax.releasing = False, self.release_s > 0.0
                ax.fade_from = ax.last if ax.last is not None else model
                ax.fade_start_s = time_s
                pilot_out = self._pilot_output(ax, model, time_s)
                self.switches.append((time_s, i, "pilot"))
            if ax.manual:
                if ax.mode == "fade":
                    w = self._weight(ax, time_s, self.fade_s)
                    v = ax.fade_from + (value - ax.fade_from) * w
                else:
                    v = value + ax.offset
            else:
                v = pilot_out
            lo, hi = CONTROL_LIMITS[i]
            v = lo if v < lo else hi if v > hi else v
            ax.last = v
            out.append(v)
        return tuple(out), self.authority

    def _pilot_output(self, ax: _Axis, model: float, time_s: float) -> float:
        if not ax.releasing:
            return model
        w = self._weight(ax, time_s, self.release_s)
        if w >= 1.0:
            ax.releasing = False
            return model
        return ax.fade_from + (model - ax.fade_from) * w

    @staticmethod
    def _weight(ax: _Axis, time_s: float, span_s: float) -> float:
        if span_s <= 0.0:
            return 1.0
        return min(1.0, max(0.0, (time_s - ax.fade_start_s) / span_s))
