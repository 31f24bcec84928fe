"""The mission injected into the master controller before release (seed 002 §4.3.1 (3))."""

from __future__ import annotations

from dataclasses import dataclass, field

from airdrop_sim.params_io import spec


def _f(default=None, **kw):
    if default is None:
        return field(metadata=spec(**kw))
    return field(default=default, metadata=spec(**kw))


@dataclass(frozen=True)
class Mission:
    """Target, loiter ("hovering") point and the figures guidance plans with.

    Points are (north, east) in the drop-zone NED frame [m], on the ground.
    """

    target_ne_m: tuple[float, float] = _f((0.0, 0.0))
    loiter_ne_m: tuple[float, float] = _f((0.0, 0.0), doc='hovering point, usually the target')
    loiter_radius_m: float = _f(150.0, gt=0.0)
    expected_glide_ratio: float = _f(4.0, gt=0.5, le=10.0)
    final_approach_length_m: float = _f(300.0, gt=0.0)
    flare_height_m: float = _f(8.0, ge=0.0)
    navigation_mode: str = _f('ins_gnss', choices=('ins_gnss', 'gnss_only'))
    control_mode: str = _f('auto', choices=('auto', 'ground'))
