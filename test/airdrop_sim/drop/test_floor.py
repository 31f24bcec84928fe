"""The turbulence floor (``uncorrected_miss_ne_m``) on hand-made descents whose answer is
known, and in the batch command's report."""

import math

import numpy as np
import pytest

from airdrop_sim.cli import batch as batch_cli
from airdrop_sim.drop.floor import uncorrected_miss_ne_m
from airdrop_sim.drop.stats import floor_medians

DT = 0.1


def descent(seconds=60.0, air_ne=(0.0, -8.0), sink=lambda t: 4.0, wind=lambda t: (0.0, 6.0)):
    """A point descending at sink(t) [m/s] with air velocity air_ne plus wind(t), NED,
    landing at the last sample."""
    t = np.arange(0.0, seconds + DT / 2, DT)
    w = np.array([[*wind(x), 0.0] for x in t])
    v = np.array([[air_ne[0] + wi[0], air_ne[1] + wi[1], sink(x)] for x, wi in zip(t, w)])
    p = np.zeros_like(v)
    p[1:] = np.cumsum(v[:-1] * DT, axis=0)
    return {'t_s': t, 'truth_position_ned_m': p, 'truth_velocity_ned_mps': v,
            'wind_truth_ned_mps': w}


def test_a_steady_wind_and_sink_leave_nothing():
    floor = uncorrected_miss_ne_m(descent())
    assert set(floor) == {3.0, 5.0, 10.0, 15.0, 20.0, 30.0, 60.0}
    for north, east in floor.values():
        assert math.hypot(north, east) < 1e-6


def test_a_gust_after_the_last_correction_is_its_integral():
    # +2 m/s east for the last 4 s: stopped 10 s out (the estimate then the old wind),
    # the vehicle lands 8 m east of the prediction; 3 s out, the 5-s estimate has taken
    # 1 - exp(-1/5) of it, so 3 s of what it missed are left
    rec = descent(wind=lambda t: (0.0, 8.0 if t >= 56.0 - 1e-9 else 6.0))
    floor = uncorrected_miss_ne_m(rec, horizons_s=(3.0, 10.0))
    assert floor[10.0] == pytest.approx((0.0, 8.0), abs=0.25)
    assert floor[3.0] == pytest.approx((0.0, 3 * 2.0 * math.exp(-1.0 / 5.0)), abs=0.25)


def test_a_downdraft_shortens_the_flight_by_its_share_times_the_ground_speed():
    # 5 m/s of sink instead of 4 for the last 10 s: 50 m in 10 s, predicted 12.5 s at the
    # 4 m/s estimated then; the vehicle lands 2.5 s of its ground velocity (2 m/s west)
    # short of the prediction: 5 m east
    rec = descent(sink=lambda t: 5.0 if t >= 50.0 - 1e-9 else 4.0)
    north, east = uncorrected_miss_ne_m(rec, horizons_s=(10.0,))[10.0]
    assert north == pytest.approx(0.0, abs=1e-9)
    assert east == pytest.approx(-2.0 * (10.0 - 50.0 / 4.0), abs=0.15)


def test_bad_records_are_refused_with_the_field_named():
    rec = descent()
    rec['wind_truth_ned_mps'][5, 1] = np.nan
    with pytest.raises(ValueError, match='wind_truth_ned_mps'):
        uncorrected_miss_ne_m(rec)
    with pytest.raises(ValueError, match='lowpass_s'):
        uncorrected_miss_ne_m(descent(), lowpass_s=0.0)
    short = {k: v[:1] for k, v in descent().items()}
    with pytest.raises(ValueError, match='at least two samples'):
        uncorrected_miss_ne_m(short)


def test_horizons_longer_than_the_drop_are_left_out_of_the_medians():
    drops = [{'uncorrected_miss': [{'horizon_s': 5.0, 'miss_ne_m': [3.0, 4.0]},
                                   {'horizon_s': 60.0, 'miss_ne_m': [0.0, 9.0]}]},
             {'uncorrected_miss': [{'horizon_s': 5.0, 'miss_ne_m': [0.0, 1.0]}]},
             {'uncorrected_miss': [{'horizon_s': 5.0, 'miss_ne_m': [0.0, 2.0]}]}]
    assert floor_medians(drops) == {5.0: 2.0}


def test_the_batch_command_reports_the_floor(capsys):
    assert batch_cli.main(['--preset', 'snowflake', '--scenario', 'short_hop',
                           '--seeds', '0', '--workers', '1']) == 0
    out = capsys.readouterr().out
    assert 'floor, median miss left if guidance stopped correcting' in out
    assert '3 s:' in out and '10 s:' in out
    assert '95 % interval of the median' not in out       # one drop: no interval
