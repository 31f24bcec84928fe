"""The stage-by-stage timing of one drop (airdrop-bench --drop)."""

import json
import math

import pytest

from airdrop_sim.cli import bench
from airdrop_sim.drop.bench import STAGE_CALLS, time_drop
from airdrop_sim.drop.run import run_drop
from airdrop_sim.model.presets import load_params
from airdrop_sim.scenario import load_scenario


@pytest.fixture(scope='module')
def timed():
    return time_drop(load_params('snowflake'), load_scenario('short_hop'), 0)


def test_the_timed_drop_lands_where_airdrop_sim_lands(timed):
    flown = run_drop(load_params('snowflake'), load_scenario('short_hop'), 0).summary
    assert timed['landing_enu_m'] == flown['landing_enu_m']
    assert timed['miss_m'] == pytest.approx(flown['miss_m'], abs=1e-9)
    assert timed['flight_time_s'] == pytest.approx(flown['flight_time_s'], abs=1e-9)


def test_every_stage_is_timed_and_the_shares_add_up(timed):
    assert set(timed['stage_s']) == set(STAGE_CALLS) | {'loop'}
    assert all(v > 0.0 for k, v in timed['stage_s'].items() if k != 'loop')
    assert sum(timed['stage_share'].values()) == pytest.approx(1.0, abs=1e-9)
    assert sum(timed['stage_s'].values()) == pytest.approx(timed['wall_s'], rel=1e-9)
    assert timed['sim_s_per_wall_s'] == pytest.approx(
        timed['flight_time_s'] / timed['wall_s'])
    assert timed['tick_us'] == pytest.approx(timed['wall_s'] / timed['ticks'] * 1e6)
    # one tick of the default 10 ms per step of flight, the release frame included
    assert timed['ticks'] == math.ceil(timed['flight_time_s'] / 0.01 - 1e-9) + 1


LOW_HOP = '''name: low_hop
description: 80 m up, 100 m from the target
release: {offset_from_target_ne_m: [-100.0, 0.0], height_m: 80.0, heading_deg: 0.0}
target_ne_m: [0.0, 0.0]
wind: {speed_mps: 2.0, from_deg: 0.0}
max_duration_s: 120.0
'''


def test_bench_drop_json(capsys, tmp_path):
    scenario = tmp_path / 'low_hop.yaml'
    scenario.write_text(LOW_HOP)
    assert bench.main(['--json', '--duration-s', '5', '--preset', 'snowflake',
                       '--drop', str(scenario), '--seed', '1']) == 0
    out = json.loads(capsys.readouterr().out)
    assert out['drop_seed'] == 1 and out['drop_scenario'] == 'low_hop'
    assert 10.0 < out['drop_flight_time_s'] < 30.0
    shares = {k: v for k, v in out.items() if k.startswith('drop_share_')}
    assert set(shares) == {f'drop_share_{k}' for k in [*STAGE_CALLS, 'loop']}
    assert out['drop_sim_s_per_wall_s'] > 0


def test_bench_drop_refuses_an_unknown_scenario(capsys):
    assert bench.main(['--json', '--duration-s', '5', '--drop', 'no_such_scenario']) == 2
    assert 'no_such_scenario' in capsys.readouterr().err
