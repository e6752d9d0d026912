"""Cue generator (seed section IV.B): vehicle state + scene -> the cues the pilot perceives.

Cues are the actual states, task-axis (runway or ship-course) positions and velocities
(ship-relative on a ship), range / perceived range / tau / glideslope / lineup to the scene's
target point, control activity, ground contact, and the active commands' errors. Any cue can
carry Gaussian or band-limited noise (a degraded visual environment), seeded for repeatability:
`generate` gives the true cues, `perceive` what the pilot sees.
"""

from __future__ import annotations

import copy
import math
import random
from dataclasses import dataclass

from ..units import wrap_pi
from ..vehicle.state import euler_from_quat
from .scene import Scene
from .ship import ShipState, ship_state
from .vocabulary import CUES

ACTIVITY_TIME_CONSTANT_S = 1.0


@dataclass(slots=True)
class Cues:
    time_s: float = 0.0
    elapsed_s: float = 0.0
    x_m: float = 0.0
    y_m: float = 0.0
    h_m: float = 0.0
    altitude_m: float = 0.0
    vx_mps: float = 0.0
    vy_mps: float = 0.0
    climb_mps: float = 0.0
    u_head_mps: float = 0.0        # velocity in the heading frame (forward, right), task-relative
    v_head_mps: float = 0.0
    phi_rad: float = 0.0
    theta_rad: float = 0.0
    psi_rad: float = 0.0           # true heading
    heading_rad: float = 0.0       # heading relative to the task x axis
    p_radps: float = 0.0
    q_radps: float = 0.0
    r_radps: float = 0.0
    airspeed_mps: float = 0.0
    groundspeed_mps: float = 0.0
    control_activity_norm_per_s: float = 0.0
    position_error_m: float = 0.0
    heading_error_rad: float = 0.0
    altitude_error_m: float = 0.0
    range_m: float = 0.0
    perceived_range_m: float = 0.0
    range_rate_mps: float = 0.0
    tau_s: float = math.inf
    glideslope_rad: float = 0.0
    lineup_rad: float = 0.0
    flight_path_rad: float = 0.0
    wow_count: float = 0.0
    on_ground: float = 0.0
    at_rest: float = 0.0


class CueGenerator:
    """Ports: in = vehicle (state, contact, pilot station), controls, commands, time; out = Cues."""

    def __init__(self, scene: Scene, vehicle, seed: int = 0):
        self.scene = scene
        self.vehicle = vehicle
        self.rng = random.Random(seed)
        self.z_low_m = vehicle.ground.lowest_point_m()
        self._last_controls = None
        self._activity_sq = 0.0
        self._noise_state = {name: (0.0, 0.0) for name in scene.cue_noise}
        self.ship: ShipState | None = None
        self.course_rad = scene.reference.heading_rad

    def ship_at(self, time_s: float) -> ShipState | None:
        if self.scene.ship is None:
            return None
        return ship_state(self.scene.ship, self.course_rad, time_s)

    def update_activity(self, controls, dt: float) -> None:
        """Control activity: first-order filtered sum of squared control rates, its square root."""
        if self._last_controls is not None and dt > 0:
            s = 0.0
            for a, b in zip(controls, self._last_controls):
                rate = (a - b) / dt
                s += rate * rate
            self._activity_sq += (s - self._activity_sq) * min(1.0, dt / ACTIVITY_TIME_CONSTANT_S)
        self._last_controls = tuple(controls)

    def generate(self, time_s: float, elapsed_s: float, commands, dt: float) -> Cues:
        v = self.vehicle
        s = v.state
        c = Cues(time_s=time_s, elapsed_s=elapsed_s)
        phi, theta, psi = euler_from_quat(s[6], s[7], s[8], s[9])
        q0, q1, q2, q3 = s[6], s[7], s[8], s[9]
        u, vv, w = s[3], s[4], s[5]
        vn = (q0*q0 + q1*q1 - q2*q2 - q3*q3) * u + 2*(q1*q2 - q0*q3) * vv + 2*(q1*q3 + q0*q2) * w
        ve = 2*(q1*q2 + q0*q3) * u + (q0*q0 - q1*q1 + q2*q2 - q3*q3) * vv + 2*(q2*q3 - q0*q1) * w
        vd = 2*(q1*q3 - q0*q2) * u + 2*(q2*q3 + q0*q1) * vv + (q0*q0 - q1*q1 - q2*q2 + q3*q3) * w
        # task axes: runway from the reference point, or the ship's landing spot and course
        ship = self.ship = self.ship_at(time_s)
        dn, de, dd = s[0], s[1], s[2] - v.ground_down_m
        rvn, rve, rvd = vn, ve, vd
        course = self.course_rad
        if ship is not None:
            dn, de, dd = s[0] - ship.north_m, s[1] - ship.east_m, s[2] - ship.down_m
            rvn, rve, rvd = vn - ship.vn_mps, ve - ship.ve_mps, vd - ship.vd_mps
        cc, sc = math.cos(course), math.sin(course)
        c.x_m, c.y_m, c.h_m = cc * dn + sc * de, -sc * dn + cc * de, -dd
        c.vx_mps, c.vy_mps, c.climb_mps = cc * rvn + sc * rve, -sc * rvn + cc * rve, -rvd
        c.altitude_m = c.h_m - self.z_low_m
        c.phi_rad, c.theta_rad, c.psi_rad = phi, theta, psi
        c.heading_rad = wrap_pi(psi - course)
        ch, sh = math.cos(c.heading_rad), math.sin(c.heading_rad)
        c.u_head_mps = ch * c.vx_mps + sh * c.vy_mps
        c.v_head_mps = -sh * c.vx_mps + ch * c.vy_mps
        c.p_radps, c.q_radps, c.r_radps = s[10], s[11], s[12]
        wn, we, wd = v.air.wind_ned_mps
        c.airspeed_mps = math.sqrt((vn - wn) ** 2 + (ve - we) ** 2 + (vd - wd) ** 2)
        c.groundspeed_mps = math.hypot(c.vx_mps, c.vy_mps)
        c.flight_path_rad = math.atan2(c.climb_mps, c.groundspeed_mps) if c.groundspeed_mps > 0.1 else 0.0
        c.control_activity_norm_per_s = math.sqrt(self._activity_sq)
        # the pilot's eye (cockpit) in task axes, and the target point
        px, py, pz = v.pilot_station_m
        ex = dn + (q0*q0 + q1*q1 - q2*q2 - q3*q3) * px + 2*(q1*q2 - q0*q3) * py + 2*(q1*q3 + q0*q2) * pz
        ey = de + 2*(q1*q2 + q0*q3) * px + (q0*q0 - q1*q1 + q2*q2 - q3*q3) * py + 2*(q2*q3 - q0*q1) * pz
        ez = dd + 2*(q1*q3 - q0*q2) * px + 2*(q2*q3 + q0*q1) * py + (q0*q0 - q1*q1 - q2*q2 + q3*q3) * pz
        eye_x, eye_y, eye_h = cc * ex + sc * ey, -sc * ex + cc * ey, -ez
        tx, ty, th = self.scene.target_m
        rx, ry = tx - eye_x, ty - eye_y
        c.range_m = math.hypot(rx, ry)
        c.perceived_range_m = math.sqrt(rx * rx + ry * ry + (eye_h - th) ** 2)
        if c.range_m > 1e-6:
            c.range_rate_mps = -(rx * c.vx_mps + ry * c.vy_mps) / c.range_m
        c.tau_s = c.range_m / -c.range_rate_mps if c.range_rate_mps < -1e-6 else math.inf
        c.glideslope_rad = math.atan2(eye_h - th, c.range_m)
        c.lineup_rad = math.atan2(eye_y - ty, tx - eye_x) if c.range_m > 1e-6 else 0.0
        wow = v.contact.wow
        c.wow_count = float(sum(wow))
        c.on_ground = 1.0 if c.wow_count else 0.0
        c.at_rest = 1.0 if c.on_ground and c.groundspeed_mps < 0.1 else 0.0
        if commands is not None:
            self._command_errors(c, commands)
        return c

    def perceive(self, c: Cues, commands, dt: float) -> Cues:
        """The cues as the pilot perceives them: `c` itself without cue noise, else a noisy copy
        (the true cues stay true for the record, the standards and the crash checks)."""
        if not self._noise_state:
            return c
        seen = copy.copy(c)
        self._add_noise(seen, dt)
        if commands is not None:
            self._command_errors(seen, commands)
        return seen

    @staticmethod
    def _command_errors(c: Cues, commands) -> None:
        modes, values = commands.modes, commands.values
        ex = values[0] - c.x_m if modes[0] == "x_position" else 0.0
        ey = values[1] - c.y_m if modes[1] == "y_position" else 0.0
        c.position_error_m = math.hypot(ex, ey)
        c.altitude_error_m = abs(values[2] - c.altitude_m) if modes[2] == "altitude" else 0.0
        c.heading_error_rad = abs(wrap_pi(values[3] - c.heading_rad)) if modes[3] == "heading" else 0.0

    def _add_noise(self, c: Cues, dt: float) -> None:
        """White noise, or band-limited: white noise through two first-order low-pass stages at
        `bandwidth_hz` (a second-order roll-off, so the noise has no jagged rate content), scaled
        so that its standard deviation is `std`."""
        for name, spec in self.scene.cue_noise.items():
            attr = CUES[name][1]
            n = self.rng.gauss(0.0, 1.0)
            if spec.bandwidth_hz is None:
                value = spec.std * n
            else:
                a = math.exp(-2 * math.pi * spec.bandwidth_hz * dt)
                # stage 1 is a Gauss-Markov process of std s1; stage 2 a unity-gain lag of it, whose
                # variance is s1^2 (1 + a^2) / (1 + a)^2: choose s1 so that stage 2 has std `std`
                s1 = spec.std * (1 + a) / math.sqrt(1 + a * a)
                y1, y2 = self._noise_state[name]
                y1 = a * y1 + math.sqrt(1 - a * a) * s1 * n
                y2 = a * y2 + (1 - a) * y1
                self._noise_state[name] = (y1, y2)
                value = y2
            setattr(c, attr, getattr(c, attr) + value)
