"""Cost of manual input per frame: ManualInput.poll + ManualBlender.apply with a real SDL virtual
joystick whose four axes move every frame (all four axes manual), and the keyboard window's
redraw. Prints microseconds per frame. Run: SDL_VIDEODRIVER=dummy python tools/bench_manual.py"""

import math
import os
import statistics
import time

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import pygame  # noqa: E402

from tpvrt.manual import ManualBlender, ManualInput, load_profile  # noqa: E402
from tpvrt.manual.keyboard import KeyboardWindow  # noqa: E402
from tpvrt.manual.virtual_joystick import VirtualJoystick  # noqa: E402

FRAMES = 5000
DT = 0.01


def percentile(xs, q):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(q * len(xs)))]


def main() -> None:
    pygame.display.init()
    pygame.joystick.init()
    profile = load_profile("generic-4axis")
    with VirtualJoystick("tpvrt virtual stick") as vj, \
            ManualInput(profile, ("lon", "lat", "col", "ped"), keyboard=False) as manual:
        blender = ManualBlender(profile.fade_s)
        model = (0.1, 0.0, 0.5, 0.0)
        poll_us, apply_us = [], []
        for k in range(FRAMES):
            t = k * DT
            for a in range(4):
                vj.set_axis(a, 0.5 * math.sin(t + a))
            t0 = time.perf_counter()
            manual.poll(t)
            t1 = time.perf_counter()
            blender.apply(model, manual.state, t)
            t2 = time.perf_counter()
            poll_us.append((t1 - t0) * 1e6)
            apply_us.append((t2 - t1) * 1e6)
    for name, xs in (("poll (events + 4 axes)", poll_us), ("blend (4 axes)", apply_us)):
        print(f"{name:24s} mean {statistics.fmean(xs):7.1f} us  p50 {percentile(xs, 0.5):7.1f} us  "
              f"p99 {percentile(xs, 0.99):7.1f} us  over {FRAMES} frames")
    window = KeyboardWindow()
    frame = type("F", (), {"time_s": 0.0, "phi_rad": 0.1, "theta_rad": 0.05})()
    draw_us = []
    for k in range(200):
        frame.time_s = k * 0.05
        t0 = time.perf_counter()
        window.show(frame, ("manual", "pilot", "manual", "pilot"), force=True)
        draw_us.append((time.perf_counter() - t0) * 1e6)
    print(f"{'keyboard window redraw':24s} mean {statistics.fmean(draw_us):7.1f} us  "
          f"p99 {percentile(draw_us, 0.99):7.1f} us  (at 20 Hz: "
          f"{statistics.fmean(draw_us) * 20 / 1e4:.2f} % of a core)")
    pygame.joystick.quit()
    pygame.display.quit()


if __name__ == "__main__":
    main()
