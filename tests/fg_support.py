"""Frames for the FlightGear link tests, built by hand (no simulation needed)."""

import struct

from tpvrt.frames import SceneReference
from tpvrt.sinks.base import Frame, RunInfo

PHNL_08L = SceneReference(21.325247, -157.943233, 4.0, 90.0)


def make_frame(**values) -> Frame:
    """A hover frame at the scene reference; keyword arguments override any field."""
    base = dict(time_s=0.0, segment="hover", segment_index=0,
                north_m=0.0, east_m=0.0, down_m=-10.0, x_m=0.0, y_m=0.0, h_m=10.0,
                phi_rad=0.0, theta_rad=0.0, psi_rad=1.5707963267948966,
                p_radps=0.0, q_radps=0.0, r_radps=0.0,
                phidot_radps=0.0, thetadot_radps=0.0, psidot_radps=0.0,
                u_mps=0.0, v_mps=0.0, w_mps=0.0, vn_mps=0.0, ve_mps=0.0, vd_mps=0.0,
                airspeed_mps=0.0, groundspeed_mps=0.0, climb_rate_mps=0.0,
                alpha_rad=0.0, beta_rad=0.0,
                ax_pilot_mps2=0.0, ay_pilot_mps2=0.0, az_pilot_mps2=-9.80665,
                lon_norm=0.0, lat_norm=0.0, col_norm=0.5, ped_norm=0.0,
                cmd_lon_si=0.0, cmd_lat_si=0.0, cmd_vert_si=0.0, cmd_dir_si=0.0,
                modes=("position", "position", "altitude", "heading"))
    base.update(values)
    return Frame(**base)


def run_info(reference=PHNL_08L, rate_hz=100.0) -> RunInfo:
    return RunInfo("test", "runway", reference, "test-vehicle", "test-pilot", None, physics_rate_hz=rate_hz)


def ctrls_bytes(**over) -> bytes:
    """A v27 ctrls packet built field by field with struct, independently of the decoder."""
    v = dict(version=27, aileron=0.25, elevator=-0.5, rudder=0.125, throttle=(0.75, 0.5, 0.0, 0.0),
             wind_speed_kt=12.0, wind_dir_deg=270.0, turbulence=0.1, temp_c=25.0, press_inhg=29.92,
             hground=3.5, magvar=9.5, freeze=1, speedup=2)
    v.update(over)
    parts = [struct.pack(">I4x", v["version"]),
             struct.pack(">9d", v["aileron"], v["elevator"], v["rudder"], 0, 0, 0, 0.5, 0, 0),
             struct.pack(">3I", 1, 1, 2), struct.pack(">16I", *range(16)), b"\x00" * 4,
             struct.pack(">4d", *v["throttle"]), struct.pack(">8d", *([1.0] * 8)),
             struct.pack(">4I", 0, 0, 0, 0), struct.pack(">4d", 0, 0, 0, 0), struct.pack(">32I", *([1] * 32)),
             struct.pack(">I8I5II", 2, *([0] * 8), *([0] * 5), 0), b"\x00" * 4,
             struct.pack(">5d", 0, 0, 0, 0, 1.0), struct.pack(">2I", 1, 1),
             struct.pack(">11d", 118.0, 121.5, 110.3, 112.1, v["wind_speed_kt"], v["wind_dir_deg"],
                         v["turbulence"], v["temp_c"], v["press_inhg"], v["hground"], v["magvar"]),
             struct.pack(">3I", 0, v["speedup"], v["freeze"]), struct.pack(">25I", *([0] * 25))]
    return b"".join(parts)
