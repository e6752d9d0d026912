"""FlightGear model wrapper XML for a calibrated model.

FlightGear's model axes are x aft, y right, z up, origin at the model's reference point; a wrapper
`<PropertyList>` names the model `<path>` and aligns it with `<offsets>`: SimGear builds
v_fg = Rz(heading) . Rx(roll) . Ry(pitch) . v + (x, y, z)  (right-handed rotations about the FG
axes, pitch applied first, then roll, then heading; then the translation). The calibration maps
file points to body axes (x forward, y right, z down) about the datum; FG axes are body axes
turned 180 deg about y, so M = F . R(calibration), offsets t = -M . scale . datum_file. A scale
other than 1 is a `scale` animation on the whole model, applied in file coordinates before the
offsets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from xml.sax.saxutils import escape

import numpy as np

from ..viz.assets import Calibration

BODY_TO_FG = np.diag([-1.0, 1.0, -1.0])     # body (x fwd, y right, z down) -> FG (x aft, y right, z up)


@dataclass(frozen=True)
class FgOffsets:
    x_m: float
    y_m: float
    z_m: float
    pitch_deg: float
    roll_deg: float
    heading_deg: float
    scale: float


def fg_rotation(heading_deg: float, pitch_deg: float, roll_deg: float) -> np.ndarray:
    """The matrix SimGear builds from <offsets> angles: Rz(h) . Rx(r) . Ry(p)."""
    h, p, r = (math.radians(v) for v in (heading_deg, pitch_deg, roll_deg))
    rz = np.array([[math.cos(h), -math.sin(h), 0], [math.sin(h), math.cos(h), 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    return rz @ rx @ ry


def fg_offsets(cal: Calibration) -> FgOffsets:
    """The <offsets> (and scale) that put the calibrated model's datum at FG's model origin."""
    m = BODY_TO_FG @ cal.rotation_matrix()
    roll = math.asin(max(-1.0, min(1.0, m[2, 1])))
    if math.hypot(m[2, 0], m[2, 2]) > 1e-9:
        pitch = math.atan2(-m[2, 0], m[2, 2])
        heading = math.atan2(-m[0, 1], m[1, 1])
    else:                    # roll +-90 deg: pitch and heading turn about the same axis; pitch 0
        pitch = 0.0
        heading = math.atan2(m[1, 0], m[0, 0])
    t = -m @ (cal.scale * np.asarray(cal.datum_file, float))
    return FgOffsets(float(t[0]), float(t[1]), float(t[2]), math.degrees(pitch), math.degrees(roll),
                     math.degrees(heading), cal.scale)


def fg_apply(off: FgOffsets, file_vertices: np.ndarray) -> np.ndarray:
    """What FlightGear does with the file's vertices given the wrapper: FG model-axis points."""
    m = fg_rotation(off.heading_deg, off.pitch_deg, off.roll_deg)
    return (off.scale * np.asarray(file_vertices, float)) @ m.T + np.array([off.x_m, off.y_m, off.z_m])


def wrapper_xml(cal: Calibration, model_path: str | None = None) -> str:
    """The wrapper XML text; `model_path` defaults to the calibration's model file name."""
    off = fg_offsets(cal)

    def num(v: float) -> str:
        v = 0.0 if abs(v) < 5e-10 else v
        return f"{v:.6f}"
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        "<!-- written by tpvrt calibrate: datum at the origin, FG model axes x aft, y right, z up -->",
        "<PropertyList>",
        f"  <path>{escape(model_path or cal.file)}</path>",
        "  <offsets>",
        f"    <x-m>{num(off.x_m)}</x-m>",
        f"    <y-m>{num(off.y_m)}</y-m>",
        f"    <z-m>{num(off.z_m)}</z-m>",
        f"    <pitch-deg>{num(off.pitch_deg)}</pitch-deg>",
        f"    <roll-deg>{num(off.roll_deg)}</roll-deg>",
        f"    <heading-deg>{num(off.heading_deg)}</heading-deg>",
        "  </offsets>",
    ]
    if abs(off.scale - 1.0) > 1e-12:
        lines += ["  <animation>", "    <type>scale</type>",
                  *(f"    <{a}-offset>{off.scale:.9g}</{a}-offset>" for a in "xyz"), "  </animation>"]
    lines.append("</PropertyList>")
    return "\n".join(lines) + "\n"
