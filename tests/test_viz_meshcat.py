"""meshcat: the live sink against a real meshcat server (and its teardown), the HTML export."""

from __future__ import annotations

import base64
import os
import re
import signal
import subprocess
import sys
import time
import urllib.request

import numpy as np
import pytest
import umsgpack

from tpvrt.viz.demo import demo_frames, demo_info, write_demo_run
from tpvrt.viz.meshcat_sink import MeshcatSink, export_html


def alive(pid: int) -> bool:
    """True while the process exists and is not a zombie."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def meshcat_servers() -> set[int]:
    pids = set()
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/cmdline", "rb") as f:
                    if b"meshcat.servers.zmqserver" in f.read():
                        pids.add(int(entry))
            except OSError:
                pass
    return {p for p in pids if alive(p)}


def wait_gone(pid: int, timeout_s: float = 20.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if not alive(pid):
            return True
        time.sleep(0.05)
    return False


@pytest.fixture
def no_new_servers():
    before = meshcat_servers()
    yield
    leftover = meshcat_servers() - before
    for pid in leftover:                          # do not let a failure leak a server
        os.kill(pid, signal.SIGKILL)
    assert not leftover, f"meshcat servers left running: {leftover}"


def html_commands(html: str) -> list[dict]:
    return [umsgpack.unpackb(base64.b64decode(b))
            for b in re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)]


def test_live_sink_serves_the_scene_and_moves_the_aircraft(no_new_servers):
    frames = demo_frames("ship", duration_s=3.0, rate_hz=30.0)
    sink = MeshcatSink()
    sink.open(demo_info("ship", None))
    server_pid = sink.server.pid
    try:
        page = urllib.request.urlopen(sink.url, timeout=10).read().decode()
        assert "meshcat" in page.lower()
        for f in frames:
            sink.write(f)
        commands = html_commands(sink.vis.static_html())
    finally:
        figures = sink.close()
    assert figures["meshcat_frames"] == len(frames)
    assert not alive(server_pid)                                     # killed and reaped by close()
    paths = {c.get("path") for c in commands}
    assert {"/meshcat/tpvrt/aircraft/model", "/meshcat/tpvrt/ship/model", "/meshcat/tpvrt/scene/sea"} <= paths
    # the last aircraft transform is the last frame's pose (column-major 4x4 in meshcat)
    last = [c for c in commands if c["type"] == "set_transform" and c["path"] == "/meshcat/tpvrt/aircraft"][-1]
    m = np.array(last["matrix"]).reshape(4, 4).T
    f = frames[-1]
    np.testing.assert_allclose(m[:3, 3], [f.north_m, f.east_m, f.down_m], atol=1e-6)
    np.testing.assert_allclose(m[:3, 0], [np.cos(f.theta_rad) * np.cos(f.psi_rad),
                                          np.cos(f.theta_rad) * np.sin(f.psi_rad), -np.sin(f.theta_rad)], atol=1e-9)
    sink.close()                                                     # a second close is harmless


def test_server_dies_with_a_killed_parent(no_new_servers):
    code = ("from tpvrt.viz.meshcat_sink import MeshcatServer; import sys, time\n"
            "s = MeshcatServer(); print(s.pid, flush=True); time.sleep(120)\n")
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        server_pid = int(parent.stdout.readline())
        assert alive(server_pid)
        parent.send_signal(signal.SIGKILL)          # no atexit, no finally: only the kernel is left
        parent.wait()
        assert wait_gone(server_pid), "meshcat server outlived its killed parent"
    finally:
        if parent.poll() is None:
            parent.kill()
        parent.stdout.close()


def test_interrupted_open_leaves_no_server(no_new_servers, monkeypatch):
    import tpvrt.viz.meshcat_sink as ms

    def boom(*args):
        raise KeyboardInterrupt
    monkeypatch.setattr(ms, "draw_scene", boom)
    sink = MeshcatSink()
    with pytest.raises(KeyboardInterrupt):
        sink.open(demo_info("runway", None))
    assert sink.server is None


def test_export_html_holds_the_whole_animation(tmp_path, no_new_servers):
    run = write_demo_run(tmp_path / "run", "runway", duration_s=12.0, rate_hz=20.0)
    path = export_html(run, fps=10.0)
    assert path == run / "animation.html"
    html = path.read_text()
    assert "<script" in html and "127.0.0.1:7000" not in html        # opens without a server
    commands = html_commands(html)
    anim = [c for c in commands if c["type"] == "set_animation"]
    assert len(anim) == 1
    clips = {a["path"]: a["clip"] for a in anim[0]["animations"]}
    aircraft = clips["/meshcat/tpvrt/aircraft"]
    position = next(t for t in aircraft["tracks"] if t["name"] == ".position")
    assert aircraft["fps"] == 10.0 and len(position["keys"]) == 121   # 0 .. 12 s at 10 fps
    from tpvrt.recorder import read_frames
    frames = read_frames(run / "timeseries.csv")
    f = min(frames, key=lambda fr: abs(fr.time_s - 9.0))
    key = position["keys"][90]
    assert key["time"] == 90
    np.testing.assert_allclose(key["value"], [f.north_m, f.east_m, f.down_m], atol=1e-6)
    assert "/meshcat/tpvrt" in clips                                  # the world follows the aircraft
