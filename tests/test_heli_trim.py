"""Trim of the A109: hover against the hand check, the power bucket, attitude trend, honest failure."""

import math

import pytest

from tpvrt.units import HP_W, KT_MPS, FT_M
from tpvrt.vehicle.trim import trim
from tpvrt.vehicle.vehicle import load_vehicle

LB_N = 4.4482216
TIGHT = 1e-8     # m/s^2 and rad/s^2 left after trim


@pytest.fixture(scope="module")
def a109():
    return load_vehicle("a109")


def test_hover_trim_matches_the_hand_check(a109):
    tr = trim(a109, h_m=10.7)
    assert tr.converged and tr.residual < TIGHT
    out = tr.outputs
    # flight-data.md hand check: ~600 hp total, v_i ~33 ft/s, tail thrust ~310 lb, C_T ~0.0042
    assert 560 < out["power_total_w"] / HP_W < 680
    assert 30 < out["induced_velocity_mps"] / FT_M < 37
    assert 280 < out["tail_thrust_n"] / LB_N < 420
    assert 0.0040 < out["ct"] < 0.0046
    # thrust carries the weight plus the downloads on fuselage and tail (a few percent)
    w = a109.mass.mass_kg * 9.80665
    assert 1.0 < out["thrust_n"] / w < 1.08
    assert 0.3 < tr.controls[2] < 0.8      # collective near mid travel
    assert tr.controls[3] < 0              # left pedal in hover (anticlockwise rotor)


def test_speed_sweep_power_bucket_and_attitude(a109):
    speeds = (0, 40, 60, 80, 140)
    res = []
    guess = None
    for kt in speeds:
        tr = trim(a109, forward_mps=kt * KT_MPS, h_m=300.0, guess=guess)
        assert tr.converged and tr.residual < TIGHT, (kt, tr.message)
        res.append(tr)
        guess = tr
    power = [r.outputs["power_total_w"] for r in res]
    i_min = power.index(min(power))
    assert 40 <= speeds[i_min] <= 80
    assert power[0] > 1.3 * min(power) and power[-1] > 1.3 * min(power)
    theta = [r.theta_rad for r in res]
    assert all(a > b for a, b in zip(theta, theta[1:])), theta     # nose down grows with speed
    assert theta[-1] < 0


def test_climb_and_sideward_and_turn(a109):
    level = trim(a109, forward_mps=60 * KT_MPS, h_m=300.0)
    climb = trim(a109, forward_mps=60 * KT_MPS, climb_mps=1000 * FT_M / 60, h_m=300.0)
    assert climb.converged and climb.residual < TIGHT
    # climb power ~ W * climb rate added
    extra = climb.outputs["power_total_w"] - level.outputs["power_total_w"]
    assert extra == pytest.approx(a109.mass.mass_kg * 9.80665 * 1000 * FT_M / 60, rel=0.3)
    side = trim(a109, sideward_mps=10 * KT_MPS, h_m=300.0)
    assert side.converged and side.residual < TIGHT
    assert side.phi_rad > trim(a109, h_m=300.0).phi_rad       # bank into a rightward drift
    turn = trim(a109, forward_mps=60 * KT_MPS, turn_rate_radps=0.1, h_m=300.0)
    assert turn.converged and turn.residual < TIGHT
    bank = math.atan(60 * KT_MPS * 0.1 / 9.80665)
    assert turn.phi_rad == pytest.approx(bank, abs=math.radians(2.0))


def test_impossible_trim_is_reported_not_hidden(a109):
    tr = trim(a109, forward_mps=260 * KT_MPS, h_m=300.0)
    assert not tr.converged
    assert tr.message.startswith("not converged")


def test_linear_vehicle_still_trims():
    v = load_vehicle("lynx-linear")
    tr = trim(v, h_m=20.0)
    assert tr.converged and tr.residual < 1e-9
