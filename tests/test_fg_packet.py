"""FGNetFDM v24 / v25 and FGNetCtrls v27: bytes at known offsets, round trips, clamping,
NaN sanitising, JSBSim's own packet, and a ctrls packet built independently here."""

from __future__ import annotations

import json
import math
import struct
from pathlib import Path

import pytest

from fg_support import ctrls_bytes, make_frame
from tpvrt.fg.packet import (AGL_UNKNOWN_M, CTRLS_V27, FDM_V24, FDM_V25, FLT_MAX, FdmPacket, PacketError,
                             Sanitiser, decode_ctrls, decode_fdm, encode_frame, pack_fdm)

FIXTURES = Path(__file__).resolve().parents[2] / "shared" / "reference" / "fixtures"
if not FIXTURES.is_dir():
    FIXTURES = Path("/work/shared/reference/fixtures")

# the layouts as FlightGear's headers give them (flightgear.md), written out independently
V24_REFERENCE_FORMAT = ">II3d6f11f3f2fI4I36fI4fI3I9fIif10f"
V27_REFERENCE_FORMAT = ">I4x9d3I16I4x12d4I4d8I24II8I5II4x5d2I11d3I25I"
FT = 0.3048
KT = 1852.0 / 3600.0


def f32(x: float) -> float:
    return struct.unpack(">f", struct.pack(">f", x))[0]


def be_u32(data: bytes, offset: int) -> int:
    return struct.unpack_from(">I", data, offset)[0]


def be_f32(data: bytes, offset: int) -> float:
    return struct.unpack_from(">f", data, offset)[0]


def be_f64(data: bytes, offset: int) -> float:
    return struct.unpack_from(">d", data, offset)[0]


def test_struct_sizes_match_flightgear():
    assert FDM_V24.size == struct.calcsize(V24_REFERENCE_FORMAT) == 408
    assert FDM_V25.size == 552
    assert CTRLS_V27.size == struct.calcsize(V27_REFERENCE_FORMAT) == 744


KNOWN = make_frame(phi_rad=0.1, theta_rad=-0.05, psi_rad=1.6, alpha_rad=0.02, beta_rad=-0.01,
                   phidot_radps=0.01, thetadot_radps=-0.02, psidot_radps=0.03,
                   airspeed_mps=20.0, climb_rate_mps=1.5, vn_mps=3.0, ve_mps=19.0, vd_mps=-1.5,
                   u_mps=19.5, v_mps=0.5, w_mps=1.0,
                   ax_pilot_mps2=0.3, ay_pilot_mps2=-0.2, az_pilot_mps2=-9.9,
                   lon_norm=0.25, lat_norm=-0.5, ped_norm=0.1,
                   wow=(True, False, True), rotor_rpm=326.0)
LON, LAT, ALT = math.radians(-157.943233), math.radians(21.325247), 14.0


def test_known_state_bytes_at_their_offsets():
    data = encode_frame(KNOWN, LON, LAT, ALT, Sanitiser(), unix_time_s=1_700_000_000)
    assert len(data) == 408
    assert data[0:4] == b"\x00\x00\x00\x18"                    # version 24, big-endian
    assert data[4:8] == b"\x00\x00\x00\x00"                    # padding
    assert be_f64(data, 8) == LON and be_f64(data, 16) == LAT and be_f64(data, 24) == ALT
    assert be_f32(data, 32) == AGL_UNKNOWN_M                   # agl: let FlightGear compute it
    assert be_f32(data, 36) == f32(0.1) and be_f32(data, 44) == f32(1.6)
    assert be_f32(data, 68) == f32(20.0 / KT)                  # vcas in knots
    assert be_f32(data, 72) == f32(1.5 / FT)                   # climb rate ft/s
    assert be_f32(data, 80) == f32(19.0 / FT)                  # v_east ft/s
    assert be_f32(data, 108) == f32(-9.9 / FT)                 # A_Z_pilot ft/s^2
    assert be_f32(data, 116) == f32(math.degrees(-0.01))       # slip_deg
    assert be_u32(data, 120) == 1 and be_u32(data, 124) == 2   # one engine, running
    assert be_f32(data, 140) == 326.0                          # rotor rpm as engine rpm
    assert be_u32(data, 284) == 0                              # no tanks
    assert be_u32(data, 304) == 3                              # num_wheels
    assert [be_u32(data, 308 + 4 * i) for i in range(3)] == [1, 0, 1]
    assert be_f32(data, 320) == 1.0                            # gear down
    assert be_u32(data, 356) == 1_700_000_000
    assert be_f32(data, 368) == 0.25                           # elevator = longitudinal cyclic
    assert be_f32(data, 384) == -0.5 and be_f32(data, 388) == 0.5   # left/right aileron
    assert be_f32(data, 392) == f32(0.1)                       # rudder = pedals


def test_encode_frame_decodes_back():
    pkt = decode_fdm(encode_frame(KNOWN, LON, LAT, ALT, Sanitiser()))
    assert pkt.version == 24 and pkt.v25_tanks is None
    assert (pkt.longitude_rad, pkt.latitude_rad, pkt.altitude_m) == (LON, LAT, ALT)
    assert pkt.theta_rad == f32(-0.05) and pkt.v_body_u_fps == f32(19.5 / FT)
    assert pkt.wow == (1, 0, 1) and pkt.num_wheels == 3 and pkt.rpm[0] == 326.0


def test_packet_round_trip_and_general_packer_agrees_with_frame_encoder():
    data = encode_frame(KNOWN, LON, LAT, ALT, Sanitiser(), unix_time_s=42)
    pkt = decode_fdm(data)
    assert pack_fdm(pkt) == data
    custom = FdmPacket(latitude_rad=0.3, num_tanks=2, fuel_quantity_gal=(10.0, 20.0, 0.0, 0.0),
                       egt_degf=(1200.0, 0.0, 0.0, 0.0), warp_s=-3600, visibility_m=5000.0)
    back = decode_fdm(pack_fdm(custom))
    assert back == custom


@pytest.mark.parametrize("field, given, sent", [
    ("num_engines", 9, 4), ("num_engines", -2, 0), ("num_tanks", 100, 4), ("num_wheels", 7, 3),
])
def test_counts_are_clamped(field, given, sent):
    assert getattr(decode_fdm(pack_fdm(FdmPacket(**{field: given}))), field) == sent


def test_frame_encoder_clamps_wheels_to_three():
    data = encode_frame(make_frame(wow=(True,) * 5), LON, LAT, ALT, Sanitiser())
    assert be_u32(data, 304) == 3 and [be_u32(data, 308 + 4 * i) for i in range(3)] == [1, 1, 1]
    none = decode_fdm(encode_frame(make_frame(wow=()), LON, LAT, ALT, Sanitiser()))
    assert none.num_wheels == 0 and none.gear_pos_norm == (0.0, 0.0, 0.0)


def test_nan_and_inf_are_never_sent_and_are_counted():
    san = Sanitiser()
    bad = make_frame(phi_rad=float("nan"), u_mps=float("inf"), vd_mps=-float("inf"), rotor_rpm=float("nan"))
    pkt = decode_fdm(encode_frame(bad, float("nan"), LAT, ALT, san))
    assert san.count == 5
    values = [v for name, v in pkt.__dict__.items() if isinstance(v, float)]
    assert all(math.isfinite(v) for v in values)
    assert pkt.phi_rad == 0.0 and pkt.v_body_u_fps == 0.0 and pkt.longitude_rad == 0.0
    assert pkt.latitude_rad == LAT and pkt.num_engines == 0      # a NaN rpm is no running engine
    # a float32 overflow is clamped, not raised
    san2 = Sanitiser()
    huge = decode_fdm(encode_frame(make_frame(u_mps=1e300), LON, LAT, ALT, san2))
    assert huge.v_body_u_fps == f32(FLT_MAX) and san2.count == 1
    # a clean frame changes nothing
    san3 = Sanitiser()
    encode_frame(KNOWN, LON, LAT, ALT, san3)
    assert san3.count == 0


def test_general_packer_sanitises_too():
    san = Sanitiser()
    pkt = decode_fdm(pack_fdm(FdmPacket(vcas_kt=float("nan"), rpm=(float("inf"), 1.0, 2.0, 3.0)), san))
    assert san.count == 2 and pkt.vcas_kt == 0.0 and pkt.rpm == (0.0, 1.0, 2.0, 3.0)


def test_decoder_rejects_wrong_sizes_and_versions():
    good = pack_fdm(FdmPacket())
    for data in (b"", good[:-1], good + b"\x00", b"x" * 1000):
        with pytest.raises(PacketError, match="bytes"):
            decode_fdm(data)
    with pytest.raises(PacketError, match="version 23"):
        decode_fdm(struct.pack(">I", 23) + good[4:])
    with pytest.raises(PacketError, match="version 24 in a 552"):
        decode_fdm(good[:304] + bytes(144) + good[304:])


def test_v25_packet_decodes_with_its_tank_block():
    base = pack_fdm(FdmPacket(latitude_rad=0.5, num_wheels=2, wow=(1, 1, 0), rudder_norm=0.25))
    tanks = struct.pack(">4I16d", 1, 0, 1, 0, *[float(i) for i in range(16)])
    v25 = struct.pack(">I", 25) + base[4:304] + tanks + base[304:]
    assert len(v25) == 552
    pkt = decode_fdm(v25)
    assert pkt.version == 25 and pkt.latitude_rad == 0.5 and pkt.wow == (1, 1, 0) and pkt.rudder_norm == 0.25
    assert pkt.v25_tanks["tank_selected"] == (1, 0, 1, 0)
    assert pkt.v25_tanks["capacity_m3"] == (0.0, 1.0, 2.0, 3.0)
    assert pkt.v25_tanks["level_m3"] == (12.0, 13.0, 14.0, 15.0)


def test_jsbsim_packet_decodes_to_jsbsims_values():
    data = (FIXTURES / "jsbsim_c172x_v24.bin").read_bytes()
    want = json.loads((FIXTURES / "jsbsim_c172x_v24.json").read_text())
    pkt = decode_fdm(data)
    assert pkt.version == 24
    # doubles exactly, floats to float32 precision
    assert pkt.latitude_rad == want["position/lat-geod-rad"]
    assert pkt.longitude_rad == want["position/long-gc-rad"]
    assert pkt.altitude_m == want["position/h-sl-meters"]
    pairs = [("agl_m", want["position/h-agl-ft"] * FT), ("phi_rad", want["attitude/phi-rad"]),
             ("theta_rad", want["attitude/theta-rad"]), ("psi_rad", want["attitude/psi-rad"]),
             ("alpha_rad", want["aero/alpha-rad"]), ("beta_rad", want["aero/beta-rad"]),
             ("vcas_kt", want["velocities/vc-kts"]), ("climb_rate_fps", -want["velocities/v-down-fps"]),
             ("v_north_fps", want["velocities/v-north-fps"]), ("v_east_fps", want["velocities/v-east-fps"]),
             ("v_down_fps", want["velocities/v-down-fps"]), ("v_body_u_fps", want["velocities/u-fps"]),
             ("v_body_v_fps", want["velocities/v-fps"]), ("v_body_w_fps", want["velocities/w-fps"])]
    for name, value in pairs:
        assert getattr(pkt, name) == pytest.approx(f32(value), rel=2e-7, abs=1e-9), name
    assert pkt.num_engines == 1 and pkt.eng_state[0] == 2
    # JSBSim sends the piston's own rpm, which differs slightly from the engine-rpm property
    assert pkt.rpm[0] == pytest.approx(want["propulsion/engine/engine-rpm"], rel=1e-3)
    # and our packer reproduces JSBSim's bytes from the decoded values
    assert pack_fdm(pkt) == data


def test_ctrls_v27_decode_of_an_independently_built_packet():
    data = ctrls_bytes()
    assert len(data) == 744
    c = decode_ctrls(data)
    assert (c.version, c.aileron, c.elevator, c.rudder) == (27, 0.25, -0.5, 0.125)
    assert c.throttle == (0.75, 0.5, 0.0, 0.0)
    assert (c.wind_speed_kt, c.wind_dir_deg, c.turbulence_norm, c.temp_c) == (12.0, 270.0, 0.1, 25.0)
    assert (c.press_inhg, c.hground_m, c.freeze) == (29.92, 3.5, 1)
    assert c.values["flaps"] == 0.5 and c.values["num_engines"] == 2
    assert c.values["master_bat"] == (0, 1, 2, 3) and c.values["starter_power"] == (12, 13, 14, 15)
    assert c.values["brake_parking"] == 1.0 and c.values["comm_1"] == 118.0
    assert c.values["magvar_deg"] == 9.5 and c.values["speedup"] == 2 and c.values["num_tanks"] == 2


def test_ctrls_decoder_rejects_wrong_length_and_version():
    with pytest.raises(PacketError, match="744"):
        decode_ctrls(ctrls_bytes()[:-8])
    with pytest.raises(PacketError, match="version 26"):
        decode_ctrls(ctrls_bytes(version=26))
