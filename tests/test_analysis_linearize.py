"""Numerical derivatives of the A109: step-size independence, the linear twin's eigenvalues, modes."""

import numpy as np
import pytest

from tpvrt.analysis.export import export_linear
from tpvrt.analysis.linearize import linearize
from tpvrt.units import KT_MPS
from tpvrt.vehicle.trim import trim
from tpvrt.vehicle.vehicle import load_vehicle


@pytest.fixture(scope="module")
def a109():
    return load_vehicle("a109")


@pytest.fixture(scope="module", params=[0.0, 80.0], ids=["hover", "80kt"])
def point(request, a109):
    tr = trim(a109, forward_mps=request.param * KT_MPS, h_m=300.0)
    assert tr.converged
    return request.param, tr, linearize(a109, tr)


def test_central_differences_agree_with_a_finer_step(a109, point):
    _, tr, ls = point
    fine = linearize(a109, tr, scale=0.25)
    assert np.max(np.abs(ls.a - fine.a)) < 1e-4 * np.max(np.abs(ls.a))
    assert np.max(np.abs(ls.b - fine.b)) < 1e-4 * np.max(np.abs(ls.b))


def test_linear_twin_has_the_same_eigenvalues(a109, point, tmp_path):
    kt, tr, ls = point
    twin = load_vehicle(str(export_linear(a109, tr, str(tmp_path / "twin.toml"))))
    assert twin.kind == "linear"
    trt = trim(twin, forward_mps=kt * KT_MPS, h_m=300.0)
    assert trt.converged
    assert np.allclose(trt.controls, tr.controls, atol=1e-6)
    lt = linearize(twin, trt)
    e_nl = np.sort_complex(np.linalg.eigvals(ls.a))
    e_tw = np.sort_complex(np.linalg.eigvals(lt.a))
    assert np.max(np.abs(e_nl - e_tw)) < 1e-6
    assert np.max(np.abs(ls.a - lt.a)) < 1e-6
    assert np.max(np.abs(ls.b - lt.b)) < 1e-3 * np.max(np.abs(ls.b))


def test_modes_are_named_and_match_the_matrix(point):
    kt, _, ls = point
    modes = ls.modes()
    eig = np.linalg.eigvals(ls.a)
    for m in modes:
        assert np.min(np.abs(eig - m.eigenvalue)) < 1e-9
    names = [m.name for m in modes]
    assert "roll subsidence" in names
    assert "heading (neutral)" in names
    if kt > 0:
        assert "Dutch-roll-like" in names


def test_derivative_signs_and_units(point):
    _, _, ls = point
    d = ls.derivative_table()
    for name in ("Lp", "Mq", "Zw", "Nr", "Xu", "Yv", "Z_col_norm"):
        assert d[name]["value"] < 0, name
    for name in ("M_lon_norm", "L_lat_norm", "N_ped_norm"):
        assert d[name]["value"] > 0, name
    assert d["Mu"]["unit"] == "(rad/s/s)/(m/s)"
    assert d["Zw"]["unit"] == "(m/s/s)/(m/s)"
