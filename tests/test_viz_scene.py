"""What the viewers draw for the real scenes (scenes/*.toml through tpvrt.task.scene)."""

from __future__ import annotations

import numpy as np
import pytest

from tpvrt.sinks.base import RunInfo
from tpvrt.task.scene import load_scene
from tpvrt.viz.scene_geometry import quaternion_xyzw, quaternions_xyzw, scene_geometry

FT_M = 0.3048


def info_for(name: str) -> RunInfo:
    scene = load_scene(name)
    return RunInfo(scene.name, scene.kind, scene.reference, "v", "p", None, scene=scene)


def mesh(geometry, name):
    return next(m for m in geometry.fixed if m.name == name)


def test_depart_abort_runway_threshold_and_markers():
    geo = scene_geometry(info_for("depart-abort"))
    assert geo.kind == "runway" and geo.heading_rad == pytest.approx(np.pi / 2)
    pavement = mesh(geo, "runway").vertices_m
    paint = pavement[:, 2] < -0.01
    # the scene's threshold is 300 m behind the task origin (the markings start there, the paved
    # overrun 60 m before it); the runway is 45.72 m wide and about 3748 m long
    assert pavement[paint][:, 0].min() == pytest.approx(-300.0, abs=0.5)
    assert pavement[:, 0].min() == pytest.approx(-360.0, abs=0.5)
    assert np.ptp(pavement[:, 1]) == pytest.approx(45.72, rel=0.01)
    assert pavement[:, 0].max() == pytest.approx(-300.0 + 3748.0 + 60.0, rel=0.01)
    start, end = mesh(geo, "marker_0_bar").vertices_m.mean(axis=0), mesh(geo, "marker_1_bar").vertices_m.mean(axis=0)
    assert start[0] == pytest.approx(0.0, abs=0.1) and end[0] == pytest.approx(800 * FT_M, abs=0.1)
    assert [lb.text for lb in geo.fixed_labels] == ["start (x = 0 ft)", "endpoint (x = 800 ft)"]


def test_ddg_fitted_to_the_scene_ship():
    info = info_for("ddg-stationkeeping")
    ship = info.scene.ship
    geo = scene_geometry(info)
    v = geo.ship.vertices_m
    assert np.ptp(v[:, 0]) == pytest.approx(ship.length_m, rel=0.01)
    assert v[:, 0].min() == pytest.approx(-ship.spot_from_stern_m, abs=0.1)
    assert v[:, 2].max() == pytest.approx(ship.deck_height_m + 1.0, abs=0.2)   # keel below the waterline
    assert mesh(geo, "sea").vertices_m[:, 2].max() == 0.0


def test_quaternions_scalar_and_vector_agree():
    angles = np.array([[0.1, -0.3, 2.0], [0.0, 0.0, -3.0], [1.2, 0.4, 0.0]])
    q = quaternions_xyzw(angles[:, 0], angles[:, 1], angles[:, 2])
    for row, qi in zip(angles, q):
        np.testing.assert_allclose(quaternion_xyzw(*row), qi, atol=1e-12)
        assert np.linalg.norm(qi) == pytest.approx(1.0)
