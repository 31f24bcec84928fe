"""What the navigation reads from the sensors: structural types only.

The sensor models live elsewhere (``airdrop_sim.sensors``, ROS adapters); the filters
code against these attribute names and never import a sensor package.  Any object with
the attributes works (a dataclass, a namedtuple, a message adapter's record).
"""

from __future__ import annotations

from typing import NamedTuple, Protocol, Sequence

import numpy as np

__all__ = ['BaroSampleLike', 'GnssSampleLike', 'ImuSampleLike', 'MagSampleLike', 'NavSamples']


class ImuSampleLike(Protocol):
    """IMU sample, payload FRD axes.

    ``specific_force_frd_mps2`` = R^T (a - g) with g = (0, 0, +9.80665) NED, so a level
    IMU at rest reads (0, 0, -g).
    """

    t_s: float                                  # [s]
    angular_velocity_frd_radps: np.ndarray      # (3,) [rad/s]
    specific_force_frd_mps2: np.ndarray         # (3,) [m/s^2]


class GnssSampleLike(Protocol):
    """GNSS fix; ``t_s`` is the measurement epoch (it is delivered later)."""

    t_s: float                                  # [s] epoch
    position_ned_m: np.ndarray                  # (3,) drop-zone NED [m]
    velocity_ned_mps: np.ndarray                # (3,) NED [m/s]
    position_sigma_m: Sequence[float]           # (horizontal, vertical) 1-sigma [m]
    velocity_sigma_mps: float | Sequence[float]  # 1-sigma [m/s]: scalar, (h, v) or (n, e, d)
    fix: bool


class BaroSampleLike(Protocol):
    """Static pressure sample."""

    t_s: float                                  # [s]
    pressure_pa: float                          # [Pa]
    temperature_k: float                        # [K] (not used by the filter)


class MagSampleLike(Protocol):
    """Magnetometer sample, payload FRD axes."""

    t_s: float                                  # [s]
    field_frd_t: np.ndarray                     # (3,) [T]


class NavSamples(NamedTuple):
    """Everything that arrived since the last ``nav_step``; any order within a list."""

    imu: Sequence[ImuSampleLike] = ()
    gnss: Sequence[GnssSampleLike] = ()
    baro: Sequence[BaroSampleLike] = ()
    mag: Sequence[MagSampleLike] = ()
