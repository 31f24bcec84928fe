"""The navigation filter's state layout, named once.

Nominal state (17): position NED [m], velocity NED [m/s], quaternion FRD -> NED
(scalar first), gyro bias FRD [rad/s], accelerometer bias FRD [m/s^2], baro bias [m].

Error state (16): the classic 15 INS error states (position, velocity, attitude error,
gyro bias, accelerometer bias) plus the barometer bias.  The attitude error is a small
rotation vector in NED (global): q_true = Exp(dtheta) * q_nominal, so its third
component is the heading error.
"""

from __future__ import annotations

__all__ = [
    'E_ACCEL_BIAS', 'E_ATT', 'E_BARO_BIAS', 'E_GYRO_BIAS', 'E_NAV', 'E_POS', 'E_VEL',
    'ERROR_SIZE', 'NOMINAL_SIZE',
    'X_ACCEL_BIAS', 'X_BARO_BIAS', 'X_GYRO_BIAS', 'X_POS', 'X_QUAT', 'X_VEL',
]

# Nominal state.
X_POS = slice(0, 3)
X_VEL = slice(3, 6)
X_QUAT = slice(6, 10)
X_GYRO_BIAS = slice(10, 13)
X_ACCEL_BIAS = slice(13, 16)
X_BARO_BIAS = 16
NOMINAL_SIZE = 17

# Error state (covariance rows / columns).
E_POS = slice(0, 3)
E_VEL = slice(3, 6)
E_ATT = slice(6, 9)
E_GYRO_BIAS = slice(9, 12)
E_ACCEL_BIAS = slice(12, 15)
E_BARO_BIAS = 15
ERROR_SIZE = 16
E_NAV = slice(0, 9)          # what NavEstimate.covariance carries
