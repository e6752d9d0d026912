"""What every sink receives: one `Frame` per output tick, plus open/event/close.

A `Frame` is the whole observable picture at one instant, SI and radians, names with units. Sinks
convert to their own units (the FlightGear packet encoder to ft/s and knots, for instance) and
never reach back into the simulation.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

from ..frames import SceneReference


@dataclass(slots=True)
class Frame:
    time_s: float
    segment: str
    segment_index: int
    # position: local NED at the scene reference, and task axes (x along runway/course, y right, h up)
    north_m: float
    east_m: float
    down_m: float
    x_m: float
    y_m: float
    h_m: float
    # attitude (3-2-1 Euler, true heading) and rates
    phi_rad: float
    theta_rad: float
    psi_rad: float
    p_radps: float
    q_radps: float
    r_radps: float
    phidot_radps: float
    thetadot_radps: float
    psidot_radps: float
    # velocities
    u_mps: float
    v_mps: float
    w_mps: float
    vn_mps: float
    ve_mps: float
    vd_mps: float
    airspeed_mps: float
    groundspeed_mps: float
    climb_rate_mps: float
    alpha_rad: float
    beta_rad: float
    # specific force at the pilot station, body axes
    ax_pilot_mps2: float
    ay_pilot_mps2: float
    az_pilot_mps2: float
    # pilot controls (see vehicle/fcs.py) and the active commands: value in SI units of the axis
    # mode (m, m/s, rad, rad/s), modes = (lon, lat, vert, dir) mode names
    lon_norm: float
    lat_norm: float
    col_norm: float
    ped_norm: float
    cmd_lon_si: float
    cmd_lat_si: float
    cmd_vert_si: float
    cmd_dir_si: float
    modes: tuple[str, str, str, str]
    # ground contact and extras
    wow: tuple[bool, ...] = ()
    rotor_rpm: float = 0.0
    # ship (when the scene has one): position in local NED and heading
    ship_north_m: float = 0.0
    ship_east_m: float = 0.0
    ship_down_m: float = 0.0
    ship_heading_rad: float = 0.0
    # who flies each axis: "pilot" (the model) or "manual" (joystick/keyboard)
    authority: tuple[str, str, str, str] = ("pilot", "pilot", "pilot", "pilot")
    extras: dict[str, float] = field(default_factory=dict)

    # who flies each axis as a number (1 manual, 0 pilot model), for plots
    @property
    def manual_lon(self) -> float:
        return 1.0 if self.authority[0] == "manual" else 0.0

    @property
    def manual_lat(self) -> float:
        return 1.0 if self.authority[1] == "manual" else 0.0

    @property
    def manual_col(self) -> float:
        return 1.0 if self.authority[2] == "manual" else 0.0

    @property
    def manual_ped(self) -> float:
        return 1.0 if self.authority[3] == "manual" else 0.0


@dataclass
class RunInfo:
    """Handed to every sink at open: what is being flown and where."""
    scene_name: str
    scene_kind: str                  # "runway" | "ship" | "open"
    reference: SceneReference
    vehicle_name: str
    pilot_name: str
    out_dir: Any                     # pathlib.Path of the run folder, or None
    scene: Any = None                # the loaded Scene (task/scene.py), for geometry
    vehicle: Any = None              # the loaded Vehicle, for geometry (contact points, pilot station)
    physics_rate_hz: float = 100.0


class Sink(Protocol):
    name: str
    rate_hz: float | None            # None: every physics frame

    def open(self, info: RunInfo) -> None: ...
    def write(self, frame: Frame) -> None: ...
    def event(self, time_s: float, text: str) -> None: ...
    def close(self) -> dict[str, Any]:
        """Stop cleanly (also after Ctrl-C) and return figures for summary.json."""
        ...
