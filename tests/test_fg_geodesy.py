"""Scene-local NED <-> WGS-84: against pymap3d, against closed-form values, and the flat-earth
scene mapping the FlightGear sink uses."""

from __future__ import annotations

import math

import pymap3d
import pytest
from pymap3d.vincenty import vdist

from tpvrt.fg.geodesy import LocalFrame, WGS84_A_M, WGS84_B_M, ecef_to_geodetic, geodetic_to_ecef
from tpvrt.frames import SceneReference

PHNL_08L = SceneReference(21.325247, -157.943233, 4.0, 90.0)
REFERENCES = [PHNL_08L, SceneReference(64.13, -21.94, 50.0, 190.0),      # Reykjavik
              SceneReference(-33.9, 151.2, 0.0, 0.0), SceneReference(0.0, 0.0, 0.0, 0.0)]
POINTS_NED = [(5000.0, 0.0, 0.0), (0.0, 5000.0, 0.0), (-3535.5, 3535.5, -300.0),
              (20000.0, -15000.0, -3000.0), (1.0, 2.0, 3.0)]


def test_closed_form_ecef_values():
    assert geodetic_to_ecef(0.0, 0.0, 0.0) == pytest.approx((WGS84_A_M, 0.0, 0.0), abs=1e-9)
    assert geodetic_to_ecef(math.pi / 2, 0.0, 0.0) == pytest.approx((0.0, 0.0, WGS84_B_M), abs=1e-6)
    assert geodetic_to_ecef(0.0, math.pi / 2, 100.0) == pytest.approx((0.0, WGS84_A_M + 100.0, 0.0), abs=1e-6)
    assert WGS84_B_M == pytest.approx(6356752.314245, abs=1e-6)
    lat, lon, alt = ecef_to_geodetic(0.0, 0.0, -WGS84_B_M - 10.0)
    assert (lat, alt) == (pytest.approx(-math.pi / 2), pytest.approx(10.0))


@pytest.mark.parametrize("ref", REFERENCES, ids=lambda r: f"{r.latitude_deg},{r.longitude_deg}")
@pytest.mark.parametrize("ned", POINTS_NED)
def test_ned_to_geodetic_matches_pymap3d(ref, ned):
    lat, lon, alt = LocalFrame(ref).ned_to_geodetic(*ned)
    lat_ref, lon_ref, alt_ref = pymap3d.ned2geodetic(*ned, ref.latitude_deg, ref.longitude_deg, ref.elevation_m)
    # 1e-10 deg is about 1 cm; 1 mm in height
    assert math.degrees(lat) == pytest.approx(lat_ref, abs=1e-10)
    assert math.degrees(lon) == pytest.approx(lon_ref, abs=1e-10)
    assert alt == pytest.approx(alt_ref, abs=1e-3)


@pytest.mark.parametrize("ref", REFERENCES, ids=lambda r: f"{r.latitude_deg},{r.longitude_deg}")
@pytest.mark.parametrize("ned", POINTS_NED)
def test_round_trip_geodetic_to_ned(ref, ned):
    frame = LocalFrame(ref)
    assert frame.geodetic_to_ned(*frame.ned_to_geodetic(*ned)) == pytest.approx(ned, abs=1e-6)
    lat, lon, alt = frame.ned_to_geodetic(*ned)
    assert frame.geodetic_to_ned(lat, lon, alt) == pytest.approx(
        pymap3d.geodetic2ned(math.degrees(lat), math.degrees(lon), alt,
                             ref.latitude_deg, ref.longitude_deg, ref.elevation_m, deg=True), abs=1e-6)


def test_ecef_to_geodetic_high_and_low():
    for lat_deg, lon_deg, alt in [(45.0, 10.0, -100.0), (89.9, -170.0, 30000.0), (-60.0, 120.0, 1e5)]:
        back = ecef_to_geodetic(*geodetic_to_ecef(math.radians(lat_deg), math.radians(lon_deg), alt))
        assert math.degrees(back[0]) == pytest.approx(lat_deg, abs=1e-11)
        assert math.degrees(back[1]) == pytest.approx(lon_deg, abs=1e-11)
        assert back[2] == pytest.approx(alt, abs=1e-4)


def test_scene_mapping_5_km_out_lands_within_centimetres():
    """The sink's flat-earth mapping: 5 km along the runway heading, on the scene ground, lands
    where an independent geodesic (Vincenty) says, on the ground at the reference elevation."""
    frame = LocalFrame(PHNL_08L)
    for north, east in [(0.0, 5000.0), (5000.0, 0.0), (3000.0, -4000.0)]:
        lat, lon, alt = frame.scene_to_geodetic(north, east, 0.0)
        assert alt == PHNL_08L.elevation_m
        dist_m, azimuth_deg = vdist(PHNL_08L.latitude_deg, PHNL_08L.longitude_deg,
                                    math.degrees(lat), math.degrees(lon))
        assert float(dist_m) == pytest.approx(5000.0, abs=0.05)
        azimuth_error_deg = (float(azimuth_deg) - math.degrees(math.atan2(east, north)) + 180.0) % 360.0 - 180.0
        assert azimuth_error_deg == pytest.approx(0.0, abs=1e-4)      # 1e-4 deg at 5 km: 9 mm
    lat, lon, alt = frame.scene_to_geodetic(0.0, 0.0, -10.0)
    assert (math.degrees(lat), math.degrees(lon), alt) == pytest.approx((21.325247, -157.943233, 14.0),
                                                                        abs=1e-12)
