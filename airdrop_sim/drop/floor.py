"""What turbulence leaves that no guidance takes back: the miss a drop would have if its
guidance stopped correcting T seconds before touchdown.

At T seconds out a guidance predicts the landing from what it can know then: the wind
and the sink rate low-passed over ``lowpass_s`` (the estimates follow the truth with
about that lag) and the ground velocity they give.  If the vehicle then held its air
velocity, it would land off that prediction by

    integral over the last T of (wind - estimated wind) dt   [the horizontal gusts]
  + estimated ground velocity * (T - height / estimated sink)  [the vertical ones,
                                                                through the flight time]

Computed here on the truth of a flown drop (``DropRecord.arrays()``), so it is the
wind that drop met along its own path.  A batch of these, by T, is the accuracy floor
of a scenario for a canopy: a median miss below the floor at T needs a guidance that
corrects, both ways, until T seconds out.  Frames: NED, metres and seconds.
"""

from __future__ import annotations

import numpy as np

__all__ = ['FLOOR_HORIZONS_S', 'uncorrected_miss_ne_m']

FLOOR_HORIZONS_S = (3.0, 5.0, 10.0, 15.0, 20.0, 30.0, 60.0)


def _lowpass(t_s: np.ndarray, x: np.ndarray, tau_s: float) -> np.ndarray:
    """First-order low-pass of the rows of ``x`` (exact for a sample-and-hold input)."""
    out = np.empty_like(x)
    out[0] = x[0]
    for i in range(1, len(t_s)):
        a = 1.0 - np.exp(-(t_s[i] - t_s[i - 1]) / tau_s)
        out[i] = out[i - 1] + a * (x[i] - out[i - 1])
    return out


def uncorrected_miss_ne_m(record: dict, horizons_s=FLOOR_HORIZONS_S,
                          lowpass_s: float = 5.0) -> dict[float, tuple[float, float]]:
    """For each horizon T [s]: the (north, east) miss [m] left if guidance had stopped
    correcting T seconds before touchdown (see the module).  Needs the record's
    ``t_s``, ``truth_position_ned_m``, ``truth_velocity_ned_mps`` and
    ``wind_truth_ned_mps``; horizons longer than the drop are left out."""
    if lowpass_s <= 0.0:
        raise ValueError(f'lowpass_s must be > 0, got {lowpass_s!r}')
    t = np.asarray(record['t_s'], dtype=float)
    pos = np.asarray(record['truth_position_ned_m'], dtype=float)
    vel = np.asarray(record['truth_velocity_ned_mps'], dtype=float)
    wind = np.asarray(record['wind_truth_ned_mps'], dtype=float)
    if len(t) < 2 or not (len(pos) == len(vel) == len(wind) == len(t)):
        raise ValueError('the record needs at least two samples of t_s, truth position, '
                         'truth velocity and truth wind, all of the same length')
    for name, arr in (('t_s', t), ('truth_position_ned_m', pos),
                      ('truth_velocity_ned_mps', vel), ('wind_truth_ned_mps', wind)):
        if not np.all(np.isfinite(arr)):
            raise ValueError(f'the record\'s {name} has non-finite samples')
    wind_est = _lowpass(t, wind[:, :2], lowpass_s)
    vel_est = _lowpass(t, vel, lowpass_s)
    dt = np.diff(t)
    t_end = t[-1]
    out = {}
    for horizon in horizons_s:
        if horizon <= 0.0 or horizon > t_end - t[0]:
            continue
        i0 = int(np.searchsorted(t, t_end - horizon))
        # the rectangle rule over the samples from i0 (each holds to the next)
        gust = ((wind[i0:-1, :2] - wind_est[i0]) * dt[i0:, None]).sum(axis=0)
        height = pos[-1, 2] - pos[i0, 2]
        sink = vel_est[i0, 2]
        flight = t_end - t[i0]
        t_pred = height / sink if sink > 1e-6 else flight
        miss = gust + vel_est[i0, :2] * (flight - t_pred)
        out[float(horizon)] = (float(miss[0]), float(miss[1]))
    return out
