"""Against a real FlightGear: Xvfb + fgfs as a visual slave, streamed by the FlightGear sink, the
pose read back over the telnet property server.

Marker `flightgear`; skipped (with the reason) when fgfs, Xvfb or dbus-run-session is missing.
Bounded to about 5 minutes: loading scenery in software rendering takes 1-3 minutes on two cores.
Every process it starts runs in its own process group, and every group is killed at the end,
also on failure. Set TPVRT_FG_ARTIFACTS=DIR to keep fgfs.log, trace.log and the screenshot
flightgear.png (taken with imagemagick's `import`) there instead of in pytest's tmp_path.
"""

from __future__ import annotations

import math
import os
import shutil
import signal
import socket
import subprocess
import threading
import time
from pathlib import Path

import pytest

from fg_support import PHNL_08L, make_frame, run_info
from tpvrt.fg import launch as fglaunch
from tpvrt.fg.geodesy import LocalFrame
from tpvrt.fg.props import PropertyClient
from tpvrt.fg.sink import FlightGearSink
from tpvrt.units import FT_M

pytestmark = pytest.mark.flightgear

TOTAL_BUDGET_S = 300.0
FG_ROOT = os.environ.get("FG_ROOT", fglaunch.FG_ROOT_DEBIAN)

FGFS = fglaunch.find_fgfs()
MISSING = [name for name, found in (("fgfs (apt-get install flightgear, or tools/install_flightgear.sh)", FGFS),
                                    ("Xvfb (apt-get install xvfb)", shutil.which("Xvfb")),
                                    ("dbus-run-session (apt-get install dbus)", shutil.which("dbus-run-session")))
           if not found]
if MISSING:
    pytestmark = [pytestmark, pytest.mark.skip(reason="real FlightGear test needs " + ", ".join(MISSING))]


def _free_port(kind: int) -> int:
    with socket.socket(socket.AF_INET, kind) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _kill_group(proc: subprocess.Popen) -> None:
    for sig, wait_s in ((signal.SIGTERM, 10.0), (signal.SIGKILL, 5.0)):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            break
        try:
            proc.wait(timeout=wait_s)
        except subprocess.TimeoutExpired:
            continue
        # the leader is gone; take the rest of its group too
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        break
    proc.wait(timeout=5.0)


def _trajectory(t_s: float):
    """The streamed run: a slow climb and drift along runway 08L for 6 s, then a held pose."""
    s = min(t_s, 6.0)
    return dict(time_s=t_s, north_m=2.0 * s, east_m=5.0 * s, down_m=-(10.0 + 1.0 * s),
                phi_rad=math.radians(2.0 * s), theta_rad=math.radians(-1.0 * s),
                psi_rad=math.radians(90.0 + 3.0 * s), ve_mps=5.0 if t_s < 6.0 else 0.0,
                airspeed_mps=5.0 if t_s < 6.0 else 0.0, wow=(False, False, False), rotor_rpm=320.0)


@pytest.fixture
def processes():
    procs: list[subprocess.Popen] = []
    yield procs
    for p in reversed(procs):
        _kill_group(p)


def test_flightgear_shows_the_streamed_pose(processes, tmp_path):
    start = time.monotonic()
    deadline = start + TOTAL_BUDGET_S
    out_dir = Path(os.environ.get("TPVRT_FG_ARTIFACTS") or tmp_path)
    out_dir.mkdir(parents=True, exist_ok=True)
    trace_file = open(out_dir / "trace.log", "w", buffering=1)

    def trace(text: str) -> None:
        trace_file.write(f"{time.monotonic() - start:7.1f} s  {text}\n")

    udp_port, telnet_port = _free_port(socket.SOCK_DGRAM), _free_port(socket.SOCK_STREAM)
    # Xvfb picks a free display itself and writes its number to the pipe (-displayfd)
    read_fd, write_fd = os.pipe()
    xvfb = subprocess.Popen(["Xvfb", "-displayfd", str(write_fd), "-screen", "0", "1024x768x24",
                             "-nolisten", "tcp"], pass_fds=(write_fd,), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    processes.append(xvfb)
    os.close(write_fd)
    with os.fdopen(read_fd) as pipe:
        display = pipe.readline().strip()         # blocks until Xvfb is ready (or exits: "")
    assert display.isdigit(), f"Xvfb did not start (exit code {xvfb.poll()})"
    env = dict(os.environ, DISPLAY=f":{display}")

    argv = fglaunch.fgfs_command(PHNL_08L, udp_port, "chase", aircraft="ufo", rate_hz=30, fgfs=FGFS,
                                 telnet_port=telnet_port, geometry="800x600", software_rendering=True,
                                 sound=False, extra=(f"--fg-root={FG_ROOT}",))
    trace("Xvfb up; starting " + " ".join(argv))
    log_path = out_dir / "fgfs.log"
    with open(log_path, "wb") as log:
        fg = subprocess.Popen(["dbus-run-session", "--", *argv], stdout=log, stderr=subprocess.STDOUT,
                              stdin=subprocess.DEVNULL, env=env, start_new_session=True)
    processes.append(fg)

    def fg_log_tail() -> str:
        return log_path.read_text(errors="replace")[-3000:]

    try:
        props = PropertyClient.connect_when_up(telnet_port, deadline - 60, timeout_s=60.0,
                                               alive=lambda: fg.poll() is None)
    except TimeoutError as exc:
        pytest.fail(f"{exc}; fgfs exit code {fg.poll()}; log tail:\n{fg_log_tail()}")
    trace("property server answers")
    with props:
        while (loaded := props.get("/sim/sceneryloaded")) != "true":
            trace(f"/sim/sceneryloaded = {loaded!r}")
            assert fg.poll() is None, f"fgfs exited ({fg.returncode}) while loading:\n{fg_log_tail()}"
            assert time.monotonic() < deadline - 45, "scenery did not load within the time budget"
            time.sleep(2.0)
        trace("scenery loaded")
        assert props.get("/sim/flight-model") == "null"

        # Stream the run at 30 Hz through the real sink from a thread, in real time, then keep
        # sending the held pose until told to stop: FlightGear 2020.3 blocks its main loop
        # (and so the property server) on the native-fdm socket when no packet is waiting.
        sink = FlightGearSink([f"127.0.0.1:{udp_port}"], rate_hz=30.0)
        sink.open(run_info())
        stop_streaming = threading.Event()

        def stream() -> None:
            t0, n = time.monotonic(), 0
            while not stop_streaming.is_set():
                sink.write(make_frame(**_trajectory(n / 30.0)))
                n += 1
                time.sleep(max(0.0, t0 + n / 30.0 - time.monotonic()))

        streamer = threading.Thread(target=stream, daemon=True)
        streamer.start()
        try:
            time.sleep(10.5)                       # the moving part (6 s) and some of the hold
            held = make_frame(**_trajectory(10.0))
            lat_rad, lon_rad, alt_m = LocalFrame(PHNL_08L).scene_to_geodetic(held.north_m, held.east_m,
                                                                             held.down_m)
            want_lat = math.degrees(lat_rad)
            # FlightGear shows the newest packet it read at its last frame (about 1 per second here)
            while True:
                read_lat = props.get_float("/position/latitude-deg")
                trace(f"latitude reads {read_lat!r}, sent {want_lat!r}")
                if abs(read_lat - want_lat) <= 1e-7 * abs(want_lat):
                    break
                assert time.monotonic() < deadline - 30, "FlightGear never showed the held pose"
            got = {}
            for path in ("/position/latitude-deg", "/position/longitude-deg", "/position/altitude-ft",
                         "/orientation/roll-deg", "/orientation/pitch-deg", "/orientation/heading-deg"):
                got[path] = props.get_float(path)
                trace(f"{path} = {got[path]!r}")
            print("sent:", math.degrees(lat_rad), math.degrees(lon_rad), alt_m / FT_M,
                  math.degrees(held.phi_rad), math.degrees(held.theta_rad), math.degrees(held.psi_rad))
            print("FlightGear shows:", got)
            if shutil.which("import"):
                subprocess.run(["import", "-window", "root", str(out_dir / "flightgear.png")], env=env,
                               timeout=60, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                trace("screenshot taken")
        finally:
            stop_streaming.set()
            streamer.join(timeout=5.0)
            figures = sink.close()
            trace(f"sink figures {figures}")
    assert figures["send_errors"] == 0 and figures["packets_sent"] >= 301
    trace_file.close()

    # FlightGear converts with single-precision constants: relative error about 5.5e-8
    assert got["/position/latitude-deg"] == pytest.approx(math.degrees(lat_rad), rel=1e-7)
    assert got["/position/longitude-deg"] == pytest.approx(math.degrees(lon_rad), rel=1e-7)
    assert got["/position/altitude-ft"] == pytest.approx(alt_m / FT_M, rel=1e-7, abs=0.01)
    # attitude travels as float32 radians
    assert got["/orientation/roll-deg"] == pytest.approx(math.degrees(held.phi_rad), abs=1e-4)
    assert got["/orientation/pitch-deg"] == pytest.approx(math.degrees(held.theta_rad), abs=1e-4)
    assert got["/orientation/heading-deg"] == pytest.approx(math.degrees(held.psi_rad), abs=1e-4)
