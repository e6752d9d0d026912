"""Joystick profiles: shaping against hand-derived values, shipped profiles, strict loading."""

import pytest

from tpvrt.errors import ConfigError
from tpvrt.manual.profile import AxisSpec, load_profile, parse_profile, profiles_dir

# (spec, raw, expected control): derivations in the comments
SHAPING = [
    (AxisSpec("lon", "s", 1), 0.4, 0.4),                                   # identity
    (AxisSpec("lon", "s", 1, invert=True), 0.4, -0.4),
    # deadzone 0.1: (0.55 - 0.1) / 0.9 = 0.5; inside it: 0
    (AxisSpec("lon", "s", 1, deadzone=0.1), 0.55, 0.5),
    (AxisSpec("lon", "s", 1, deadzone=0.1), -0.08, 0.0),
    # expo 0.5 at n = 0.5: 0.5 * 0.5 + 0.5 * 0.125 = 0.3125
    (AxisSpec("lat", "s", 0, deadzone=0.1, expo=0.5), 0.55, 0.3125),
    (AxisSpec("lat", "s", 0, invert=True, deadzone=0.1, expo=0.5), 0.55, -0.3125),
    (AxisSpec("ped", "s", 2, expo=1.0), -0.5, -0.125),
    # calibration: range [-0.8, 0.6], centre 0.1: each side scaled by its own half range
    (AxisSpec("lon", "s", 1, raw_low=-0.8, raw_center=0.1, raw_high=0.6), 0.35, 0.5),
    (AxisSpec("lon", "s", 1, raw_low=-0.8, raw_center=0.1, raw_high=0.6), -0.35, -0.5),
    (AxisSpec("lon", "s", 1, raw_low=-0.8, raw_center=0.1, raw_high=0.6), 0.9, 1.0),  # clamped
    # collective: linear over the range to 0..1
    (AxisSpec("col", "s", 3), -1.0, 0.0),
    (AxisSpec("col", "s", 3), 0.5, 0.75),
    (AxisSpec("col", "s", 3, invert=True), 0.5, 0.25),
    (AxisSpec("col", "s", 3, raw_low=-0.5, raw_high=0.5), 0.0, 0.5),
    # collective deadzone 0.1 at both ends: u = 0.75 -> (0.75 - 0.1) / 0.8 = 0.8125
    (AxisSpec("col", "s", 3, deadzone=0.1), 0.5, 0.8125),
    (AxisSpec("col", "s", 3, deadzone=0.1), 0.85, 1.0),
]


@pytest.mark.parametrize("spec, raw, expected", SHAPING)
def test_shaping(spec, raw, expected):
    assert spec.shape(raw) == pytest.approx(expected, abs=1e-12)


def test_shaping_is_continuous_at_the_deadzone_edge():
    spec = AxisSpec("lon", "s", 1, deadzone=0.1, expo=0.3)
    assert abs(spec.shape(0.1 + 1e-9)) < 1e-8
    assert spec.shape(1.0) == pytest.approx(1.0)


@pytest.mark.parametrize("name", sorted(p.stem for p in profiles_dir().glob("*.toml")))
def test_shipped_profiles_load(name):
    p = load_profile(name)
    assert set(p.axes) == {"lon", "lat", "col", "ped"}
    assert p.axes["col"].takeover == "fade"


def test_shipped_profile_set():
    assert {p.stem for p in profiles_dir().glob("*.toml")} >= {"generic-4axis", "stick-throttle"}


def test_device_override_by_index_and_name():
    p = load_profile("generic-4axis")
    assert p.with_device("2").devices[0].matches(2, "anything")
    by_name = p.with_device("extreme")
    assert by_name.devices[0].matches(5, "Logitech Extreme 3D") and not by_name.devices[0].matches(0, "pad")


GOOD = """
[devices.stick]
index = 0
[axes.lon]
axis = 1
"""

# (file text, table named in the error, key named in the error)
MALFORMED = [
    ("[devices.stick]\n[axes.lon]\naxis = \"one\"\n", "axes.lon", "axis"),
    ("[devices.stick]\n[axes.lon]\naxis = 1\ndedzone = 0.1\n", "axes.lon", "dedzone"),
    ("[devices.stick]\n[axes.yaw]\naxis = 1\n", "axes", "yaw"),
    ("[devices.stick]\n[axes.lon]\naxis = 1\ndeadzone = 0.9\n", "axes.lon", "deadzone"),
    ("[devices.stick]\n[axes.lon]\naxis = 1\nrange = [1.0, -1.0]\n", "axes.lon", "range"),
    ("[devices.stick]\n[axes.lon]\naxis = 1\ncenter = 2.0\n", "axes.lon", "center"),
    ("[devices.stick]\n[axes.col]\naxis = 3\nexpo = 0.2\n", "axes.col", "expo"),
    ("[devices.stick]\n[axes.lon]\naxis = 1\ntakeover = \"snap\"\n", "axes.lon", "takeover"),
    ("[devices.stick]\nname = \"x\"\nindex = 0\n[axes.lon]\naxis = 1\n", "devices.stick", "index"),
    ("[devices.stick.buttons]\nfire = 0\n[axes.lon]\naxis = 1\n", "devices.stick.buttons", "fire"),
    ("[devices.stick.buttons]\npause = 1\nreset = 1\n[axes.lon]\naxis = 1\n",
     "devices.stick.buttons", "reset"),
    ("[devices.a]\n[devices.b]\n[axes.lon]\naxis = 1\n", "axes.lon", "device"),
    ("[devices.a]\n[devices.b]\n[axes.lon]\ndevice = \"c\"\naxis = 1\n", "axes.lon", "device"),
    ("[devices.stick]\n[axes.lon]\naxis = 1\n[axes.lat]\naxis = 1\n", "axes", "lat"),
    ("[devices.stick]\n[axes.lon]\n", "axes.lon", "axis"),
    ("fade = 1\n" + GOOD, None, "fade"),
]


@pytest.mark.parametrize("text, table, key", MALFORMED)
def test_malformed_profile_names_file_and_key(tmp_path, text, table, key):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ConfigError) as info:
        load_profile(path)
    err = info.value
    assert err.file == str(path) and err.key == key and err.table == (table or "")
    assert str(path) in str(err) and key in str(err)


def test_toml_syntax_error_names_file(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[devices.stick\n")
    with pytest.raises(ConfigError, match="broken.toml: malformed TOML"):
        load_profile(path)


def test_unknown_profile_name_lists_known():
    with pytest.raises(ConfigError, match="generic-4axis"):
        load_profile("no-such-stick")


def test_good_minimal_profile(tmp_path):
    p = parse_profile({"devices": {"stick": {}}, "axes": {"lon": {"axis": 1}}}, tmp_path / "p.toml")
    assert p.axes["lon"].device == "stick" and p.axes["lon"].takeover == "offset"
    assert p.devices[0].matches(0, "whatever") and not p.devices[0].matches(1, "whatever")
