"""GNSS latency: late fixes are fused at their epoch (rewind and replay).

Flight: 60 s, swinging, turning at 6 deg/s from 10 s on (the ground velocity keeps
changing, so a fix fused at the wrong time is visibly wrong: 16 m/s x 0.2 s = 3 m).
Horizontal position RMS over 15-60 s; tolerance: delayed / on-time < 1.5.
"""

import functools
from dataclasses import replace

import numpy as np
import pytest

T_EVAL_S = 15.0


@pytest.fixture(scope='module')
def latency(sim):
    truth = sim.make_truth(sim.FlightSpec(duration_s=60.0, swing_pitch_amp_rad=10 * sim.DEG,
                                          turns=((10.0, 70.0, sim.TURN_RATE_RADPS),)))

    @functools.lru_cache(maxsize=None)
    def run(delay_s: float, handling: str = 'replay', stamp_at_delivery: bool = False):
        spec = replace(sim.MAIN_SENSORS, seed=3, gnss_delay_s=delay_s,
                       gnss_stamp_at_delivery=stamp_at_delivery)
        params = sim.nav_params_for(spec, gnss_latency_handling=handling)
        return sim.run_filter(truth, sim.make_sensors(truth, spec), params)

    def horizontal_rms(r) -> float:
        err = r.position_error_m()[r.window(T_EVAL_S)]
        return sim.rms(np.linalg.norm(err[:, :2], axis=1))

    return run, horizontal_rms


@pytest.mark.parametrize('delay_s', [0.1, 0.2])
def test_delayed_fix_as_good_as_on_time(latency, delay_s):
    run, horizontal_rms = latency
    base = horizontal_rms(run(0.0))
    late = horizontal_rms(run(delay_s))
    assert late < 1.5 * base, (late, base)
    c = run(delay_s).final_state.counters
    assert c.gnss_extrapolated == 0 and c.gnss_position_gated == 0


def test_extrapolation_fallback_also_compensates(latency):
    """``gnss_latency_handling='extrapolate'``: fix + velocity x delay, inflated noise."""
    run, horizontal_rms = latency
    r = run(0.2, 'extrapolate')
    assert r.final_state.counters.gnss_extrapolated > 250
    assert horizontal_rms(r) < 1.5 * horizontal_rms(run(0.0))


def test_negative_control_uncompensated_delay_is_worse(latency):
    """Same 0.2 s delay, but stamped at delivery (what no compensation amounts to):
    the metric above catches it, so the tests above can fail."""
    run, horizontal_rms = latency
    broken = horizontal_rms(run(0.2, stamp_at_delivery=True))
    assert broken > 3.0 * horizontal_rms(run(0.0)), broken


def test_replay_equals_on_time_fusion(latency):
    """Between the delivery of a fix (epoch + 0.15 s) and the next epoch both runs have
    seen exactly the same fixes: the rewound and replayed filter must agree with the
    on-time one to rounding (the same operations in the same order)."""
    run, _ = latency
    on_time, late = run(0.0), run(0.15)
    n = min(len(on_time.t_s), len(late.t_s))
    assert np.array_equal(on_time.t_s[-n:], late.t_s[-n:])
    t = late.t_s[-n:]
    phase = np.round(t / 0.02).astype(int) % 10             # calls within a 0.2 s epoch
    same_info = (phase == 8) | (phase == 9)                  # t = epoch + 0.16, + 0.18
    a = on_time.position_ned_m[-n:][same_info]
    b = late.position_ned_m[-n:][same_info]
    assert same_info.sum() > 500
    np.testing.assert_allclose(b, a, rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(late.covariance[-n:][same_info],
                               on_time.covariance[-n:][same_info], rtol=0.0, atol=1e-12)
    # ... while in between they differ (the late run has not seen the newest fix yet).
    other = ~same_info
    assert np.max(np.abs(late.position_ned_m[-n:][other]
                         - on_time.position_ned_m[-n:][other])) > 1e-3
