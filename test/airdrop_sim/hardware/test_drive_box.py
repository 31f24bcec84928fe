"""Motor drive box: PI position loop with deadband, clamping, anti-windup and faults."""
import math

import pytest

from airdrop_sim.hardware.drive_box import (FAULT_POT_NOT_FINITE, FAULT_SETPOINT_NOT_FINITE,
                                            DriveBoxParams, DriveState, drive_initial_state,
                                            drive_step)
from airdrop_sim.params_io import ParameterError, from_mapping

P = DriveBoxParams()
DT = 0.01


def test_proportional_and_integral_action_with_the_deadband_subtracted():
    state, out = drive_step(DriveState(), 0.45, 0.40, P, DT)
    e_eff = 0.05 - 0.002
    assert out.error_m == pytest.approx(0.05)
    assert state.integral_m_s == pytest.approx(e_eff * DT)
    assert out.command == pytest.approx(10.0 * e_eff + 8.0 * e_eff * DT)
    assert not out.saturated and out.fault is None and not out.setpoint_clamped
    # negative error mirrors it
    _, out = drive_step(DriveState(), 0.35, 0.40, P, DT)
    assert out.command == pytest.approx(-(10.0 * e_eff + 8.0 * e_eff * DT))


def test_inside_the_deadband_the_integrator_holds_the_load():
    held = DriveState(setpoint_m=0.5, integral_m_s=0.025)     # 8 * 0.025 = 0.2 of drive
    state, out = drive_step(held, 0.5, 0.5015, P, DT)
    assert out.command == pytest.approx(0.2)
    assert state.integral_m_s == 0.025


def test_saturation_and_anti_windup():
    state = DriveState()
    for _ in range(1000):                            # 10 s far from the setpoint
        state, out = drive_step(state, 1.0, 0.0, P, DT)
        assert out.command == 1.0 and out.saturated
    assert state.integral_m_s == 0.0                 # conditional integration: no windup
    # slewing the other way the holding integral is kept, not wound further
    loaded = DriveState(setpoint_m=0.5, integral_m_s=0.03)
    state, out = drive_step(loaded, 0.0, 0.5, P, DT)
    assert out.command == -1.0 and out.saturated and state.integral_m_s == 0.03
    # and it integrates again once out of saturation
    state, out = drive_step(loaded, 0.49, 0.5, P, DT)
    assert not out.saturated
    assert state.integral_m_s == pytest.approx(0.03 - 0.008 * DT)


def test_integrator_contribution_is_bounded_by_the_command_limit():
    params = DriveBoxParams(command_limit=0.6, kp_per_m=0.1, ki_per_m_s=50.0)
    state = DriveState()
    for _ in range(2000):
        state, out = drive_step(state, 0.8, 0.79, params, DT)
        assert abs(out.command) <= 0.6
    assert out.command == pytest.approx(0.6, abs=1e-3) and out.saturated
    assert 0.59 <= 50.0 * state.integral_m_s <= 0.6


@pytest.mark.parametrize('requested, used, clamped', [
    (1.5, 1.30, True), (-0.2, 0.0, True), (0.6, 0.6, False), (1.30, 1.30, False),
    (0.0, 0.0, False)])
def test_setpoints_outside_the_stroke_are_clamped_and_flagged(requested, used, clamped):
    state, out = drive_step(DriveState(), requested, 0.5, P, DT)
    assert out.setpoint_m == used and state.setpoint_m == used
    assert out.setpoint_clamped is clamped
    assert out.fault is None


def test_full_stroke_setpoint_seeks_the_stop_at_the_command_limit():
    held = DriveState(setpoint_m=0.5, integral_m_s=0.02)
    for pot in (0.5, 1.299, 1.30):
        state, out = drive_step(held, 1.5, pot, P, DT)
        assert out.command == 1.0 and out.saturated and out.setpoint_m == 1.30
        assert state.integral_m_s == 0.02
    limited = DriveBoxParams(command_limit=0.7)
    assert drive_step(held, 1.30, 1.30, limited, DT)[1].command == 0.7
    # 1 mm short of an interior setpoint is inside the deadband
    _, out = drive_step(DriveState(), 1.0, 0.999, P, DT)
    assert out.command == 0.0


@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf, None, 'half'])
def test_non_finite_setpoint_holds_the_last_one_and_flags_a_fault(bad):
    state, _ = drive_step(DriveState(), 0.4, 0.3, P, DT)
    state, out = drive_step(state, bad, 0.3, P, DT)
    assert out.fault == FAULT_SETPOINT_NOT_FINITE
    assert out.setpoint_m == 0.4 and state.setpoint_m == 0.4
    assert out.error_m == pytest.approx(0.1)
    assert out.command > 0.9                         # still drives towards 0.4
    state, out = drive_step(state, 0.2, 0.3, P, DT)  # recovers on the next good one
    assert out.fault is None and out.setpoint_m == 0.2


def test_non_finite_potentiometer_releases_the_motor_and_flags_a_fault():
    held = DriveState(setpoint_m=0.5, integral_m_s=0.025)
    state, out = drive_step(held, 0.5, math.nan, P, DT)
    assert out.command == 0.0 and out.fault == FAULT_POT_NOT_FINITE
    assert state == held
    _, out = drive_step(held, math.nan, math.nan, P, DT)
    assert out.fault == f'{FAULT_SETPOINT_NOT_FINITE},{FAULT_POT_NOT_FINITE}'
    assert out.command == 0.0


def test_initial_state_is_clamped():
    assert drive_initial_state(P, 2.0).setpoint_m == 1.30
    with pytest.raises(ValueError, match='setpoint_m'):
        drive_initial_state(P, math.nan)


@pytest.mark.parametrize('dt', [0.0, -1.0, math.nan])
def test_bad_dt_is_refused(dt):
    with pytest.raises(ValueError, match='dt'):
        drive_step(DriveState(), 0.5, 0.4, P, dt)


def test_parameter_validation_names_the_field():
    assert from_mapping(DriveBoxParams, {'kp_per_m': 5.0}).kp_per_m == 5.0
    for bad, name in (({'command_limit': 1.2}, 'command_limit'),
                      ({'command_limit': 0.0}, 'command_limit'),
                      ({'kp_per_m': 0.0}, 'kp_per_m'),
                      ({'ki_per_m_s': -1.0}, 'ki_per_m_s'),
                      ({'deadband_m': -0.001}, 'deadband_m'),
                      ({'full_stroke_m': float('inf')}, 'full_stroke_m')):
        with pytest.raises(ParameterError) as err:
            from_mapping(DriveBoxParams, bad)
        assert err.value.field_path == name
