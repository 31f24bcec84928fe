"""Ground-command validation: every refusal reason, and acceptance of valid commands."""
import math

import pytest

from airdrop_gnc.control.ground_command import (GroundCommand, GroundCommandLimits,
                                                validate_ground_command)
from airdrop_sim.params_io import ParameterError

LIM = GroundCommandLimits()     # 2 s, 0.1 s, 20 km, 0.14 rad/s, 120 s
NOW = 100.0


@pytest.mark.parametrize('cmd, last_seq', [
    (GroundCommand('new_target', 99.5, 4, target_ne_m=(120.0, -40.0)), 3),
    (GroundCommand('new_target', NOW, 0, target_ne_m=(0, 19999.0)), None),
    (GroundCommand('new_target', NOW + 0.05, 9, target_ne_m=[10.0, 10.0]), 3),  # skew ok
    (GroundCommand('manual_turn', 98.0, 5, turn_rate_radps=-0.14, duration_s=120.0), 4),
    (GroundCommand('manual_turn', 99.0, 5, turn_rate_radps=0.05, duration_s=0.5), None),
    (GroundCommand('abort', 99.9, 12), 11),
    (GroundCommand('resume_auto', 99.9, 13, target_ne_m=(math.nan, 0)), 12),  # unused field
])
def test_valid_commands_are_accepted(cmd, last_seq):
    assert validate_ground_command(cmd, NOW, last_seq, LIM) == (True, 'accepted')


@pytest.mark.parametrize('cmd, last_seq, keyword, fragment', [
    (GroundCommand('abort', 96.9, 7), None, 'stale', 'age 3.10 s > max_age_s 2.00 s'),
    (GroundCommand('abort', 101.5, 7), None, 'future-dated', 'sent_s 101.50 s is 1.50 s ahead'),
    (GroundCommand('abort', 99.0, 7), 7, 'duplicate seq', 'seq 7'),
    (GroundCommand('abort', 99.0, 5), 7, 'old seq', 'seq 5 < last accepted seq 7'),
    (GroundCommand('land_now', 99.0, 8), 7, 'unknown kind', "kind 'land_now'"),
    (GroundCommand('abort', 99.0, 1.5), None, 'bad seq', 'seq'),
    (GroundCommand('abort', 99.0, -1), None, 'bad seq', 'seq'),
    (GroundCommand('abort', math.nan, 3), None, 'not finite', 'sent_s'),
    (GroundCommand('new_target', 99.0, 8), 7, 'missing field', 'target_ne_m'),
    (GroundCommand('new_target', 99.0, 8, target_ne_m=(math.nan, 3.0)), 7,
     'not finite', 'target_ne_m is (nan, 3)'),
    (GroundCommand('new_target', 99.0, 8, target_ne_m=(1.0, math.inf)), 7,
     'not finite', 'target_ne_m'),
    (GroundCommand('new_target', 99.0, 8, target_ne_m=(1.0,)), 7,
     'malformed field', 'target_ne_m'),
    (GroundCommand('new_target', 99.0, 8, target_ne_m=('1', 2.0)), 7,
     'malformed field', 'target_ne_m'),
    (GroundCommand('new_target', 99.0, 8, target_ne_m=(18000.0, 12000.0)), 7,
     'target too far', '21633 m from the drop-zone origin (mission_radius_m 20000 m)'),
    (GroundCommand('manual_turn', 99.0, 8, turn_rate_radps=0.3, duration_s=5.0), 7,
     'turn too fast', 'turn_rate_radps 0.300 exceeds the vehicle limit 0.140'),
    (GroundCommand('manual_turn', 99.0, 8, turn_rate_radps=-0.15, duration_s=5.0), 7,
     'turn too fast', 'turn_rate_radps'),
    (GroundCommand('manual_turn', 99.0, 8, turn_rate_radps=math.nan, duration_s=5.0), 7,
     'not finite', 'turn_rate_radps'),
    (GroundCommand('manual_turn', 99.0, 8, duration_s=5.0), 7,
     'missing field', 'turn_rate_radps'),
    (GroundCommand('manual_turn', 99.0, 8, turn_rate_radps=0.1), 7,
     'missing field', 'duration_s'),
    (GroundCommand('manual_turn', 99.0, 8, turn_rate_radps=0.1, duration_s=0.0), 7,
     'bad duration', 'duration_s 0 must be > 0'),
    (GroundCommand('manual_turn', 99.0, 8, turn_rate_radps=0.1, duration_s=-2.0), 7,
     'bad duration', 'duration_s'),
    (GroundCommand('manual_turn', 99.0, 8, turn_rate_radps=0.1, duration_s=600.0), 7,
     'bad duration', 'exceeds max_duration_s 120 s'),
    (GroundCommand('manual_turn', 99.0, 8, turn_rate_radps=0.1, duration_s=math.inf), 7,
     'not finite', 'duration_s'),
    (GroundCommand('manual_turn', 99.0, 8, turn_rate_radps=True, duration_s=3.0), 7,
     'malformed field', 'turn_rate_radps'),
])
def test_each_refusal_reason(cmd, last_seq, keyword, fragment):
    ok, reason = validate_ground_command(cmd, NOW, last_seq, LIM)
    assert not ok
    assert reason.startswith(keyword + ':'), reason
    assert fragment in reason, reason


def test_not_a_command_is_refused_and_a_bad_clock_is_a_caller_error():
    ok, reason = validate_ground_command({'kind': 'abort'}, NOW, None, LIM)
    assert not ok and 'GroundCommand' in reason
    with pytest.raises(ValueError, match='now_s'):
        validate_ground_command(GroundCommand('abort', 1.0, 1), math.nan, None, LIM)


def test_age_limits_are_inclusive_at_the_edge():
    assert validate_ground_command(GroundCommand('abort', NOW - 2.0, 1), NOW, None, LIM)[0]
    assert not validate_ground_command(GroundCommand('abort', NOW - 2.001, 1), NOW, None,
                                       LIM)[0]


def test_limits_are_validated():
    with pytest.raises(ParameterError, match='max_age_s'):
        GroundCommandLimits(max_age_s=0.0)
