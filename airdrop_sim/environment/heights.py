"""Height conventions of the drop-zone NED frame used by the environment.

Positions are NED [m] relative to the drop-zone origin, a point on the
ground at `ground_altitude_m` above mean sea level. Hence

* height above ground level (AGL) = -position_ned_m[2],
* geometric altitude above MSL = ground_altitude_m - position_ned_m[2].

The ground is taken as flat at the origin's elevation.
"""
from __future__ import annotations

import numpy as np

__all__ = ['altitude_msl_m', 'height_agl_m']


def height_agl_m(position_ned_m: np.ndarray) -> float:
    """Height above ground level [m] of a drop-zone NED position [m]."""
    return -float(position_ned_m[2])


def altitude_msl_m(position_ned_m: np.ndarray, ground_altitude_m: float) -> float:
    """Geometric altitude above mean sea level [m] of a drop-zone NED position [m].

    Args:
        position_ned_m: position in the drop-zone NED frame [m].
        ground_altitude_m: elevation of the drop-zone origin above MSL [m].
    """
    return float(ground_altitude_m) - float(position_ned_m[2])
