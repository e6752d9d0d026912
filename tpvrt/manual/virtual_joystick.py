"""A real SDL joystick without hardware: SDL's virtual joystick driven through ctypes.

pygame does not expose SDL_JoystickAttachVirtualEx, but its wheel bundles libSDL2 (2.28 here):
loading that same library (not the system one, which would be a second, separate SDL) gives a
device that pygame lists, polls and raises JOYDEVICEADDED/REMOVED, axis, button and hat events
for. Used by the tests and by `tpvrt joystick --virtual`.

    pygame.init()
    with VirtualJoystick("tpvrt virtual stick", axes=4, buttons=8, hats=1) as vj:
        vj.set_axis(1, 0.5)        # pygame's get_axis(1) reads 0.5 after the next event pump
        vj.press(0)                # JOYBUTTONDOWN; vj.release(0) for JOYBUTTONUP
        vj.set_hat(0, (0, 1))      # hat up
    # leaving the block detaches it: JOYDEVICEREMOVED
"""

from __future__ import annotations

import ctypes
import glob
import os

import pygame

SDL_JOYSTICK_TYPE_FLIGHT_STICK = 4
SDL_VIRTUAL_JOYSTICK_DESC_VERSION = 1
_HAT_BITS = {(0, 0): 0, (0, 1): 1, (1, 0): 2, (0, -1): 4, (-1, 0): 8,
             (1, 1): 3, (1, -1): 6, (-1, -1): 12, (-1, 1): 9}


class _Desc(ctypes.Structure):
    """SDL_VirtualJoystickDesc of SDL 2.24-2.30 (version 1); callbacks left NULL."""
    _fields_ = [("version", ctypes.c_uint16), ("type", ctypes.c_uint16),
                ("naxes", ctypes.c_uint16), ("nbuttons", ctypes.c_uint16),
                ("nhats", ctypes.c_uint16), ("vendor_id", ctypes.c_uint16),
                ("product_id", ctypes.c_uint16), ("padding", ctypes.c_uint16),
                ("button_mask", ctypes.c_uint32), ("axis_mask", ctypes.c_uint32),
                ("name", ctypes.c_char_p), ("userdata", ctypes.c_void_p),
                ("Update", ctypes.c_void_p), ("SetPlayerIndex", ctypes.c_void_p),
                ("Rumble", ctypes.c_void_p), ("RumbleTriggers", ctypes.c_void_p),
                ("SetLED", ctypes.c_void_p), ("SendEffect", ctypes.c_void_p)]


_sdl: ctypes.CDLL | None = None


def pygame_sdl() -> ctypes.CDLL:
    """The libSDL2 that pygame itself uses, with the virtual-joystick signatures declared."""
    global _sdl
    if _sdl is not None:
        return _sdl
    site = os.path.dirname(os.path.dirname(pygame.__file__))
    found = sorted(glob.glob(os.path.join(site, "pygame.libs", "libSDL2-2*.so*")))
    if not found:
        raise RuntimeError("pygame's bundled libSDL2 not found (a pygame wheel bundles it under "
                           "site-packages/pygame.libs); virtual joysticks need it")
    lib = ctypes.CDLL(found[0])
    lib.SDL_JoystickAttachVirtualEx.argtypes = [ctypes.POINTER(_Desc)]
    lib.SDL_JoystickAttachVirtualEx.restype = ctypes.c_int
    lib.SDL_JoystickDetachVirtual.argtypes = [ctypes.c_int]
    lib.SDL_JoystickDetachVirtual.restype = ctypes.c_int
    lib.SDL_JoystickOpen.argtypes = [ctypes.c_int]
    lib.SDL_JoystickOpen.restype = ctypes.c_void_p
    lib.SDL_JoystickClose.argtypes = [ctypes.c_void_p]
    lib.SDL_JoystickInstanceID.argtypes = [ctypes.c_void_p]
    lib.SDL_JoystickInstanceID.restype = ctypes.c_int32
    lib.SDL_JoystickGetDeviceInstanceID.argtypes = [ctypes.c_int]
    lib.SDL_JoystickGetDeviceInstanceID.restype = ctypes.c_int32
    lib.SDL_NumJoysticks.restype = ctypes.c_int
    lib.SDL_JoystickSetVirtualAxis.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int16]
    lib.SDL_JoystickSetVirtualButton.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_uint8]
    lib.SDL_JoystickSetVirtualHat.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_uint8]
    for fn in ("SDL_JoystickSetVirtualAxis", "SDL_JoystickSetVirtualButton",
               "SDL_JoystickSetVirtualHat"):
        getattr(lib, fn).restype = ctypes.c_int
    lib.SDL_GetError.restype = ctypes.c_char_p
    _sdl = lib
    return lib


class VirtualJoystick:
    """One attached virtual joystick; values take effect at pygame's next event pump."""

    def __init__(self, name: str = "tpvrt virtual stick", axes: int = 4, buttons: int = 8,
                 hats: int = 1):
        self.name, self.naxes, self.nbuttons, self.nhats = name, axes, buttons, hats
        self._handle: int | None = None
        self.instance_id: int | None = None
        self.attach()

    def attach(self) -> None:
        """Plug the device in (again); pygame sees JOYDEVICEADDED."""
        if self._handle is not None:
            return
        if not pygame.joystick.get_init():
            pygame.joystick.init()
        sdl = pygame_sdl()
        self._name_bytes = self.name.encode()        # kept alive while SDL may read it
        desc = _Desc(version=SDL_VIRTUAL_JOYSTICK_DESC_VERSION, type=SDL_JOYSTICK_TYPE_FLIGHT_STICK,
                     naxes=self.naxes, nbuttons=self.nbuttons, nhats=self.nhats,
                     name=self._name_bytes)
        index = sdl.SDL_JoystickAttachVirtualEx(ctypes.byref(desc))
        if index < 0:
            raise RuntimeError(f"SDL_JoystickAttachVirtualEx failed: {sdl.SDL_GetError().decode()}")
        handle = sdl.SDL_JoystickOpen(index)
        if not handle:
            raise RuntimeError(f"SDL_JoystickOpen failed: {sdl.SDL_GetError().decode()}")
        self._handle = handle
        self.instance_id = sdl.SDL_JoystickInstanceID(handle)

    @property
    def attached(self) -> bool:
        return self._handle is not None

    def detach(self) -> None:
        """Pull the device out; pygame sees JOYDEVICEREMOVED. Safe to call twice."""
        if self._handle is None:
            return
        sdl = pygame_sdl()
        handle, self._handle = self._handle, None
        if not pygame.joystick.get_init():      # SDL already tore its joysticks down
            return
        for index in range(sdl.SDL_NumJoysticks()):
            # instance ids are never reused, so a match is still our device and handle
            if sdl.SDL_JoystickGetDeviceInstanceID(index) == self.instance_id:
                sdl.SDL_JoystickClose(handle)
                sdl.SDL_JoystickDetachVirtual(index)
                return

    def _check(self, rc: int, what: str) -> None:
        if rc != 0:
            raise RuntimeError(f"{what} failed: {pygame_sdl().SDL_GetError().decode()}")

    def set_axis(self, axis: int, value: float) -> None:
        """Axis position in pygame's units, -1..1."""
        self._need()
        raw = max(-32768, min(32767, round(value * 32767)))
        self._check(pygame_sdl().SDL_JoystickSetVirtualAxis(self._handle, axis, raw), "set axis")

    def set_button(self, button: int, pressed: bool) -> None:
        self._need()
        self._check(pygame_sdl().SDL_JoystickSetVirtualButton(self._handle, button, int(pressed)),
                    "set button")

    def press(self, button: int) -> None:
        self.set_button(button, True)

    def release(self, button: int) -> None:
        self.set_button(button, False)

    def set_hat(self, hat: int, xy: tuple[int, int]) -> None:
        """Hat position as pygame reports it: (x, y), x = 1 right, y = 1 up."""
        self._need()
        self._check(pygame_sdl().SDL_JoystickSetVirtualHat(self._handle, hat, _HAT_BITS[tuple(xy)]),
                    "set hat")

    def _need(self) -> None:
        if self._handle is None:
            raise RuntimeError(f"virtual joystick {self.name!r} is detached")

    def __enter__(self) -> VirtualJoystick:
        return self

    def __exit__(self, *exc) -> None:
        self.detach()
