"""Microseconds to build one FGNetFDM v24 packet: tpvrt's encoder vs the flightgear-python package.

flightgear-python is not a tpvrt dependency; install it beside tpvrt only to run this:

    python -m venv --system-site-packages /tmp/fgbench && /tmp/fgbench/bin/pip install flightgear-python
    PYTHONPATH=. /tmp/fgbench/bin/python tools/bench_fg_packet.py

Prints, per packet: tpvrt's frame encoder (Frame + geodetic position -> bytes, all unit
conversions included), tpvrt's general packer (FdmPacket -> bytes), the sink's whole write
(geodesy + encode + sendto to loopback), and flightgear-python's `fdm_struct.build` of the same
field values, and checks that the bytes are identical.
"""

from __future__ import annotations

import os
import socket
import sys
import timeit

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))

from fg_support import make_frame, run_info  # noqa: E402
from tpvrt.fg.geodesy import LocalFrame  # noqa: E402
from tpvrt.fg.packet import Sanitiser, decode_fdm, encode_frame, pack_fdm  # noqa: E402
from tpvrt.fg.sink import FlightGearSink  # noqa: E402


def best_us(fn, number: int = 20000, repeat: int = 5) -> float:
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number * 1e6


def fgpython_container(pkt):
    """The same field values in flightgear-python's v24 names."""
    return dict(
        version=24, _padding=b"\x00" * 4, lon_rad=pkt.longitude_rad, lat_rad=pkt.latitude_rad,
        alt_m=pkt.altitude_m, agl_m=pkt.agl_m, phi_rad=pkt.phi_rad, theta_rad=pkt.theta_rad,
        psi_rad=pkt.psi_rad, alpha_rad=pkt.alpha_rad, beta_rad=pkt.beta_rad,
        phidot_rad_per_s=pkt.phidot_radps, thetadot_rad_per_s=pkt.thetadot_radps,
        psidot_rad_per_s=pkt.psidot_radps, vcas=pkt.vcas_kt, climb_rate_ft_per_s=pkt.climb_rate_fps,
        v_north_ft_per_s=pkt.v_north_fps, v_east_ft_per_s=pkt.v_east_fps, v_down_ft_per_s=pkt.v_down_fps,
        v_body_u=pkt.v_body_u_fps, v_body_v=pkt.v_body_v_fps, v_body_w=pkt.v_body_w_fps,
        A_X_pilot_ft_per_s_per_s=pkt.a_x_pilot_fps2, A_Y_pilot_ft_per_s_per_s=pkt.a_y_pilot_fps2,
        A_Z_pilot_ft_per_s_per_s=pkt.a_z_pilot_fps2, stall_warning=pkt.stall_warning_norm,
        slip_deg=pkt.slip_deg, num_engines=pkt.num_engines,
        eng_state=[{0: "off", 1: "cranking", 2: "running"}[s] for s in pkt.eng_state],
        rpm=list(pkt.rpm), fuel_flow_gal_per_hr=list(pkt.fuel_flow_gph), fuel_px_psi=list(pkt.fuel_px_psi),
        egt_deg_F=list(pkt.egt_degf), cht_deg_F=list(pkt.cht_degf), mp_osi=list(pkt.mp_osi),
        tit=list(pkt.tit), oil_temp_deg_F=list(pkt.oil_temp_degf), oil_px_psi=list(pkt.oil_px_psi),
        num_tanks=pkt.num_tanks, fuel_quantity=list(pkt.fuel_quantity_gal), num_wheels=pkt.num_wheels,
        wow=list(pkt.wow), gear_pos=list(pkt.gear_pos_norm), gear_steer=list(pkt.gear_steer_norm),
        gear_compression=list(pkt.gear_compression_norm), cur_time_s=pkt.cur_time_s, warp_s=pkt.warp_s,
        visibility_m=pkt.visibility_m, elevator=pkt.elevator_norm,
        elevator_trim_tab=pkt.elevator_trim_tab_norm, left_flap=pkt.left_flap_norm,
        right_flap=pkt.right_flap_norm, left_aileron=pkt.left_aileron_norm,
        right_aileron=pkt.right_aileron_norm, rudder=pkt.rudder_norm, nose_wheel=pkt.nose_wheel_norm,
        speedbrake=pkt.speedbrake_norm, spoilers=pkt.spoilers_norm)


def main() -> int:
    frame = make_frame(north_m=120.0, east_m=240.0, down_m=-10.7, phi_rad=0.05, theta_rad=-0.08,
                       psi_rad=1.58, alpha_rad=-0.1, beta_rad=0.02, airspeed_mps=20.6, climb_rate_mps=0.3,
                       vn_mps=0.5, ve_mps=20.5, vd_mps=-0.3, u_mps=20.4, v_mps=0.4, w_mps=-1.7,
                       ax_pilot_mps2=-0.8, ay_pilot_mps2=0.1, az_pilot_mps2=-9.9, lon_norm=0.12,
                       lat_norm=-0.03, ped_norm=0.05, wow=(False, False, False), rotor_rpm=326.0)
    lat, lon, alt = LocalFrame(run_info().reference).scene_to_geodetic(frame.north_m, frame.east_m, frame.down_m)
    san = Sanitiser()
    ours = encode_frame(frame, lon, lat, alt, san, 1_700_000_000)
    pkt = decode_fdm(ours)
    assert pack_fdm(pkt) == ours

    t_frame = best_us(lambda: encode_frame(frame, lon, lat, alt, san, 1_700_000_000))
    t_pack = best_us(lambda: pack_fdm(pkt), number=5000)
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    sink = FlightGearSink([f"127.0.0.1:{rx.getsockname()[1]}"])
    sink.open(run_info())

    def write_and_drain():
        sink.write(frame)
        rx.recv(1024)
    t_sink = best_us(write_and_drain, number=5000)
    sink.close()
    rx.close()
    print(f"tpvrt encode_frame (Frame -> 408 bytes, units converted): {t_frame:7.2f} us")
    print(f"tpvrt pack_fdm (FdmPacket dataclass -> bytes):           {t_pack:7.2f} us")
    print(f"tpvrt sink write (geodesy + encode + sendto + recv):      {t_sink:7.2f} us")

    try:
        from flightgear_python.fg_if import fdm_struct_v24
    except ImportError:
        print("flightgear-python not installed: comparison skipped (see this file's docstring)")
        return 0
    container = fgpython_container(pkt)
    theirs = fdm_struct_v24.build(container)
    t_theirs = best_us(lambda: fdm_struct_v24.build(container), number=2000)
    print(f"flightgear-python fdm_struct_v24.build (same values):   {t_theirs:7.2f} us")
    print(f"byte-identical: {theirs == ours}   speed-up of encode_frame: {t_theirs / t_frame:.0f}x, "
          f"of pack_fdm: {t_theirs / t_pack:.0f}x")
    return 0 if theirs == ours else 1


if __name__ == "__main__":
    sys.exit(main())
