"""State estimation: IMU/GNSS/baro/magnetometer fusion and wind estimation (no rclpy).

* ``ekf``: error-state EKF for the payload (``nav_init`` / ``nav_step`` -> ``NavEstimate``).
* ``wind``: wind + airspeed filter from ground velocity and heading (``wind_init`` /
  ``wind_step`` -> ``WindEstimate``) and the loiter circle fit ``fit_wind_circle``.
"""

from .ekf import (
    NavCounters, NavInitialCondition, NavParams, NavState, nav_estimate, nav_init, nav_step)
from .estimate import NavEstimate, WindEstimate
from .samples import BaroSampleLike, GnssSampleLike, ImuSampleLike, MagSampleLike, NavSamples
from .wind import (
    CircleFit, WindInputs, WindParams, WindState, fit_wind_circle, wind_estimate_from_circle,
    wind_init, wind_inputs_from_nav, wind_step)

__all__ = [
    'BaroSampleLike',
    'CircleFit',
    'GnssSampleLike',
    'ImuSampleLike',
    'MagSampleLike',
    'NavCounters',
    'NavEstimate',
    'NavInitialCondition',
    'NavParams',
    'NavSamples',
    'NavState',
    'WindEstimate',
    'WindInputs',
    'WindParams',
    'WindState',
    'fit_wind_circle',
    'nav_estimate',
    'nav_init',
    'nav_step',
    'wind_estimate_from_circle',
    'wind_init',
    'wind_inputs_from_nav',
    'wind_step',
]
