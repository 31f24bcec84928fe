"""The MIL-F-8785C "1 - cosine" discrete gust."""
import math

import pytest

from airdrop_sim.environment import DiscreteGust, gust_velocity_ned_mps

GUST = DiscreteGust(start_s=10.0, duration_s=4.0, amplitude_ned_mps=(3.0, -2.0, 1.0))


def test_peak_at_mid_duration_equals_amplitude():
    assert gust_velocity_ned_mps((GUST,), 12.0) == pytest.approx((3.0, -2.0, 1.0), abs=1e-12)


def test_half_amplitude_at_quarter_and_three_quarters():
    for t in (11.0, 13.0):
        assert gust_velocity_ned_mps((GUST,), t) == pytest.approx((1.5, -1.0, 0.5), abs=1e-12)


@pytest.mark.parametrize('t_s', [0.0, 9.999, 10.0, 14.0, 14.001, 100.0])
def test_zero_at_and_outside_the_window(t_s):
    assert gust_velocity_ned_mps((GUST,), t_s) == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)


def test_gusts_add_up():
    other = DiscreteGust(start_s=11.0, duration_s=2.0, amplitude_ned_mps=(1.0, 1.0, 1.0))
    assert gust_velocity_ned_mps((GUST, other), 12.0) == pytest.approx((4.0, -1.0, 2.0))
    assert gust_velocity_ned_mps((), 12.0) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize('kwargs, field', [
    (dict(start_s=math.nan, duration_s=1.0, amplitude_ned_mps=(0.0, 0.0, 0.0)),
     'DiscreteGust.start_s'),
    (dict(start_s=0.0, duration_s=0.0, amplitude_ned_mps=(0.0, 0.0, 0.0)),
     'DiscreteGust.duration_s'),
    (dict(start_s=0.0, duration_s=-1.0, amplitude_ned_mps=(0.0, 0.0, 0.0)),
     'DiscreteGust.duration_s'),
    (dict(start_s=0.0, duration_s=1.0, amplitude_ned_mps=(0.0, 0.0)),
     'DiscreteGust.amplitude_ned_mps'),
    (dict(start_s=0.0, duration_s=1.0, amplitude_ned_mps=[0.0, 0.0, 0.0]),
     'DiscreteGust.amplitude_ned_mps'),
    (dict(start_s=0.0, duration_s=1.0, amplitude_ned_mps=(0.0, math.inf, 0.0)),
     r'DiscreteGust.amplitude_ned_mps\[1\]'),
])
def test_gust_validation(kwargs, field):
    with pytest.raises(ValueError, match=field):
        DiscreteGust(**kwargs)
