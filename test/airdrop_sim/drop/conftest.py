"""Fixtures of the drop tests."""

import pytest


@pytest.fixture
def fake_flying(monkeypatch):
    """``install(miss_of_seed)`` makes ``airdrop-batch`` fly no drop: each seed lands at
    ``miss_of_seed(seed)`` metres with fixed navigation figures and floor, so a test of
    the batch statistics runs in milliseconds."""
    import airdrop_sim.drop.batch as batch_mod

    def install(miss_of_seed, seen=None):
        """``seen``, a dict, receives the ``config`` and ``scenario`` the command hands
        the batch."""
        def fly(params, scenario, seeds, workers=None, on_drop=None, config=None):
            if seen is not None:
                seen['config'] = config
                seen['scenario'] = scenario
            drops = [{'seed': s, 'miss_m': float(miss_of_seed(s)), 'wall_s': 1.0,
                      'navigation': {'horizontal_rms_m': 1.0, 'heading_rms_deg': 0.5},
                      'uncorrected_miss': [{'horizon_s': 5.0, 'miss_ne_m': [0.0, 1.0]}],
                      'flight_time_s': 100.0,
                      'phases': [{'name': 'homing', 'start_s': 0.0},
                                 {'name': 'final_approach', 'start_s': 100.0 - 10.0 - s}]}
                     for s in seeds]
            for d in drops:
                on_drop(d)
            return drops
        monkeypatch.setattr(batch_mod, 'fly_seeds', fly)
    return install
