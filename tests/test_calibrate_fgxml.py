"""The FlightGear wrapper XML puts the calibrated datum at FG's model origin in FG's axes."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from tpvrt.calibrate.fgxml import BODY_TO_FG, fg_apply, fg_offsets, fg_rotation, wrapper_xml
from tpvrt.cli import main
from tpvrt.viz.assets import Calibration

IN = 0.0254


def offsets_of(xml_text):
    root = ET.fromstring(xml_text)
    assert root.tag == "PropertyList"
    off = root.find("offsets")
    return root.findtext("path"), {child.tag: float(child.text) for child in off}


def test_gltf_inches_with_datum():
    # glTF axes (+Y up, +Z forward, +X left), inches, datum 100 in forward and 40 in up of the file origin
    cal = Calibration(file="heli.glb", target="body", scale=IN, datum_file=(0.0, 40.0, 100.0))
    path, off = offsets_of(wrapper_xml(cal))
    assert path == "heli.glb"
    # FG x aft = -file z, y right = -file x, z up = +file y: roll 90 then heading -90
    assert off["roll-deg"] == pytest.approx(90.0) and off["heading-deg"] == pytest.approx(-90.0)
    assert off["pitch-deg"] == pytest.approx(0.0)
    # the datum (100 in forward, 40 in up) lands on the origin: the model moves 2.54 m aft, 1.016 m down
    assert off["x-m"] == pytest.approx(100 * IN) and off["y-m"] == pytest.approx(0.0, abs=1e-9)
    assert off["z-m"] == pytest.approx(-40 * IN)
    root = ET.fromstring(wrapper_xml(cal))
    anim = root.find("animation")
    assert anim.findtext("type") == "scale" and float(anim.findtext("x-offset")) == pytest.approx(IN)


@pytest.mark.parametrize("axes, rotation", [
    (("+z", "-x", "-y"), (3.0, -7.0, 25.0)),
    (("+x", "+y", "+z"), (10.0, 20.0, -30.0)),
    (("-y", "+x", "+z"), (0.0, 0.0, 0.0)),
    (("+x", "-z", "+y"), (-45.0, 60.0, 170.0)),
])
def test_offsets_reproduce_the_calibration(axes, rotation):
    cal = Calibration(file="m.glb", target="body", scale=0.3048, axes=axes, rotation_deg=rotation,
                      datum_file=(1.5, -2.0, 4.0))
    rng = np.random.default_rng(1)
    file_v = rng.uniform(-50, 50, (200, 3))
    _, off = offsets_of(wrapper_xml(cal))      # read back from the XML text (6 decimals)
    fg = fg_apply(fg_offsets(cal), file_v)
    assert np.allclose(fg, cal.apply(file_v) @ BODY_TO_FG.T, atol=1e-9)
    m = fg_rotation(off["heading-deg"], off["pitch-deg"], off["roll-deg"])
    from_xml = 0.3048 * file_v @ m.T + np.array([off["x-m"], off["y-m"], off["z-m"]])
    assert np.allclose(from_xml, cal.apply(file_v) @ BODY_TO_FG.T, atol=1e-4)


def test_cli_writes_xml(tmp_path, capsys):
    out = tmp_path / "helicopter.xml"
    assert main(["calibrate", "helicopter", "--fg-xml", str(out), "--fg-path", "Models/heli.glb"]) == 0
    path, off = offsets_of(out.read_text())
    assert path == "Models/heli.glb"
    assert set(off) == {"x-m", "y-m", "z-m", "pitch-deg", "roll-deg", "heading-deg"}
