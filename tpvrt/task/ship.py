"""Ship motion: a ship on a constant course and speed, with an optional heave oscillation.

The scene's task origin is the ship's landing spot; at t = 0 it sits above the scene reference
point at flight-deck height. Ship-course task axes move and turn with the ship.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .scene import Ship


@dataclass(frozen=True)
class ShipState:
    north_m: float          # landing spot, local NED
    east_m: float
    down_m: float
    heading_rad: float      # course (true)
    vn_mps: float
    ve_mps: float
    vd_mps: float


def ship_state(ship: Ship, course_rad: float, time_s: float) -> ShipState:
    c, s = math.cos(course_rad), math.sin(course_rad)
    v = ship.speed_mps
    heave, heave_rate = 0.0, 0.0
    if ship.heave_amplitude_m:
        w = 2 * math.pi / ship.heave_period_s
        heave = ship.heave_amplitude_m * math.sin(w * time_s)
        heave_rate = ship.heave_amplitude_m * w * math.cos(w * time_s)
    return ShipState(v * c * time_s, v * s * time_s, -ship.deck_height_m - heave, course_rad,
                     v * c, v * s, -heave_rate)
