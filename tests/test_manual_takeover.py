"""ManualBlender on synthetic signals: authority per axis, bumpless takeover and release."""

import math

import pytest

from tpvrt.manual.takeover import ManualBlender, ManualState

DT = 0.01


def model_at(t):
    """Synthetic pilot-model controls, smooth and all different."""
    return (0.2 * math.sin(1.3 * t), -0.1 + 0.15 * math.cos(0.7 * t), 0.55 + 0.05 * math.sin(t),
            0.1 * math.sin(2.1 * t))


def state(values, manual, takeover=("offset", "offset", "fade", "offset"), source="joystick"):
    return ManualState(tuple(values), tuple(manual), tuple(takeover),
                       tuple(source if v is not None else None for v in values))


def run(blender, n, t0, values_at, manual_at, **kw):
    out = []
    for k in range(n):
        t = t0 + k * DT
        c, a = blender.apply(model_at(t), state(values_at(t), manual_at(t), **kw), t)
        out.append((t, c, a))
    return out


def max_step(rows, axis):
    return max(abs(b[1][axis] - a[1][axis]) for a, b in zip(rows, rows[1:]))


def model_max_step(axis, t0, n):
    return max(abs(model_at(t0 + (k + 1) * DT)[axis] - model_at(t0 + k * DT)[axis]) for k in range(n))


def test_all_pilot_passes_the_model_through():
    b = ManualBlender()
    for t, c, a in run(b, 50, 0.0, lambda t: (0.9, 0.9, 0.9, 0.9), lambda t: (False,) * 4):
        assert c == pytest.approx(model_at(t)) and a == ("pilot",) * 4


def test_offset_takeover_and_release_are_bumpless_where_a_hard_switch_jumps():
    b = ManualBlender(fade_s=0.5)
    stick = lambda t: (0.7 + 0.1 * math.sin(3 * t), None, None, None)   # deflected far from model
    manual = lambda t: (1.0 <= t < 2.0, False, False, False)
    rows = run(b, 300, 0.0, stick, manual)
    bound = model_max_step(0, 0.0, 300) + 0.1 * 3 * DT + 1.0 * DT / 0.5 + 1e-9
    assert max_step(rows, 0) <= bound
    # a hard switch would have jumped by |stick - model| ~ 0.6 at t = 1
    assert abs(stick(1.0)[0] - model_at(1.0)[0]) > 0.4
    # while manual: control = model at takeover + stick change since takeover
    t_take, c_take, _ = next(r for r in rows if r[2][0] == "manual")
    for t, c, a in rows:
        if a[0] == "manual":
            assert c[0] == pytest.approx(c_take[0] + stick(t)[0] - stick(t_take)[0])
        assert a[1:] == ("pilot",) * 3 and c[1:] == pytest.approx(model_at(t)[1:])
    # release: pilot authority at once, then the model's output again after release_s
    assert [a[0] for t, c, a in rows if t >= 2.0 - 1e-9][0] == "pilot"
    for t, c, a in rows:
        if t >= 2.5 + 1e-9:
            assert c[0] == pytest.approx(model_at(t)[0])


def test_fade_takeover_reaches_the_lever():
    b = ManualBlender(fade_s=0.5)
    lever = lambda t: (None, None, 0.9, None)
    rows = run(b, 200, 0.0, lever, lambda t: (False, False, t >= 0.5, False))
    assert max_step(rows, 2) <= model_max_step(2, 0.0, 200) + abs(0.9 - 0.5) * DT / 0.5 + 1e-9
    for t, c, a in rows:
        if t >= 1.0 + 1e-9:
            assert c[2] == pytest.approx(0.9) and a[2] == "manual"


def test_retake_during_release_fade_is_bumpless():
    b = ManualBlender(fade_s=1.0)
    stick = lambda t: (0.8, None, None, None)
    manual = lambda t: (t < 0.5 or t >= 0.8, False, False, False)
    rows = run(b, 150, 0.0, stick, manual)
    assert max_step(rows, 0) <= model_max_step(0, 0.0, 150) + 1.0 * DT / 1.0 + 1e-9


def test_source_lost_releases_and_controls_are_clamped():
    b = ManualBlender(fade_s=0.2)
    values = lambda t: (3.0 + t if t < 0.5 else None, None, None, None)   # stick gone at 0.5
    rows = run(b, 100, 0.0, values, lambda t: (True, False, False, False))
    for t, c, a in rows:
        assert -1.0 <= c[0] <= 1.0
        assert a[0] == ("manual" if t < 0.5 - 1e-9 else "pilot")
    assert max_step(rows, 0) <= model_max_step(0, 0.0, 100) + 2.0 * DT / 0.2 + 1e-9


def test_reset_hands_everything_back():
    b = ManualBlender()
    run(b, 10, 0.0, lambda t: (0.5, 0.5, 0.5, 0.5), lambda t: (True,) * 4)
    assert b.authority == ("manual",) * 4
    b.reset()
    c, a = b.apply(model_at(0.0), ManualState.none(), 0.0)
    assert a == ("pilot",) * 4 and c == pytest.approx(model_at(0.0))
