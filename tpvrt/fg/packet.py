"""FlightGear's native network packets: FGNetFDM v24 (encode, and decode v24/v25), FGNetCtrls v27 (decode).

This is the one place where tpvrt's SI quantities become FlightGear's mixed units (radians and
metres for position and attitude, ft/s for velocities, knots for airspeed, ft/s^2 for
accelerations). Layouts follow FlightGear's net_fdm.hxx / net_ctrls.hxx: big-endian, the byte
layout spelled by one field table per packet from which a single precompiled `struct.Struct` is
built, so names and offsets cannot drift apart.

FlightGear loops over num_engines/num_tanks/num_wheels without range checks and lets NaN into its
property tree, so the encoder clamps every count and never sends a NaN or an infinity: non-finite
values become 0.0 and float32 overflows become +-FLT_MAX, and each such value is counted.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass, field, fields as dc_fields
from typing import Any

from ..units import FT_M, KT_MPS, RAD_DEG

FDM_VERSION = 24
FDM_VERSION_V25 = 25
CTRLS_VERSION = 27
MAX_ENGINES, MAX_WHEELS, MAX_TANKS = 4, 3, 4
AGL_UNKNOWN_M = -9999.0          # FlightGear computes agl itself when it reads a value below -9000
FLT_MAX = 3.4028234663852886e38

M_FT = 1.0 / FT_M                # metres (and m/s, m/s^2) -> feet
MPS_KT = 1.0 / KT_MPS


class PacketError(ValueError):
    """A datagram that is not a packet we can read (length, version)."""


# --- layouts: (name, struct code, count) ----------------------------------------------------------
# Names follow net_fdm.hxx with the unit spelled out; 'x' entries are holes (padding, no value).

_FDM_PART1 = (
    ("version", "I", 1), ("padding", "I", 1),
    ("longitude_rad", "d", 1), ("latitude_rad", "d", 1), ("altitude_m", "d", 1),
    ("agl_m", "f", 1), ("phi_rad", "f", 1), ("theta_rad", "f", 1), ("psi_rad", "f", 1),
    ("alpha_rad", "f", 1), ("beta_rad", "f", 1),
    ("phidot_radps", "f", 1), ("thetadot_radps", "f", 1), ("psidot_radps", "f", 1),
    ("vcas_kt", "f", 1), ("climb_rate_fps", "f", 1),
    ("v_north_fps", "f", 1), ("v_east_fps", "f", 1), ("v_down_fps", "f", 1),
    ("v_body_u_fps", "f", 1), ("v_body_v_fps", "f", 1), ("v_body_w_fps", "f", 1),
    ("a_x_pilot_fps2", "f", 1), ("a_y_pilot_fps2", "f", 1), ("a_z_pilot_fps2", "f", 1),
    ("stall_warning_norm", "f", 1), ("slip_deg", "f", 1),
    ("num_engines", "I", 1), ("eng_state", "I", MAX_ENGINES), ("rpm", "f", MAX_ENGINES),
    ("fuel_flow_gph", "f", MAX_ENGINES), ("fuel_px_psi", "f", MAX_ENGINES),
    ("egt_degf", "f", MAX_ENGINES), ("cht_degf", "f", MAX_ENGINES), ("mp_osi", "f", MAX_ENGINES),
    ("tit", "f", MAX_ENGINES), ("oil_temp_degf", "f", MAX_ENGINES), ("oil_px_psi", "f", MAX_ENGINES),
    ("num_tanks", "I", 1), ("fuel_quantity_gal", "f", MAX_TANKS),
)
_FDM_V25_TANKS = (      # only in the reverted v25, between fuel_quantity and num_wheels
    ("tank_selected", "I", MAX_TANKS), ("capacity_m3", "d", MAX_TANKS),
    ("unusable_m3", "d", MAX_TANKS), ("density_kgpm3", "d", MAX_TANKS), ("level_m3", "d", MAX_TANKS),
)
_FDM_PART3 = (
    ("num_wheels", "I", 1), ("wow", "I", MAX_WHEELS), ("gear_pos_norm", "f", MAX_WHEELS),
    ("gear_steer_norm", "f", MAX_WHEELS), ("gear_compression_norm", "f", MAX_WHEELS),
    ("cur_time_s", "I", 1), ("warp_s", "i", 1), ("visibility_m", "f", 1),
    ("elevator_norm", "f", 1), ("elevator_trim_tab_norm", "f", 1),
    ("left_flap_norm", "f", 1), ("right_flap_norm", "f", 1),
    ("left_aileron_norm", "f", 1), ("right_aileron_norm", "f", 1),
    ("rudder_norm", "f", 1), ("nose_wheel_norm", "f", 1),
    ("speedbrake_norm", "f", 1), ("spoilers_norm", "f", 1),
)
FDM_V24_LAYOUT = _FDM_PART1 + _FDM_PART3
FDM_V25_LAYOUT = _FDM_PART1 + _FDM_V25_TANKS + _FDM_PART3

_CTRLS_LAYOUT = (
    ("version", "I", 1), ("_hole0", "x", 4),
    ("aileron", "d", 1), ("elevator", "d", 1), ("rudder", "d", 1),
    ("aileron_trim", "d", 1), ("elevator_trim", "d", 1), ("rudder_trim", "d", 1),
    ("flaps", "d", 1), ("spoilers", "d", 1), ("speedbrake", "d", 1),
    ("flaps_power", "I", 1), ("flap_motor_ok", "I", 1), ("num_engines", "I", 1),
    ("master_bat", "I", 4), ("master_alt", "I", 4), ("magnetos", "I", 4), ("starter_power", "I", 4),
    ("_hole1", "x", 4),
    ("throttle", "d", 4), ("mixture", "d", 4), ("condition", "d", 4),
    ("fuel_pump_power", "I", 4), ("prop_advance", "d", 4),
    ("feed_tank_to", "I", 4), ("reverse", "I", 4), ("engine_ok", "I", 4), ("mag_left_ok", "I", 4),
    ("mag_right_ok", "I", 4), ("spark_plugs_ok", "I", 4), ("oil_press_status", "I", 4),
    ("fuel_pump_ok", "I", 4),
    ("num_tanks", "I", 1), ("fuel_selector", "I", 8), ("xfer_pump", "I", 5), ("cross_feed", "I", 1),
    ("_hole2", "x", 4),
    ("brake_left", "d", 1), ("brake_right", "d", 1), ("copilot_brake_left", "d", 1),
    ("copilot_brake_right", "d", 1), ("brake_parking", "d", 1),
    ("gear_handle", "I", 1), ("master_avionics", "I", 1),
    ("comm_1", "d", 1), ("comm_2", "d", 1), ("nav_1", "d", 1), ("nav_2", "d", 1),
    ("wind_speed_kt", "d", 1), ("wind_dir_deg", "d", 1), ("turbulence_norm", "d", 1),
    ("temp_c", "d", 1), ("press_inhg", "d", 1), ("hground_m", "d", 1), ("magvar_deg", "d", 1),
    ("icing", "I", 1), ("speedup", "I", 1), ("freeze", "I", 1), ("reserved", "I", 25),
)


def _struct_for(layout) -> struct.Struct:
    return struct.Struct(">" + "".join(f"{n}{c}" if n > 1 else c for _, c, n in layout))


FDM_V24 = _struct_for(FDM_V24_LAYOUT)
FDM_V25 = _struct_for(FDM_V25_LAYOUT)
CTRLS_V27 = _struct_for(_CTRLS_LAYOUT)
assert FDM_V24.size == 408 and FDM_V25.size == 552 and CTRLS_V27.size == 744


def _split(layout, values) -> dict[str, Any]:
    """Flat unpacked values -> {name: scalar or tuple}, following a layout (holes take no value)."""
    out, i = {}, 0
    for name, code, n in layout:
        if code == "x":
            continue
        out[name] = values[i] if n == 1 else tuple(values[i:i + n])
        i += n
    return out


# --- FGNetFDM -------------------------------------------------------------------------------------

def _zeros(n, v=0.0):
    return field(default_factory=lambda: (v,) * n)


@dataclass
class FdmPacket:
    """One FGNetFDM packet in FlightGear's units (field names as net_fdm.hxx, units spelled out)."""
    version: int = FDM_VERSION
    padding: int = 0
    longitude_rad: float = 0.0
    latitude_rad: float = 0.0
    altitude_m: float = 0.0
    agl_m: float = AGL_UNKNOWN_M
    phi_rad: float = 0.0
    theta_rad: float = 0.0
    psi_rad: float = 0.0
    alpha_rad: float = 0.0
    beta_rad: float = 0.0
    phidot_radps: float = 0.0
    thetadot_radps: float = 0.0
    psidot_radps: float = 0.0
    vcas_kt: float = 0.0
    climb_rate_fps: float = 0.0
    v_north_fps: float = 0.0
    v_east_fps: float = 0.0
    v_down_fps: float = 0.0
    v_body_u_fps: float = 0.0
    v_body_v_fps: float = 0.0
    v_body_w_fps: float = 0.0
    a_x_pilot_fps2: float = 0.0
    a_y_pilot_fps2: float = 0.0
    a_z_pilot_fps2: float = 0.0
    stall_warning_norm: float = 0.0
    slip_deg: float = 0.0
    num_engines: int = 0
    eng_state: tuple = _zeros(MAX_ENGINES, 0)
    rpm: tuple = _zeros(MAX_ENGINES)
    fuel_flow_gph: tuple = _zeros(MAX_ENGINES)
    fuel_px_psi: tuple = _zeros(MAX_ENGINES)
    egt_degf: tuple = _zeros(MAX_ENGINES)
    cht_degf: tuple = _zeros(MAX_ENGINES)
    mp_osi: tuple = _zeros(MAX_ENGINES)
    tit: tuple = _zeros(MAX_ENGINES)
    oil_temp_degf: tuple = _zeros(MAX_ENGINES)
    oil_px_psi: tuple = _zeros(MAX_ENGINES)
    num_tanks: int = 0
    fuel_quantity_gal: tuple = _zeros(MAX_TANKS)
    num_wheels: int = 0
    wow: tuple = _zeros(MAX_WHEELS, 0)
    gear_pos_norm: tuple = _zeros(MAX_WHEELS)
    gear_steer_norm: tuple = _zeros(MAX_WHEELS)
    gear_compression_norm: tuple = _zeros(MAX_WHEELS)
    cur_time_s: int = 0
    warp_s: int = 0
    visibility_m: float = 0.0
    elevator_norm: float = 0.0
    elevator_trim_tab_norm: float = 0.0
    left_flap_norm: float = 0.0
    right_flap_norm: float = 0.0
    left_aileron_norm: float = 0.0
    right_aileron_norm: float = 0.0
    rudder_norm: float = 0.0
    nose_wheel_norm: float = 0.0
    speedbrake_norm: float = 0.0
    spoilers_norm: float = 0.0
    # v25 only (None in v24 packets)
    v25_tanks: dict | None = None


_FDM_NAMES = tuple(name for name, _, _ in FDM_V24_LAYOUT)
assert _FDM_NAMES == tuple(f.name for f in dc_fields(FdmPacket))[:-1]


_CODES = tuple(code for _, code, n in FDM_V24_LAYOUT for _ in range(n))   # one per packed value
_COUNT_INDEX = {name: sum(n for _, _, n in FDM_V24_LAYOUT[:i]) for i, (name, _, _) in enumerate(FDM_V24_LAYOUT)}
_I_ENGINES, _I_TANKS, _I_WHEELS = (_COUNT_INDEX[n] for n in ("num_engines", "num_tanks", "num_wheels"))
_COUNT_LIMITS = ((_I_ENGINES, MAX_ENGINES), (_I_TANKS, MAX_TANKS), (_I_WHEELS, MAX_WHEELS))


class Sanitiser:
    """Makes packed values safe for FlightGear and counts the values it had to change."""

    def __init__(self) -> None:
        self.count = 0

    def fdm_values(self, values) -> list:
        """All FGNetFDM v24 values (layout order) made packable: NaN/inf -> 0.0, float32 overflow
        -> +-FLT_MAX (counted), integers clamped to their type, counts to the array sizes."""
        if len(values) != len(_CODES):
            raise ValueError(f"FGNetFDM v24 has {len(_CODES)} values, got {len(values)}")
        out = []
        for v, code in zip(values, _CODES):
            if code == "I":
                v = _int_within(v, 0, 0xFFFFFFFF)
            elif code == "i":
                v = _int_within(v, -0x80000000, 0x7FFFFFFF)
            else:
                v = float(v)
                if v != v or v in (math.inf, -math.inf):
                    v = 0.0
                    self.count += 1
                elif code == "f" and (v > FLT_MAX or v < -FLT_MAX):
                    v = math.copysign(FLT_MAX, v)
                    self.count += 1
            out.append(v)
        out[0] = FDM_VERSION
        for i, top in _COUNT_LIMITS:
            out[i] = min(out[i], top)
        return out


def _int_within(v, lo: int, hi: int) -> int:
    try:
        return min(max(int(v), lo), hi)
    except (ValueError, OverflowError):     # NaN or inf in an integer field
        return 0


_DISCARD = Sanitiser()      # for callers that do not keep the count


def pack_fdm_values(values, sanitiser: Sanitiser | None = None) -> bytes:
    """The 99 FGNetFDM v24 values in layout order -> 408 bytes.

    Fast path: one sum tells that every value is finite, and one struct.pack takes them when the
    version and counts are in range; anything else goes through `Sanitiser.fdm_values`.
    """
    try:
        total = sum(values)
        if (total - total == 0.0 and values[0] == FDM_VERSION and values[_I_ENGINES] <= MAX_ENGINES
                and values[_I_TANKS] <= MAX_TANKS and values[_I_WHEELS] <= MAX_WHEELS):
            return FDM_V24.pack(*values)
    except (OverflowError, struct.error, TypeError):
        pass
    return FDM_V24.pack(*(sanitiser or _DISCARD).fdm_values(values))


def pack_fdm(p: FdmPacket, sanitiser: Sanitiser | None = None) -> bytes:
    """Encode an FdmPacket as v24 (408 bytes): counts clamped to FlightGear's array sizes,
    integers to their ranges, non-finite floats replaced (counted in `sanitiser`)."""
    return pack_fdm_values((
        FDM_VERSION, p.padding, p.longitude_rad, p.latitude_rad, p.altitude_m,
        p.agl_m, p.phi_rad, p.theta_rad, p.psi_rad, p.alpha_rad, p.beta_rad,
        p.phidot_radps, p.thetadot_radps, p.psidot_radps, p.vcas_kt, p.climb_rate_fps,
        p.v_north_fps, p.v_east_fps, p.v_down_fps, p.v_body_u_fps, p.v_body_v_fps, p.v_body_w_fps,
        p.a_x_pilot_fps2, p.a_y_pilot_fps2, p.a_z_pilot_fps2, p.stall_warning_norm, p.slip_deg,
        p.num_engines, *p.eng_state, *p.rpm, *p.fuel_flow_gph, *p.fuel_px_psi, *p.egt_degf,
        *p.cht_degf, *p.mp_osi, *p.tit, *p.oil_temp_degf, *p.oil_px_psi,
        p.num_tanks, *p.fuel_quantity_gal,
        p.num_wheels, *p.wow, *p.gear_pos_norm, *p.gear_steer_norm, *p.gear_compression_norm,
        p.cur_time_s, p.warp_s, p.visibility_m,
        p.elevator_norm, p.elevator_trim_tab_norm, p.left_flap_norm, p.right_flap_norm,
        p.left_aileron_norm, p.right_aileron_norm, p.rudder_norm, p.nose_wheel_norm,
        p.speedbrake_norm, p.spoilers_norm), sanitiser)


def decode_fdm(data: bytes) -> FdmPacket:
    """Decode a v24 (408 bytes) or v25 (552 bytes) FGNetFDM datagram; PacketError otherwise."""
    if len(data) == FDM_V24.size:
        layout, st, want = FDM_V24_LAYOUT, FDM_V24, FDM_VERSION
    elif len(data) == FDM_V25.size:
        layout, st, want = FDM_V25_LAYOUT, FDM_V25, FDM_VERSION_V25
    else:
        raise PacketError(f"FGNetFDM datagram of {len(data)} bytes (expected 408 for v24 or 552 for v25)")
    d = _split(layout, st.unpack(data))
    if d["version"] != want:
        raise PacketError(f"FGNetFDM version {d['version']} in a {len(data)}-byte packet (expected {want})")
    tanks = {name: d.pop(name) for name, _, _ in _FDM_V25_TANKS} if want == FDM_VERSION_V25 else None
    return FdmPacket(**d, v25_tanks=tanks)


# --- the hot path: one Frame -> bytes ------------------------------------------------------------

_Z6 = (0.0,) * 6                                          # gear_steer, gear_compression
_AFTER_RPM0 = (0.0,) * 3 + (0.0,) * (4 * 8) + (0,) + (0.0,) * 4   # rpm[1:], fuel_flow..oil_px, no tanks
_GEAR_POS = {n: (1.0,) * n + (0.0,) * (3 - n) for n in range(4)}      # fixed gear, down


def encode_frame(frame, longitude_rad: float, latitude_rad: float, altitude_m: float,
                 sanitiser: Sanitiser, unix_time_s: int = 0, agl_m: float = AGL_UNKNOWN_M) -> bytes:
    """A v24 packet for a tpvrt Frame (SI) at a geodetic position (WGS-84, radians, metres).

    Airspeed is sent as calibrated airspeed (the Frame's airspeed is true airspeed; the two agree
    near sea level, where the scenes are). slip_deg is the sideslip angle, as JSBSim sends it.
    Rotor rpm is engine 0's rpm (running when turning); wheels are the Frame's ground-contact
    points (the first three), gear fixed down. Surfaces show the controls: elevator =
    longitudinal cyclic, ailerons = lateral (right = -left), rudder = pedals.
    """
    f = frame
    rpm = f.rotor_rpm
    wow = f.wow
    n_wheels = len(wow)
    if n_wheels >= 3:
        n_wheels, w0, w1, w2 = 3, wow[0], wow[1], wow[2]
    else:
        w0 = n_wheels > 0 and wow[0]
        w1 = n_wheels > 1 and wow[1]
        w2 = False
    running = rpm > 0.0
    phi, theta, psi, alpha, beta = f.phi_rad, f.theta_rad, f.psi_rad, f.alpha_rad, f.beta_rad
    phidot, thetadot, psidot = f.phidot_radps, f.thetadot_radps, f.psidot_radps
    vcas_kt, climb_fps = f.airspeed_mps * MPS_KT, f.climb_rate_mps * M_FT
    vn, ve, vd = f.vn_mps * M_FT, f.ve_mps * M_FT, f.vd_mps * M_FT
    u, v, w = f.u_mps * M_FT, f.v_mps * M_FT, f.w_mps * M_FT
    ax, ay, az = f.ax_pilot_mps2 * M_FT, f.ay_pilot_mps2 * M_FT, f.az_pilot_mps2 * M_FT
    elevator, aileron, rudder = f.lon_norm, f.lat_norm, f.ped_norm
    values = (
        FDM_VERSION, 0, longitude_rad, latitude_rad, altitude_m,
        agl_m, phi, theta, psi, alpha, beta, phidot, thetadot, psidot, vcas_kt, climb_fps,
        vn, ve, vd, u, v, w, ax, ay, az, 0.0, beta * RAD_DEG,
        int(running), 2 if running else 0, 0, 0, 0, rpm, *_AFTER_RPM0,
        n_wheels, int(w0), int(w1), int(w2), *_GEAR_POS[n_wheels], *_Z6,
        unix_time_s & 0xFFFFFFFF, 0, 0.0,
        elevator, 0.0, 0.0, 0.0, aileron, -aileron, rudder, 0.0, 0.0, 0.0)
    # every other value is a finite constant: these sum to a finite number unless one is NaN/inf
    live = (longitude_rad + latitude_rad + altitude_m + agl_m + phi + theta + psi + alpha + beta
            + phidot + thetadot + psidot + vcas_kt + climb_fps + vn + ve + vd + u + v + w
            + ax + ay + az + rpm + elevator + aileron + rudder)
    if live - live == 0.0:
        try:
            return FDM_V24.pack(*values)
        except (OverflowError, struct.error):      # beyond float32, or an integer out of range
            pass
    return pack_fdm_values(values, sanitiser)


# --- FGNetCtrls ----------------------------------------------------------------------------------

@dataclass
class CtrlsPacket:
    """One FGNetCtrls v27 packet as FlightGear sends it (--native-ctrls=socket,out,...).

    All fields of net_ctrls.hxx by name in `values`; the ones tpvrt may use are attributes.
    comm/nav fields can hold garbage in packets FlightGear sends.
    """
    version: int
    aileron: float
    elevator: float
    rudder: float
    throttle: tuple
    wind_speed_kt: float
    wind_dir_deg: float
    turbulence_norm: float
    temp_c: float
    press_inhg: float
    hground_m: float
    freeze: int
    values: dict


def decode_ctrls(data: bytes) -> CtrlsPacket:
    """Decode an FGNetCtrls v27 datagram (744 bytes); PacketError for a wrong length or version."""
    if len(data) != CTRLS_V27.size:
        raise PacketError(f"FGNetCtrls datagram of {len(data)} bytes (expected {CTRLS_V27.size} for v27)")
    d = _split(_CTRLS_LAYOUT, CTRLS_V27.unpack(data))
    if d["version"] != CTRLS_VERSION:
        raise PacketError(f"FGNetCtrls version {d['version']} (expected {CTRLS_VERSION})")
    return CtrlsPacket(d["version"], d["aileron"], d["elevator"], d["rudder"], d["throttle"],
                       d["wind_speed_kt"], d["wind_dir_deg"], d["turbulence_norm"], d["temp_c"],
                       d["press_inhg"], d["hground_m"], d["freeze"], d)


CTRLS_LAYOUT = _CTRLS_LAYOUT
