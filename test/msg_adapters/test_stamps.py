"""Stamps: nearest-nanosecond rounding, refusals, round trips."""

import math

import pytest

from msg_adapters import stamps


@pytest.mark.parametrize('t_s, expected', [
    (0.0, (0, 0)),
    (1.5e-9, (0, 2)),
    (2.5e-9, (0, 3)),          # ties away from zero
    (3.5e-9, (0, 4)),          # the float 3.5e-9 is a hair below 3.5 ns: still the tie
    (0.4e-9, (0, 0)),
    (0.6e-9, (0, 1)),
    (1.0, (1, 0)),
    (1.25, (1, 250_000_000)),
    (0.9999999996, (1, 0)),    # carries into the seconds
    (12.000000001, (12, 1)),
    (123456.789012345, (123456, 789012345)),
    (float(stamps.SEC_MAX), (stamps.SEC_MAX, 0)),
])
def test_seconds_to_stamp(t_s, expected):
    assert stamps.seconds_to_stamp(t_s) == expected


@pytest.mark.parametrize('bad', [-1e-9, -1.0, math.nan, math.inf, -math.inf, 2.0 ** 31, 'x',
                                 None])
def test_seconds_to_stamp_refuses(bad):
    with pytest.raises(ValueError, match='t_s'):
        stamps.seconds_to_stamp(bad)


@pytest.mark.parametrize('sec, nanosec', [(0, 0), (0, 1), (1, 999_999_999), (3600, 123_456_789),
                                          (999_999, 1), (4_000_000, 999_999_999)])
def test_stamp_round_trip(sec, nanosec):
    t = stamps.stamp_to_seconds(sec, nanosec)
    assert t == (sec * 10 ** 9 + nanosec) / 10 ** 9
    assert stamps.seconds_to_stamp(t) == (sec, nanosec)


def test_stamp_to_seconds_refuses_bad_nanosec():
    with pytest.raises(ValueError, match='nanosec'):
        stamps.stamp_to_seconds(0, 1_000_000_000)


def test_nanoseconds():
    assert stamps.nanoseconds_to_stamp(1_500_000_001) == (1, 500_000_001)
    assert stamps.stamp_to_nanoseconds(1, 500_000_001) == 1_500_000_001
    with pytest.raises(ValueError, match='t_ns'):
        stamps.nanoseconds_to_stamp(-1)
    with pytest.raises(ValueError, match='t_ns'):
        stamps.nanoseconds_to_stamp(1.5)
