import json
import math

import numpy as np
import pytest

from airdrop_gnc.traces.analyze import analyze_bag, drop_summary, load_analysis_data
from airdrop_gnc.traces.cli import main
from airdrop_gnc.traces.errors import BagMissingTopicsError
from airdrop_gnc.traces.plots import PLOT_NAMES, write_plots

TOUCHDOWN_S = 20.0


def truth_state(t):
    """As conftest.truth_state: flying west 5 m/s, sinking 5 m/s, touchdown at N 3, E 4."""
    pos = np.array([3.0, 4.0 + 5.0 * (TOUCHDOWN_S - t), -5.0 * (TOUCHDOWN_S - t)])
    return pos, np.array([0.0, -5.0, 5.0])


def _truth(until=TOUCHDOWN_S, dt=0.01):
    t = np.arange(0.0, until + dt / 2, dt)
    pos, vel = zip(*(truth_state(x) for x in t))
    return t, np.array(pos), np.array(vel)


def test_drop_summary_straight_in_landing():
    t, pos, vel = _truth()
    s = drop_summary(t, pos, vel, phases=[(0.0, 'homing'), (10.0, 'final_approach')],
                     touchdown={'touchdown_s': TOUCHDOWN_S, 'target_east_m': 0.0,
                                'target_north_m': 0.0, 'wind_from_deg': 270.0,
                                'wind_speed_mps': 5.0})
    assert s['miss_m'] == pytest.approx(5.0)
    assert s['landing_enu_m'] == pytest.approx([4.0, 3.0])
    assert s['final_heading_to_wind_deg'] == pytest.approx(0.0, abs=1e-9)
    assert s['final_track_deg'] == pytest.approx(270.0)
    assert s['touchdown_vertical_mps'] == pytest.approx(5.0)
    assert s['touchdown_horizontal_mps'] == pytest.approx(5.0)
    assert s['flight_time_s'] == TOUCHDOWN_S and s['landed']
    assert s['phases'] == [{'name': 'homing', 'start_s': 0.0},
                           {'name': 'final_approach', 'start_s': 10.0}]


def test_drop_summary_crosswind_calm_and_not_landed():
    t, pos, vel = _truth()
    # wind from the north: a westward track is 90 deg off; explicit target overrides
    s = drop_summary(t, pos, vel, touchdown=TOUCHDOWN_S, target_ne_m=(3.0, 0.0),
                     wind_speed_mps=4.0, wind_from_deg=0.0)
    assert s['final_heading_to_wind_deg'] == pytest.approx(90.0)
    assert s['miss_m'] == pytest.approx(4.0)
    assert drop_summary(t, pos, vel, touchdown=TOUCHDOWN_S, wind_speed_mps=0.0,
                        wind_from_deg=270.0)['final_heading_to_wind_deg'] is None
    # the last 3 s turn north: the mean track of the tail is north-west, 45 deg off
    vel2 = vel.copy()
    vel2[t > TOUCHDOWN_S - 1.5] = [5.0, 0.0, 5.0]
    s = drop_summary(t, pos, vel2, touchdown=TOUCHDOWN_S, wind_speed_mps=5.0,
                     wind_from_deg=270.0)
    assert s['final_heading_to_wind_deg'] == pytest.approx(45.0, abs=2.0)
    s = drop_summary(t[:1001], pos[:1001], vel[:1001], target_ne_m=(0.0, 0.0))
    assert not s['landed'] and s['flight_time_s'] is None
    assert s['landing_enu_m'] == pytest.approx([4.0 + 50.0, 3.0])


@pytest.fixture(scope='module')
def drop_bag(tmp_path_factory, kit):
    path = tmp_path_factory.mktemp('drop') / 'bag'
    kit.write_drop_bag(path, kit.store)
    return path


def test_analyze_bag_numbers(drop_bag):
    a = analyze_bag(drop_bag)
    assert a['miss_m'] == pytest.approx(5.0)
    assert a['final_heading_to_wind_deg'] == pytest.approx(0.0, abs=1e-6)
    assert a['flight_time_s'] == TOUCHDOWN_S
    assert a['target_enu_m'] == [0.0, 0.0]
    assert a['phases'] == [{'name': 'homing', 'start_s': 0.0},
                           {'name': 'final_approach', 'start_s': 10.0}]
    n = a['navigation_error']
    assert n['samples'] == 201
    assert n['horizontal_rms_m'] == pytest.approx(1.0, abs=1e-6)
    assert n['horizontal_max_m'] == pytest.approx(1.0, abs=1e-6)
    assert n['vertical_rms_m'] == pytest.approx(0.5, abs=1e-6)
    assert n['velocity_rms_mps'] == pytest.approx(0.0, abs=1e-6)
    assert n['heading_rms_deg'] == pytest.approx(2.0, abs=1e-6)
    w = a['wind_error']
    assert w['converged_from_s'] == pytest.approx(5.0)
    assert w['samples'] == 76
    assert w['rms_mps'] == pytest.approx(0.3, abs=1e-9)
    c = a['control_effort']
    assert c['left_setpoint_travel_m'] == pytest.approx(0.2)
    assert c['right_setpoint_travel_m'] == 0.0
    assert c['left_setpoint_rms_m'] == pytest.approx(0.2 * math.sqrt(41 / 81))
    assert c['line_travel_m'] == pytest.approx(0.2)
    assert c['brake_rms'] == pytest.approx(0.5 * math.sqrt(41 / 81))
    assert a['topics']['/sim/truth/odom']['count'] == 201
    assert a['topics']['/sim/truth/odom']['rate_hz'] == pytest.approx(10.0)
    assert a['topics']['/sim/truth/odom']['gaps'] == []
    assert a['topics']['/sensors/imu']['count'] == 0


def test_missing_topic(tmp_path, kit):
    path = tmp_path / 'bag'
    kit.write_drop_bag(path, kit.store, skip=('/nav/wind', '/winch/state'))
    with pytest.raises(BagMissingTopicsError) as err:
        analyze_bag(path)
    assert err.value.topics == ('/nav/wind', '/winch/state')
    assert '/nav/wind' in str(err.value) and str(path) in str(err.value)
    # relaxed: the wind section is None
    a = analyze_bag(path, required=('/sim/truth/odom', '/diagnostics'))
    assert a['wind_error'] is None and a['miss_m'] == pytest.approx(5.0)


def test_plots_and_refusal(drop_bag, tmp_path):
    data = load_analysis_data(drop_bag)
    out = tmp_path / 'plots'
    paths = write_plots(data, out)
    assert [p.name for p in paths] == list(PLOT_NAMES)
    for p in paths:
        assert p.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n' and p.stat().st_size > 5000
    before = {p: p.stat().st_mtime_ns for p in paths}
    with pytest.raises(FileExistsError, match='refusing to overwrite'):
        write_plots(data, out)
    assert {p: p.stat().st_mtime_ns for p in paths} == before


def test_cli(drop_bag, tmp_path, capsys):
    assert main([str(drop_bag), '--json']) == 0
    a = json.loads(capsys.readouterr().out)
    assert a['miss_m'] == pytest.approx(5.0)
    assert main([str(drop_bag)]) == 0
    text = capsys.readouterr().out
    assert 'miss: 5.0 m' in text and 'final_approach@10.0s' in text
    assert main([str(tmp_path / 'nope')]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and err.startswith('airdrop-analyze: error:') and 'nope' in err
