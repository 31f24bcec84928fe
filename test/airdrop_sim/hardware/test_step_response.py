"""Closed loop drive box + winch: a 0.5 m step of the steering line under load."""
import numpy as np
import pytest

from airdrop_sim.hardware.drive_box import DriveBoxParams, drive_initial_state, drive_step
from airdrop_sim.hardware.winch import WinchParams, winch_initial_state, winch_step

WINCH = WinchParams()
DRIVE = DriveBoxParams()
DT = 0.005
SETPOINT = 0.5


def step_response(tension_n, duration_s=10.0, drive=DRIVE, winch=WINCH, seed=3,
                  setpoint=SETPOINT):
    ws, ds = winch_initial_state(winch), drive_initial_state(drive)
    rng = np.random.default_rng(seed)
    pot, t, x = 0.0, [], []
    for k in range(round(duration_s / DT)):
        ds, d_out = drive_step(ds, setpoint, pot, drive, DT)
        ws, w_out = winch_step(ws, d_out.command, tension_n, winch, DT, rng)
        pot = w_out.potentiometer_m
        t.append((k + 1) * DT)
        x.append(w_out.position_m)
    return np.array(t), np.array(x)


def metrics(t, x, setpoint=SETPOINT):
    rise = t[np.argmax(x >= 0.9 * setpoint)] - t[np.argmax(x >= 0.1 * setpoint)]
    reach = t[np.argmax(np.abs(x - setpoint) <= 0.01)]
    overshoot = (x.max() - setpoint) / setpoint
    tail = np.abs(x[t >= 5.0] - setpoint).max()
    return rise, reach, overshoot, tail


@pytest.mark.parametrize('tension_n', [0.0, 150.0, 250.0])
def test_half_metre_step_under_moderate_load(tension_n):
    t, x = step_response(tension_n)
    rise, reach, overshoot, tail = metrics(t, x)
    # 10-90 %: 0.4 m at the 0.4 m/s governor is 1.0 s; the load (T / T_stall of the
    # 0.5 m/s no-load speed) lowers the line speed towards 0.375 m/s at 250 N.
    assert 1.0 - DT <= rise <= 1.12
    # within 1 cm: 0.49 m at ~0.4 m/s plus the lag and the final approach
    assert 1.25 <= reach <= 1.7
    assert overshoot < 0.05
    assert tail <= WINCH.backlash_m + DRIVE.deadband_m       # 7 mm
    assert np.all(np.isfinite(x))


def test_measured_figures_at_150_newton():
    t, x = step_response(150.0)
    rise, reach, overshoot, tail = metrics(t, x)
    assert rise == pytest.approx(1.015, abs=0.02)
    assert reach == pytest.approx(1.405, abs=0.03)
    assert overshoot < 0.01
    assert tail < 0.005


def test_unloaded_step_overshoots_a_little_but_under_5_percent():
    _, x = step_response(0.0)
    overshoot = (x.max() - SETPOINT) / SETPOINT
    assert 0.01 < overshoot < 0.05


def test_the_overshoot_criterion_catches_an_over_tuned_loop():
    hot = DriveBoxParams(kp_per_m=10.0, ki_per_m_s=40.0)
    _, x = step_response(0.0, drive=hot)
    assert (x.max() - SETPOINT) / SETPOINT > 0.05


def test_time_to_pull_half_a_metre_grows_with_the_line_load_in_closed_loop():
    reach = []
    for tension in (100.0, 400.0, 800.0):
        t, x = step_response(tension, duration_s=20.0)
        reach.append(t[np.argmax(x >= SETPOINT - 0.01)])
    assert reach[0] < reach[1] < reach[2]
    # full drive: 0.4 (governor), 0.3 and 0.1 m/s line speed
    assert reach[2] > 4.5 and reach[1] > 1.5 and reach[0] < 1.5


def test_the_rate_limit_sets_the_rise_time():
    slow = WinchParams(max_line_rate_mps=0.2)
    t, x = step_response(0.0, winch=slow)
    rise, reach, overshoot, _ = metrics(t, x)
    assert rise == pytest.approx(0.4 / 0.2, abs=0.03)
    assert overshoot < 0.05
