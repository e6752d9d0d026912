"""Keyboard fallback from posted pygame key events, in its real (dummy-driver) window."""

import os
from types import SimpleNamespace

import pytest

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import pygame  # noqa: E402

from tpvrt.manual import ManualBlender, ManualInput, load_profile  # noqa: E402
from tpvrt.manual.keyboard import COLLECTIVE_RATE_PER_S, DEFLECTION, KeyboardWindow  # noqa: E402

DT = 0.01
MODEL = (0.1, -0.05, 0.5, 0.02)




def key(kind, k):
    pygame.event.post(pygame.event.Event(kind, key=k, mod=0, unicode="", scancode=0))


def fly(manual, blender, t0, n):
    rows = []
    for k in range(n):
        t = t0 + k * DT
        events = manual.poll(t)
        rows.append((t, *blender.apply(MODEL, manual.state, t), events))
    return rows


def test_keys_drive_the_manual_axes(sdl):
    with ManualInput(None, ("lon", "col"), keyboard=True) as manual:
        blender = ManualBlender()
        rows = fly(manual, blender, 0.0, 5)
        assert rows[-1][2] == ("manual", "pilot", "manual", "pilot")
        assert rows[-1][1] == pytest.approx(MODEL)            # bumpless: keys at rest = model
        key(pygame.KEYDOWN, pygame.K_DOWN)                    # pull aft: lon +
        key(pygame.KEYDOWN, pygame.K_w)                       # collective up
        key(pygame.KEYDOWN, pygame.K_RIGHT)                   # lat is not manual: ignored
        rows = fly(manual, blender, 0.05, 50)
        c = rows[-1][1]
        assert c[0] == pytest.approx(MODEL[0] + DEFLECTION)   # full key deflection reached
        # held from the poll before the key event (t = 0.04) to the last one (0.54)
        assert c[2] == pytest.approx(MODEL[2] + COLLECTIVE_RATE_PER_S * 0.50, abs=1e-9)
        assert c[1] == MODEL[1] and c[3] == MODEL[3]
        key(pygame.KEYUP, pygame.K_DOWN)
        key(pygame.KEYUP, pygame.K_w)
        rows = fly(manual, blender, 0.55, 50)
        assert rows[-1][1][0] == pytest.approx(MODEL[0])      # cyclic springs back
        assert rows[-1][1][2] == pytest.approx(c[2])          # the lever stays


def test_keys_toggle_authority_trim_and_run_control(sdl):
    with ManualInput(None, (), keyboard=True) as manual:
        blender = ManualBlender()
        key(pygame.KEYDOWN, pygame.K_2)
        key(pygame.KEYUP, pygame.K_2)
        rows = fly(manual, blender, 0.0, 1)
        assert [e.kind for e in rows[0][3]] == ["authority"]
        for k in (pygame.K_j, pygame.K_p, pygame.K_r, pygame.K_ESCAPE):
            key(pygame.KEYDOWN, k)
            key(pygame.KEYUP, k)
        rows = fly(manual, blender, 0.01, 3)
        assert [e.kind for e in rows[0][3]] == ["trim", "pause", "reset", "quit"]
        assert rows[-1][2] == ("pilot", "manual", "pilot", "pilot")
        assert rows[-1][1][1] == pytest.approx(MODEL[1] - 0.02)   # trim left after takeover
        key(pygame.KEYDOWN, pygame.K_m)                           # all manual
        assert fly(manual, blender, 0.1, 1)[0][2] == ("manual",) * 4
        key(pygame.KEYDOWN, pygame.K_m)                           # and all back
        assert fly(manual, blender, 0.2, 1)[0][2] == ("pilot",) * 4


def test_no_joystick_falls_back_to_the_keyboard(sdl):
    manual = ManualInput(load_profile("generic-4axis"), ("ped",), keyboard="auto")
    events = manual.open()
    assert [e.text for e in events] == ["keyboard input window open (no joystick found)"]
    assert manual.state.source == ("keyboard",) * 4 and manual.state.manual[3]
    key(pygame.KEYDOWN, pygame.K_a)
    manual.poll(0.0)
    manual.poll(0.1)
    assert manual.state.values[3] == pytest.approx(-0.15)
    manual.close()


def test_no_source_at_all_keeps_the_model(sdl):
    manual = ManualInput(load_profile("generic-4axis"), ("lon",), keyboard=False)
    events = manual.open()
    assert events[0].kind == "authority" and "stays with the pilot model" in events[0].text
    manual.poll(0.0)
    controls, authority = ManualBlender().apply(MODEL, manual.state, 0.0)
    assert authority == ("pilot",) * 4 and controls == MODEL
    manual.close()


def test_window_shows_authority(sdl):
    window = KeyboardWindow()
    frame = SimpleNamespace(time_s=1.0, segment="hover", x_m=10.0, y_m=0.0, h_m=5.0, phi_rad=0.2,
                            theta_rad=0.05, psi_rad=0.0, groundspeed_mps=0.0, lon_norm=0.1,
                            lat_norm=0.0, col_norm=0.5, ped_norm=0.0)
    assert window.show(frame, ("manual", "pilot", "pilot", "manual"))
    assert not window.show(frame, ("manual", "pilot", "pilot", "manual"))   # same frame time
    box = lambda i: window.surface.get_at((180 + 68 * i + 50, 158))[:3]
    assert box(0) == box(3) == (40, 160, 70) and box(1) == box(2) == (70, 70, 80)
    # banked right, the horizon's right end stands higher (smaller y) than its left end;
    # pitched up, it sits below the centre (y 90): derived for phi 0.2, theta 0.05 rad
    horizon_y = lambda x: [y for y in range(250) if window.surface.get_at((x, y))[:3] == (240, 200, 80)]
    left, right = horizon_y(40), horizon_y(130)
    assert left and right
    assert sum(left) / len(left) == pytest.approx(106.4, abs=2.0)
    assert sum(right) / len(right) == pytest.approx(88.2, abs=2.0)
    assert window.draws == 1
