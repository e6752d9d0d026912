"""Keyboard fallback: keys fly the four controls when no joystick is there, in a small window
that also shows who flies each axis and a simple attitude/position display.

Keys (the window must have focus):

    Up / Down        cyclic forward / aft   (lon - / +; springs back to centre when released)
    Left / Right     cyclic left / right    (lat - / +; springs back)
    A / D            pedals left / right    (ped - / +; springs back)
    W / S            collective up / down   (a lever: stays where you leave it)
    I / K, J / L     beep trim: cyclic forward / aft, left / right
    Z / C            beep trim: pedals left / right
    1 2 3 4          toggle lon, lat, col, ped between pilot model and manual
    M                all manual (again: all back to the pilot model)
    P or Space       pause / resume        R  reset to the scene start       Esc  quit

Keyboard axes always take over bumplessly by offset: what the pilot model commanded at the
moment of takeover is the centre the keys deflect about (see takeover.py).
"""

from __future__ import annotations

import math

import pygame

from .profile import AXES

DEFLECTION = 0.3                 # control units at full key deflection (cyclic, pedals)
DEFLECT_RATE_PER_S = 1.5         # how fast a held key reaches it, and the spring back
COLLECTIVE_RATE_PER_S = 0.15     # W/S lever speed, control units per second
TRIM_STEP = 0.02

_DEFLECT_KEYS = {  # key -> (axis index, direction)
    pygame.K_UP: (0, -1.0), pygame.K_DOWN: (0, 1.0),
    pygame.K_LEFT: (1, -1.0), pygame.K_RIGHT: (1, 1.0),
    pygame.K_a: (3, -1.0), pygame.K_d: (3, 1.0),
}
_COLLECTIVE_KEYS = {pygame.K_w: 1.0, pygame.K_s: -1.0}
ACTION_KEYS = {
    pygame.K_1: "toggle_lon", pygame.K_2: "toggle_lat", pygame.K_3: "toggle_col",
    pygame.K_4: "toggle_ped", pygame.K_m: "all_manual",
    pygame.K_p: "pause", pygame.K_SPACE: "pause", pygame.K_r: "reset", pygame.K_ESCAPE: "quit",
    pygame.K_i: "trim_lon_minus", pygame.K_k: "trim_lon_plus",
    pygame.K_j: "trim_lat_minus", pygame.K_l: "trim_lat_plus",
    pygame.K_z: "trim_ped_minus", pygame.K_c: "trim_ped_plus",
}


class KeyboardControls:
    """Control deflections from KEYDOWN/KEYUP events (not key.get_pressed, so posted events and a
    window without focus behave alike). Values are offsets about the takeover point."""

    def __init__(self):
        self.held: set[int] = set()
        self.values = [0.0, 0.0, 0.0, 0.0]          # lon, lat, col, ped

    def handle(self, event: pygame.event.Event) -> str | None:
        """Take one key event; returns the action it triggers, if any."""
        key = getattr(event, "key", None)
        if event.type == pygame.KEYDOWN:
            self.held.add(key)
            return ACTION_KEYS.get(key)
        if event.type == pygame.KEYUP:
            self.held.discard(key)
        return None

    def advance(self, dt_s: float) -> None:
        """Move the deflections toward what the held keys ask for over dt_s."""
        if dt_s <= 0.0:
            return
        targets = [0.0, 0.0, 0.0, 0.0]
        for key, (i, sign) in _DEFLECT_KEYS.items():
            if key in self.held:
                targets[i] += sign * DEFLECTION
        step = DEFLECT_RATE_PER_S * dt_s
        for i in (0, 1, 3):
            v, target = self.values[i], targets[i]
            self.values[i] = min(target, v + step) if v < target else max(target, v - step)
        lever = sum(sign for key, sign in _COLLECTIVE_KEYS.items() if key in self.held)
        self.values[2] = max(-1.0, min(1.0, self.values[2] + lever * COLLECTIVE_RATE_PER_S * dt_s))

    def rebase(self, axis: int) -> None:
        """Zero one axis's offset (done at each takeover, so the keys deflect about it afresh)."""
        self.values[axis] = 0.0


class KeyboardWindow:
    """The small pygame window: authority per axis, attitude and position, key help."""

    SIZE = (460, 250)
    REDRAW_S = 1.0 / 20.0

    def __init__(self, title: str = "tpvrt fly"):
        self.surface = pygame.display.set_mode(self.SIZE)
        pygame.display.set_caption(title)
        self.font = None
        try:
            pygame.font.init()
            self.font = pygame.font.Font(None, 20)
        except (pygame.error, FileNotFoundError, OSError):
            self.font = None
        self._last_draw_s: float | None = None
        self.draws = 0

    def show(self, frame, authority, values=None, force: bool = False) -> bool:
        """Draw `frame` (any object with Frame's attribute names) and the authority per axis; at
        most REDRAW_S apart in frame time unless forced. Returns whether it drew."""
        t = float(getattr(frame, "time_s", 0.0))
        if not force and self._last_draw_s is not None and 0.0 <= t - self._last_draw_s < self.REDRAW_S:
            return False
        self._last_draw_s = t
        s = self.surface
        s.fill((20, 24, 32))
        self._horizon(s, getattr(frame, "phi_rad", 0.0), getattr(frame, "theta_rad", 0.0))
        lines = [
            f"t {t:7.2f} s   {getattr(frame, 'segment', '')}",
            f"x {getattr(frame, 'x_m', 0.0):8.1f} m  y {getattr(frame, 'y_m', 0.0):7.1f} m",
            f"h {getattr(frame, 'h_m', 0.0):8.1f} m  V {getattr(frame, 'groundspeed_mps', 0.0):5.1f} m/s",
            f"phi {math.degrees(getattr(frame, 'phi_rad', 0.0)):6.1f}  "
            f"theta {math.degrees(getattr(frame, 'theta_rad', 0.0)):6.1f} deg",
            f"psi {math.degrees(getattr(frame, 'psi_rad', 0.0)) % 360.0:6.1f} deg",
        ]
        for k, line in enumerate(lines):
            self._text(s, line, (180, 12 + 20 * k), (220, 220, 220))
        controls = [getattr(frame, f"{a}_norm", 0.0) for a in AXES]
        for i, axis in enumerate(AXES):
            manual = authority[i] == "manual"
            x = 180 + 68 * i
            pygame.draw.rect(s, (40, 160, 70) if manual else (70, 70, 80), (x, 120, 62, 40))
            self._text(s, axis.upper(), (x + 6, 124), (255, 255, 255))
            self._text(s, "manual" if manual else "pilot", (x + 6, 142), (255, 255, 255))
            self._text(s, f"{controls[i]:+.2f}", (x + 6, 166), (200, 200, 200))
        self._text(s, "arrows cyclic, A/D pedals, W/S collective, 1-4/M authority,", (10, 200),
                   (150, 150, 160))
        self._text(s, "IJKL ZC trim, P pause, R reset, Esc quit", (10, 220), (150, 150, 160))
        pygame.display.flip()
        self.draws += 1
        return True

    def _horizon(self, s, phi_rad: float, theta_rad: float) -> None:
        cx, cy, r = 85, 90, 75
        pygame.draw.circle(s, (60, 110, 190), (cx, cy), r)
        shift = max(-r, min(r, theta_rad / math.radians(30.0) * r))   # 30 deg pitch = radius
        dx, dy = math.cos(phi_rad), math.sin(phi_rad)
        # horizon line: rotated by -phi (banking right tilts the horizon left-down), moved by pitch
        mx, my = cx + dy * shift, cy + dx * shift
        a = (mx - dx * r, my + dy * r)
        b = (mx + dx * r, my - dy * r)
        pygame.draw.line(s, (240, 200, 80), a, b, 3)
        pygame.draw.line(s, (255, 255, 255), (cx - 25, cy), (cx + 25, cy), 2)
        pygame.draw.circle(s, (200, 200, 200), (cx, cy), r, 2)

    def _text(self, s, text: str, pos, colour) -> None:
        if self.font is not None:
            s.blit(self.font.render(text, True, colour), pos)
