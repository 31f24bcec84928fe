"""WGS-84 geodesy: known values, exact round trips, origin validation."""

import dataclasses
import math

import numpy as np
import pytest

from msg_adapters import geodesy
from msg_adapters.geodesy import GeoOrigin

RNG = np.random.default_rng(47)
ORIGINS = [GeoOrigin(47.0, 8.0, 500.0), GeoOrigin(0.0, 0.0, 0.0), GeoOrigin(-33.9, 151.2, 40.0),
           GeoOrigin(89.9, -120.0, 2000.0), GeoOrigin(-89.5, 179.9, -50.0),
           GeoOrigin(31.5, -110.3, 1300.0)]


@pytest.mark.parametrize('lat, lon, h, xyz', [
    (0.0, 0.0, 0.0, (6378137.0, 0.0, 0.0)),
    (0.0, 90.0, 0.0, (0.0, 6378137.0, 0.0)),
    (0.0, 180.0, 100.0, (-6378237.0, 0.0, 0.0)),
    (90.0, 0.0, 0.0, (0.0, 0.0, 6356752.314245179)),
    (-90.0, 0.0, 10.0, (0.0, 0.0, -6356762.314245179)),
    (45.0, 45.0, 0.0, (3194419.145, 3194419.145, 4487348.409)),
])
def test_geodetic_to_ecef_known_values(lat, lon, h, xyz):
    np.testing.assert_allclose(geodesy.geodetic_to_ecef(lat, lon, h), xyz, rtol=0, atol=1e-3)
    lat2, lon2, h2 = geodesy.ecef_to_geodetic(xyz)
    assert lat2 == pytest.approx(lat, abs=2e-8)   # references are rounded to 1 mm
    assert h2 == pytest.approx(h, abs=1e-3)
    if abs(lat) < 90:
        assert math.cos(math.radians(lon2 - lon)) == pytest.approx(1.0, abs=1e-15)


def test_ecef_to_geodetic_poles_exact():
    lat, lon, h = geodesy.ecef_to_geodetic([0.0, 0.0, geodesy.WGS84_B_M + 123.0])
    assert (lat, lon) == (90.0, 0.0) and h == pytest.approx(123.0, abs=1e-9)


@pytest.mark.parametrize('h', [-1000.0, 0.0, 3000.0, 40000.0, 4.0e5])
def test_geodetic_ecef_round_trip(h):
    lat = RNG.uniform(-90, 90, 200)
    lon = RNG.uniform(-180, 180, 200)
    ecef = geodesy.geodetic_to_ecef(lat, lon, np.full(200, h))
    lat2, lon2, h2 = geodesy.ecef_to_geodetic(ecef)
    np.testing.assert_allclose(lat2, lat, rtol=0, atol=1e-11)
    np.testing.assert_allclose(np.cos(np.radians(lon2 - lon)), 1.0, rtol=0, atol=1e-15)
    np.testing.assert_allclose(h2, h, rtol=0, atol=1e-6)
    np.testing.assert_allclose(geodesy.geodetic_to_ecef(lat2, lon2, h2), ecef, rtol=0, atol=1e-6)


def test_one_km_north_at_47_deg():
    o = GeoOrigin(47.0, 8.0, 0.0)
    lat, lon, h = geodesy.ned_to_geodetic([1000.0, 0.0, 0.0], o)
    e2, a, phi = geodesy.WGS84_E2, geodesy.WGS84_A_M, math.radians(47.0)
    meridian_radius = a * (1 - e2) / (1 - e2 * math.sin(phi) ** 2) ** 1.5
    assert lat - 47.0 == pytest.approx(0.00899, abs=1e-5)
    assert lat - 47.0 == pytest.approx(math.degrees(1000.0 / meridian_radius), abs=1e-8)
    assert lon == pytest.approx(8.0, abs=1e-12)
    # The tangent plane leaves the curved earth: 1 km out it is ~8 cm above the ellipsoid.
    assert h == pytest.approx(1000.0 ** 2 / (2 * meridian_radius), rel=1e-3)


def test_one_km_east_at_equator():
    lat, lon, h = geodesy.ned_to_geodetic([0.0, 1000.0, 0.0], GeoOrigin(0.0, 0.0, 0.0))
    assert lat == pytest.approx(0.0, abs=1e-12)
    assert lon == pytest.approx(math.degrees(math.atan(1000.0 / geodesy.WGS84_A_M)), abs=1e-12)


@pytest.mark.parametrize('origin', ORIGINS)
def test_up_is_ellipsoid_normal(origin):
    lat, lon, h = geodesy.ned_to_geodetic([0.0, 0.0, -250.0], origin)
    assert lat == pytest.approx(origin.latitude_deg, abs=1e-11)
    assert math.cos(math.radians(lon - origin.longitude_deg)) == pytest.approx(1.0, abs=1e-15)
    assert h == pytest.approx(origin.altitude_m + 250.0, abs=1e-6)
    np.testing.assert_allclose(geodesy.geodetic_to_ned(origin.latitude_deg, origin.longitude_deg,
                                                       origin.altitude_m, origin),
                               [0, 0, 0], atol=1e-6)


@pytest.mark.parametrize('origin', ORIGINS)
def test_local_round_trips_over_50_km(origin):
    ned = RNG.uniform(-50e3, 50e3, size=(300, 3))
    ned[:, 2] = RNG.uniform(-12e3, 1e3, 300)
    lat, lon, h = geodesy.ned_to_geodetic(ned, origin)
    back = geodesy.geodetic_to_ned(lat, lon, h, origin)
    np.testing.assert_allclose(back, ned, rtol=0, atol=1e-6)
    enu = ned[:, [1, 0, 2]] * [1, 1, -1]
    np.testing.assert_allclose(geodesy.geodetic_to_enu(lat, lon, h, origin), enu, rtol=0,
                               atol=1e-6)
    lat2, lon2, h2 = geodesy.enu_to_geodetic(enu, origin)
    np.testing.assert_allclose(lat2, lat, rtol=0, atol=1e-11)
    np.testing.assert_allclose(h2, h, rtol=0, atol=1e-6)


def test_distances_preserved():
    # The local frame is a rigid transform of ECEF: distances are the same.
    o = GeoOrigin(47.0, 8.0, 500.0)
    ned = RNG.uniform(-20e3, 20e3, size=(2, 3))
    ecef = geodesy.ned_to_ecef(ned, o)
    assert np.linalg.norm(ecef[0] - ecef[1]) == pytest.approx(np.linalg.norm(ned[0] - ned[1]),
                                                              abs=1e-6)
    np.testing.assert_allclose(geodesy.ecef_to_ned(ecef, o), ned, atol=1e-6)


def test_single_point_returns_floats():
    lat, lon, h = geodesy.ned_to_geodetic([1.0, 2.0, 3.0], ORIGINS[0])
    assert all(isinstance(v, float) for v in (lat, lon, h))


@pytest.mark.parametrize('kwargs, field', [
    ({'latitude_deg': 90.5, 'longitude_deg': 0.0}, 'latitude_deg'),
    ({'latitude_deg': math.nan, 'longitude_deg': 0.0}, 'latitude_deg'),
    ({'latitude_deg': 0.0, 'longitude_deg': 181.0}, 'longitude_deg'),
    ({'latitude_deg': 0.0, 'longitude_deg': math.inf}, 'longitude_deg'),
    ({'latitude_deg': 0.0, 'longitude_deg': 0.0, 'altitude_m': math.nan}, 'altitude_m'),
    ({'latitude_deg': 0.0, 'longitude_deg': 0.0, 'altitude_m': 1e6}, 'altitude_m'),
    ({'latitude_deg': 'north', 'longitude_deg': 0.0}, 'latitude_deg'),
])
def test_origin_validation_names_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        GeoOrigin(**kwargs)


def test_origin_is_frozen_and_from_ground():
    o = GeoOrigin.from_ground(47.0, 8.0, ground_altitude_m=420.0)
    assert o == GeoOrigin(47.0, 8.0, 420.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        o.latitude_deg = 1.0
    with pytest.raises(ValueError, match='origin'):
        geodesy.ned_to_geodetic([0, 0, 0], (47.0, 8.0, 0.0))
