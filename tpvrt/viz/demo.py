"""Synthetic runs for the viewers' tests, benchmarks and pictures: no simulation needed.

`demo_frames("runway")` is a depart/abort-like profile along PHNL 08L (hover at 35 ft over x = 0,
nose down to accelerate to about 45 kt, nose up to stop near x = 800 ft, hover); `demo_frames("ship")`
is a hover 35 ft over the landing spot of a DDG steaming at 15 kt. Frames follow the kinematics
exactly (positions are the integral of the velocities) so a viewer shows what the numbers say.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from ..frames import SceneReference, ned_to_task
from ..sinks.base import Frame, RunInfo
from .assets import load_model

FT_M = 0.3048
KT_MPS = 0.514444
PHNL_08L = SceneReference(21.325247, -157.943233, 4.0, 90.0)
DDG_COURSE = SceneReference(21.28, -157.95, 0.0, 90.0)      # as scenes/ddg-stationkeeping.toml
SHIP_SPEED_MPS = 15.0 * KT_MPS
HOVER_H_M = 35.0 * FT_M


def make_frame(**values) -> Frame:
    """A Frame with every required field zero (segment "", modes "position") except those given."""
    base: dict = {f.name: 0.0 for f in dataclasses.fields(Frame)
                  if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING}
    base.update(segment="", segment_index=0, modes=("position",) * 4)
    base.update({k: float(v) if isinstance(v, np.floating) else v for k, v in values.items()})
    return Frame(**base)


def demo_info(kind: str, out_dir: Path | str | None) -> RunInfo:
    return RunInfo(scene_name=f"demo-{kind}", scene_kind=kind, reference=PHNL_08L if kind == "runway" else DDG_COURSE,
                   vehicle_name="lynx-linear", pilot_name="demo", out_dir=Path(out_dir) if out_dir else None)


def demo_frames(kind: str = "runway", duration_s: float = 60.0, rate_hz: float = 100.0) -> list[Frame]:
    n = int(round(duration_s * rate_hz)) + 1
    t = np.arange(n) / rate_hz
    return _runway(t) if kind == "runway" else _ship(t)


def _runway(t: np.ndarray) -> list[Frame]:
    heading = PHNL_08L.heading_rad
    # along-runway speed: hover 8 s, accelerate at 2.4 m/s^2 to 45 kt, hold it, decelerate alike,
    # stopping at x = 800 ft (the endpoint), hover
    v_max, acc = 45.0 * KT_MPS, 2.4
    t_acc0, t_acc1 = 8.0, 8.0 + v_max / acc
    t_dec0 = t_acc1 + (800.0 * FT_M - v_max ** 2 / acc) / v_max
    t_dec1 = t_dec0 + v_max / acc
    u = np.clip(np.minimum((t - t_acc0) * acc, v_max), 0.0, None)
    u = np.where(t > t_dec0, np.clip(v_max - (t - t_dec0) * acc, 0.0, None), u)
    dt = np.diff(t, prepend=t[0])
    x = np.cumsum(u * dt)
    theta = np.where((t > t_acc0) & (t < t_acc1), -math.radians(20.0), 0.0)
    theta = np.where((t > t_dec0) & (t < t_dec1), math.radians(20.0), theta)
    theta = np.convolve(theta, np.ones(101) / 101, mode="same")     # 1 s to pitch over at 100 Hz
    phi = math.radians(2.0) * np.sin(0.7 * t)
    h = np.full_like(t, HOVER_H_M)
    segment = np.select([t < t_acc0, t < t_dec0, t < t_dec1], [0, 1, 2], 3)
    names = ("stabilised hover", "accelerate", "decelerate", "hover at endpoint")
    frames = []
    for i in range(len(t)):
        north, east = x[i] * math.cos(heading), x[i] * math.sin(heading)
        frames.append(make_frame(
            time_s=float(t[i]), segment=names[segment[i]], segment_index=int(segment[i]),
            north_m=north, east_m=east, down_m=-h[i], x_m=float(x[i]), y_m=0.0, h_m=float(h[i]),
            phi_rad=float(phi[i]), theta_rad=float(theta[i]), psi_rad=heading,
            u_mps=float(u[i]), vn_mps=u[i] * math.cos(heading), ve_mps=u[i] * math.sin(heading),
            airspeed_mps=float(u[i]), groundspeed_mps=float(u[i]),
            lon_norm=float(-theta[i] / 0.7), lat_norm=float(phi[i] * 2.0), col_norm=0.55, ped_norm=0.02,
            cmd_lon_si=float(u[i]), cmd_vert_si=HOVER_H_M, cmd_dir_si=heading,
            ax_pilot_mps2=0.0, az_pilot_mps2=-9.81,
            modes=("velocity", "attitude", "altitude", "heading")))
    return frames


def _ship(t: np.ndarray) -> list[Frame]:
    course = DDG_COURSE.heading_rad
    deck_h = load_model("ddg").dimensions.get("deck_height_m", 5.0)
    ship_n = SHIP_SPEED_MPS * t * math.cos(course)
    ship_e = SHIP_SPEED_MPS * t * math.sin(course)
    wander_x = 2.0 * np.sin(0.25 * t)                  # ship-relative stationkeeping error, ship axes
    wander_y = 1.0 * np.sin(0.17 * t + 1.0)
    north = ship_n + wander_x * math.cos(course) - wander_y * math.sin(course)
    east = ship_e + wander_x * math.sin(course) + wander_y * math.cos(course)
    h = deck_h + HOVER_H_M + 0.5 * np.sin(0.3 * t)
    frames = []
    for i in range(len(t)):
        x, y = ned_to_task(north[i], east[i], course)
        frames.append(make_frame(
            time_s=float(t[i]), segment="stationkeep over deck", segment_index=0,
            north_m=float(north[i]), east_m=float(east[i]), down_m=float(-h[i]),
            x_m=x, y_m=y, h_m=float(h[i]),
            phi_rad=math.radians(1.5) * math.sin(0.5 * t[i]), theta_rad=math.radians(3.0), psi_rad=course,
            u_mps=SHIP_SPEED_MPS, airspeed_mps=SHIP_SPEED_MPS, groundspeed_mps=SHIP_SPEED_MPS,
            col_norm=0.55, ship_north_m=float(ship_n[i]), ship_east_m=float(ship_e[i]),
            ship_down_m=-deck_h, ship_heading_rad=course,
            modes=("position", "position", "altitude", "heading")))
    return frames


def write_demo_run(run_dir: Path | str, kind: str = "runway", duration_s: float = 30.0,
                   rate_hz: float = 20.0) -> Path:
    """A run folder (timeseries.csv by the real Recorder, a minimal summary.json) for replays."""
    import json
    from ..recorder import Recorder
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    info = demo_info(kind, run_dir)
    recorder = Recorder(rate_hz=None)
    recorder.open(info)
    for frame in demo_frames(kind, duration_s, rate_hz):
        recorder.write(frame)
    recorder.close()
    scene = {"runway": "depart-abort", "ship": "ddg-stationkeeping"}.get(kind, "")
    (run_dir / "summary.json").write_text(json.dumps({"scene": scene, "vehicle": info.vehicle_name,
                                                      "pilot": info.pilot_name, "outcome": "completed"}))
    return run_dir
