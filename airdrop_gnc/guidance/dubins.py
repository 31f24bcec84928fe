"""Shortest Dubins paths (Dubins 1957; Shkel & Lumelsky 2001) in the horizontal plane.

Coordinates are (north, east) [m] and heading is radians clockwise from north, so the
plane is the usual (x, y, theta) plane with x = north, y = east.  A turn of sign +1
increases the heading: a right (clockwise) turn seen from above, positive turn rate.

Guidance plans in the air mass (steady wind: a constant-rate turn is a circle there), so
the goal handed in is the ground goal moved by -wind * time (see ``planner``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

TWO_PI = 2.0 * math.pi
_EPS = 1e-9        # round-off allowance in the feasibility tests of the words

# word -> signs of the three segments (0: straight)
_WORDS = {
    'LSL': (-1, 0, -1), 'RSR': (1, 0, 1), 'LSR': (-1, 0, 1),
    'RSL': (1, 0, -1), 'RLR': (1, -1, 1), 'LRL': (-1, 1, -1),
}


def _mod2pi(a: float) -> float:
    return a % TWO_PI


@dataclass(frozen=True)
class DubinsPath:
    """Three segments of a Dubins path.

    ``signs``: +1 right turn, -1 left turn, 0 straight.  ``params``: turn angles [rad]
    for turns, length / radius for the straight.  Words use L/R in the physical sense
    (R = clockwise = heading increasing).
    """

    word: str
    signs: tuple[int, int, int]
    params: tuple[float, float, float]
    radius_m: float

    @property
    def length_m(self) -> float:
        return self.radius_m * sum(self.params)

    @property
    def first_turn_sign(self) -> int:
        return self.signs[0]

    @property
    def first_turn_rad(self) -> float:
        return self.params[0]


def _candidates(alpha: float, beta: float, d: float):
    """Normalised (t, p, q) of each word (heading increasing = 'L' in the math texts)."""
    sa, sb, ca, cb = math.sin(alpha), math.sin(beta), math.cos(alpha), math.cos(beta)
    c_ab = math.cos(alpha - beta)
    out = {}
    # math-left (heading increasing) = physical right: the math word LSL is our RSR, etc.
    p_sq = 2.0 + d * d - 2.0 * c_ab + 2.0 * d * (sa - sb)
    if p_sq >= -_EPS:
        tmp = math.atan2(cb - ca, d + sa - sb)
        out['RSR'] = (_mod2pi(-alpha + tmp), math.sqrt(max(p_sq, 0.0)), _mod2pi(beta - tmp))
    p_sq = 2.0 + d * d - 2.0 * c_ab + 2.0 * d * (sb - sa)
    if p_sq >= -_EPS:
        tmp = math.atan2(ca - cb, d - sa + sb)
        out['LSL'] = (_mod2pi(alpha - tmp), math.sqrt(max(p_sq, 0.0)), _mod2pi(-beta + tmp))
    p_sq = -2.0 + d * d + 2.0 * c_ab + 2.0 * d * (sa + sb)
    if p_sq >= -_EPS:
        p = math.sqrt(max(p_sq, 0.0))
        tmp = math.atan2(-ca - cb, d + sa + sb) - math.atan2(-2.0, p)
        out['RSL'] = (_mod2pi(-alpha + tmp), p, _mod2pi(-_mod2pi(beta) + tmp))
    p_sq = -2.0 + d * d + 2.0 * c_ab - 2.0 * d * (sa + sb)
    if p_sq >= -_EPS:
        p = math.sqrt(max(p_sq, 0.0))
        tmp = math.atan2(ca + cb, d - sa - sb) - math.atan2(2.0, p)
        out['LSR'] = (_mod2pi(alpha - tmp), p, _mod2pi(beta - tmp))
    tmp = (6.0 - d * d + 2.0 * c_ab + 2.0 * d * (sa - sb)) / 8.0
    if abs(tmp) <= 1.0 + _EPS:
        p = _mod2pi(TWO_PI - math.acos(max(-1.0, min(1.0, tmp))))
        t = _mod2pi(alpha - math.atan2(ca - cb, d - sa + sb) + p / 2.0)
        out['LRL'] = (t, p, _mod2pi(alpha - beta - t + p))
    tmp = (6.0 - d * d + 2.0 * c_ab + 2.0 * d * (-sa + sb)) / 8.0
    if abs(tmp) <= 1.0 + _EPS:
        p = _mod2pi(TWO_PI - math.acos(max(-1.0, min(1.0, tmp))))
        t = _mod2pi(-alpha - math.atan2(ca - cb, d + sa - sb) + p / 2.0)
        out['RLR'] = (t, p, _mod2pi(_mod2pi(beta) - alpha - t + p))
    return out


def dubins_paths(start: tuple[float, float, float], goal: tuple[float, float, float],
                 radius_m: float) -> list[DubinsPath]:
    """All feasible Dubins words from ``start`` to ``goal`` (north_m, east_m, heading_rad),
    shortest first."""
    dn, de = goal[0] - start[0], goal[1] - start[1]
    d = math.hypot(dn, de) / radius_m
    phi = math.atan2(de, dn) if d > 0.0 else 0.0
    alpha = _mod2pi(start[2] - phi)
    beta = _mod2pi(goal[2] - phi)
    paths = [DubinsPath(word, _WORDS[word], params, radius_m)
             for word, params in _candidates(alpha, beta, d).items()]
    paths.sort(key=lambda p: p.length_m)
    return paths


def shortest_length_m(start, goal, radius_m: float) -> float:
    """Length of the shortest Dubins path [m] (always exists)."""
    return dubins_paths(start, goal, radius_m)[0].length_m


def sample_path(start: tuple[float, float, float], path: DubinsPath,
                step_m: float = 1.0) -> list[tuple[float, float, float]]:
    """Points (north_m, east_m, heading_rad) along ``path`` from ``start`` (closed form)."""
    n, e, psi = start
    out = [(n, e, psi)]
    r = path.radius_m
    for sign, param in zip(path.signs, path.params):
        seg_len = param * r
        k = max(1, int(math.ceil(seg_len / step_m)))
        n0, e0, psi0 = n, e, psi
        for i in range(1, k + 1):
            s = seg_len * i / k
            if sign == 0:
                n, e = n0 + s * math.cos(psi0), e0 + s * math.sin(psi0)
                psi = psi0
            else:
                psi = psi0 + sign * s / r
                n = n0 + sign * r * (math.sin(psi) - math.sin(psi0))
                e = e0 - sign * r * (math.cos(psi) - math.cos(psi0))
            out.append((n, e, psi))
    return out
