"""The scene's frames.

- Local NED: origin at the scene reference point (lat, lon, elevation), x north, y east, z down.
  The EOM integrates in this frame; geodesy (WGS-84) maps it to latitude/longitude/altitude.
- Task axes: x along the runway (or ship course), y to the right, h up; the seed's task tables are
  written in them. They are the NED frame turned by the scene heading, height instead of down.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class SceneReference:
    """Where the scene's local frame sits on the earth."""
    latitude_deg: float
    longitude_deg: float
    elevation_m: float        # altitude (above mean sea level / WGS-84 ellipsoid: see geodesy) of h = 0
    heading_deg: float        # true heading of the task x axis (runway heading or ship course)

    @property
    def heading_rad(self) -> float:
        return math.radians(self.heading_deg)


def ned_to_task(north_m: float, east_m: float, heading_rad: float) -> tuple[float, float]:
    """Rotate a horizontal NED vector into task axes (x along heading, y to the right)."""
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    return c * north_m + s * east_m, -s * north_m + c * east_m


def task_to_ned(x_m: float, y_m: float, heading_rad: float) -> tuple[float, float]:
    """Rotate a horizontal task-axis vector into NED (north, east)."""
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    return c * x_m - s * y_m, s * x_m + c * y_m
