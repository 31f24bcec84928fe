"""What the navigation publishes: the payload's estimated state and the wind estimate."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class NavEstimate:
    """Estimated payload state, drop-zone NED frame, body FRD.

    ``covariance`` is the error covariance of (position NED [m], velocity NED [m/s],
    attitude error [rad], in that order: 9x9).  Heading is the yaw of the payload,
    radians clockwise from north.
    """

    t_s: float
    position_ned_m: np.ndarray
    velocity_ned_mps: np.ndarray
    quat_frd_to_ned: np.ndarray
    rates_frd_radps: np.ndarray
    heading_rad: float
    covariance: np.ndarray
    valid: bool = True


@dataclass(frozen=True)
class WindEstimate:
    """Estimated horizontal wind (velocity of the air, NED [m/s]) and airspeed.

    ``covariance`` is 3x3 over (wind north, wind east, airspeed).
    """

    t_s: float
    wind_ned_mps: np.ndarray       # z component 0
    airspeed_mps: float
    covariance: np.ndarray
    converged: bool
