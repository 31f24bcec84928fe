"""Name the eigenvalues of the linearised channels as flight modes.

Longitudinal (u, w, q and pitch of both bodies): ``payload_pitch`` is the pair whose
eigenvector is most a relative pitch of payload against canopy; of the other two,
the faster is ``short_period`` and the slower ``phugoid``.

Lateral-directional: the zero root of heading is dropped (``heading``), the pairs
most made of relative yaw and relative roll are ``payload_yaw`` and ``payload_roll``;
of what remains, of two oscillatory pairs the one with more sideslip per bank is
``dutch_roll`` and the other ``roll_spiral`` (roll and spiral coupled), and real roots
are ``roll`` (the faster) and ``spiral``.  A single pair slower than both real roots
is the coupled ``roll_spiral``; the real roots are then the two halves of an
overdamped dutch roll, ``dutch_roll_fast`` and ``dutch_roll_slow``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from airdrop_sim.analysis.linearise import Linearisation

_OSC = 1e-6     # |imag| below this counts as a real root
_LAT_ANGLES = (3, 4, 7, 8)   # canopy roll, yaw; payload roll, yaw in the lateral channel


@dataclass(frozen=True)
class Mode:
    name: str
    eigenvalue: complex

    @property
    def oscillatory(self) -> bool:
        return abs(self.eigenvalue.imag) > _OSC

    @property
    def period_s(self) -> Optional[float]:
        return 2 * math.pi / abs(self.eigenvalue.imag) if self.oscillatory else None

    @property
    def damping(self) -> float:
        """Damping ratio; +1 / -1 for a stable / unstable real root, 0 for a zero root."""
        lam = self.eigenvalue
        if not self.oscillatory:
            if abs(lam.real) < 1e-9:
                return 0.0
            return 1.0 if lam.real < 0 else -1.0
        return -lam.real / abs(lam)

    @property
    def time_constant_s(self) -> Optional[float]:
        return -1.0 / self.eigenvalue.real if self.eigenvalue.real != 0 else None

    def to_json(self) -> dict:
        return {'name': self.name, 'period_s': self.period_s, 'damping': self.damping,
                'time_constant_s': self.time_constant_s,
                'eigenvalue': [float(self.eigenvalue.real), float(self.eigenvalue.imag)]}


def _groups(eigvals, eigvecs):
    """One entry per real root or conjugate pair: (eigenvalue with imag >= 0, vector)."""
    out = []
    used = set()
    for i, lam in enumerate(eigvals):
        if i in used:
            continue
        if abs(lam.imag) > _OSC:
            j = min((k for k in range(len(eigvals)) if k != i and k not in used),
                    key=lambda k: abs(eigvals[k] - lam.conjugate()))
            used.update((i, j))
            k = i if lam.imag > 0 else j
            out.append((complex(eigvals[k]), eigvecs[:, k]))
        else:
            used.add(i)
            out.append((complex(lam.real, 0.0), eigvecs[:, i]))
    return out


def _relative_share(vec, canopy_at, payload_at, angles):
    """How much of the eigenvector's attitude motion is the payload turning against the
    canopy about one axis: |payload - canopy| over the sum of all attitude entries."""
    total = sum(abs(vec[i]) for i in angles) + 1e-300
    return abs(vec[payload_at] - vec[canopy_at]) / total


def longitudinal_modes(lin: Linearisation) -> list[Mode]:
    # local order: u, w, q_c, theta_c, q_b, theta_b
    vals, vecs = np.linalg.eig(lin.longitudinal)
    groups = _groups(vals, vecs)
    oscillatory = [g for g in groups if abs(g[0].imag) > _OSC]
    real = [g for g in groups if abs(g[0].imag) <= _OSC]
    modes = []
    pool = sorted(groups, key=lambda g: -_relative_share(g[1], 3, 5, (3, 5)))
    rel = pool[0]
    modes.append(Mode('payload_pitch', rel[0]))
    rest = [g for g in oscillatory + real if g is not rel]
    rest.sort(key=lambda g: -abs(g[0]))
    names = ['short_period', 'phugoid']
    for k, g in enumerate(rest):
        if k < 2:
            modes.append(Mode(names[k], g[0]))
        else:
            modes.append(Mode(f'longitudinal_{k - 1}', g[0]))
    return modes


def lateral_modes(lin: Linearisation) -> list[Mode]:
    # local order: v, p_c, r_c, phi_c, psi_c, p_b, r_b, phi_b, psi_b
    vals, vecs = np.linalg.eig(lin.lateral)
    groups = _groups(vals, vecs)
    groups.sort(key=lambda g: abs(g[0]))
    modes = [Mode('heading', groups[0][0])]
    rest = groups[1:]
    yaw = max(rest, key=lambda g: _relative_share(g[1], 4, 8, _LAT_ANGLES))
    rest = [g for g in rest if g is not yaw]
    roll_rel = max(rest, key=lambda g: _relative_share(g[1], 3, 7, _LAT_ANGLES))
    rest = [g for g in rest if g is not roll_rel]
    modes += [Mode('payload_yaw', yaw[0]), Mode('payload_roll', roll_rel[0])]
    speed = float(np.linalg.norm(lin.z0[0:3]))
    osc = [g for g in rest if abs(g[0].imag) > _OSC]
    real = sorted([g for g in rest if abs(g[0].imag) <= _OSC], key=lambda g: -abs(g[0]))
    # Of two pairs, the one with more sideslip per bank is the dutch roll.
    osc.sort(key=lambda g: abs(g[1][3]) / (abs(g[1][0]) / speed + 1e-300))
    # A single pair slower than every real root is the coupled roll-spiral mode.
    single_is_roll_spiral = (len(osc) == 1 and len(real) >= 2
                             and all(abs(osc[0][0]) < abs(g[0]) for g in real))
    if len(osc) >= 2:
        modes += [Mode('dutch_roll', osc[0][0]), Mode('roll_spiral', osc[1][0])]
        extra = osc[2:] + real
    elif len(osc) == 1 and not single_is_roll_spiral:
        modes.append(Mode('dutch_roll', osc[0][0]))
        modes += [Mode(n, g[0]) for n, g in zip(('roll', 'spiral'), real)]
        extra = real[2:]
    elif len(osc) == 1:
        # roll and spiral coupled; the dutch roll is overdamped into two real roots
        modes.append(Mode('roll_spiral', osc[0][0]))
        modes += [Mode(n, g[0]) for n, g in zip(('dutch_roll_fast', 'dutch_roll_slow'), real)]
        extra = real[2:]
    else:
        modes += [Mode(n, g[0]) for n, g in zip(('roll', 'spiral'), real)]
        extra = real[2:]
    modes += [Mode(f'lateral_{k + 1}', g[0]) for k, g in enumerate(extra)]
    return modes


def flight_modes(lin: Linearisation) -> list[Mode]:
    return longitudinal_modes(lin) + lateral_modes(lin)


def mode_by_name(modes: list[Mode], name: str) -> Mode:
    for m in modes:
        if m.name == name:
            return m
    raise KeyError(f'no mode named {name!r} (have {[m.name for m in modes]})')
