"""Trim: controls and attitude for steady flight at given earth-axis velocities.

Unknowns: the four pilot controls and pitch/roll attitude; residuals: the six body accelerations
(linear and angular). Solved with scipy's least_squares; a trim whose residual is not small is
reported as not converged, never passed off as a trim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from .fcs import CONTROL_LIMITS
from .state import dcm_body_to_ned, make_state


@dataclass
class TrimResult:
    state: list[float]
    controls: list[float]         # lon, lat, col, ped (norm)
    theta_rad: float
    phi_rad: float
    residual: float               # max |acceleration| left, m/s^2 or rad/s^2
    converged: bool
    message: str


def trim(vehicle, forward_mps: float = 0.0, sideward_mps: float = 0.0, climb_mps: float = 0.0,
         h_m: float = 10.0, psi_rad: float = 0.0, tol: float = 1e-3) -> TrimResult:
    """Trim `vehicle` in straight flight: velocity (forward, sideward, climb) in the heading frame."""
    c, s = math.cos(psi_rad), math.sin(psi_rad)
    vn = c * forward_mps - s * sideward_mps
    ve = s * forward_mps + c * sideward_mps
    vd = -climb_mps
    lo = [a for a, _ in CONTROL_LIMITS] + [-math.pi / 3, -math.pi / 3]
    hi = [b for _, b in CONTROL_LIMITS] + [math.pi / 3, math.pi / 3]

    def build(x):
        lon, lat, col, ped, theta, phi = x
        st = make_state(h_m=h_m, phi_rad=phi, theta_rad=theta, psi_rad=psi_rad)
        # earth velocity into body axes
        rm = dcm_body_to_ned(*st[6:10])
        st[3] = rm[0][0] * vn + rm[1][0] * ve + rm[2][0] * vd
        st[4] = rm[0][1] * vn + rm[1][1] * ve + rm[2][1] * vd
        st[5] = rm[0][2] * vn + rm[1][2] * ve + rm[2][2] * vd
        return st, [float(lon), float(lat), float(col), float(ped)]

    def resid(x):
        st, ctrl = build(x)
        d = vehicle.derivative(st, ctrl)
        return np.array(d[3:6] + d[10:13])

    x0 = np.array([0.0, 0.0, 0.5, 0.0, 0.0, 0.0])
    lin = getattr(vehicle.model, "trim_actuators", None)
    if lin is not None:
        x0[:4] = np.clip(vehicle.fcs.controls_for(lin), lo[:4], hi[:4])
        x0[4], x0[5] = vehicle.model.trim_theta_rad, vehicle.model.trim_phi_rad
    sol = least_squares(resid, x0, bounds=(lo, hi), xtol=1e-12, ftol=1e-12, gtol=1e-12)
    st, ctrl = build(sol.x)
    r = float(np.max(np.abs(resid(sol.x))))
    return TrimResult(st, ctrl, float(sol.x[4]), float(sol.x[5]), r, bool(r < tol),
                      "converged" if r < tol else f"not converged: residual {r:.3g}")
