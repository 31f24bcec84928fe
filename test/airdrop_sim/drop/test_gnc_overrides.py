"""--set PATH=VALUE: a field of a drop's GNC configuration changed and validated by name."""

import dataclasses
import json

import pytest

from airdrop_sim.cli import batch as batch_cli
from airdrop_sim.cli import sim as sim_cli
from airdrop_sim.drop.gnc_overrides import apply_overrides, parse_assignment, parse_assignments
from airdrop_sim.drop.run import drop_setup, run_drop
from airdrop_sim.model.presets import load_params
from airdrop_sim.params_io import ParameterError
from airdrop_sim.scenario import load_scenario


@pytest.fixture(scope='module')
def config():
    return drop_setup(load_params('snowflake'), load_scenario('turbulent'))


@pytest.mark.parametrize('text,expected', [
    ('guidance.heading_gain_per_s=0.8', ('guidance.heading_gain_per_s', 0.8)),
    ('guidance.final_crab=false', ('guidance.final_crab', False)),
    (' master.turn.kp = 2 ', ('master.turn.kp', 2)),
    ('mission.target_ne_m=[10, -20.5]', ('mission.target_ne_m', [10, -20.5]))])
def test_assignments_parse_as_yaml_values(text, expected):
    assert parse_assignment(text) == expected


@pytest.mark.parametrize('text', ['guidance.heading_gain_per_s', '=3', 'guidance.kp=',
                                  'guidance.kp=[1, 2'])
def test_a_malformed_assignment_is_refused(text):
    with pytest.raises(ParameterError, match='PATH=VALUE|not valid YAML'):
        parse_assignment(text)


def test_a_field_set_twice_is_refused():
    with pytest.raises(ParameterError, match='master.turn.kp: set more than once'):
        parse_assignments(['master.turn.kp=1', 'master.turn.kp=2'])


def test_the_fields_named_are_set_and_nothing_else(config):
    new = apply_overrides(config, {'guidance.heading_gain_per_s': 0.8,
                                   'guidance.drift_down_final_bias_m': 10,
                                   'master.turn.kp': 0.5})
    assert new.guidance.heading_gain_per_s == 0.8
    assert new.guidance.drift_down_final_bias_m == 10.0
    assert new.master.turn.kp == 0.5
    assert dataclasses.replace(new.guidance, heading_gain_per_s=config.guidance.heading_gain_per_s,
                               drift_down_final_bias_m=config.guidance.drift_down_final_bias_m
                               ) == config.guidance
    assert new.master.allocation == config.master.allocation
    assert (new.mission, new.nav, new.wind, new.steering) == (
        config.mission, config.nav, config.wind, config.steering)
    assert config.master.turn.kp != 0.5                 # the original is left alone


@pytest.mark.parametrize('preset', ['snowflake', 'gpdas'])
def test_every_section_rebuilds_to_itself(preset):
    """Setting a field of each section to its own value gives the configuration back: the
    rebuild through the validated loader loses nothing (numbers stay Python floats)."""
    cfg = drop_setup(load_params(preset), load_scenario('steady_wind'))
    same = {'mission.flare_height_m': cfg.mission.flare_height_m,
            'guidance.airspeed_mps': cfg.guidance.airspeed_mps,
            'master.turn.kp': cfg.master.turn.kp,
            'nav.gnss_vertical_error_time_s': cfg.nav.gnss_vertical_error_time_s,
            'wind.initial_airspeed_mps': cfg.wind.initial_airspeed_mps,
            'steering.winch.full_stroke_m': cfg.steering.winch.full_stroke_m}
    assert apply_overrides(cfg, same) == cfg


@pytest.mark.parametrize('path,value,match', [
    ('guidance.no_such_gain', 1.0, r'guidance.no_such_gain: unknown key \(valid keys: '),
    ('guidance.heading_gain_per_s', -1.0, 'guidance.heading_gain_per_s: must be > 0.0'),
    ('guidance.heading_gain_per_s', float('nan'), 'guidance.heading_gain_per_s: must be finite'),
    ('guidance.heading_gain_per_s', 'fast', 'guidance.heading_gain_per_s: expected a number'),
    ('guidance.final_crab', 1, 'guidance.final_crab: expected true or false'),
    ('mission.target_ne_m', [1, 2, 3], 'mission.target_ne_m: expected 2 entries'),
    ('master.turn', 1.0, 'master.turn: is a group of fields'),
    ('master.turn.kp.x', 1.0, 'master.turn.kp.x: master.turn.kp is not a group of fields'),
    ('master.tur.kp', 1.0, "master.tur.kp: unknown key 'master.tur'"),
    ('autopilot.kp', 1.0, r'autopilot.kp: unknown section \(valid: mission, guidance'),
    ('guidance', 1.0, 'guidance: expected SECTION.FIELD')])
def test_a_bad_assignment_is_refused_by_its_field(config, path, value, match):
    with pytest.raises(ParameterError, match=match):
        apply_overrides(config, {path: value})


def test_the_batch_command_flies_the_fields_it_is_told(fake_flying, capsys):
    seen = {}
    fake_flying(lambda seed: seed + 1.0, seen)
    assert batch_cli.main(['--scenario', 'short_hop', '--seeds', '0-1', '--json',
                           '--set', 'guidance.heading_gain_per_s=0.8',
                           '--set', 'master.turn.kp=0.5']) == 0
    out = json.loads(capsys.readouterr().out)
    assert out['gnc_set'] == {'guidance.heading_gain_per_s': 0.8, 'master.turn.kp': 0.5}
    assert seen['config'].guidance.heading_gain_per_s == 0.8
    assert seen['config'].master.turn.kp == 0.5
    assert batch_cli.main(['--scenario', 'short_hop', '--seeds', '0-1', '--json']) == 0
    assert json.loads(capsys.readouterr().out)['gnc_set'] == {}
    assert seen['config'] is None                        # each drop sets itself up


def test_the_batch_command_refuses_a_bad_field_before_flying(fake_flying, capsys):
    seen = {}
    fake_flying(lambda seed: 1.0, seen)
    assert batch_cli.main(['--scenario', 'short_hop', '--seeds', '0',
                           '--set', 'guidance.heading_gain_per_s=-2']) == 2
    assert 'guidance.heading_gain_per_s: must be > 0.0' in capsys.readouterr().err
    assert seen == {}


def test_a_drop_flies_the_configuration_it_is_given(capsys):
    """short_hop with its target moved 150 m north lands elsewhere than as shipped, and
    where run_drop lands with the same configuration."""
    params, scenario = load_params('snowflake'), load_scenario('short_hop')
    assert sim_cli.main(['--preset', 'snowflake', '--scenario', 'short_hop', '--json']) == 0
    shipped = json.loads(capsys.readouterr().out)
    target = [scenario.target_ne_m[0] + 150.0, scenario.target_ne_m[1]]
    assert sim_cli.main(['--preset', 'snowflake', '--scenario', 'short_hop', '--json',
                         '--set', f'mission.target_ne_m={target}']) == 0
    moved = json.loads(capsys.readouterr().out)
    assert set(moved) == set(shipped)
    cfg = apply_overrides(drop_setup(params, scenario), {'mission.target_ne_m': target})
    direct = run_drop(params, scenario, 0, config=cfg).summary
    assert moved['landing_enu_m'] == direct['landing_enu_m']
    assert abs(moved['landing_enu_m'][1] - shipped['landing_enu_m'][1]) > 50.0
