"""Opt-in (`-m viewer`): render recording.rrd with the headless rerun viewer and look at the PNG.

Needs a Vulkan driver: apt-get install -y mesa-vulkan-drivers libvulkan1."""

from __future__ import annotations

import socket

import numpy as np
import pytest

from tpvrt.viz.demo import demo_frames, demo_info
from tpvrt.viz.rerun_sink import log_finished_run

pytestmark = pytest.mark.viewer


@pytest.fixture(autouse=True)
def only_when_asked(request):
    if "viewer" not in (request.config.getoption("markexpr") or ""):
        pytest.skip("opt-in: run with -m viewer")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def colour_share(rgb: np.ndarray, colour, tol=30) -> float:
    return float(np.mean(np.all(np.abs(rgb.astype(int) - np.array(colour)) < tol, axis=-1)))


@pytest.mark.parametrize("kind, time_s, ground", [("runway", 14.0, (62, 90, 48)), ("ship", 30.0, (20, 48, 82))])
def test_headless_viewer_renders_the_scene(tmp_path, kind, time_s, ground):
    from PIL import Image
    from tpvrt.viz.render import screenshot_rrd
    rrd = log_finished_run(demo_frames(kind, 40.0, 30.0), demo_info(kind, tmp_path))
    png = screenshot_rrd(rrd, tmp_path / f"{kind}.png", time_s=time_s, port=free_port())
    rgb = np.asarray(Image.open(png).convert("RGB"))
    assert rgb.shape[0] >= 600 and rgb.shape[1] >= 800
    view3d = rgb[: int(rgb.shape[0] * 0.9), : int(rgb.shape[1] * 0.55)]  # the 3D view: left 3/5
    assert colour_share(view3d, ground) > 0.05, "no ground/sea in the 3D view"
    assert view3d.std() > 20, "a flat image"
