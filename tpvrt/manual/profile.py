"""Joystick profiles: which device, which device axis drives which pilot control, and how.

A profile is a TOML file (shipped ones live in assets/joysticks/). Controls are the four pilot
controls of tpvrt/vehicle/fcs.py, by short name:

  lon  longitudinal cyclic, -1..1, + = aft stick (nose up)
  lat  lateral cyclic,      -1..1, + = right stick
  col  collective,           0..1, + = up
  ped  pedals,              -1..1, + = right pedal

Layout:

    name = "generic-4axis"
    description = "..."
    fade_s = 0.5               # takeover fade ("fade" axes) and release fade, seconds
    resume_on_replug = false   # re-plugged stick retakes the axes it had when pulled

    [devices.stick]            # one table per physical device; the key is its id
    name = "Extreme 3D"        # case-insensitive part of the SDL device name, or
    index = 0                  # the SDL device index (give at most one; neither = index 0)
    trim_hat = 0               # hat that beep-trims the cyclic: x -> lat, up -> lon - (nose down)
    [devices.stick.buttons]    # action = button number (see ACTIONS)
    all_manual = 0

    [axes.lon]
    device = "stick"           # optional when there is one device
    axis = 1                   # device axis number (see `tpvrt joystick`)
    invert = false
    range = [-1.0, 1.0]        # raw reading at the two ends of travel (calibration)
    center = 0.0               # raw reading at rest (cyclic and pedals only)
    deadzone = 0.05            # fraction of half travel around the centre (ends, for col)
    expo = 0.3                 # 0 = linear, 1 = cubic (cyclic and pedals only)
    trim_step = 0.02           # control units per trim press
    takeover = "offset"        # "offset" (default, not col) or "fade" (default for col)

Shaping of a raw reading r (pygame's -1..1), cyclic and pedals: calibrate about the centre to
n in -1..1 (each side scaled by its own half range), invert, deadzone (removed and the rest
rescaled so the output is continuous), expo  n' = (1 - expo) n + expo n^3.
Collective: u = (r - low) / (high - low) in 0..1, invert u -> 1 - u, deadzone at both ends.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..config import Table, load_toml
from ..paths import data_home, resolve

AXES = ("lon", "lat", "col", "ped")             # index = position in the FCS control tuple
TAKEOVER_MODES = ("offset", "fade")
ACTIONS = (
    "toggle_lon", "toggle_lat", "toggle_col", "toggle_ped",   # that axis manual <-> pilot model
    "all_manual",                                             # all manual, or all back if all are
    "pause", "reset",                                         # run control, handled by the loop
    *(f"trim_{a}_{s}" for a in AXES for s in ("plus", "minus")),  # beep trim, one step per press
)
DEFAULT_TRIM_STEP = {"lon": 0.02, "lat": 0.02, "col": 0.01, "ped": 0.02}


def profiles_dir() -> Path:
    return data_home() / "assets" / "joysticks"


@dataclass(frozen=True)
class DeviceSpec:
    """One physical device of a profile and the button/hat actions it carries."""
    key: str                              # the id in the profile ("stick", "throttle")
    name: str | None = None               # case-insensitive part of the SDL name
    index: int | None = None              # SDL device index
    trim_hat: int | None = None
    buttons: dict[int, str] = field(default_factory=dict)   # button number -> action

    def matches(self, device_index: int, device_name: str) -> bool:
        if self.name is not None:
            return self.name.lower() in device_name.lower()
        return device_index == (self.index if self.index is not None else 0)

    def describe(self) -> str:
        if self.name is not None:
            return f"name containing {self.name!r}"
        return f"device index {self.index if self.index is not None else 0}"


@dataclass(frozen=True)
class AxisSpec:
    """How one device axis becomes one pilot control."""
    control: str                          # "lon" | "lat" | "col" | "ped"
    device: str                           # DeviceSpec.key
    axis: int
    invert: bool = False
    raw_low: float = -1.0
    raw_center: float = 0.0
    raw_high: float = 1.0
    deadzone: float = 0.0
    expo: float = 0.0
    trim_step: float = 0.02
    takeover: str = "offset"

    def shape(self, raw: float) -> float:
        """Control value (control units, before trim) for a raw axis reading."""
        if self.control == "col":
            u = (raw - self.raw_low) / (self.raw_high - self.raw_low)
            u = min(1.0, max(0.0, u))
            if self.invert:
                u = 1.0 - u
            d = self.deadzone
            if d > 0.0:
                u = 0.0 if u <= d else 1.0 if u >= 1.0 - d else (u - d) / (1.0 - 2.0 * d)
            return u
        c = self.raw_center
        n = (raw - c) / (self.raw_high - c) if raw >= c else (raw - c) / (c - self.raw_low)
        n = min(1.0, max(-1.0, n))
        if self.invert:
            n = -n
        a, d = abs(n), self.deadzone
        n = 0.0 if a <= d else (a - d) / (1.0 - d) * (1.0 if n > 0 else -1.0)
        return (1.0 - self.expo) * n + self.expo * n ** 3


@dataclass(frozen=True)
class Profile:
    name: str
    file: str
    devices: tuple[DeviceSpec, ...]
    axes: dict[str, AxisSpec]             # control -> spec; a control may be missing
    description: str = ""
    fade_s: float = 0.5
    resume_on_replug: bool = False

    def device(self, key: str) -> DeviceSpec:
        return next(d for d in self.devices if d.key == key)

    def with_device(self, selector: str | int) -> Profile:
        """The profile with its first device chosen by index (digits) or name part instead."""
        first = self.devices[0]
        sel = str(selector)
        new = DeviceSpec(first.key, None if sel.isdigit() else sel, int(sel) if sel.isdigit() else None,
                         first.trim_hat, dict(first.buttons))
        return Profile(self.name, self.file, (new, *self.devices[1:]), dict(self.axes),
                       self.description, self.fade_s, self.resume_on_replug)


def load_profile(name_or_path: str | Path) -> Profile:
    """A profile by name (assets/joysticks/NAME.toml) or path; malformed -> ConfigError."""
    path = resolve(str(name_or_path), profiles_dir(), "joystick profile")
    return parse_profile(load_toml(path), path)


def parse_profile(data: dict[str, Any], file: Path | str) -> Profile:
    top = Table(data, file, "")
    name = top.str("name", Path(file).stem)
    description = top.str("description", "")
    fade_s = top.float("fade_s", 0.5, min=0.0, max=10.0)
    resume = top.bool("resume_on_replug", False)

    devices_t = top.table("devices", required=True)
    devices = [_parse_device(devices_t.table(key), key) for key in list(devices_t.data)]
    if not devices:
        raise devices_t.error(None, "a profile needs at least one device table ([devices.stick])")
    devices_t.done()

    axes_t = top.table("axes", required=True)
    axes: dict[str, AxisSpec] = {}
    used: dict[tuple[str, int], str] = {}
    for control in list(axes_t.data):
        if control not in AXES:
            raise axes_t.error(control, f"unknown control; expected one of: {', '.join(AXES)}")
        spec = _parse_axis(axes_t.table(control), control, devices)
        where = (spec.device, spec.axis)
        if where in used:
            raise axes_t.error(control, f"device {spec.device!r} axis {spec.axis} is already "
                                        f"mapped to {used[where]}")
        used[where] = control
        axes[control] = spec
    if not axes:
        raise axes_t.error(None, "a profile needs at least one axis ([axes.lon] ...)")
    axes_t.done()
    top.done()
    return Profile(name, str(file), tuple(devices), axes, description, fade_s, resume)


def _parse_device(t: Table, key: str) -> DeviceSpec:
    name = t.str("name")
    index = t.int("index")
    if name is not None and index is not None:
        raise t.error("index", "give either name or index, not both")
    if index is not None and index < 0:
        raise t.error("index", "must be 0 or more")
    trim_hat = t.int("trim_hat")
    if trim_hat is not None and trim_hat < 0:
        raise t.error("trim_hat", "must be 0 or more")
    buttons: dict[int, str] = {}
    bt = t.table("buttons")
    if bt is not None:
        for action in list(bt.data):
            if action not in ACTIONS:
                raise bt.error(action, f"unknown action; expected one of: {', '.join(ACTIONS)}")
            button = bt.int(action)
            if button < 0:
                raise bt.error(action, "button numbers start at 0")
            if button in buttons:
                raise bt.error(action, f"button {button} is already bound to {buttons[button]}")
            buttons[button] = action
        bt.done()
    t.done()
    return DeviceSpec(key, name, index, trim_hat, buttons)


def _parse_axis(t: Table, control: str, devices: list[DeviceSpec]) -> AxisSpec:
    keys = [d.key for d in devices]
    if len(devices) == 1:
        device = t.str("device", keys[0], choices=keys)
    else:
        device = t.str("device", required=True, choices=keys)
    axis = t.int("axis", required=True)
    if axis < 0:
        raise t.error("axis", "axis numbers start at 0")
    invert = t.bool("invert", False)
    low, high = t.floats("range", 2, default=[-1.0, 1.0])
    if not low < high:
        raise t.error("range", "expected [low, high] with low < high (use invert to reverse)")
    if control == "col":
        for key in ("center", "expo"):
            if t.has(key):
                raise t.error(key, "not used for the collective lever (it maps range linearly)")
        center, expo = 0.5 * (low + high), 0.0
        deadzone = t.float("deadzone", 0.0, min=0.0, max=0.25)
    else:
        center = t.float("center", 0.5 * (low + high))
        if not low < center < high:
            raise t.error("center", f"must lie inside range [{low}, {high}]")
        deadzone = t.float("deadzone", 0.0, min=0.0, max=0.5)
        expo = t.float("expo", 0.0, min=0.0, max=1.0)
    trim_step = t.float("trim_step", DEFAULT_TRIM_STEP[control], min=0.0, max=0.5)
    takeover = t.str("takeover", "fade" if control == "col" else "offset", choices=TAKEOVER_MODES)
    t.done()
    return AxisSpec(control, device, axis, invert, low, center, high, deadzone, expo, trim_step,
                    takeover)


