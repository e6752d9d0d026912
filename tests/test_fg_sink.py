"""The FlightGear sink over real loopback UDP, the ctrls receiver with good and bad datagrams,
address parsing, and the packet rate from a real run."""

from __future__ import annotations

import math
import socket

import pytest

from fg_support import PHNL_08L, ctrls_bytes, make_frame, run_info
from tpvrt.errors import ConfigError
from tpvrt.fg.ctrls import CtrlsReceiver
from tpvrt.fg.geodesy import LocalFrame
from tpvrt.fg.packet import decode_fdm
from tpvrt.fg.sink import FlightGearSink, parse_address


def _receiver() -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    s.settimeout(2.0)
    return s


def _drain(s: socket.socket) -> list[bytes]:
    out = []
    s.settimeout(0.2)
    try:
        while True:
            out.append(s.recv(65536))
    except socket.timeout:
        return out


@pytest.mark.parametrize("text, want", [
    ("127.0.0.1:5502", ("127.0.0.1", 5502)), ("localhost:5503", ("localhost", 5503)),
    ("[::1]:5504", ("::1", 5504)), (":5505", ("127.0.0.1", 5505)), ("5506", ("127.0.0.1", 5506)),
    (" 10.0.0.7:65535 ", ("10.0.0.7", 65535)),
])
def test_parse_good_addresses(text, want):
    assert parse_address(text) == want


@pytest.mark.parametrize("text, message", [
    ("127.0.0.1", "HOST:PORT"), ("host:", "HOST:PORT"), ("host:0", "1..65535"), ("host:70000", "1..65535"),
    ("host:55x", "HOST:PORT"), ("::1:5502", "brackets"), ("my host:5502", "spaces"), ("", "HOST:PORT"),
])
def test_bad_addresses_are_config_errors(text, message):
    with pytest.raises(ConfigError, match=message) as info:
        parse_address(text)
    assert str(info.value).startswith("--fg: bad address")


def test_unresolvable_host_fails_at_construction_not_in_the_loop():
    with pytest.raises(ConfigError, match="cannot resolve"):
        FlightGearSink(["no-such-host.invalid:5502"])
    with pytest.raises(ConfigError, match="no FlightGear destination"):
        FlightGearSink([])


def test_sink_sends_decodable_packets_to_every_destination():
    a, b = _receiver(), _receiver()
    sink = FlightGearSink([f"127.0.0.1:{a.getsockname()[1]}", f"127.0.0.1:{b.getsockname()[1]}"])
    assert sink.rate_hz == 60.0 and sink.name == "flightgear"
    sink.open(run_info())
    frame = make_frame(north_m=100.0, east_m=250.0, down_m=-12.0, phi_rad=0.05, psi_rad=1.55,
                       airspeed_mps=10.0, wow=(False, False, False))
    sink.write(frame)
    sink.write(make_frame())
    got_a, got_b = _drain(a), _drain(b)
    assert len(got_a) == len(got_b) == 2 and got_a == got_b
    pkt = decode_fdm(got_a[0])
    lat, lon, alt = LocalFrame(PHNL_08L).scene_to_geodetic(100.0, 250.0, -12.0)
    assert (pkt.latitude_rad, pkt.longitude_rad, pkt.altitude_m) == (lat, lon, alt)
    assert alt == 16.0 and pkt.vcas_kt == pytest.approx(10.0 / 0.514444, rel=1e-6)
    figures = sink.close()
    assert figures == {"destinations": [f"127.0.0.1:{a.getsockname()[1]}", f"127.0.0.1:{b.getsockname()[1]}"],
                       "rate_hz": 60.0, "packets_sent": 4, "send_errors": 0, "frames_dropped": 0,
                       "sanitised_values": 0}
    a.close(), b.close()


def test_absent_flightgear_and_failing_sends_never_raise():
    # nothing listens on the first port; sending to the broadcast address without SO_BROADCAST
    # fails with EACCES on every send: counted, not raised
    nobody = _receiver()
    port = nobody.getsockname()[1]
    nobody.close()
    sink = FlightGearSink([f"127.0.0.1:{port}", "255.255.255.255:5502"])
    sink.open(run_info())
    for i in range(20):
        sink.write(make_frame(time_s=i / 60.0))
    sink.write(make_frame(phi_rad=math.nan))
    figures = sink.close()
    assert figures["packets_sent"] == 21 and figures["send_errors"] == 21
    assert figures["sanitised_values"] == 1 and "255.255.255.255:5502" in figures["last_error"]


def test_a_frame_that_cannot_be_encoded_is_dropped_and_counted():
    rx = _receiver()
    sink = FlightGearSink([f"127.0.0.1:{rx.getsockname()[1]}"], rate_hz=30.0)
    sink.open(run_info())
    sink.write(make_frame(phi_rad="not a number"))
    sink.write(make_frame())
    figures = sink.close()
    assert figures["frames_dropped"] == 1 and figures["packets_sent"] == 1 and len(_drain(rx)) == 1
    rx.close()


def test_ctrls_receiver_reads_good_packets_and_counts_garbage():
    with CtrlsReceiver(0) as rx:
        assert rx.address[0] == "127.0.0.1"
        tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        assert rx.poll() is None
        for data in (b"", b"garbage", ctrls_bytes()[:100], ctrls_bytes(version=99), b"\x00" * 5000,
                     ctrls_bytes(aileron=0.1), ctrls_bytes(aileron=0.2), b"\xff" * 744):
            tx.sendto(data, rx.address)
        tx.close()
        import time
        newest, deadline = None, time.monotonic() + 5.0
        while rx.received + rx.rejected < 8 and time.monotonic() < deadline:
            newest = rx.poll() or newest
            time.sleep(0.01)
        assert (rx.received, rx.rejected) == (2, 6)
        assert newest.aileron == 0.2 and rx.latest.aileron == 0.2
        assert "version" in rx.last_rejection


def test_packet_rate_from_a_real_run(tmp_path):
    """A short depart-abort run (100 Hz physics) with the sink at 50 Hz: one packet per
    decimated frame, all received over loopback."""
    from tpvrt.run import RunOptions, fly, prepare
    rx = _receiver()
    rx.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
    opts = RunOptions("depart-abort", out=tmp_path / "run", duration_s=2.0, plots=False, echo=None)
    sim, info = prepare(opts)
    sink = FlightGearSink([f"127.0.0.1:{rx.getsockname()[1]}"], rate_hz=50.0)
    result = fly(sim, info, [sink], opts)
    packets = _drain(rx)
    rx.close()
    figures = result.summary["sinks"]["flightgear"]
    assert figures["packets_sent"] == len(packets) and figures["send_errors"] == 0
    sim_time_s = result.summary["end_time_s"]
    assert sim_time_s == pytest.approx(2.0, abs=0.02)
    assert abs(len(packets) - (1 + 50 * sim_time_s)) <= 1       # frame 0, then every 2nd step
    first, last = decode_fdm(packets[0]), decode_fdm(packets[-1])
    ref_lat = math.radians(info.reference.latitude_deg)
    assert first.latitude_rad == pytest.approx(ref_lat, abs=1e-5)
    assert first.altitude_m > info.reference.elevation_m and last.num_wheels >= 0
