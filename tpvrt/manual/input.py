"""Manual input for the run loop: joystick (per a profile) and/or keyboard, polled once a frame.

Use from the run loop (one call of each per frame; `time_s` is simulation time):

    from tpvrt.manual import ManualInput, ManualBlender, load_profile

    profile = load_profile("generic-4axis")              # or None: keyboard only
    manual = ManualInput(profile, manual_axes=("col",))  # these axes start manual
    blender = ManualBlender(fade_s=profile.fade_s)
    for ev in manual.open():                             # opens devices / the keyboard window
        log(ev.text)
    try:
        while running:
            for ev in manual.poll(time_s):               # hot-plug, buttons, keys
                sink_event(time_s, ev.text)              # every event has a one-line text
                if ev.kind == "pause": paused = not paused
                elif ev.kind == "reset": restart_scene(); blender.reset()
                elif ev.kind == "quit": running = False
            controls, authority = blender.apply(model_controls, manual.state, time_s)
            ...  # step the vehicle with `controls`; Frame(authority=authority, ...)
            manual.show(frame, authority)                # keyboard window display (~20 Hz)
    finally:
        manual.close()

Which source flies a manual axis: the joystick if the profile maps that axis and its device is
connected, else the keyboard if its window is open, else none (the axis stays with the model).
Unplugging a device releases its manual axes to the pilot model at once (event "disconnected");
plugging it back offers it again (event "connected"; the axes are retaken only after a toggle,
or automatically when the profile says resume_on_replug = true).
"""

from __future__ import annotations

from dataclasses import dataclass

import pygame

from .joystick import JoystickSet, init_pygame_input
from .keyboard import TRIM_STEP as KEY_TRIM_STEP
from .keyboard import KeyboardControls, KeyboardWindow
from .profile import AXES, DEFAULT_TRIM_STEP, Profile
from .takeover import ManualState

KINDS = ("connected", "disconnected", "authority", "trim", "pause", "reset", "quit", "info")


@dataclass(frozen=True)
class InputEvent:
    kind: str                 # one of KINDS
    text: str                 # one line for the log / sinks' event()
    axis: str | None = None   # for authority and trim events


def parse_axes(text: str | None) -> tuple[str, ...]:
    """'lon,col' -> ('lon', 'col'); 'all' -> all four; ValueError names a bad one."""
    if not text:
        return ()
    if text.strip() == "all":
        return AXES
    names = tuple(p.strip() for p in text.split(",") if p.strip())
    bad = [n for n in names if n not in AXES]
    if bad:
        raise ValueError(f"unknown axis {bad[0]!r}; expected names from: {', '.join(AXES)} or all")
    return names


class ManualInput:
    """Polls joystick devices and keys; holds who-wants-manual and the user trim per axis."""

    def __init__(self, profile: Profile | None, manual_axes=(), keyboard: bool | str = "auto"):
        """keyboard: True (always open the keyboard window), False (never), or "auto" (open it
        when no profile device is connected at open())."""
        self.profile = profile
        self.keyboard_mode = keyboard
        self.wanted = [a in tuple(manual_axes) for a in AXES]
        self.trim = [0.0, 0.0, 0.0, 0.0]
        self.joysticks = JoystickSet(profile.devices if profile else ())
        self.keys: KeyboardControls | None = None
        self.window: KeyboardWindow | None = None
        self._started: list[str] = []
        self._last_time_s: float | None = None
        self._lost: dict[str, list[str]] = {}      # device key -> axes it flew when pulled
        self._state = ManualState.none()
        self._opened = False

    # --- life cycle -------------------------------------------------------------------------
    def open(self) -> list[InputEvent]:
        """Start pygame input, open present devices, open the keyboard window if wanted."""
        self._started = init_pygame_input()
        self._opened = True
        events = [InputEvent("connected", line) for line in self.joysticks.claim_present()]
        if self.keyboard_mode is True or (self.keyboard_mode == "auto" and not self.joysticks.open):
            self.keys = KeyboardControls()
            self.window = KeyboardWindow()
            why = "" if self.keyboard_mode is True else " (no joystick found)"
            events.append(InputEvent("info", f"keyboard input window open{why}"))
        for i, axis in enumerate(AXES):
            if self.wanted[i] and self._source(i) is None:
                self.wanted[i] = False
                events.append(InputEvent("authority", f"{axis}: no joystick axis or keyboard for "
                                                      f"it; stays with the pilot model", axis))
        self._update_state()
        return events

    def close(self) -> None:
        """Close devices and the window; quit only the pygame parts open() started."""
        self.joysticks.close()
        self.window = None
        if "joystick" in self._started and pygame.joystick.get_init():
            pygame.joystick.quit()
        if "display" in self._started and pygame.display.get_init():
            pygame.display.quit()
        self._started = []
        self._opened = False

    def __enter__(self) -> ManualInput:
        self.open()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # --- per frame --------------------------------------------------------------------------
    @property
    def state(self) -> ManualState:
        """The manual side for ManualBlender.apply, as of the last poll()."""
        return self._state

    def poll(self, time_s: float) -> list[InputEvent]:
        """Handle all pending pygame events, read the axes; returns what happened."""
        events: list[InputEvent] = []
        for ev in pygame.event.get():
            events += self._handle(ev)
        dt_s = 0.0 if self._last_time_s is None else time_s - self._last_time_s
        self._last_time_s = time_s
        if self.keys is not None:
            self.keys.advance(dt_s)
        self._update_state()
        return events

    def show(self, frame, authority) -> bool:
        """Refresh the keyboard window (if open) with a Frame and the authority per axis."""
        if self.window is None:
            return False
        return self.window.show(frame, authority)

    # --- internals --------------------------------------------------------------------------
    def _handle(self, ev) -> list[InputEvent]:
        if ev.type == pygame.JOYDEVICEADDED:
            return self._on_added(ev.device_index)
        if ev.type == pygame.JOYDEVICEREMOVED:
            return self._on_removed(ev.instance_id)
        if ev.type == pygame.JOYBUTTONDOWN:
            key = self.joysticks.slot_of(ev.instance_id)
            if key is None:
                return []
            action = self.profile.device(key).buttons.get(ev.button)
            return self._action(action, "joystick") if action else []
        if ev.type == pygame.JOYHATMOTION:
            key = self.joysticks.slot_of(ev.instance_id)
            spec = self.profile.device(key) if key is not None else None
            if spec is None or spec.trim_hat != ev.hat:
                return []
            x, y = ev.value
            out = []
            if x:
                out += self._action("trim_lat_plus" if x > 0 else "trim_lat_minus", "joystick")
            if y:   # hat forward = nose down = lon -
                out += self._action("trim_lon_minus" if y > 0 else "trim_lon_plus", "joystick")
            return out
        if ev.type in (pygame.KEYDOWN, pygame.KEYUP) and self.keys is not None:
            action = self.keys.handle(ev)
            return self._action(action, "keyboard") if action else []
        if ev.type == pygame.QUIT:
            return [InputEvent("quit", "input window closed")]
        return []

    def _on_added(self, device_index: int) -> list[InputEvent]:
        lines = self.joysticks.on_added(device_index)
        events = [InputEvent("connected", line) for line in lines]
        for key, axes in list(self._lost.items()):
            if not self.joysticks.connected(key):
                continue
            del self._lost[key]
            if self.profile.resume_on_replug:
                for axis in axes:
                    self.wanted[AXES.index(axis)] = True
                    events.append(InputEvent("authority", f"{axis}: manual again (joystick {key!r} "
                                                          f"re-plugged)", axis))
            elif axes:
                events.append(InputEvent("info", f"joystick {key!r} is back: toggle "
                                                 f"{', '.join(axes)} to fly them by hand again"))
        return events

    def _on_removed(self, instance_id: int) -> list[InputEvent]:
        key = self.joysticks.on_removed(instance_id)
        if key is None:
            return []
        handed = []
        for i, axis in enumerate(AXES):
            spec = self.profile.axes.get(axis)
            if spec is not None and spec.device == key and self.wanted[i]:
                self.wanted[i] = False
                handed.append(axis)
        self._lost[key] = handed
        back = f"; {', '.join(handed)} back to the pilot model" if handed else ""
        return [InputEvent("disconnected", f"joystick {key!r} disconnected{back}")]

    def _action(self, action: str, origin: str) -> list[InputEvent]:
        if action in ("pause", "reset", "quit"):
            return [InputEvent(action, f"{action} ({origin})")]
        if action == "all_manual":
            avail = [i for i in range(4) if self._source(i) is not None]
            target = not all(self.wanted[i] for i in avail) if avail else False
            events = []
            for i in avail:
                if self.wanted[i] != target:
                    events += self._set_wanted(i, target, origin)
            return events or [InputEvent("info", "all manual: no axis has a manual source")]
        if action.startswith("toggle_"):
            i = AXES.index(action[len("toggle_"):])
            return self._set_wanted(i, not self.wanted[i], origin)
        if action.startswith("trim_"):
            _, axis, sign = action.split("_")
            i = AXES.index(axis)
            step = self._trim_step(i, origin) * (1.0 if sign == "plus" else -1.0)
            self.trim[i] += step
            return [InputEvent("trim", f"{axis} trim {self.trim[i]:+.3f} ({origin})", axis)]
        return []

    def _set_wanted(self, i: int, manual: bool, origin: str) -> list[InputEvent]:
        axis = AXES[i]
        if manual and self._source(i) is None:
            return [InputEvent("authority", f"{axis}: no joystick axis or keyboard for it; stays "
                                            f"with the pilot model", axis)]
        self.wanted[i] = manual
        if manual and self._source(i) == "keyboard":
            self.keys.rebase(i)
        who = f"manual ({self._source(i)})" if manual else "pilot model"
        return [InputEvent("authority", f"{axis}: {who} ({origin})", axis)]

    def _trim_step(self, i: int, origin: str) -> float:
        spec = self.profile.axes.get(AXES[i]) if self.profile else None
        if origin == "joystick" and spec is not None:
            return spec.trim_step
        return KEY_TRIM_STEP if i != 2 else DEFAULT_TRIM_STEP["col"]

    def _source(self, i: int) -> str | None:
        spec = self.profile.axes.get(AXES[i]) if self.profile else None
        if spec is not None and self.joysticks.raw_axis(spec.device, spec.axis) is not None:
            return "joystick"
        if self.keys is not None:
            return "keyboard"
        return None

    def _update_state(self) -> None:
        values, sources, modes = [], [], []
        for i, axis in enumerate(AXES):
            source = self._source(i)
            if source == "joystick":
                spec = self.profile.axes[axis]
                values.append(spec.shape(self.joysticks.raw_axis(spec.device, spec.axis)) + self.trim[i])
                modes.append(spec.takeover)
            elif source == "keyboard":
                values.append(self.keys.values[i] + self.trim[i])
                modes.append("offset")
            else:
                values.append(None)
                modes.append("offset")
            sources.append(source)
        manual = tuple(self.wanted[i] and values[i] is not None for i in range(4))
        self._state = ManualState(tuple(values), manual, tuple(modes), tuple(sources))
