"""Dubins paths: every word ends at the goal pose; the shortest is the shortest."""
from __future__ import annotations

import math

import numpy as np
import pytest

from airdrop_gnc.guidance.dubins import dubins_paths, sample_path, shortest_length_m


def _end_error(start, goal, path):
    n, e, psi = sample_path(start, path, step_m=5.0)[-1]
    return math.hypot(n - goal[0], e - goal[1]), abs(math.remainder(psi - goal[2], 2 * math.pi))


@pytest.mark.parametrize('seed', range(5))
def test_every_word_reaches_the_goal(seed):
    rng = np.random.default_rng(seed)
    for _ in range(200):
        start = (*rng.uniform(-500, 500, 2), rng.uniform(-7, 7))
        goal = (*rng.uniform(-500, 500, 2), rng.uniform(-7, 7))
        radius = rng.uniform(10, 200)
        paths = dubins_paths(start, goal, radius)
        assert paths, 'a CSC word always exists'
        assert [p.length_m for p in paths] == sorted(p.length_m for p in paths)
        for path in paths:
            pos_err, psi_err = _end_error(start, goal, path)
            assert pos_err < 1e-6 and psi_err < 1e-9, path.word


def test_straight_ahead_and_u_turn():
    assert shortest_length_m((0, 0, 0), (100, 0, 0), 20) == pytest.approx(100.0)
    # goal 2r to the right, heading reversed: a half circle clockwise (right turn)
    path = dubins_paths((0, 0, 0), (0, 40, math.pi), 20)[0]
    assert path.length_m == pytest.approx(math.pi * 20)
    assert path.first_turn_sign == +1            # right turn: heading increasing


def test_right_turn_increases_heading_clockwise():
    # a quarter turn to the right from north ends heading east, displaced north-east
    path = dubins_paths((0, 0, 0), (30, 30, math.pi / 2), 30)[0]
    assert path.first_turn_sign == +1 and path.first_turn_rad == pytest.approx(math.pi / 2)
    assert path.length_m == pytest.approx(math.pi / 2 * 30)
