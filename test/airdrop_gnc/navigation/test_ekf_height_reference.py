"""Height from a barometer set against the drop zone, against a GNSS height that is off.

The receiver's height error is correlated over minutes (Gauss-Markov, 100 s by default
in ``airdrop_sim.sensors.gnss``); fused as white noise at 5 Hz, a run of fixes looks a
thousand times better than it is and pulls the height (and the baro bias) onto the
receiver's error.  Here the GNSS height is 4 m high for the whole flight, the barometer
is 0.5 m off: the filter told both facts holds the barometer's height, the filter that is
not holds the GNSS's.
"""
from __future__ import annotations

import numpy as np
import pytest

from airdrop_gnc.navigation import NavParams
from airdrop_sim.params_io import ParameterError, from_mapping

BARO_BIAS_M = 0.5


@pytest.fixture(scope='module')
def flown(sim):
    spec = sim.SensorSpec(seed=11, gnss_height_offset_m=4.0, baro_bias0_m=BARO_BIAS_M,
                          baro_drift_mps=0.0)
    truth = sim.make_truth(sim.FlightSpec(duration_s=240.0))
    sensors = sim.make_sensors(truth, spec)

    def height_error_m(**overrides):
        run = sim.run_filter(truth, sensors, sim.nav_params_for(spec, **overrides))
        late = run.window(180.0)
        return float(np.mean(-run.position_error_m()[late, 2])), run
    return height_error_m


def test_told_the_baro_is_referenced_and_the_gnss_correlated_it_keeps_the_baro_height(flown):
    err, run = flown(baro_reference='drop_zone', init_baro_bias_sigma_m=1.0,
                     baro_bias_walk_m_rts=0.005, gnss_vertical_error_time_s=100.0)
    assert abs(err - BARO_BIAS_M) < 0.5, err
    c = run.final_state.counters
    assert c.baro_gated + c.gnss_position_gated <= 2     # the 99.99 % gate, ~2000 samples
    # its height sigma is honest about it (the 4 m pull is not hidden)
    assert abs(err) < 3.0 * float(np.sqrt(run.covariance[-1, 2, 2]))


def test_either_half_alone_is_not_enough(flown):
    """Negative controls: the default filter (bias from the first sample, white GNSS) and
    each change alone end up metres onto the GNSS's error."""
    default, _ = flown()
    referenced_only, _ = flown(baro_reference='drop_zone', init_baro_bias_sigma_m=1.0,
                               baro_bias_walk_m_rts=0.005)
    correlated_only, _ = flown(gnss_vertical_error_time_s=100.0)
    assert default > 3.0, default
    assert referenced_only > 2.0, referenced_only
    assert correlated_only > 3.0, correlated_only


@pytest.mark.parametrize('mapping, field_name', [
    ({'baro_reference': 'guess'}, 'baro_reference'),
    ({'gnss_vertical_error_time_s': -1.0}, 'gnss_vertical_error_time_s'),
    ({'gnss_rate_hz': 0.0}, 'gnss_rate_hz'),
])
def test_bad_height_reference_params_name_the_field(mapping, field_name):
    with pytest.raises(ParameterError) as err:
        from_mapping(NavParams, mapping)
    assert err.value.field_path.startswith(field_name)
