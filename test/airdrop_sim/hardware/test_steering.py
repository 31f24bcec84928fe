"""The steering pair under the load simulator: both sides, events, substeps, faults."""
import math

import numpy as np
import pytest

from airdrop_sim.hardware.line_load import line_tension_n
from airdrop_sim.hardware.steering import (SteeringParams, steering_initial_state,
                                           steering_step)
from airdrop_sim.params_io import ParameterError, from_mapping

P = SteeringParams()
Q_BAR, AREA = 150.0, 90.0


def fly(setpoints, duration_s, dt=0.25, q_bar=Q_BAR, seed=11, state=None, params=P):
    state = steering_initial_state(params) if state is None else state
    rng = np.random.default_rng(seed)
    outs = []
    for _ in range(round(duration_s / dt)):
        state, out = steering_step(state, setpoints, q_bar, AREA, params, dt, rng)
        outs.append(out)
    return state, outs


def test_both_sides_reach_their_setpoints_under_the_line_load():
    _, outs = fly((0.5, 0.3), 6.0)
    last = outs[-1]
    np.testing.assert_allclose(last.positions_m, [0.5, 0.3], atol=0.007)
    np.testing.assert_allclose(last.deflection_fraction, last.positions_m / 1.30, rtol=1e-12)
    # tension from the load simulator at (very nearly) the final positions
    np.testing.assert_allclose(last.tensions_n,
                               line_tension_n(Q_BAR, AREA, last.positions_m / 1.30,
                                              P.line_load), rtol=1e-4)
    assert 240.0 < last.tensions_n[0] < 243.0        # 148.5 + 243 * 0.5 / 1.3
    # the drive boxes hold the load: ~T / 1000 N of drive each
    np.testing.assert_allclose(last.commands, last.tensions_n / 1000.0, atol=0.01)
    reach = [next(i for i, o in enumerate(outs) if abs(o.positions_m[s] - sp) <= 0.01) * 0.25
             for s, sp in ((0, 0.5), (1, 0.3))]
    assert reach[0] <= 1.75 and reach[1] <= 1.25


def test_substepping_makes_the_call_rate_irrelevant():
    a, _ = fly((0.8, 0.2), 3.0, dt=0.25)
    b, _ = fly((0.8, 0.2), 3.0, dt=0.005)
    np.testing.assert_allclose([w.position_m for w in a.winches],
                               [w.position_m for w in b.winches], atol=1e-12)
    assert a.potentiometer_m == b.potentiometer_m


def test_setpoint_beyond_the_stroke_ends_exactly_at_full_stroke_for_60_s():
    state, outs = fly((1.5, 0.5), 60.0)
    last = outs[-1]
    assert last.positions_m[0] == 1.30
    assert last.at_stroke_limit[0] and not last.at_stroke_limit[1]
    assert last.velocities_mps[0] == 0.0
    assert state.winches[0].motor_velocity_mps == 0.0
    assert last.setpoints_m[0] == 1.30
    assert max(o.positions_m[0] for o in outs) == 1.30
    assert all(np.all(np.isfinite(np.concatenate(
        [o.positions_m, o.velocities_mps, o.potentiometer_m, o.tensions_n, o.commands])))
        for o in outs)
    events = [e for o in outs for e in o.events]
    assert events.count('left_stroke_limit') == 1        # edge-triggered
    assert events.count('left_setpoint_clamped') == 1
    assert outs[0].events == ('left_setpoint_clamped',)
    assert not any(e.startswith('right') for e in events)
    # seeks the stop at full drive: 1.3 m at 0.4 m/s, slowed to ~0.3 m/s by the
    # 390 N full-stroke load near the end: on the stop after ~3.75 s
    first = next(i for i, o in enumerate(outs) if 'left_stroke_limit' in o.events)
    assert 3.4 <= (first + 1) * 0.25 <= 4.0


def test_nan_setpoint_holds_the_side_and_reports_it():
    state, _ = fly((0.4, 0.6), 5.0)
    state, outs = fly((0.4, math.nan), 2.0, state=state)
    assert outs[0].events == ('right_setpoint_not_finite',)
    assert all(o.events == () for o in outs[1:])
    assert outs[-1].setpoints_m[1] == 0.6
    assert outs[-1].positions_m[1] == pytest.approx(0.6, abs=0.007)


def test_load_above_stall_back_drives_to_where_the_tension_equals_stall():
    # q S = 90 kN: T(x) = 90 kN (0.011 + 0.018 x / 1.3) reaches the 1000 N stall at
    # x = (1000 / 90000 - 0.011) / 0.018 * 1.3 = 8.0 mm; full pull cannot hold more.
    state, outs = fly((0.5, 0.5), 30.0, state=steering_initial_state(P, (0.5, 0.5)),
                      q_bar=1000.0)
    events = [e for o in outs for e in o.events]
    assert 'left_line_tension_above_stall' in events and 'right_line_tension_above_stall' in events
    x_eq = (1000.0 / 90000.0 - 0.011) / 0.018 * 1.3
    np.testing.assert_allclose(outs[-1].positions_m, x_eq, atol=2e-4)
    np.testing.assert_allclose(outs[-1].commands, 1.0)


def test_loaded_line_pays_out_onto_the_zero_stop():
    _, outs = fly((0.0, 0.0), 2.0, state=steering_initial_state(P, (0.3, 0.3)))
    events = [e for o in outs for e in o.events]
    assert events.count('left_zero_stop') == 1 and events.count('right_zero_stop') == 1
    np.testing.assert_array_equal(outs[-1].positions_m, [0.0, 0.0])


def test_reproducible_from_a_seed():
    a, oa = fly((0.7, 0.1), 4.0, seed=5)
    b, ob = fly((0.7, 0.1), 4.0, seed=5)
    c, oc = fly((0.7, 0.1), 4.0, seed=6)
    assert a == b
    assert all(np.array_equal(x.potentiometer_m, y.potentiometer_m) for x, y in zip(oa, ob))
    assert a.potentiometer_m != c.potentiometer_m


@pytest.mark.parametrize('kwargs, name', [
    ({'q_bar_pa': math.nan}, 'q_bar_pa'), ({'q_bar_pa': -5.0}, 'q_bar_pa'),
    ({'canopy_area_m2': 0.0}, 'canopy_area_m2'), ({'dt': 0.0}, 'dt'),
    ({'setpoints_m': (0.1, 0.2, 0.3)}, 'setpoints_m')])
def test_bad_inputs_are_refused_by_name(kwargs, name):
    args = dict(setpoints_m=(0.1, 0.2), q_bar_pa=Q_BAR, canopy_area_m2=AREA, dt=0.1)
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        steering_step(steering_initial_state(P), args['setpoints_m'], args['q_bar_pa'],
                      args['canopy_area_m2'], P, args['dt'], np.random.default_rng(0))


def test_parameter_validation_names_the_nested_field():
    params = from_mapping(SteeringParams, {'winch': {'backlash_m': 0.01},
                                           'line_load': {'c_tension_0': 0.02}})
    assert params.winch.backlash_m == 0.01 and params.drive == P.drive
    for bad, name in (({'winch': {'backlash_m': -0.01}}, 'winch.backlash_m'),
                      ({'winch': {'backlash_m': 0.9}}, 'winch.backlash_m'),
                      ({'drive': {'command_limit': 2.0}}, 'drive.command_limit'),
                      ({'drive': {'full_stroke_m': 1.0}}, 'drive.full_stroke_m'),
                      ({'line_load': {'c_tension_0': -1.0}}, 'line_load.c_tension_0'),
                      ({'substep_max_s': 0.0}, 'substep_max_s'),
                      ({'winch': 3}, 'winch')):
        with pytest.raises(ParameterError) as err:
            from_mapping(SteeringParams, bad)
        assert err.value.field_path == name
