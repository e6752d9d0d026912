"""Joystick input through a real SDL virtual joystick (pygame's own libSDL2, no mocks): mapping,
per-axis takeover in a frame loop, buttons and hat trim, hot-plug mid-run, two-device profiles."""

import math
import os

import pytest

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")


from tpvrt.manual import ManualBlender, ManualInput, load_profile  # noqa: E402
from tpvrt.manual.virtual_joystick import VirtualJoystick  # noqa: E402

DT = 0.01




def model_at(t):
    return (0.2 * math.sin(1.3 * t), -0.1 + 0.15 * math.cos(0.7 * t), 0.55 + 0.05 * math.sin(t),
            0.1 * math.sin(2.1 * t))


def profile(tmp_path, text):
    path = tmp_path / "p.toml"
    path.write_text(text)
    return load_profile(path)


STICK = """
fade_s = 0.5
[devices.stick]
name = "tpvrt virtual"
trim_hat = 0
[devices.stick.buttons]
all_manual = 0
toggle_lon = 1
toggle_col = 2
pause = 3
reset = 4
[axes.lat]
axis = 0
invert = true
deadzone = 0.1
expo = 0.5
[axes.lon]
axis = 1
range = [-0.8, 0.6]
center = 0.1
trim_step = 0.05
[axes.ped]
axis = 2
deadzone = 0.1
[axes.col]
axis = 3
invert = true
"""


# (device axis, raw value, control index, expected control value): see test_manual_profile.py
MAPPING = [
    (0, 0.55, 1, -0.3125),   # lat: invert, deadzone 0.1, expo 0.5
    (0, -0.05, 1, 0.0),      # inside the deadzone
    (1, 0.35, 0, 0.5),       # lon: calibrated range [-0.8, 0.6] about 0.1
    (1, -0.35, 0, -0.5),
    (2, -0.55, 3, -0.5),     # ped: deadzone 0.1
    (3, 0.5, 2, 0.25),       # col: inverted lever, raw 0.5 -> u 0.75 -> 0.25
    (3, -1.0, 2, 1.0),
]


@pytest.mark.parametrize("axis, raw, control, expected", MAPPING)
def test_axis_values_map_through_the_profile(sdl, tmp_path, axis, raw, control, expected):
    with VirtualJoystick("tpvrt virtual stick") as vj:
        manual = ManualInput(profile(tmp_path, STICK), keyboard=False)
        events = manual.open()
        assert [e.kind for e in events] == ["connected"]
        vj.set_axis(axis, raw)
        manual.poll(0.0)
        assert manual.state.values[control] == pytest.approx(expected, abs=2e-4)  # int16 steps
        assert manual.state.source == ("joystick",) * 4
        manual.close()


def fly(manual, blender, vj, t0, n, stick_at=None, actions=None):
    """The run loop in miniature: move the stick, poll, blend; returns rows (t, controls,
    authority, events)."""
    rows = []
    for k in range(n):
        t = t0 + k * DT
        if stick_at is not None:
            for axis, value in stick_at(t).items():
                vj.set_axis(axis, value)
        if actions and k in actions:
            actions[k]()
        events = manual.poll(t)
        controls, authority = blender.apply(model_at(t), manual.state, t)
        rows.append((t, controls, authority, events))
    return rows


def test_manual_axis_follows_the_stick_others_stay_with_the_model(sdl, tmp_path):
    p = profile(tmp_path, STICK)
    with VirtualJoystick("tpvrt virtual stick") as vj, ManualInput(p, ("lon",), keyboard=False) as manual:
        blender = ManualBlender(p.fade_s)
        stick = lambda t: {1: 0.1 + 0.4 * math.sin(2.0 * t), 0: 0.7, 3: -0.3}
        rows = fly(manual, blender, vj, 0.0, 200, stick)
        shaped = lambda t: p.axes["lon"].shape(stick(t)[1])
        t0, c0 = rows[1][0], rows[1][1]
        for t, c, a, _ in rows[1:]:
            assert a == ("manual", "pilot", "pilot", "pilot")
            assert c[0] == pytest.approx(c0[0] + shaped(t) - shaped(t0), abs=1e-3)
            assert c[1:] == pytest.approx(model_at(t)[1:], abs=1e-12)
        # it does move with the stick (not just the model)
        assert max(r[1][0] for r in rows) - min(r[1][0] for r in rows) > 0.5


def test_takeover_and_release_by_buttons_are_bumpless(sdl, tmp_path):
    p = profile(tmp_path, STICK)
    with VirtualJoystick("tpvrt virtual stick") as vj, ManualInput(p, keyboard=False) as manual:
        blender = ManualBlender(p.fade_s)
        # stick far aft and lever far up before anyone takes over: a hard switch would jump
        stick = lambda t: {1: 0.5, 3: -0.9}
        press = lambda b: (lambda: (vj.press(b), ))
        release = lambda b: (lambda: (vj.release(b), ))
        actions = {100: press(1), 101: release(1), 110: press(2), 111: release(2),
                   200: press(1), 201: release(1), 210: press(2), 211: release(2)}
        rows = fly(manual, blender, vj, 0.0, 320, stick, actions)
    auth = [r[2] for r in rows]
    assert auth[99][0] == "pilot" and auth[100][0] == "manual" and auth[200][0] == "pilot"
    assert auth[109][2] == "pilot" and auth[110][2] == "manual" and auth[210][2] == "pilot"
    kinds = [e.kind for r in rows for e in r[3]]
    assert kinds.count("authority") == 4
    for axis in (0, 2):
        steps = [abs(b[1][axis] - a[1][axis]) for a, b in zip(rows, rows[1:])]
        model_steps = [abs(model_at(b[0])[axis] - model_at(a[0])[axis]) for a, b in zip(rows, rows[1:])]
        assert max(steps) <= max(model_steps) + 1.0 * DT / p.fade_s + 1e-6
    lever = p.axes["col"].shape(-0.9)
    assert abs(lever - model_at(1.1)[2]) > 0.3            # the jump a hard switch would make
    assert rows[170][1][2] == pytest.approx(lever, abs=1e-3)  # the fade has reached the lever
    assert rows[-1][1] == pytest.approx(model_at(rows[-1][0]))  # all back with the model


def test_buttons_pause_reset_and_hat_trim(sdl, tmp_path):
    p = profile(tmp_path, STICK)
    with VirtualJoystick("tpvrt virtual stick") as vj, ManualInput(p, ("lon", "lat"), keyboard=False) as manual:
        manual.poll(0.0)
        before = manual.state.values
        vj.press(3)               # a virtual device is sampled at each pump: poll per change
        assert [e.kind for e in manual.poll(0.005)] == ["pause"]
        vj.release(3)
        vj.press(4)
        vj.set_hat(0, (0, 1))     # hat forward: nose-down trim, lon - one step
        kinds = [e.kind for e in manual.poll(0.01)]
        assert kinds == ["reset", "trim"]
        vj.set_hat(0, (0, 0))
        vj.set_hat(0, (1, 0))     # hat right: lat + one step
        manual.poll(0.02)
        after = manual.state.values
        assert after[0] == pytest.approx(before[0] - 0.05)
        assert after[1] == pytest.approx(before[1] + 0.02)
        vj.press(0)               # all manual: the two manual ones stay, the others join
        events = manual.poll(0.03)
        assert manual.state.manual == (True, True, True, True)
        assert {e.axis for e in events} == {"col", "ped"}


def test_unplugged_stick_hands_back_and_replug_offers_it_again(sdl, tmp_path):
    p = profile(tmp_path, STICK)
    vj = VirtualJoystick("tpvrt virtual stick")
    try:
        with ManualInput(p, ("lon", "col"), keyboard=False) as manual:
            blender = ManualBlender(p.fade_s)
            stick = lambda t: {1: 0.45, 3: -0.6} if vj.attached else {}
            rows = fly(manual, blender, vj, 0.0, 100, stick)
            assert rows[-1][2] == ("manual", "pilot", "manual", "pilot")
            vj.detach()                                   # pulled mid-run
            rows += fly(manual, blender, vj, 1.0, 100, stick)
            pulled = rows[100]
            assert [e.kind for e in pulled[3]] == ["disconnected"]
            assert "lon, col back to the pilot model" in pulled[3][0].text
            assert pulled[2] == ("pilot",) * 4                    # at once
            for axis in (0, 2):                                   # and without a jump
                assert abs(pulled[1][axis] - rows[99][1][axis]) < 0.03
            assert rows[-1][1] == pytest.approx(model_at(rows[-1][0]))  # model flies again
            assert manual.state.source == (None,) * 4

            vj.attach()                                    # plugged back in
            rows += fly(manual, blender, vj, 2.0, 10, stick)
            back = [e for r in rows[200:] for e in r[3]]
            assert [e.kind for e in back] == ["connected", "info"]
            assert rows[-1][2] == ("pilot",) * 4                  # offered, not grabbed
            vj.press(1)
            rows += fly(manual, blender, vj, 2.1, 50, lambda t: {1: 0.1 + 0.3 * math.sin(5 * t)})
            assert rows[-1][2][0] == "manual"
            t_take, c_take = rows[210][0], rows[210][1][0]
            assert c_take == pytest.approx(model_at(t_take)[0], abs=0.02)
            shaped = p.axes["lon"].shape
            for t, c, a, _ in rows[211:]:
                assert c[0] == pytest.approx(
                    c_take + shaped(0.1 + 0.3 * math.sin(5 * t)) - shaped(0.1 + 0.3 * math.sin(5 * t_take)),
                    abs=2e-3)
    finally:
        vj.detach()


def test_resume_on_replug_retakes_the_axes(sdl, tmp_path):
    p = profile(tmp_path, "resume_on_replug = true\n" + STICK)
    with VirtualJoystick("tpvrt virtual stick") as vj, ManualInput(p, ("ped",), keyboard=False) as manual:
        blender = ManualBlender(p.fade_s)
        fly(manual, blender, vj, 0.0, 5)
        vj.detach()
        assert fly(manual, blender, vj, 0.05, 5)[-1][2][3] == "pilot"
        vj.attach()
        rows = fly(manual, blender, vj, 0.1, 5)
        assert [e.kind for e in rows[0][3]] == ["connected", "authority"]
        assert rows[-1][2][3] == "manual"


def test_other_devices_are_ignored(sdl, tmp_path):
    p = profile(tmp_path, STICK)
    with VirtualJoystick("some gamepad", axes=6, buttons=4, hats=0) as pad, \
            VirtualJoystick("tpvrt virtual stick") as vj, ManualInput(p, ("lon",), keyboard=False) as manual:
        manual.poll(0.0)
        assert manual.joysticks.name("stick") == "tpvrt virtual stick"
        pad.set_axis(1, 0.9)
        pad.press(1)
        vj.set_axis(1, 0.1)
        assert manual.poll(0.01) == []
        assert manual.state.values[0] == pytest.approx(0.0, abs=1e-3)
        pad.detach()
        assert manual.poll(0.02) == [] and manual.state.manual[0]


def test_stick_and_throttle_profile_with_two_devices(sdl):
    p = load_profile("stick-throttle")
    with VirtualJoystick("Thrustmaster TWCS Throttle", axes=6, buttons=8, hats=0) as throttle, \
            VirtualJoystick("Thrustmaster T.16000M", axes=4, buttons=16, hats=1) as stick, \
            ManualInput(p, ("lon", "lat", "col", "ped"), keyboard=False) as manual:
        blender = ManualBlender(p.fade_s)
        stick.set_axis(1, 0.5)
        throttle.set_axis(2, -1.0)        # lever fully forward: inverted -> col 1
        throttle.set_axis(5, 0.0)
        manual.poll(0.0)
        assert manual.state.values[2] == pytest.approx(1.0, abs=1e-4)
        assert manual.state.values[0] == pytest.approx(p.axes["lon"].shape(0.5), abs=1e-3)
        assert manual.state.manual == (True,) * 4
        blender.apply(model_at(0.0), manual.state, 0.0)
        throttle.detach()                 # only the throttle goes
        events = manual.poll(0.01)
        _, authority = blender.apply(model_at(0.01), manual.state, 0.01)
        assert "joystick 'throttle' disconnected; col, ped back" in events[0].text
        assert authority == ("manual", "manual", "pilot", "pilot")
