"""A user's own force-and-moment model plugs in by name from a module of their own."""

import sys
import textwrap

import pytest

from tpvrt.cli import main
from tpvrt.vehicle.trim import trim
from tpvrt.vehicle.vehicle import load_vehicle

MODEL = '''
from tpvrt.vehicle.base import register_model

class ThrustBox:
    """Thrust along -z from collective, rate damping from the cyclic and pedals: a toy model."""
    actuator_names = ("thrust", "pitch", "roll", "yaw")

    def __init__(self, mass):
        self.m, self.mp = mass.mass_kg, mass

    def forces_moments(self, s, act, air):
        u, v, w, p, q, r = s[3], s[4], s[5], s[10], s[11], s[12]
        mp = self.mp
        return (-0.3 * self.m * u, -0.3 * self.m * v, -self.m * 9.80665 * 2 * act[0] - 0.5 * self.m * w,
                mp.ixx_kgm2 * (5 * act[2] - 4 * p), mp.iyy_kgm2 * (5 * act[1] - 4 * q),
                mp.izz_kgm2 * (2 * act[3] - 2 * r))

@register_model("thrustbox")
def make(table, mass, path):
    table.done()
    return ThrustBox(mass)
'''

VEHICLE = '''
[vehicle]
name = "box"
model = "thrustbox"
module = "my_thrustbox"

[mass]
mass_kg = 1000
ixx_kgm2 = 1000
iyy_kgm2 = 2000
izz_kgm2 = 2000

[fcs]
[[fcs.actuator]]
name = "thrust"
mix = { col = 1.0 }
min = 0
max = 1
[[fcs.actuator]]
name = "pitch"
mix = { lon = 1.0 }
min = -1
max = 1
[[fcs.actuator]]
name = "roll"
mix = { lat = 1.0 }
min = -1
max = 1
[[fcs.actuator]]
name = "yaw"
mix = { ped = 1.0 }
min = -1
max = 1

[ground]
points_m = [[1, -1, 1], [1, 1, 1], [-1, -1, 1], [-1, 1, 1]]

[model]
'''


@pytest.fixture
def plugin(tmp_path, monkeypatch):
    (tmp_path / "my_thrustbox.py").write_text(textwrap.dedent(MODEL))
    monkeypatch.syspath_prepend(str(tmp_path))
    vfile = tmp_path / "box.toml"
    vfile.write_text(VEHICLE)
    yield vfile
    sys.modules.pop("my_thrustbox", None)


def test_own_model_loads_trims_and_flies(plugin, tmp_path):
    v = load_vehicle(str(plugin))
    assert v.kind == "thrustbox" and v.fcs.names == ("thrust", "pitch", "roll", "yaw")
    tr = trim(v, h_m=10.0)
    assert tr.converged and tr.controls[2] == pytest.approx(0.5, abs=1e-6)
    assert main(["run", "hover-steps", "--vehicle", str(plugin), "--duration", "3",
                 "--out", str(tmp_path / "run"), "--quiet", "--no-plots", "--no-rrd"]) == 0


def test_missing_model_module_is_a_clear_error(plugin, tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(VEHICLE.replace('module = "my_thrustbox"', 'module = "no_such_module_here"'))
    assert main(["run", "hover-steps", "--vehicle", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "[vehicle] module" in err and "no_such_module_here" in err
