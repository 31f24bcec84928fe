"""WGS-84 geodetic <-> ECEF <-> local ENU / NED about a drop-zone origin (exact, no flat earth).

Geodetic coordinates are (latitude [deg], longitude [deg], height above the WGS-84 ellipsoid
[m]).  The local frames are the tangent-plane frames at the origin: ENU (east, north, up) and
NED (north, east, down), related to ECEF by a rotation and a translation, so every conversion
is exact up to floating-point rounding (sub-micrometre over tens of kilometres).

The physics side gives its drop-zone origin as ``ground_altitude_m`` above mean sea level.
This module has no geoid model: `GeoOrigin.altitude_m` *is* used as the ellipsoidal height, so
the MSL figure is taken as ellipsoidal (an offset of the geoid undulation, |N| < ~110 m, in
the absolute altitude reported by NavSatFix; local positions are unaffected).  Use
`GeoOrigin.from_ground` to say so at the call site.

Every function accepts scalars or arrays (positions as (3,) or (N, 3)).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from msg_adapters import _checks

__all__ = [
    'WGS84_A_M', 'WGS84_F', 'WGS84_B_M', 'WGS84_E2', 'GeoOrigin',
    'geodetic_to_ecef', 'ecef_to_geodetic', 'ecef_to_enu_rotation',
    'ecef_to_enu', 'enu_to_ecef', 'ecef_to_ned', 'ned_to_ecef',
    'geodetic_to_enu', 'enu_to_geodetic', 'geodetic_to_ned', 'ned_to_geodetic',
]

WGS84_A_M = 6378137.0                       #: semi-major axis [m]
WGS84_F = 1.0 / 298.257223563               #: flattening
WGS84_B_M = WGS84_A_M * (1.0 - WGS84_F)     #: semi-minor axis [m]
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)        #: first eccentricity squared
_EP2 = WGS84_E2 / (1.0 - WGS84_E2)          # second eccentricity squared

#: Accepted range of an origin's ellipsoidal height [m]: a point on or near the ground.
ORIGIN_ALTITUDE_RANGE_M = (-1000.0, 10000.0)


@dataclasses.dataclass(frozen=True)
class GeoOrigin:
    """WGS-84 origin of the local NED/ENU frames.

    Attributes:
        latitude_deg: geodetic latitude [deg], in [-90, 90].
        longitude_deg: longitude [deg], in [-180, 180].
        altitude_m: height above the WGS-84 ellipsoid [m], in ORIGIN_ALTITUDE_RANGE_M.
    """

    latitude_deg: float
    longitude_deg: float
    altitude_m: float = 0.0

    def __post_init__(self):
        lat = _checks.finite_float('latitude_deg', self.latitude_deg)
        lon = _checks.finite_float('longitude_deg', self.longitude_deg)
        alt = _checks.finite_float('altitude_m', self.altitude_m)
        if not -90.0 <= lat <= 90.0:
            raise ValueError(f'latitude_deg must be in [-90, 90], got {lat}')
        if not -180.0 <= lon <= 180.0:
            raise ValueError(f'longitude_deg must be in [-180, 180], got {lon}')
        lo, hi = ORIGIN_ALTITUDE_RANGE_M
        if not lo <= alt <= hi:
            raise ValueError(f'altitude_m must be in [{lo}, {hi}], got {alt}')
        object.__setattr__(self, 'latitude_deg', lat)
        object.__setattr__(self, 'longitude_deg', lon)
        object.__setattr__(self, 'altitude_m', alt)

    @classmethod
    def from_ground(cls, latitude_deg: float, longitude_deg: float,
                    ground_altitude_m: float) -> 'GeoOrigin':
        """Origin from the physics side's drop zone; its MSL altitude is used as ellipsoidal."""
        return cls(latitude_deg, longitude_deg, ground_altitude_m)

    @property
    def ecef_m(self) -> np.ndarray:
        """ECEF position of the origin [m]."""
        return geodetic_to_ecef(self.latitude_deg, self.longitude_deg, self.altitude_m)


def geodetic_to_ecef(latitude_deg, longitude_deg, height_m) -> np.ndarray:
    """ECEF (x, y, z) [m] of geodetic coordinates; shape (..., 3)."""
    lat = np.radians(np.asarray(latitude_deg, dtype=float))
    lon = np.radians(np.asarray(longitude_deg, dtype=float))
    h = np.asarray(height_m, dtype=float)
    slat, clat = np.sin(lat), np.cos(lat)
    n = WGS84_A_M / np.sqrt(1.0 - WGS84_E2 * slat * slat)   # prime-vertical radius
    return np.stack(np.broadcast_arrays((n + h) * clat * np.cos(lon),
                                        (n + h) * clat * np.sin(lon),
                                        (n * (1.0 - WGS84_E2) + h) * slat), axis=-1)


def ecef_to_geodetic(ecef_m, *, max_iterations: int = 10):
    """(latitude [deg], longitude [deg], ellipsoidal height [m]) of ECEF positions (..., 3).

    Bowring's parametric-latitude iteration, run until the latitude stops changing
    (< 1e-15 rad, typically 2-3 iterations near the Earth's surface; far below 1e-9 deg).
    The height uses ``p cos(lat) + z sin(lat) - a sqrt(1 - e2 sin^2 lat)``, valid at the poles.
    On the polar axis the longitude is 0.  Returns floats for a single position.
    """
    xyz = _checks.array('ecef_m', ecef_m, trailing=(3,))
    x, y, z = np.moveaxis(xyz, -1, 0)
    p = np.hypot(x, y)
    lon = np.arctan2(y, x)
    beta = np.arctan2(WGS84_A_M * z, WGS84_B_M * p)           # parametric latitude guess
    lat = np.arctan2(z + _EP2 * WGS84_B_M * np.sin(beta) ** 3,
                     p - WGS84_E2 * WGS84_A_M * np.cos(beta) ** 3)
    for _ in range(max_iterations):
        beta = np.arctan2((1.0 - WGS84_F) * np.sin(lat), np.cos(lat))
        new = np.arctan2(z + _EP2 * WGS84_B_M * np.sin(beta) ** 3,
                         p - WGS84_E2 * WGS84_A_M * np.cos(beta) ** 3)
        done = np.all(np.abs(new - lat) < 1e-15)
        lat = new
        if done:
            break
    slat = np.sin(lat)
    h = p * np.cos(lat) + z * slat - WGS84_A_M * np.sqrt(1.0 - WGS84_E2 * slat * slat)
    lat_deg, lon_deg = np.degrees(lat), np.degrees(lon)
    if xyz.ndim == 1:
        return float(lat_deg), float(lon_deg), float(h)
    return lat_deg, lon_deg, h


def ecef_to_enu_rotation(latitude_deg: float, longitude_deg: float) -> np.ndarray:
    """3x3 rotation taking ECEF vectors to ENU at the given point (rows: e, n, u)."""
    lat, lon = math.radians(latitude_deg), math.radians(longitude_deg)
    sl, cl, so, co = math.sin(lat), math.cos(lat), math.sin(lon), math.cos(lon)
    return np.array([[-so, co, 0.0],
                     [-sl * co, -sl * so, cl],
                     [cl * co, cl * so, sl]])


def _origin(origin) -> GeoOrigin:
    if not isinstance(origin, GeoOrigin):
        raise ValueError(f'origin must be a GeoOrigin, got {type(origin).__name__}')
    return origin


def ecef_to_enu(ecef_m, origin: GeoOrigin) -> np.ndarray:
    """Local ENU [m] about `origin` of ECEF positions (..., 3)."""
    o = _origin(origin)
    d = _checks.array('ecef_m', ecef_m, trailing=(3,)) - o.ecef_m
    return d @ ecef_to_enu_rotation(o.latitude_deg, o.longitude_deg).T


def enu_to_ecef(enu_m, origin: GeoOrigin) -> np.ndarray:
    """ECEF [m] of local ENU positions (..., 3) about `origin`."""
    o = _origin(origin)
    enu = _checks.array('enu_m', enu_m, trailing=(3,))
    return enu @ ecef_to_enu_rotation(o.latitude_deg, o.longitude_deg) + o.ecef_m


def _swap(v: np.ndarray) -> np.ndarray:
    # NED <-> ENU, written out here to keep geodesy independent of frames.
    return v[..., [1, 0, 2]] * np.array([1.0, 1.0, -1.0])


def ecef_to_ned(ecef_m, origin: GeoOrigin) -> np.ndarray:
    """Local NED [m] about `origin` of ECEF positions (..., 3)."""
    return _swap(ecef_to_enu(ecef_m, origin))


def ned_to_ecef(ned_m, origin: GeoOrigin) -> np.ndarray:
    """ECEF [m] of local NED positions (..., 3) about `origin`."""
    return enu_to_ecef(_swap(_checks.array('ned_m', ned_m, trailing=(3,))), origin)


def geodetic_to_enu(latitude_deg, longitude_deg, height_m, origin: GeoOrigin) -> np.ndarray:
    """Local ENU [m] about `origin` of geodetic coordinates (ellipsoidal height)."""
    return ecef_to_enu(geodetic_to_ecef(latitude_deg, longitude_deg, height_m), origin)


def enu_to_geodetic(enu_m, origin: GeoOrigin):
    """(latitude [deg], longitude [deg], ellipsoidal height [m]) of local ENU positions."""
    return ecef_to_geodetic(enu_to_ecef(enu_m, origin))


def geodetic_to_ned(latitude_deg, longitude_deg, height_m, origin: GeoOrigin) -> np.ndarray:
    """Local NED [m] about `origin` of geodetic coordinates (ellipsoidal height)."""
    return ecef_to_ned(geodetic_to_ecef(latitude_deg, longitude_deg, height_m), origin)


def ned_to_geodetic(ned_m, origin: GeoOrigin):
    """(latitude [deg], longitude [deg], ellipsoidal height [m]) of local NED positions."""
    return ecef_to_geodetic(ned_to_ecef(ned_m, origin))
