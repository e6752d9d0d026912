"""Pilot controller (seed section V.B, Figs. 10-12): nested loops per axis.

Per axis, innermost first: neuromuscular lag on the control output; a rate loop (PI on the rate
error: the integrator supplies trim, the seed's "integrator in the pitch command loop"); an
attitude loop whose gain is its crossover frequency; an attitude (command) limiter; and, selected by
the segment's mode, outer velocity and position loops whose gains are their crossovers too.

Sign conventions (controls as in vehicle/fcs.py): + lon = aft stick = nose up; + lat = right stick
= roll right; + col = up; + ped = nose right. Attitudes: + theta nose up, + phi right wing down,
heading relative to the task x axis, + clockwise seen from above. Task axes: x along the
runway/course, y right, h up. To go forward (+u) the pilot pitches nose down, to go right (+v) he
rolls right: theta_cmd = theta_hover - (K_u/g)(u_cmd - u), phi_cmd = phi_hover + (K_v/g)(v_cmd - v),
which makes K_u, K_v the velocity-loop crossovers (u' ~ -g theta).
"""

from __future__ import annotations

import math

from ..units import wrap_pi
from ..vehicle.fcs import CONTROL_LIMITS
from .params import PilotParams

G = 9.80665


def _clamp(x: float, lim: float) -> float:
    return lim if x > lim else -lim if x < -lim else x


def position_law(error_m: float, crossover: float, v_limit: float, brake_mps2: float) -> float:
    """Velocity command for a position error: linear (gain = crossover), limited, and never faster
    than a speed the pilot can stop from at the braking deceleration."""
    v = crossover * error_m
    if brake_mps2 > 0:
        vb = math.sqrt(2 * brake_mps2 * abs(error_m))
        if abs(v) > vb:
            v = math.copysign(vb, v)
    return _clamp(v, v_limit)


class PilotController:
    """Ports: in = Cues, Commands; out = controls (lon, lat, col, ped) in norm units."""

    def __init__(self, params: PilotParams):
        self.p = params
        self.integ = [0.0, 0.0, 0.0, 0.0]
        self.nm = [0.0, 0.0, 0.0, 0.0]          # neuromuscular output
        self.nm_rate = [0.0, 0.0, 0.0, 0.0]     # its derivative (second order)
        self.theta_hover = 0.0
        self.phi_hover = 0.0
        self.attitude_cmd = (0.0, 0.0)          # theta, phi commands of the last step (rad)
        lo, la, ve, di = params.longitudinal, params.lateral, params.vertical, params.directional
        self._gains = (lo.rate_gain_norm_per_radps, la.rate_gain_norm_per_radps,
                       ve.rate_gain_norm_per_mps, di.rate_gain_norm_per_radps)
        self._kis = (lo.integrator_per_s, la.integrator_per_s, ve.integrator_per_s, di.integrator_per_s)

    def reset(self, controls, theta_hover: float, phi_hover: float) -> None:
        """Start in trim: integrators and neuromuscular states hold `controls`."""
        self.integ = list(controls)
        self.nm = list(controls)
        self.nm_rate = [0.0] * 4
        self.theta_hover, self.phi_hover = theta_hover, phi_hover

    def step(self, cues, commands, dt: float) -> list[float]:
        p = self.p
        lo, la, ve, di = p.longitudinal, p.lateral, p.vertical, p.directional
        modes, vals = commands.modes, commands.values
        # --- horizontal outer loops, in task axes, then into the heading frame
        vx, vy = cues.vx_mps, cues.vy_mps
        if modes[0] == "x_position":
            vxc = position_law(vals[0] - cues.x_m, lo.position_crossover_radps,
                               lo.velocity_limit_mps, lo.braking_decel_mps2)
        elif modes[0] == "x_velocity":
            vxc = vals[0]
        else:
            vxc = vx
        if modes[1] == "y_position":
            vyc = position_law(vals[1] - cues.y_m, la.position_crossover_radps,
                               la.velocity_limit_mps, la.braking_decel_mps2)
        elif modes[1] == "y_velocity":
            vyc = vals[1]
        else:
            vyc = vy
        ch, sh = math.cos(cues.heading_rad), math.sin(cues.heading_rad)
        eu = ch * (vxc - vx) + sh * (vyc - vy)
        ev = -sh * (vxc - vx) + ch * (vyc - vy)
        if modes[0] == "pitch_attitude":
            theta_c = vals[0]
        else:
            theta_c = self.theta_hover - lo.velocity_crossover_radps / G * eu
        if modes[1] == "roll_attitude":
            phi_c = vals[1]
        else:
            phi_c = self.phi_hover + la.velocity_crossover_radps / G * ev
        theta_c = _clamp(theta_c, lo.attitude_limit_rad)
        phi_c = _clamp(phi_c, la.attitude_limit_rad)
        self.attitude_cmd = (theta_c, phi_c)
        # --- attitude -> rate command -> PI rate loop
        qc = _clamp(lo.attitude_crossover_radps * (theta_c - cues.theta_rad), lo.rate_limit_radps)
        pc = _clamp(la.attitude_crossover_radps * (phi_c - cues.phi_rad), la.rate_limit_radps)
        e_lon = qc - cues.q_radps
        e_lat = pc - cues.p_radps
        # --- vertical
        if modes[2] == "altitude":
            hdc = _clamp(ve.altitude_crossover_radps * (vals[2] - cues.altitude_m), ve.climb_limit_mps)
        else:
            hdc = vals[2]
        e_col = hdc - cues.climb_mps
        # --- directional
        if modes[3] == "heading":
            rc = _clamp(di.heading_crossover_radps * wrap_pi(vals[3] - cues.heading_rad),
                        di.yaw_rate_limit_radps)
        else:
            rc = vals[3]
        e_ped = rc - cues.r_radps
        gains, kis = self._gains, self._kis
        errors = (e_lon, e_lat, e_col, e_ped)
        demand = []
        for i in range(4):
            k, e = gains[i], errors[i]
            lo_lim, hi_lim = CONTROL_LIMITS[i]
            d = self.integ[i] + k * e
            # integrate unless pushing further into a saturated control (anti-windup)
            if not ((d >= hi_lim and e > 0) or (d <= lo_lim and e < 0)):
                self.integ[i] += k * kis[i] * e * dt
                self.integ[i] = min(max(self.integ[i], lo_lim), hi_lim)
            demand.append(min(max(self.integ[i] + k * e, lo_lim), hi_lim))
        return self._neuromuscular(demand, dt)

    def _neuromuscular(self, demand, dt: float) -> list[float]:
        p = self.p
        if p.nm_order == 1:
            a = 1.0 - math.exp(-dt / p.nm_time_constant_s) if p.nm_time_constant_s > 0 else 1.0
            for i in range(4):
                self.nm[i] += (demand[i] - self.nm[i]) * a
        else:
            wn, z = p.nm_frequency_radps, p.nm_damping
            for i in range(4):   # semi-implicit Euler of y'' = wn^2 (d - y) - 2 z wn y'
                acc = wn * wn * (demand[i] - self.nm[i]) - 2 * z * wn * self.nm_rate[i]
                self.nm_rate[i] += acc * dt
                self.nm[i] += self.nm_rate[i] * dt
        return list(self.nm)
