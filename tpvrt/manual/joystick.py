"""pygame joystick devices: listing, opening the ones a profile names, and hot-plug.

`JoystickSet` keeps one slot per profile device. JOYDEVICEADDED opens the first unclaimed device a
slot matches; JOYDEVICEREMOVED empties the slot (the input layer then hands that device's axes
back to the pilot model). Axes are read by polling (`raw_axis`) after the event pump; buttons and
hats come as events so no press is missed between frames.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import pygame

from .profile import DeviceSpec


def init_pygame_input() -> list[str]:
    """Initialise what joystick and keyboard input need (event queue, joysticks); idempotent.

    Returns the subsystems this call started ("display", "joystick") so a caller can quit just
    those. With no display, set SDL_VIDEODRIVER=dummy (done here when DISPLAY is unset).
    """
    started = []
    if not pygame.display.get_init():
        if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
            os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
        pygame.display.init()
        started.append("display")
    if not pygame.joystick.get_init():
        pygame.joystick.init()
        started.append("joystick")
    return started


@dataclass(frozen=True)
class DeviceInfo:
    index: int
    instance_id: int
    name: str
    guid: str
    axes: int
    buttons: int
    hats: int

    def line(self) -> str:
        return (f"{self.index}: {self.name!r} (instance {self.instance_id}, guid {self.guid}): "
                f"{self.axes} axes, {self.buttons} buttons, {self.hats} hats")


def list_devices() -> list[DeviceInfo]:
    """Every joystick SDL sees now (needs init_pygame_input first)."""
    out = []
    for i in range(pygame.joystick.get_count()):
        j = pygame.joystick.Joystick(i)
        out.append(DeviceInfo(i, j.get_instance_id(), j.get_name(), j.get_guid(), j.get_numaxes(),
                              j.get_numbuttons(), j.get_numhats()))
    return out


class JoystickSet:
    """The open device for each profile device slot, kept current through hot-plug events."""

    def __init__(self, specs: tuple[DeviceSpec, ...]):
        self.specs = {s.key: s for s in specs}
        self.open: dict[str, pygame.joystick.JoystickType] = {}

    def connected(self, key: str) -> bool:
        return key in self.open

    def claim_present(self) -> list[str]:
        """Open every present device a slot matches; returns log lines."""
        lines = []
        for i in range(pygame.joystick.get_count()):
            lines += self.on_added(i)
        return lines

    def on_added(self, device_index: int) -> list[str]:
        """A device appeared (or is present at start): open it for the first free slot it fits."""
        try:
            j = pygame.joystick.Joystick(device_index)
        except pygame.error:
            return []
        iid = j.get_instance_id()
        if any(o.get_instance_id() == iid for o in self.open.values()):
            return []
        name = j.get_name()
        for key, spec in self.specs.items():
            if key not in self.open and spec.matches(device_index, name):
                self.open[key] = j
                return [f"joystick {key!r} connected: {name!r} ({j.get_numaxes()} axes, "
                        f"{j.get_numbuttons()} buttons, {j.get_numhats()} hats)"]
        return []

    def on_removed(self, instance_id: int) -> str | None:
        """A device went away: the key of the slot it filled, or None if it was not ours."""
        key = self.slot_of(instance_id)
        if key is not None:
            del self.open[key]
        return key

    def slot_of(self, instance_id: int) -> str | None:
        for key, j in self.open.items():
            if j.get_instance_id() == instance_id:
                return key
        return None

    def raw_axis(self, key: str, axis: int) -> float | None:
        """Polled axis reading -1..1, or None if the slot is empty or lacks that axis."""
        j = self.open.get(key)
        if j is None or axis >= j.get_numaxes():
            return None
        return float(j.get_axis(axis))

    def name(self, key: str) -> str:
        j = self.open.get(key)
        return j.get_name() if j is not None else "(not connected)"

    def close(self) -> None:
        self.open.clear()
