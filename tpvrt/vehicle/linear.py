"""Linear force-and-moment model: trim forces plus derivative terms (seed section VI).

Forces and moments are the trim values plus dimensional derivatives times the perturbations of
air-relative body velocity, body rates and actuator positions from the trim point. Gravity and the
kinematic terms stay with the nonlinear EOM. The derivatives are mass- and inertia-normalised
(accelerations per unit perturbation, as published); this model multiplies back by mass and the
inertia matrix so that the EOM sees forces and moments.

Data (the `[model]` table of a vehicle file):
  length_unit      "m" or "ft": the unit of the published velocities and linear accelerations
  trim_u/v/w_<unit>ps, trim_theta_deg, trim_phi_deg   the trim point
  trim_actuators   actuator positions at trim, in FCS actuator units (same order as `controls`)
  controls         actuator names of the control-derivative columns (must match the FCS)
  [model.stability] rows pdot qdot rdot udot vdot wdot over columns p q r u v w
  [model.control]   the same rows over the `controls` columns, per actuator unit
"""

from __future__ import annotations

import math
from pathlib import Path

from ..config import Table
from ..units import FT_M
from .base import AirData, MassProperties, register_model
from .state import air_relative_body_velocity

ROWS = ("pdot", "qdot", "rdot", "udot", "vdot", "wdot")
STATE_COLS = ("p", "q", "r", "u", "v", "w")
G = 9.80665


class LinearForceModel:
    """Ports: in = state, actuators (FCS units), air; out = body forces/moments, gravity excluded."""

    def __init__(self, mass: MassProperties, a_rows, b_rows, controls, trim_uvw_mps, trim_theta_rad,
                 trim_phi_rad, trim_actuators, constants: dict[str, float] | None = None):
        self.mass = mass
        self.a = [list(r) for r in a_rows]      # 6x6 SI: rows pdot..wdot, cols p q r u v w
        self.b = [list(r) for r in b_rows]      # 6xnc SI per actuator unit
        self.actuator_names = tuple(controls)
        self.trim_uvw = tuple(trim_uvw_mps)
        self.trim_theta_rad, self.trim_phi_rad = trim_theta_rad, trim_phi_rad
        self.trim_actuators = tuple(trim_actuators)
        self.constants = constants or {}
        # trim force per unit mass balances gravity at the trim attitude
        st, ct = math.sin(trim_theta_rad), math.cos(trim_theta_rad)
        sp, cp = math.sin(trim_phi_rad), math.cos(trim_phi_rad)
        self.trim_acc = (G * st, -G * ct * sp, -G * ct * cp)
        self._rows = [(tuple(ra), tuple(rb)) for ra, rb in zip(self.a, self.b)]
        self._nc = len(self.actuator_names)
        self._mi = (mass.mass_kg, mass.ixx_kgm2, mass.iyy_kgm2, mass.izz_kgm2, mass.ixz_kgm2)

    def forces_moments(self, s, act, air: AirData):
        u, v, w = air_relative_body_velocity(s, air.wind_ned_mps)
        p, q, r = s[10], s[11], s[12]
        du, dv, dw = u - self.trim_uvw[0], v - self.trim_uvw[1], w - self.trim_uvw[2]
        ta = self.trim_acc
        if self._nc == 4:   # unrolled for the usual four actuators: this is the hot path
            t0, t1, t2, t3 = self.trim_actuators
            d0, d1, d2, d3 = act[0] - t0, act[1] - t1, act[2] - t2, act[3] - t3
            acc = [a0 * p + a1 * q + a2 * r + a3 * du + a4 * dv + a5 * dw
                   + b0 * d0 + b1 * d1 + b2 * d2 + b3 * d3
                   for (a0, a1, a2, a3, a4, a5), (b0, b1, b2, b3) in self._rows]
        else:
            x = (p, q, r, du, dv, dw)
            d = [a - t for a, t in zip(act, self.trim_actuators)]
            acc = [sum(ai * xi for ai, xi in zip(ra, x)) + sum(bi * di for bi, di in zip(rb, d))
                   for ra, rb in self._rows]
        m, ixx, iyy, izz, ixz = self._mi
        dp, dq, dr = acc[0], acc[1], acc[2]
        return (m * (ta[0] + acc[3]), m * (ta[1] + acc[4]), m * (ta[2] + acc[5]),
                ixx * dp - ixz * dr, iyy * dq, izz * dr - ixz * dp)

    def extra_outputs(self, s, act, air) -> dict[str, float]:
        return dict(self.constants)


@register_model("linear")
def linear_from_table(t: Table, mass: MassProperties, file: Path) -> LinearForceModel:
    unit = t.str("length_unit", "m", choices=("m", "ft"))
    lf = FT_M if unit == "ft" else 1.0
    vkind = "speed"
    trim_uvw = [t.quantity(f"trim_{c}", vkind, 0.0) for c in ("u", "v", "w")]
    theta0 = t.quantity("trim_theta", "angle", 0.0)
    phi0 = t.quantity("trim_phi", "angle", 0.0)
    controls = t.strings("controls", required=True)
    trim_act = t.floats("trim_actuators", len(controls), required=True)
    st = t.table("stability", required=True)
    ct = t.table("control", required=True)
    a_rows, b_rows = [], []
    for row in ROWS:
        ra = st.floats(row, 6, required=True)
        rb = ct.floats(row, len(controls), required=True)
        if row in ("pdot", "qdot", "rdot"):   # angular accelerations: per length in u,v,w columns
            ra = ra[:3] + [x / lf for x in ra[3:]]
        else:                                  # linear accelerations: length in rows
            ra = [x * lf for x in ra[:3]] + ra[3:]
            rb = [x * lf for x in rb]
        a_rows.append(ra)
        b_rows.append(rb)
    st.done()
    ct.done()
    consts_t = t.table("outputs")
    consts = {}
    if consts_t is not None:
        for k in list(consts_t.data):
            consts[k] = consts_t.float(k)
        consts_t.done()
    t.done()
    return LinearForceModel(mass, a_rows, b_rows, controls, trim_uvw, theta0, phi0, trim_act, consts)
