"""Time and frequency responses about a trim: control steps/doublets flown through Vehicle.step
(the nonlinear model and its linear twin alike), Bode data and factored transfer functions.

Primary axes (pilot control -> on-axis response):
  pitch: lon_norm -> q_radps (and theta_rad)     roll: lat_norm -> p_radps (and phi_rad)
  heave: col_norm -> w_mps (down +)              yaw:  ped_norm -> r_radps
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy import signal

from ..vehicle.fcs import CONTROL_NAMES
from ..vehicle.state import euler_from_quat
from .linearize import STATE_NAMES, LinearSystem

AXES = (("pitch", "lon_norm", "q_radps"), ("roll", "lat_norm", "p_radps"),
        ("heave", "col_norm", "w_mps"), ("yaw", "ped_norm", "r_radps"))
RESPONSE_NAMES = STATE_NAMES + ("h_m",)


@dataclass
class TimeResponse:
    """Perturbations from trim, sampled every step: t_s, controls (4 x n), states (10 x n)."""
    t_s: np.ndarray
    controls: np.ndarray
    states: np.ndarray

    def of(self, name: str) -> np.ndarray:
        return self.states[RESPONSE_NAMES.index(name)]


def step_input(axis: str, amplitude: float, t0_s: float = 0.5):
    """Control perturbation function of time: a step of `amplitude` (norm) at t0."""
    j = CONTROL_NAMES.index(axis)

    def f(t):
        d = [0.0] * 4
        if t >= t0_s:
            d[j] = amplitude
        return d
    return f


def doublet_input(axis: str, amplitude: float, t0_s: float = 0.5, width_s: float = 1.0):
    """+amplitude for width_s from t0, then -amplitude for width_s, then zero."""
    j = CONTROL_NAMES.index(axis)

    def f(t):
        d = [0.0] * 4
        if t0_s <= t < t0_s + width_s:
            d[j] = amplitude
        elif t0_s + width_s <= t < t0_s + 2 * width_s:
            d[j] = -amplitude
        return d
    return f


def _sample(vehicle, s0, c0) -> list[float]:
    s = vehicle.state
    phi, theta, psi = euler_from_quat(*s[6:10])
    phi0, theta0, psi0 = euler_from_quat(*s0[6:10])
    dpsi = (psi - psi0 + math.pi) % (2 * math.pi) - math.pi
    return [s[3] - s0[3], s[4] - s0[4], s[5] - s0[5], s[10] - s0[10], s[11] - s0[11], s[12] - s0[12],
            phi - phi0, theta - theta0, dpsi, -(s[2] - s0[2])]


def fly(vehicle, tr, control_fn, duration_s: float = 6.0, dt: float = 0.01) -> TimeResponse:
    """Start `vehicle` at trim `tr` and fly trim controls + control_fn(t) (clamped to the limits)."""
    from ..vehicle.fcs import CONTROL_LIMITS
    s0 = list(tr.state)
    c0 = list(tr.controls)
    vehicle.reset(s0, c0)
    n = int(round(duration_s / dt)) + 1
    ts = np.arange(n) * dt
    ctrl = np.zeros((4, n))
    st = np.zeros((len(RESPONSE_NAMES), n))
    st[:, 0] = _sample(vehicle, s0, c0)
    for k in range(1, n):
        d = control_fn(ts[k - 1])
        c = [min(max(a + b, lo), hi) for a, b, (lo, hi) in zip(c0, d, CONTROL_LIMITS)]
        ctrl[:, k - 1] = np.array(c) - np.array(c0)
        vehicle.step(c, dt)
        st[:, k] = _sample(vehicle, s0, c0)
    ctrl[:, -1] = ctrl[:, -2] if n > 1 else 0.0
    return TimeResponse(ts, ctrl, st)


def control_lags_s(vehicle) -> list[float]:
    """Per pilot control, the slowest actuator lag it drives (s): the FCS seen by the linear model."""
    lags = []
    for j in range(4):
        taus = [a.time_constant_s for a in vehicle.fcs.actuators if a.gains[j]]
        lags.append(max(taus) if taus else 0.0)
    return lags


def linear_response(ls: LinearSystem, control_fn, duration_s: float = 6.0, dt: float = 0.01,
                    lags_s=(0.0, 0.0, 0.0, 0.0)) -> TimeResponse:
    """The state-space prediction x' = A x + B u for the same input (scipy.signal.lsim), the inputs
    passed through the actuators' first-order lags `lags_s` (exact discretisation)."""
    n = int(round(duration_s / dt)) + 1
    ts = np.arange(n) * dt
    u = np.array([control_fn(t) for t in ts])
    filt = np.zeros_like(u)
    for j, tau in enumerate(lags_s):
        if tau <= 0.0:
            filt[:, j] = u[:, j]
            continue
        alpha = 1.0 - math.exp(-dt / tau)
        for k in range(1, n):
            filt[k, j] = filt[k - 1, j] + (u[k - 1, j] - filt[k - 1, j]) * alpha
    nx = ls.a.shape[0]
    sys = signal.StateSpace(ls.a, ls.b, np.eye(nx), np.zeros((nx, 4)))
    _, y, _ = signal.lsim(sys, filt, ts, interp=True)
    return TimeResponse(ts, filt.T, np.vstack([y.T, np.full(n, np.nan)]))   # h not modelled


@dataclass
class TransferFunction:
    output: str
    control: str
    gain: float
    zeros: list[complex]
    poles: list[complex]

    def describe(self) -> str:
        def fmt(rs):
            return " ".join(f"({r.real:.4g}{r.imag:+.4g}j)" if abs(r.imag) > 1e-9 else f"({r.real:.4g})"
                            for r in rs) or "1"
        return (f"{self.output}/{self.control} = {self.gain:.4g} * prod(s - z) / prod(s - p); "
                f"z: {fmt(self.zeros)}; p: {fmt(self.poles)}")

    def as_dict(self) -> dict:
        return {"output": self.output, "control": self.control, "gain": self.gain,
                "zeros": [[z.real, z.imag] for z in self.zeros],
                "poles": [[p.real, p.imag] for p in self.poles]}


def transfer_function(ls: LinearSystem, output: str, control: str, cancel_tol: float = 1e-5) -> TransferFunction:
    """Factored SISO transfer function output/control, cancelling coincident pole-zero pairs."""
    i = ls.state_names.index(output)
    j = ls.control_names.index(control)
    c = np.zeros((1, ls.a.shape[0]))
    c[0, i] = 1.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", signal.BadCoefficients)
        z, p, k = signal.ss2zpk(ls.a, ls.b[:, j:j + 1], c, np.zeros((1, 1)))
    zeros = [complex(x) for x in z if np.isfinite(x)]
    poles = [complex(x) for x in p]
    kept_zeros = []
    for zz in zeros:
        match = next((pp for pp in poles if abs(pp - zz) <= cancel_tol * max(1.0, abs(pp))), None)
        if match is not None:
            poles.remove(match)
        else:
            kept_zeros.append(zz)
    return TransferFunction(output, control, float(np.real(k)), kept_zeros, poles)


def bode(ls: LinearSystem, output: str, control: str, w_radps: np.ndarray | None = None):
    """(w rad/s, magnitude dB, phase deg) of output/control from the state-space model."""
    if w_radps is None:
        w_radps = np.logspace(-2, 1.5, 300)
    i = ls.state_names.index(output)
    j = ls.control_names.index(control)
    c = np.zeros((1, ls.a.shape[0]))
    c[0, i] = 1.0
    sys = signal.StateSpace(ls.a, ls.b[:, j:j + 1], c, np.zeros((1, 1)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", signal.BadCoefficients)
        w, mag, phase = signal.bode(sys, w_radps)
    return w, mag, phase
