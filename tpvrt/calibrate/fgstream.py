"""Streaming a placed model's pose to FlightGear, to check it on FlightGear's own terrain.

The pose is the datum's placement (lat, lon, alt, heading); it goes out as native-FDM packets
through tpvrt/fg/sink.py's FlightGearSink, so the FlightGear instance is the same kind of visual
slave `tpvrt fg launch` starts. FlightGear's ground elevation under the model, read back over its
telnet property server (`--telnet=PORT`) when one answers, gives the height above its terrain.
"""

from __future__ import annotations

import math
import time

from ..frames import SceneReference
from ..sinks.base import RunInfo
from ..viz.demo import make_frame
from .placement import Placement

GROUND_ELEV_PROP = "/position/ground-elev-m"


def pose_frame(placement: Placement, time_s: float = 0.0):
    """A Frame holding only the pose, at the origin of a reference put at the placement."""
    return make_frame(time_s=time_s, psi_rad=math.radians(placement.heading_deg), h_m=0.0)


def pose_info(placement: Placement) -> RunInfo:
    ref = SceneReference(placement.latitude_deg, placement.longitude_deg, placement.altitude_m, placement.heading_deg)
    return RunInfo(scene_name=placement.scene or "calibrate", scene_kind="open", reference=ref,
                   vehicle_name="calibrate", pilot_name="none", out_dir=None)


def stream_pose(destinations, placement: Placement, duration_s: float, rate_hz: float = 10.0,
                sleep=time.sleep) -> dict:
    """Send the pose at `rate_hz` for `duration_s` (at least one packet); the sink's figures."""
    from ..fg.sink import FlightGearSink
    sink = FlightGearSink(destinations, rate_hz=rate_hz)
    sink.open(pose_info(placement))
    try:
        n = max(1, int(round(duration_s * rate_hz)))
        for i in range(n):
            sink.write(pose_frame(placement, i / rate_hz))
            if i + 1 < n:
                sleep(1.0 / rate_hz)
    finally:
        figures = sink.close()
    return figures


def ground_elevation_m(host: str, port: int, timeout_s: float = 5.0) -> float | None:
    """FlightGear's ground elevation under the current position, or None if it cannot be read."""
    from ..fg.props import PropertyClient
    try:
        client = PropertyClient(host, port, timeout_s)
    except OSError:
        return None
    try:
        return client.get_float(GROUND_ELEV_PROP)
    except (OSError, ValueError, ConnectionError):
        return None
    finally:
        client.close()
