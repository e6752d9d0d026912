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
        props = PropertyClient.connect_when_up(telnet_port, deadline - 60, timeout_s=120.0,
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

        # Stream the run through the real sink in real time: the moving part (6 s) at 10 Hz, then
        # the held pose at 2 Hz for 3 s. FlightGear applies every queued packet at its next frame,
        # each with a ground-elevation query that costs tens of ms in software rendering; at
        # under 1 frame/s here, 30 Hz would pile up faster than it drains. When the stream
        # stops, FlightGear keeps showing the last packet it read.
        sink = FlightGearSink([f"127.0.0.1:{udp_port}"], rate_hz=10.0)
        sink.open(run_info())
        t0 = time.monotonic()
        for t in [k / 10.0 for k in range(61)] + [6.0 + k / 2.0 for k in range(1, 7)]:
            time.sleep(max(0.0, t0 + t - time.monotonic()))
            sink.write(make_frame(**_trajectory(t)))
        figures = sink.close()
        trace(f"streamed; sink figures {figures}")

        held = make_frame(**_trajectory(9.0))
        lat_rad, lon_rad, alt_m = LocalFrame(PHNL_08L).scene_to_geodetic(held.north_m, held.east_m, held.down_m)
        paths = ("/position/latitude-deg", "/position/longitude-deg", "/position/altitude-ft",
                 "/orientation/roll-deg", "/orientation/pitch-deg", "/orientation/heading-deg",
                 "/sim/current-view/view-number")
        while True:                 # until FlightGear has drained its queue and shows the held pose
            t_get = time.monotonic()
            values = props.get_many(paths)
            trace(f"read back in {time.monotonic() - t_get:.1f} s: {values}")
            got = dict(zip(paths, values))
            if abs(float(got[paths[0]]) - math.degrees(lat_rad)) <= 1e-7 * abs(math.degrees(lat_rad)):
                break
            assert time.monotonic() < deadline - 20, f"FlightGear never showed the held pose: {got}"
        if shutil.which("import"):
            subprocess.run(["import", "-window", "root", str(out_dir / "flightgear.png")], env=env,
                           timeout=60, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            trace("screenshot taken")
    trace_file.close()
    print("sent:", math.degrees(lat_rad), math.degrees(lon_rad), alt_m / FT_M,
          math.degrees(held.phi_rad), math.degrees(held.theta_rad), math.degrees(held.psi_rad))
    print("FlightGear shows:", got)
    view_number = got.pop("/sim/current-view/view-number")
    got = {k: float(v) for k, v in got.items()}
    assert figures["send_errors"] == 0 and figures["packets_sent"] == 67
    assert view_number == "2"                                   # the chase view asked for

    # FlightGear converts with single-precision constants: relative error about 5.5e-8
    assert got["/position/latitude-deg"] == pytest.approx(math.degrees(lat_rad), rel=1e-7)
    assert got["/position/longitude-deg"] == pytest.approx(math.degrees(lon_rad), rel=1e-7)
    assert got["/position/altitude-ft"] == pytest.approx(alt_m / FT_M, rel=1e-7, abs=0.01)
    # attitude travels as float32 radians
    assert got["/orientation/roll-deg"] == pytest.approx(math.degrees(held.phi_rad), abs=1e-4)
    assert got["/orientation/pitch-deg"] == pytest.approx(math.degrees(held.theta_rad), abs=1e-4)
    assert got["/orientation/heading-deg"] == pytest.approx(math.degrees(held.psi_rad), abs=1e-4)
