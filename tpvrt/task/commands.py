"""Command generator (seed section IV.A): the active segment -> a mode and a value per axis.

A command given as `hold = true` takes the value the cue had when the segment began (hold the
initial position, heading, ...), so task files can say "maintain" as the seed's tables do.
"""

from __future__ import annotations

from dataclasses import dataclass

from .scene import Segment

# mode -> Cues attribute whose value `hold` captures
HOLD_SOURCE = {
    "x_position": "x_m", "x_velocity": "vx_mps", "pitch_attitude": "theta_rad",
    "y_position": "y_m", "y_velocity": "vy_mps", "roll_attitude": "phi_rad",
    "altitude": "altitude_m", "climb_rate": "climb_mps",
    "heading": "heading_rad", "yaw_rate": "r_radps",
}


@dataclass(frozen=True, slots=True)
class Commands:
    modes: tuple[str, str, str, str]        # lon, lat, vert, dir
    values: tuple[float, float, float, float]


def segment_commands(segment: Segment, cues_at_start) -> Commands:
    modes = tuple(c.mode for c in segment.commands)
    values = tuple(getattr(cues_at_start, HOLD_SOURCE[c.mode]) if c.value is None else c.value
                   for c in segment.commands)
    return Commands(modes, values)
