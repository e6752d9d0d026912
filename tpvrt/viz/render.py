"""A PNG of a recording as the rerun viewer shows it, without a screen (headless viewer).

Needs a Vulkan driver (Debian: mesa-vulkan-drivers libvulkan1, software rendering is fine).
Uses rerun's experimental ViewerClient (0.41): spawn headless, open the file, set the time
cursor, save a screenshot, quit (the viewer is our attached child and is shut down with us).
"""

from __future__ import annotations

import time
from pathlib import Path


def viewer_executable() -> str:
    """The real viewer binary shipped in the rerun-sdk wheel (not the Python wrapper script)."""
    import rerun_cli
    return str(Path(rerun_cli.__file__).resolve().parent / "rerun")


def screenshot_rrd(rrd_path: Path | str, png_path: Path | str, time_s: float | None = None,
                   port: int = 9877, settle_s: float = 1.5) -> Path:
    from rerun.experimental import ViewerClient
    client = ViewerClient.spawn(headless=True, port=port, hide_welcome_screen=True,
                                executable_path=viewer_executable())
    try:
        client.open(str(rrd_path))
        if time_s is not None:
            client.set_time("sim_time", duration=time_s, play_state="paused")
        time.sleep(settle_s)                    # let the viewer load and draw a frame or two
        client.save_screenshot(str(png_path))
    finally:
        client.quit()
    return Path(png_path)
