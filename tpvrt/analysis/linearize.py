"""Numerical linearization about a trim point: state-space A, B, dimensional derivatives, modes.

Two linearizations, both by central differences of the vehicle's own equations:
- `linearize`: the full rigid-body small-perturbation system x' = A x + B u with named states
  u v w (m/s), p q r (rad/s), phi theta psi (rad) and the pilot controls (norm), gravity and
  kinematics included (what the eigenvalues, time and frequency responses use);
- `aero_derivatives`: the force-and-moment model's own derivatives (gravity and kinematics
  excluded), mass- and inertia-normalised, per actuator unit: exactly what the linear model kind
  (tpvrt/vehicle/linear.py) takes, so the linear twin rebuilds the same A with the nonlinear EOM.

Step sizes (STEP): 0.05 m/s, 0.005 rad/s, 0.005 rad, 0.005 of control travel (0.06 deg of cyclic)
and the matching 0.005-0.1 actuator units. Central differences err by O(h^2 f''') (nonlinearity)
plus O(eps |f| / h) round-off; the model is a smooth pure function to ~1e-12 (its iterations run to
convergence), so round-off is ~1e-10 at these steps while h is small enough that the truncation
error stays well under 0.1 % for the A109 (tests halve the steps and compare). The steps are kept
finite on purpose: the tails' stall law and |u| u drags have kinks, and a derivative averaged over a
few cm/s is the one a linear model flown with finite perturbations should have.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..vehicle.fcs import CONTROL_LIMITS, CONTROL_NAMES
from ..vehicle.state import make_state

STATE_NAMES = ("u_mps", "v_mps", "w_mps", "p_radps", "q_radps", "r_radps", "phi_rad", "theta_rad", "psi_rad")
STATE_UNITS = ("m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s", "rad", "rad", "rad")
STEP = (0.05, 0.05, 0.05, 0.005, 0.005, 0.005, 0.005, 0.005, 0.005)
CONTROL_STEP = 0.005
CONTROL_UNITS = ("norm",) * 4
# linear.py's layout: rows pdot..wdot, columns p q r u v w
AERO_ROWS = ("pdot", "qdot", "rdot", "udot", "vdot", "wdot")
AERO_COLS = ("p", "q", "r", "u", "v", "w")
_FORCE_LETTER = {"u": "X", "v": "Y", "w": "Z", "p": "L", "q": "M", "r": "N"}
_LON = (0, 2, 4, 7)      # u w q theta
_LAT = (1, 3, 5, 6, 8)   # v p r phi psi


@dataclass
class Mode:
    eigenvalue: complex
    name: str
    wn_radps: float
    zeta: float
    time_constant_s: float | None     # real modes: -1/lambda (negative = divergence time)
    period_s: float | None            # oscillatory modes
    dominant: list[str] = field(default_factory=list)

    def as_dict(self) -> dict:
        return {"real": self.eigenvalue.real, "imag": self.eigenvalue.imag, "name": self.name,
                "wn_radps": self.wn_radps, "zeta": self.zeta, "time_constant_s": self.time_constant_s,
                "period_s": self.period_s, "dominant": self.dominant}


@dataclass
class LinearSystem:
    """x' = A x + B u about a trim; x = STATE_NAMES perturbations, u = pilot-control perturbations."""
    a: np.ndarray
    b: np.ndarray
    state_names: tuple[str, ...]
    control_names: tuple[str, ...]
    trim: object
    forward_mps: float = 0.0

    def modes(self) -> list[Mode]:
        return classify_modes(self.a, self.state_names)

    def derivative_table(self) -> dict[str, dict]:
        """Dimensional derivatives by name (Xu, Mq, Lp, Z_col_norm, ...) with units."""
        out = {}
        for i, row in enumerate(self.state_names[:6]):
            letter = _FORCE_LETTER[row[0]]
            runit = STATE_UNITS[i] + "/s"
            for j, col in enumerate(self.state_names):
                out[f"{letter}{col.split('_')[0]}"] = {"value": float(self.a[i, j]),
                                                        "unit": f"({runit})/({STATE_UNITS[j]})"}
            for j, col in enumerate(self.control_names):
                out[f"{letter}_{col}"] = {"value": float(self.b[i, j]), "unit": f"({runit})/norm"}
        return out

    def as_dict(self) -> dict:
        return {"states": list(self.state_names), "state_units": list(STATE_UNITS),
                "controls": list(self.control_names), "A": self.a.tolist(), "B": self.b.tolist(),
                "eigenvalues": [m.as_dict() for m in self.modes()],
                "derivatives": self.derivative_table()}


def _state_from(x, h_m: float) -> list[float]:
    u, v, w, p, q, r, phi, theta, psi = (float(a) for a in x)
    return make_state(h_m=h_m, u_mps=u, v_mps=v, w_mps=w, phi_rad=phi, theta_rad=theta, psi_rad=psi,
                      p_radps=p, q_radps=q, r_radps=r)


def euler_derivative(vehicle, x, controls, h_m: float) -> np.ndarray:
    """d/dt of (u v w p q r phi theta psi) from the vehicle's own 13-state derivative."""
    d = vehicle.derivative(_state_from(x, h_m), list(controls))
    p, q, r, phi, theta = x[3], x[4], x[5], x[6], x[7]
    sf, cf, ct = math.sin(phi), math.cos(phi), math.cos(theta)
    return np.array([d[3], d[4], d[5], d[10], d[11], d[12],
                     p + (q * sf + r * cf) * math.tan(theta), q * cf - r * sf, (q * sf + r * cf) / ct])


def trim_vector(tr) -> np.ndarray:
    """The trim as an Euler-angle state vector (STATE_NAMES order)."""
    from ..vehicle.state import euler_from_quat
    phi, theta, psi = euler_from_quat(*tr.state[6:10])
    s = tr.state
    return np.array([s[3], s[4], s[5], s[10], s[11], s[12], phi, theta, psi])


def _central(f, x0, steps, lo=None, hi=None) -> np.ndarray:
    cols = []
    for j, h in enumerate(steps):
        xp, xm = x0.copy(), x0.copy()
        hp = hm = h
        if hi is not None and x0[j] + h > hi[j]:
            hp = 0.0
        if lo is not None and x0[j] - h < lo[j]:
            hm = 0.0
        xp[j] += hp
        xm[j] -= hm
        cols.append((f(xp) - f(xm)) / (hp + hm))
    return np.array(cols).T


def linearize(vehicle, tr, scale: float = 1.0) -> LinearSystem:
    """A and B of the vehicle about trim `tr` (a TrimResult), steps STEP * scale."""
    h_m = -tr.state[2]
    x0 = trim_vector(tr)
    u0 = np.array(tr.controls, dtype=float)
    a = _central(lambda x: euler_derivative(vehicle, x, u0, h_m), x0, np.array(STEP) * scale)
    lo = np.array([c[0] for c in CONTROL_LIMITS])
    hi = np.array([c[1] for c in CONTROL_LIMITS])
    b = _central(lambda u: euler_derivative(vehicle, x0, u, h_m), u0, [CONTROL_STEP * scale] * 4, lo, hi)
    fwd = float(math.hypot(tr.state[3], tr.state[5]))
    return LinearSystem(a, b, STATE_NAMES, CONTROL_NAMES, tr, fwd)


@dataclass
class AeroDerivatives:
    """Model derivatives in linear.py's layout (SI, mass/inertia-normalised, per actuator unit)."""
    stability: list[list[float]]      # rows AERO_ROWS, cols AERO_COLS
    control: list[list[float]]        # rows AERO_ROWS, cols actuator_names
    actuator_names: tuple[str, ...]
    trim_actuators: list[float]
    trim_uvw_mps: tuple[float, float, float]
    trim_theta_rad: float
    trim_phi_rad: float


def _normalised_loads(vehicle, s, act) -> np.ndarray:
    """Model (not ground) loads as accelerations: (pdot qdot rdot) = I^-1 M, (udot..) = F / m."""
    fx, fy, fz, l, m, n = vehicle.model.forces_moments(s, act, vehicle.air)
    body = vehicle.body
    return np.array([body.ia * l + body.ib * n, body.inv_iyy * m, body.ib * l + body.ic * n,
                     fx * body.inv_mass, fy * body.inv_mass, fz * body.inv_mass])


def aero_derivatives(vehicle, tr, scale: float = 1.0) -> AeroDerivatives:
    """The force-and-moment model's derivatives at trim (state perturbed, attitude held)."""
    if any(tr.state[10:13]):
        raise ValueError("aero derivatives for a linear twin need a trim without body rates (no turn)")
    s0 = list(tr.state)
    act0 = np.array(vehicle.fcs.command(tr.controls), dtype=float)
    idx = {"p": 10, "q": 11, "r": 12, "u": 3, "v": 4, "w": 5}
    steps = {"p": STEP[3], "q": STEP[4], "r": STEP[5], "u": STEP[0], "v": STEP[1], "w": STEP[2]}

    def f_state(x):
        s = list(s0)
        for c, val in zip(AERO_COLS, x):
            s[idx[c]] = float(val)
        return _normalised_loads(vehicle, s, list(act0))

    x0 = np.array([s0[idx[c]] for c in AERO_COLS])
    a = _central(f_state, x0, [steps[c] * scale for c in AERO_COLS])
    acts = vehicle.fcs.actuators
    lo = np.array([ac.minimum for ac in acts])
    hi = np.array([ac.maximum for ac in acts])
    # actuator steps: 0.005 of each actuator's travel
    da = (hi - lo) * CONTROL_STEP * scale
    b = _central(lambda act: _normalised_loads(vehicle, s0, list(act)), act0, da, lo, hi)
    from ..vehicle.state import euler_from_quat
    phi, theta, _ = euler_from_quat(*s0[6:10])
    return AeroDerivatives(a.tolist(), b.tolist(), tuple(vehicle.fcs.names), act0.tolist(),
                           (s0[3], s0[4], s0[5]), theta, phi)


# -- modes -------------------------------------------------------------------------------------

def _scaled(vec: np.ndarray, lam: complex) -> np.ndarray:
    """Eigenvector magnitudes on comparable scales: 5 m/s ~ 0.1 rad ~ 0.1 rad/s; heading weighs
    10x less (it integrates r and would otherwise dominate every slow lateral mode)."""
    scale = np.array([1 / 5.0] * 3 + [1 / 0.1] * 3 + [1 / 0.1] * 2 + [1.0])
    mag = np.abs(vec) * scale
    return mag / (np.linalg.norm(mag) or 1.0)


def classify_modes(a: np.ndarray, names=STATE_NAMES) -> list[Mode]:
    """Eigenvalues of A with a mode name where the eigenvector makes it recognisable."""
    lam, vec = np.linalg.eig(a)
    modes = []
    seen = set()
    order = np.argsort(lam.real)
    for k in order:
        l = complex(lam[k])
        key = (round(l.real, 9), round(abs(l.imag), 9))
        if l.imag < 0 and (key in seen):
            continue
        if l.imag < -1e-9:
            continue          # report each complex pair once (the + imag member)
        seen.add(key)
        mag = _scaled(vec[:, k], l)
        share_lon = float(np.sum(mag[list(_LON)] ** 2))
        share_lat = float(np.sum(mag[list(_LAT)] ** 2))
        dom = [names[i] for i in np.argsort(-mag)[:3] if mag[i] > 0.3]
        wn = abs(l)
        oscill = abs(l.imag) > 1e-6
        zeta = -l.real / wn if wn > 0 else 1.0
        tc = (-1.0 / l.real) if (not oscill and abs(l.real) > 1e-9) else None
        period = (2 * math.pi / abs(l.imag)) if oscill else None
        modes.append(Mode(l, _name(l, mag, share_lon, share_lat, oscill), wn, zeta, tc, period, dom))
    return modes


def _name(l: complex, mag, share_lon: float, share_lat: float, oscill: bool) -> str:
    u, v, w, p, q, r, phi, theta, psi = mag
    if abs(l) < 1e-6:
        return "heading (neutral)" if psi > 0.5 else "neutral"
    group = "lon" if share_lon > 0.7 else "lat" if share_lat > 0.7 else "coupled"
    if not oscill:
        if group == "lon":
            if w >= max(q + theta, u):
                top = (w, "heave subsidence")
            elif q >= theta:
                top = (q, "pitch subsidence")
            else:
                top = (u, "speed/pitch subsidence" if l.real < 0 else "speed/pitch divergence")
        elif group == "lat":
            if abs(l) < 0.2 and phi + psi > p:
                top = (phi, "spiral")
            else:
                top = max((p + phi, "roll subsidence"), (r + psi, "yaw subsidence"), (v, "sideslip subsidence"))
        else:
            top = max((p + phi, "roll subsidence (coupled)"), (q + theta, "pitch subsidence (coupled)"),
                      (w, "heave subsidence (coupled)"), (r + psi, "spiral/yaw (coupled)"),
                      (u + v, "velocity subsidence (coupled)"))
        name = top[1]
        return name + (" (unstable)" if l.real > 0 else "")
    slow = abs(l) < 1.2
    if group == "lon":
        name = "phugoid-like" if slow else "short-period-like"
    elif group == "lat":
        if (r + v) > (p + phi) and not slow:
            name = "Dutch-roll-like"
        elif slow:
            name = "lateral phugoid-like" if (phi + v) > (r + psi) else "Dutch-roll-like (slow)"
        else:
            name = "roll-yaw oscillation"
    else:
        name = "coupled oscillation (phugoid-like)" if slow else "coupled oscillation"
    return name + (" (unstable)" if l.real > 0 else "")
