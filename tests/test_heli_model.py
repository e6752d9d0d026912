"""The nonlinear minimum-complexity helicopter (kind heffley) and the ISA atmosphere."""

import math
import random
from pathlib import Path

import pytest

from tpvrt.errors import ConfigError
from tpvrt.units import FT_M
from tpvrt.vehicle.atmosphere import density_altitude_m, isa, isa_density
from tpvrt.vehicle.state import make_state
from tpvrt.vehicle.trim import trim
from tpvrt.vehicle.vehicle import load_vehicle

LB_N = 4.4482216


@pytest.fixture(scope="module")
def a109():
    return load_vehicle("a109")


# ICAO standard atmosphere table, geopotential altitude
@pytest.mark.parametrize("h_m, t_k, p_pa, rho", [(0.0, 288.15, 101325.0, 1.2250), (5000.0, 255.65, 54020.0, 0.73612),
                                                 (11000.0, 216.65, 22632.0, 0.36392),
                                                 (15000.0, 216.65, 12045.0, 0.19367)])
def test_isa_table_values(h_m, t_k, p_pa, rho):
    t, p, d = isa(h_m)
    assert t == pytest.approx(t_k, abs=0.01)
    assert p == pytest.approx(p_pa, rel=2e-4)
    assert d == pytest.approx(rho, rel=2e-4)


def test_density_altitude_inverts_isa():
    assert density_altitude_m(isa_density(3000.0)) == pytest.approx(3000.0, abs=0.5)


def test_rotor_constants_match_the_hand_check(a109):
    m = a109.model
    assert m.main.omega_radps == pytest.approx(40.3, abs=0.05)
    assert m.main.tip_speed_mps / FT_M == pytest.approx(726, abs=1)
    assert m.main.solidity == pytest.approx(0.078, abs=0.001)
    assert m.lock_number(1.225) == pytest.approx(7.4, abs=0.1)


def test_controls_act_in_the_pilot_convention(a109):
    """Aft stick pitches nose up, right stick rolls right, right pedal yaws right, collective lifts."""
    tr = trim(a109, h_m=100.0)
    base = a109.derivative(tr.state, tr.controls)
    for j, idx, sign in ((0, 11, +1), (1, 10, +1), (3, 12, +1), (2, 5, -1)):
        c = list(tr.controls)
        c[j] += 0.05
        d = a109.derivative(tr.state, c)
        assert sign * (d[idx] - base[idx]) > 0, (j, idx)


def test_internal_iterations_are_converged(a109):
    """The fixed iteration limits give the same loads as many more iterations (no iteration noise)."""
    m = a109.model
    rnd = random.Random(4)
    worst = 0.0
    for _ in range(200):
        s = make_state(h_m=50, u_mps=rnd.uniform(-10, 75), v_mps=rnd.uniform(-10, 10), w_mps=rnd.uniform(-5, 5),
                       p_radps=rnd.uniform(-0.5, 0.5), q_radps=rnd.uniform(-0.5, 0.5), r_radps=rnd.uniform(-0.5, 0.5))
        act = [rnd.uniform(6, 18), rnd.uniform(-8, 8), rnd.uniform(-6, 6), rnd.uniform(0, 20)]
        a = m.forces_moments(s, act, a109.air)
        saved = m.passes, m.newton_iterations
        m.passes, m.newton_iterations = 40, 30
        b = m.forces_moments(s, act, a109.air)
        m.passes, m.newton_iterations = saved
        worst = max(worst, max(abs(x - y) / (abs(y) + 100.0) for x, y in zip(a, b)))
    assert worst < 1e-9


def test_no_nan_anywhere_within_control_limits(a109):
    """Corners of the control box held for 3 s from hover and from 100 kt, then random controls."""
    rnd = random.Random(7)
    for kt in (0.0, 100.0):
        tr = trim(a109, forward_mps=kt * 0.514444, h_m=500.0)
        assert tr.converged
        corners = [(1, 1, 1, 1), (-1, -1, 0, -1), (1, -1, 0, 1), (-1, 1, 1, -1), (0, 0, 0, 0), (0, 0, 1, 0)]
        for c in corners:
            a109.reset(tr.state, tr.controls)
            for _ in range(300):
                a109.step(c, 0.01)
            assert all(math.isfinite(x) for x in a109.state), c
        a109.reset(tr.state, tr.controls)
        for _ in range(500):
            a109.step((rnd.uniform(-1, 1), rnd.uniform(-1, 1), rnd.uniform(0, 1), rnd.uniform(-1, 1)), 0.01)
        assert all(math.isfinite(x) for x in a109.state)
        assert all(math.isfinite(x) for x in a109.extra_outputs().values())


def test_rests_on_its_skids_with_collective_down(a109):
    """Low collective on the ground: all four contact points loaded, carrying (most of) the weight."""
    z = a109.ground.lowest_point_m()
    a109.reset(make_state(h_m=z - 0.02), [0.0, 0.0, 0.0, 0.0])
    for _ in range(300):
        a109.step([0.0, 0.0, 0.0, 0.0], 0.01)
    w = a109.mass.mass_kg * 9.80665
    assert all(a109.contact.wow)
    assert 0.6 * w < a109.contact.normal_load_n < 1.05 * w
    assert abs(a109.state[3]) < 0.05 and abs(a109.state[4]) < 0.05


def test_unknown_key_in_the_model_table_is_an_error(tmp_path):
    src = Path(load_vehicle("a109").file).read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(src.replace("hinge_offset_ft = 0.5", "hinge_offset_ft = 0.5\nhinge_ofset_ft = 0.5"))
    with pytest.raises(ConfigError) as exc:
        load_vehicle(str(bad))
    assert "main_rotor" in str(exc.value) and "hinge_ofset_ft" in str(exc.value)
