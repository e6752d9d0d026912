"""Ground contact: skid or wheel points as spring-dampers with regularised Coulomb friction.

Each contact point (body axes, from the CG) pushes back when it sinks below the ground plane:
normal force = k * depth + c * depth_rate (never pulling), friction opposing the point's
horizontal velocity, mu * normal, smoothed below `slip_speed_mps` so that a vehicle at rest
stays at rest without chatter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..config import Table


@dataclass(frozen=True)
class GroundContact:
    points_m: tuple[tuple[float, float, float], ...]
    stiffness_npm: float
    damping_nspm: float
    friction: float
    slip_speed_mps: float = 0.05

    @classmethod
    def from_table(cls, t: Table, mass_kg: float) -> GroundContact:
        pts = tuple(tuple(p) for p in t.vectors("points_m", 3, required=True))
        # default: static deflection of 5 cm with all points loaded, damping ratio ~0.5
        n = max(len(pts), 1)
        k_default = mass_kg * 9.80665 / (0.05 * n)
        k = t.float("stiffness_npm", k_default, min=0.0)
        c = t.float("damping_nspm", 2 * 0.5 * math.sqrt(k * mass_kg / n), min=0.0)
        gc = cls(pts, k, c, t.float("friction", 0.6, min=0.0), t.float("slip_speed_mps", 0.05, min=1e-4))
        t.done()
        return gc

    def lowest_point_m(self) -> float:
        """Largest body-z of the contact points (how far below the CG the skids sit, level)."""
        return max(p[2] for p in self.points_m)
