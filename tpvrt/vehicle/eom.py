"""Rigid-body 6-DOF equations of motion over a flat earth, quaternion attitude, fixed-step RK4.

`derivative` is a pure function: (state, body force without gravity, body moment) -> d(state)/dt.
Gravity acts along NED down. Angular momentum uses the full inertia with the xz product.
"""

from __future__ import annotations

from .base import MassProperties

G_MPS2 = 9.80665


class RigidBody:
    """Mass properties with the inverse inertia precomputed for the hot path."""

    def __init__(self, mp: MassProperties, g_mps2: float = G_MPS2):
        self.mp, self.g = mp, g_mps2
        self.inv_mass = 1.0 / mp.mass_kg
        ixx, izz, ixz = mp.ixx_kgm2, mp.izz_kgm2, mp.ixz_kgm2
        det = ixx * izz - ixz * ixz
        # inverse of [[Ixx,0,-Ixz],[0,Iyy,0],[-Ixz,0,Izz]]
        self.ia, self.ib, self.ic = izz / det, ixz / det, ixx / det
        self.inv_iyy = 1.0 / mp.iyy_kgm2

    def derivative(self, s, fx, fy, fz, l, m, n) -> list[float]:
        _, _, _, u, v, w, q0, q1, q2, q3, p, q, r = s
        mp = self.mp
        g = self.g
        # body->NED rotation
        r11 = q0*q0 + q1*q1 - q2*q2 - q3*q3
        r12 = 2*(q1*q2 - q0*q3)
        r13 = 2*(q1*q3 + q0*q2)
        r21 = 2*(q1*q2 + q0*q3)
        r22 = q0*q0 - q1*q1 + q2*q2 - q3*q3
        r23 = 2*(q2*q3 - q0*q1)
        r31 = 2*(q1*q3 - q0*q2)
        r32 = 2*(q2*q3 + q0*q1)
        r33 = q0*q0 - q1*q1 - q2*q2 + q3*q3
        im = self.inv_mass
        # gravity in body axes = R^T [0, 0, g]
        du = fx * im + g * r31 - (q * w - r * v)
        dv = fy * im + g * r32 - (r * u - p * w)
        dw = fz * im + g * r33 - (p * v - q * u)
        ixx, iyy, izz, ixz = mp.ixx_kgm2, mp.iyy_kgm2, mp.izz_kgm2, mp.ixz_kgm2
        # angular momentum H = I w, with I = [[Ixx,0,-Ixz],[0,Iyy,0],[-Ixz,0,Izz]]
        hx = ixx * p - ixz * r
        hy = iyy * q
        hz = izz * r - ixz * p
        tl = l - (q * hz - r * hy)
        tm = m - (r * hx - p * hz)
        tn = n - (p * hy - q * hx)
        dp = self.ia * tl + self.ib * tn
        dq = self.inv_iyy * tm
        dr = self.ib * tl + self.ic * tn
        return [r11 * u + r12 * v + r13 * w,
                r21 * u + r22 * v + r23 * w,
                r31 * u + r32 * v + r33 * w,
                du, dv, dw,
                0.5 * (-q1 * p - q2 * q - q3 * r),
                0.5 * (q0 * p + q2 * r - q3 * q),
                0.5 * (q0 * q - q1 * r + q3 * p),
                0.5 * (q0 * r + q1 * q - q2 * p),
                dp, dq, dr]


def rk4_step(f, s: list[float], dt: float) -> list[float]:
    """One classical RK4 step of ds/dt = f(s); renormalises the quaternion."""
    h2 = 0.5 * dt
    k1 = f(s)
    k2 = f([a + h2 * b for a, b in zip(s, k1)])
    k3 = f([a + h2 * b for a, b in zip(s, k2)])
    k4 = f([a + dt * b for a, b in zip(s, k3)])
    h = dt / 6.0
    out = [a + h * (b1 + b4 + 2.0 * (b2 + b3)) for a, b1, b2, b3, b4 in zip(s, k1, k2, k3, k4)]
    q0, q1, q2, q3 = out[6], out[7], out[8], out[9]
    norm = (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3) ** -0.5
    out[6], out[7], out[8], out[9] = q0 * norm, q1 * norm, q2 * norm, q3 * norm
    return out
