"""`tpvrt calibrate --fg`: the placed pose goes out as native-FDM packets over real loopback UDP;
`--fg-telnet` reads a ground elevation over TCP in FlightGear's telnet `data` protocol."""

import math
import socket
import threading

import pytest

from tpvrt.cli import main
from tpvrt.fg.packet import decode_fdm
from tpvrt.task.scene import load_scene


def udp_receiver():
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.settimeout(5.0)
    return sock


def test_streams_scene_placement(capsys):
    rx = udp_receiver()
    port = rx.getsockname()[1]
    code = main(["calibrate", "helicopter", "--scene", "depart-abort", "--benchmark", "threshold",
                 "--at", "0,0,2", "--heading-offset", "-30", "--fg", f"127.0.0.1:{port}", "--fg-seconds", "0.3"])
    out = capsys.readouterr().out
    assert code == 0 and "flightgear: 3 packets" in out
    packets = [decode_fdm(rx.recv(2048)) for _ in range(3)]
    rx.close()
    scene = load_scene("depart-abort")
    ref = scene.reference
    for p in packets:
        assert math.degrees(p.latitude_rad) == pytest.approx(ref.latitude_deg, abs=1e-6)
        east_m = math.radians(math.degrees(p.longitude_rad) - ref.longitude_deg) * 6378137 * math.cos(math.radians(ref.latitude_deg))
        assert east_m == pytest.approx(scene.runway_start_x_m, abs=0.5)      # runway heading 90: x is east
        assert p.altitude_m == pytest.approx(ref.elevation_m + 2.0, abs=1e-3)
        assert math.degrees(p.psi_rad) == pytest.approx(ref.heading_deg - 30.0, abs=1e-4)


def test_ground_elevation_over_telnet(capsys):
    """A TCP server answering like FlightGear's telnet server in data mode (FlightGear itself takes
    minutes to start; the live link is covered by test_fg_live.py)."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    seen = []

    def serve():
        conn, _ = server.accept()
        with conn:
            buf = b""
            while True:
                data = conn.recv(1024)
                if not data:
                    return
                buf += data
                while b"\r\n" in buf:
                    line, buf = buf.split(b"\r\n", 1)
                    seen.append(line.decode())
                    if line.startswith(b"get "):
                        conn.sendall(b"3.5\r\n")
                    if line == b"quit":
                        return

    t = threading.Thread(target=serve, daemon=True)
    t.start()
    code = main(["calibrate", "helicopter", "--place", "21.3,-157.9,10,45",
                 "--fg-telnet", f"127.0.0.1:{server.getsockname()[1]}"])
    t.join(5)
    server.close()
    out = capsys.readouterr().out
    assert code == 0
    assert seen[:2] == ["data", "get /position/ground-elev-m"]
    # skids 1.7 m below the datum (the helicopter's documented dimension)
    assert "ground elevation 3.50 m; datum 6.50 m and lowest point 4.80 m above FlightGear's terrain" in out


def test_fg_needs_a_placement(capsys):
    assert main(["calibrate", "helicopter", "--fg", "127.0.0.1:5599"]) == 2
    err = capsys.readouterr().err
    assert "--fg" in err and "needs a placement" in err
    assert main(["calibrate", "helicopter", "--place", "21,-157,0,0", "--fg", "nohost:port"]) == 2
    assert "bad address" in capsys.readouterr().err
