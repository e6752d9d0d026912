"""Flight control system: pilot controls -> actuator positions (mixing, limits, first-order lags).

Pilot controls (the pilot block's output, the same for every vehicle):
  lon_norm  longitudinal cyclic, -1..1, + = aft stick (nose up)
  lat_norm  lateral cyclic, -1..1, + = right stick (roll right)
  col_norm  collective, 0..1, + = up
  ped_norm  pedals, -1..1, + = right pedal (nose right)
Each actuator is `offset + sum(gain * control)` clamped to its limits, then a first-order lag.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..config import Table

CONTROL_NAMES = ("lon_norm", "lat_norm", "col_norm", "ped_norm")
CONTROL_LIMITS = ((-1.0, 1.0), (-1.0, 1.0), (0.0, 1.0), (-1.0, 1.0))
_SHORT = ("lon", "lat", "col", "ped")


@dataclass(frozen=True)
class Actuator:
    name: str
    unit: str
    gains: tuple[float, float, float, float]  # per unit of lon, lat, col, ped
    offset: float
    minimum: float
    maximum: float
    time_constant_s: float


class FCS:
    def __init__(self, actuators: list[Actuator]):
        self.actuators = actuators
        self.names = tuple(a.name for a in actuators)
        self.positions = [0.0] * len(actuators)
        self._gain_dt = None
        self._gains: list[float] = []

    @classmethod
    def from_table(cls, t: Table) -> FCS:
        acts = []
        for a in t.tables("actuator", required=True, label="fcs.actuator"):
            mix = a.table("mix", required=True)
            gains = tuple(mix.float(s, 0.0) for s in _SHORT)
            mix.done()
            act = Actuator(a.str("name", required=True), a.str("unit", "deg"), gains,
                           a.float("offset", 0.0), a.float("min", required=True),
                           a.float("max", required=True), a.float("time_constant_s", 0.05, min=0.0))
            if act.minimum >= act.maximum:
                raise a.error("max", "max must exceed min")
            a.done()
            acts.append(act)
        t.done()
        return cls(acts)

    def command(self, controls) -> list[float]:
        """Mixed and limited actuator commands for pilot controls (lon, lat, col, ped)."""
        out = []
        c0, c1, c2, c3 = controls
        for a in self.actuators:
            g = a.gains
            v = a.offset + g[0] * c0 + g[1] * c1 + g[2] * c2 + g[3] * c3
            out.append(a.minimum if v < a.minimum else a.maximum if v > a.maximum else v)
        return out

    def reset(self, controls) -> None:
        self.positions = self.command(controls)

    def step(self, controls, dt: float) -> list[float]:
        """Advance the actuator lags by dt (exact discretisation) and return positions."""
        cmd = self.command(controls)
        pos = self.positions
        if dt != self._gain_dt:     # lag gains for this step size, computed once
            self._gain_dt = dt
            self._gains = [1.0 - math.exp(-dt / a.time_constant_s) if a.time_constant_s > 0 else 1.0
                           for a in self.actuators]
        for i, k in enumerate(self._gains):
            pos[i] += (cmd[i] - pos[i]) * k
        return pos

    def controls_for(self, actuator_values) -> list[float]:
        """Pilot controls that command the given actuator values (least squares, for trim)."""
        import numpy as np
        a = np.array([act.gains for act in self.actuators])
        b = np.array(actuator_values) - np.array([act.offset for act in self.actuators])
        sol, *_ = np.linalg.lstsq(a, b, rcond=None)
        return [float(x) for x in sol]
