"""The committed 3D assets: they load with trimesh, have their documented sizes, and the loader
puts them in tpvrt's axes the right way up and round."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from tpvrt.errors import ConfigError
from tpvrt.paths import models_dir
from tpvrt.viz.assets import Calibration, load_model, read_calibration, write_calibration

FT_M = 0.3048


def part_extents(name: str, part: str) -> np.ndarray:
    """Extents of one named part straight from the GLB (file axes: y up, z forward)."""
    scene = trimesh.load_scene(str(models_dir() / f"{name}.glb"))
    return scene.geometry[part].extents


@pytest.mark.parametrize("name", ["helicopter", "runway-phnl-08l", "ddg", "cvn-deck"])
def test_every_asset_loads_with_trimesh_and_has_a_calibration(name):
    mesh = trimesh.load(str(models_dir() / f"{name}.glb"), force="mesh")
    assert len(mesh.faces) > 10
    cal = read_calibration(models_dir() / f"{name}.calib.toml")
    assert cal.file == f"{name}.glb" and cal.dimensions


def test_helicopter_rotor_diameter_and_length():
    disc = part_extents("helicopter", "main_rotor_disc")
    assert disc[0] == pytest.approx(12.8, rel=0.03) and disc[2] == pytest.approx(12.8, rel=0.03)
    assert disc[1] < 0.1                                             # flat, and horizontal (file y is up)
    heli = load_model("helicopter")
    assert heli.dimensions["rotor_diameter_m"] == pytest.approx(12.8)
    assert heli.extents_m[0] == pytest.approx(heli.dimensions["length_overall_m"], rel=0.03)
    assert 14.0 < heli.extents_m[0] < 16.0                           # Lynx/A109 class


def test_helicopter_in_body_axes_nose_forward_rotor_up_skids_down():
    heli = load_model("helicopter")
    v = heli.vertices_m
    nose = v[heli.parts["nose_marker"]].mean(axis=0)
    tail_rotor = v[heli.parts["tail_rotor_disc"]].mean(axis=0)
    hub = v[heli.parts["main_rotor_hub"]].mean(axis=0)
    assert nose[0] > 3.0 and tail_rotor[0] < -7.0                    # x forward
    assert hub[2] == pytest.approx(-heli.dimensions["hub_above_datum_m"], abs=0.05)   # z down: hub above
    assert v[:, 2].max() == pytest.approx(heli.dimensions["skid_bottom_below_datum_m"], abs=0.02)
    assert abs(v[:, 1].mean()) < 0.5                                  # symmetric about the centreline


def test_runway_width_and_length():
    runway = load_model("runway-phnl-08l")
    pavement = runway.vertices_m[runway.parts["pavement"]]
    width = pavement[:, 1].max() - pavement[:, 1].min()
    assert width == pytest.approx(45.72, rel=0.01)
    bars = runway.vertices_m[runway.parts["threshold_bars"]]
    assert bars[:, 2].max() < 0.0                                     # paint above the surface (z down)
    centreline = runway.vertices_m[runway.parts["centreline"]]
    assert np.abs(centreline[:, 1]).max() < 0.5
    assert centreline[:, 0].max() == pytest.approx(3750.0, rel=0.05)


def test_ddg_length_beam_and_datum_on_the_deck_spot():
    ddg = load_model("ddg")
    hull = ddg.vertices_m[ddg.parts["hull"]]
    assert np.ptp(hull[:, 0]) == pytest.approx(154.0, rel=0.03)
    assert np.ptp(hull[:, 1]) == pytest.approx(20.0, rel=0.03)
    spot = ddg.vertices_m[ddg.parts["landing_circle"]].mean(axis=0)
    np.testing.assert_allclose(spot, [0.0, 0.0, 0.0], atol=0.1)      # datum: the landing spot on the deck
    assert hull[:, 2].max() == pytest.approx(ddg.dimensions["deck_height_m"] + 1.0, abs=0.05)  # keel 1 m under water
    assert hull[:, 0].min() == pytest.approx(-ddg.dimensions["spot_forward_of_stern_m"], abs=0.05)
    hangar = ddg.vertices_m[ddg.parts["hangar"]]
    assert hangar[:, 2].min() < -5.0 and hangar[:, 0].min() > 0.0    # forward of the spot, standing up


def test_cvn_deck_size():
    cvn = load_model("cvn-deck")
    deck = cvn.vertices_m[cvn.parts["flight_deck"]]
    assert np.ptp(deck[:, 0]) == pytest.approx(1092 * FT_M, rel=0.02)
    assert np.ptp(deck[:, 1]) == pytest.approx(252 * FT_M, rel=0.02)


def test_calibration_scale_rotation_and_datum_apply(tmp_path):
    src = read_calibration(models_dir() / "helicopter.calib.toml")
    (tmp_path / "helicopter.glb").write_bytes((models_dir() / "helicopter.glb").read_bytes())
    edited = Calibration(file="helicopter.glb", target="body", scale=2.0, axes=src.axes,
                         rotation_deg=(0.0, 0.0, 90.0), datum_file=(0.0, 0.0, 1.0),
                         description="test", dimensions=src.dimensions)
    write_calibration(tmp_path / "helicopter.calib.toml", edited)
    assert read_calibration(tmp_path / "helicopter.calib.toml") == edited
    plain, moved = load_model("helicopter"), load_model(tmp_path / "helicopter.calib.toml")
    # file z (forward) 1 m is the new datum, scale 2, then yaw 90 deg: forward becomes right
    expected = plain.vertices_m.astype(float)
    expected[:, 0] -= 1.0
    expected *= 2.0
    yaw = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(moved.vertices_m, expected @ yaw.T, atol=1e-4)
    assert math.isclose(np.ptp(moved.vertices_m[:, 1]), 2 * np.ptp(plain.vertices_m[:, 0]), rel_tol=1e-5)


@pytest.mark.parametrize("edit, key", [
    ('axes = ["+z", "-x", "+y"]', "axes"),           # a mirror, not a rotation
    ('axes = ["+z", "+z", "-y"]', "axes"),
    ('scale = -1.0', "scale"),
    ('rotation_deg = [0.0, 0.0]', "rotation_deg"),
    ('colour = "red"', "colour"),                   # unknown key
])
def test_bad_calibration_is_a_config_error_naming_the_key(tmp_path, edit, key):
    text = (models_dir() / "helicopter.calib.toml").read_text()
    lines = text.splitlines()
    name = edit.split(" =")[0]
    start = lines.index("[calibration]")
    replaced = False
    for i in range(start + 1, len(lines)):
        if lines[i].startswith(name + " ="):
            lines[i], replaced = edit, True
    if not replaced:
        lines.insert(start + 1, edit)
    path = tmp_path / "helicopter.calib.toml"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ConfigError) as err:
        read_calibration(path)
    assert key in str(err.value) and "calibration" in str(err.value)


def test_unknown_model_name_lists_the_known_ones():
    with pytest.raises(ConfigError) as err:
        load_model("zeppelin")
    assert "helicopter" in str(err.value)
