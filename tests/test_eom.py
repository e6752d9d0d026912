"""Equations of motion and vehicle against hand-derived cases."""

import math

import pytest

from tpvrt.vehicle.base import MassProperties
from tpvrt.vehicle.eom import RigidBody, rk4_step
from tpvrt.vehicle.state import euler_from_quat, make_state, quat_from_euler
from tpvrt.vehicle.trim import trim
from tpvrt.vehicle.vehicle import load_vehicle

MP = MassProperties(1000.0, 1000.0, 2000.0, 2500.0, 0.0)


def integrate(body, s, t_end, dt=0.01, loads=(0, 0, 0, 0, 0, 0)):
    for _ in range(round(t_end / dt)):
        s = rk4_step(lambda x: body.derivative(x, *loads), s, dt)
    return s


def test_free_fall_matches_half_g_t_squared():
    body = RigidBody(MP)
    s = integrate(body, make_state(h_m=100.0), 2.0)
    assert s[2] == pytest.approx(-100.0 + 0.5 * 9.80665 * 4.0, abs=1e-9)
    assert s[5] == pytest.approx(9.80665 * 2.0, abs=1e-9)     # w grows down in a level body


def test_free_fall_with_pitch_resolves_gravity_into_body_axes():
    body = RigidBody(MP)
    theta = math.radians(30)
    s = integrate(body, make_state(theta_rad=theta), 1.0)
    assert s[3] == pytest.approx(-9.80665 * math.sin(theta), rel=1e-9)
    assert s[5] == pytest.approx(9.80665 * math.cos(theta), rel=1e-9)
    assert s[2] == pytest.approx(0.5 * 9.80665, rel=1e-9)     # still falls straight down in NED


def test_constant_roll_rate_integrates_to_the_expected_angle():
    body = RigidBody(MP)
    s = make_state(p_radps=0.5)
    # cancel gravity so only the rotation is left; no moments: p stays constant about a principal axis
    s = integrate(body, s, 2.0, loads=(0, 0, -MP.mass_kg * 9.80665 * 0, 0, 0, 0))
    phi, theta, psi = euler_from_quat(*s[6:10])
    assert phi == pytest.approx(1.0, abs=1e-9)
    assert theta == pytest.approx(0.0, abs=1e-12) and psi == pytest.approx(0.0, abs=1e-12)
    assert sum(x * x for x in s[6:10]) == pytest.approx(1.0, abs=1e-12)


def test_constant_yaw_rate_with_forward_speed_flies_a_circle():
    body = RigidBody(MP)
    u, r = 10.0, math.pi / 16      # half a circle in exactly 16 s
    s = make_state(h_m=0.0, u_mps=u, r_radps=r)
    # a centripetal side force keeps the velocity along the body x axis: Y = m u r; gravity held by Z
    loads = (0.0, MP.mass_kg * u * r, -MP.mass_kg * 9.80665, 0, 0, 0)
    t = math.pi / r                      # half a circle
    s = integrate(body, s, t, dt=0.005, loads=loads)
    assert s[0] == pytest.approx(0.0, abs=1e-3)
    assert s[1] == pytest.approx(2 * u / r, rel=1e-5)        # diameter to the right
    assert s[2] == pytest.approx(0.0, abs=1e-9)


def test_euler_quaternion_round_trip():
    for angles in [(0.1, -0.2, 0.3), (-1.0, 0.5, 3.0), (0.0, 1.2, -2.5)]:
        assert euler_from_quat(*quat_from_euler(*angles)) == pytest.approx(angles, abs=1e-12)


def test_trimmed_hover_stays_put():
    v = load_vehicle("lynx-linear")
    tr = trim(v, h_m=20.0)
    assert tr.converged and tr.residual < 1e-9
    v.reset(tr.state, tr.controls)
    for _ in range(1000):
        v.step(tr.controls, 0.01)
    s = v.state
    assert math.hypot(s[0], s[1]) < 1e-6 and s[2] == pytest.approx(-20.0, abs=1e-6)
    assert max(abs(x) for x in s[10:13]) < 1e-9


def test_helicopter_sits_on_the_runway_and_lifts_off():
    v = load_vehicle("lynx-linear")
    tr = trim(v, h_m=5.0)
    z_low = v.ground.lowest_point_m()
    start = make_state(h_m=z_low + 0.02, theta_rad=tr.theta_rad, phi_rad=tr.phi_rad)
    low = list(tr.controls)
    low[2] = tr.controls[2] - 0.05          # collective below hover: weight on the skids
    v.reset(start, low)
    for _ in range(300):
        v.step(low, 0.01)
    assert all(v.contact.wow)
    assert -v.state[2] == pytest.approx(z_low, abs=0.1)       # resting on its contact points
    assert abs(v.state[5]) < 0.05
    up = list(tr.controls)
    up[2] = tr.controls[2] + 0.05            # more than hover collective: it climbs away
    for _ in range(300):
        v.step(up, 0.01)
    assert not any(v.contact.wow)
    assert -v.state[2] > z_low + 1.0
