"""Responses: the linear twin and the nonlinear A109 agree for small inputs, part for large ones;
transfer functions and Bode data from the same linear system.

Tolerance (small inputs): a 0.02 step of one control (0.24 deg of cyclic, 0.3 deg of collective) flown
for 2 s; the on-axis response of the twin stays within 5 % of the nonlinear peak (measured:
under 0.5 % in hover, under 3 % at 80 kt).
"""

import numpy as np
import pytest

from tpvrt.analysis.export import export_linear
from tpvrt.analysis.linearize import linearize
from tpvrt.analysis.responses import (AXES, bode, control_lags_s, doublet_input, fly, linear_response,
                                      step_input, transfer_function)
from tpvrt.units import KT_MPS
from tpvrt.vehicle.trim import trim
from tpvrt.vehicle.vehicle import load_vehicle


@pytest.fixture(scope="module", params=[0.0, 80.0], ids=["hover", "80kt"])
def pair(request, tmp_path_factory):
    v = load_vehicle("a109")
    tr = trim(v, forward_mps=request.param * KT_MPS, h_m=300.0)
    path = export_linear(v, tr, str(tmp_path_factory.mktemp("twin") / "twin.toml"))
    tw = load_vehicle(str(path))
    trt = trim(tw, forward_mps=request.param * KT_MPS, h_m=300.0)
    return request.param, v, tr, tw, trt, linearize(v, tr)


def _rel(a, b, name):
    ya, yb = a.of(name), b.of(name)
    return float(np.max(np.abs(ya - yb)) / np.max(np.abs(ya)))


@pytest.mark.parametrize("axis, control, output", AXES)
def test_small_steps_match(pair, axis, control, output):
    _, v, tr, tw, trt, ls = pair
    fn = step_input(control, 0.02)
    a = fly(v, tr, fn, 2.0)
    b = fly(tw, trt, fn, 2.0)
    assert np.max(np.abs(a.of(output))) > 1e-3
    assert _rel(a, b, output) < 0.05
    c = linear_response(ls, fn, 2.0, lags_s=control_lags_s(v))
    assert _rel(a, c, output) < 0.06


def test_large_inputs_diverge(pair):
    """A 0.3 collective step: induced-velocity and power nonlinearity the twin does not have."""
    kt, v, tr, tw, trt, _ = pair
    fn = step_input("col_norm", 0.3)
    a = fly(v, tr, fn, 3.0)
    b = fly(tw, trt, fn, 3.0)
    assert _rel(a, b, "w_mps") > 0.05


def test_doublet_returns_controls_to_trim(pair):
    _, v, tr, *_ = pair
    r = fly(v, tr, doublet_input("lat_norm", 0.05, t0_s=0.2, width_s=0.5), 2.0)
    j = 1
    assert r.controls[j, r.t_s < 0.2].max() == 0.0
    assert r.controls[j, (r.t_s > 0.25) & (r.t_s < 0.65)].min() == pytest.approx(0.05)
    assert r.controls[j, (r.t_s > 0.75) & (r.t_s < 1.15)].max() == pytest.approx(-0.05)
    assert r.controls[j, r.t_s > 1.3].max() == 0.0


@pytest.mark.parametrize("axis, control, output", AXES)
def test_transfer_function_and_bode(pair, axis, control, output):
    *_, ls = pair
    tf = transfer_function(ls, output, control)
    eig = np.linalg.eigvals(ls.a)
    for p in tf.poles:
        assert np.min(np.abs(eig - p)) < 1e-6
    assert np.isfinite(tf.gain) and tf.gain != 0.0
    w, mag, ph = bode(ls, output, control, np.array([0.1, 1.0, 10.0]))
    # the factored form gives the same frequency response
    s = 1j * w
    h = tf.gain * np.prod([s - z for z in tf.zeros], axis=0) / np.prod([s - p for p in tf.poles], axis=0)
    assert np.allclose(20 * np.log10(np.abs(h)), mag, atol=0.05)
