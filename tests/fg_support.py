"""Frames for the FlightGear link tests, built by hand (no simulation needed)."""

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
