"""Node parameters of one drop (preset gpdas, scenario calm): plain YAML values, params
files that load back, dotted names, and GNC records that read back equal."""

import json
import math

import numpy as np
import pytest
import yaml

from airdrop_gnc.control.master_controller import MasterParams
from airdrop_gnc.graph.config import NODES, flat_parameters, node_parameters, write_params_files
from airdrop_gnc.guidance.mission import Mission
from airdrop_gnc.navigation.ekf import NavParams
from airdrop_sim.drop.run import default_tick_s, drop_setup
from airdrop_sim.model.presets import load_params
from airdrop_sim.params_io import from_mapping
from airdrop_sim.scenario import load_scenario

PLAIN = (bool, int, float, str)


@pytest.fixture(scope='module')
def setup():
    params = load_params('gpdas')
    scenario = load_scenario('calm')
    return params, scenario, drop_setup(params, scenario)


@pytest.fixture
def parameters(setup):
    params, scenario, config = setup
    return node_parameters(preset='gpdas', scenario_ref='calm', params=params,
                           scenario=scenario, config=config, seed=7, lockstep=True,
                           schedule=[{'at_s': 30.0, 'kind': 'abort'}])


def _assert_plain(value, path):
    if isinstance(value, dict):
        assert value, f'{path}: empty mapping'
        for k, v in value.items():
            assert type(k) is str, path
            _assert_plain(v, f'{path}.{k}')
    elif isinstance(value, list):
        assert value, f'{path}: empty list (no ROS parameter type)'
        kinds = {type(v) for v in value}
        assert len(kinds) == 1 or kinds == {int, float}, f'{path}: mixed list {value!r}'
        for i, v in enumerate(value):
            assert type(v) in PLAIN, f'{path}[{i}]: {type(v).__name__}'
    else:
        assert type(value) in PLAIN, f'{path}: {type(value).__name__} {value!r}'
        if isinstance(value, float):
            assert math.isfinite(value), path


def _unflatten(flat, prefix):
    out = {}
    for name, v in flat.items():
        if not name.startswith(prefix):
            continue
        parts = name[len(prefix):].split('.')
        node = out
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = v
    return out


def test_every_node_and_every_value_is_plain_yaml(parameters):
    assert tuple(parameters) == NODES
    for node, values in parameters.items():
        _assert_plain(values, node)
    text = yaml.safe_dump(parameters)
    assert 'numpy' not in text and '!!' not in text
    assert yaml.safe_load(text) == parameters


def test_common_and_node_specific_values(parameters, setup):
    params, scenario, config = setup
    tick = default_tick_s(params.integration.step_s)
    for name, values in parameters.items():
        assert values['lockstep'] is True
        # every node runs on /clock but the one that publishes it
        assert values['use_sim_time'] is (name != 'dynamics')
    dyn = parameters['dynamics']
    assert dyn['preset'] == 'gpdas' and dyn['scenario'] == 'calm' and dyn['seed'] == 7
    assert dyn['tick_s'] == tick
    assert dyn['participants'] == list(NODES[1:])
    assert parameters['winch']['canopy_area_m2'] == params.canopy.area_m2
    assert parameters['guidance']['control_rate_hz'] == config.master.control_rate_hz
    gs = parameters['ground_station']
    assert [json.loads(s) for s in gs['schedule']] == [{'at_s': 30.0, 'kind': 'abort'}]
    assert gs['latency_s'] == 0.3 and gs['loss_probability'] == 0.0


def test_empty_schedule_and_options(setup):
    params, scenario, config = setup
    p = node_parameters(preset='gpdas', scenario_ref='calm', params=params, scenario=scenario,
                        config=config, seed=0, lockstep=False, tick_s=0.05,
                        participants=['navigation'], latency_s=1.5, loss_probability=0.25)
    assert p['ground_station']['schedule'] == ['']
    assert p['ground_station']['latency_s'] == 1.5
    assert p['ground_station']['loss_probability'] == 0.25
    assert p['dynamics']['participants'] == ['navigation']
    assert all(v['tick_s'] == 0.05 for k, v in p.items() if 'tick_s' in v)
    assert all(v['lockstep'] is False and v['use_sim_time'] is (k != 'dynamics')
               for k, v in p.items())


def test_params_files_reload(parameters, tmp_path):
    paths = write_params_files(parameters, tmp_path / 'params')
    assert set(paths) == set(NODES)
    for node, path in paths.items():
        assert path == tmp_path / 'params' / f'{node}.yaml'
        loaded = yaml.safe_load(path.read_text())
        assert loaded == {node: {'ros__parameters': parameters[node]}}


def test_flat_parameters_are_dotted():
    nested = {'a': 1, 'b': {'c': 2.5, 'd': {'e': [1.0, 2.0]}}, 'f': 'x'}
    assert flat_parameters(nested) == {'a': 1, 'b.c': 2.5, 'b.d.e': [1.0, 2.0], 'f': 'x'}
    assert flat_parameters({'x': 1}, 'ns.') == {'ns.x': 1}
    assert flat_parameters({}) == {}


def test_flat_parameters_of_the_nodes(parameters):
    for node, values in parameters.items():
        flat = flat_parameters(values)
        for name, v in flat.items():
            assert not isinstance(v, dict)
            assert all(part for part in name.split('.')), name
        assert _unflatten(flat, '') == values
    nav = flat_parameters(parameters['navigation'])
    assert 'nav.gyro_noise_radps_rthz' in nav
    master = flat_parameters(parameters['master_controller'])
    assert 'master.turn.kp' in master and 'master.allocation.full_stroke_m' in master


@pytest.mark.parametrize('node,prefix,cls,attr', [
    ('navigation', 'nav.', NavParams, 'nav'),
    ('guidance', 'mission.', Mission, 'mission'),
    ('master_controller', 'mission.', Mission, 'mission'),
    ('master_controller', 'master.', MasterParams, 'master'),
])
def test_records_read_back_equal_to_the_config(parameters, setup, node, prefix, cls, attr):
    config = setup[2]
    flat = flat_parameters(parameters[node])
    back = from_mapping(cls, _unflatten(flat, prefix))
    assert back == getattr(config, attr)
    # also after the YAML round trip of the params file
    again = yaml.safe_load(yaml.safe_dump(parameters[node]))
    assert from_mapping(cls, _unflatten(flat_parameters(again), prefix)) == getattr(config, attr)


def test_numpy_values_are_converted():
    from airdrop_gnc.graph.config import _ros_values
    out = _ros_values({'a': np.float64(1.5), 'b': np.array([1.0, 2.0]), 'c': (np.int64(3), 4),
                       'd': None, 'e': [], 'f': math.nan, 'g': {'h': np.bool_(True)}})
    assert out == {'a': 1.5, 'b': [1.0, 2.0], 'c': [3, 4], 'g': {'h': True}}
    assert type(out['a']) is float and type(out['c'][0]) is int and type(out['g']['h']) is bool


def test_a_scenario_wind_forecast_reaches_the_guidance_mission(setup):
    """The forecast is three double arrays of ``mission.*`` (empty: not written, the
    node's own empty default stands); read back it is the config's mission."""
    from airdrop_sim.drop.dropsonde import with_dropsonde_forecast
    params = setup[0]
    scenario = with_dropsonde_forecast(load_scenario('turbulent'))
    config = drop_setup(params, scenario)
    p = node_parameters(preset='gpdas', scenario_ref='x.yaml', params=params,
                        scenario=scenario, config=config, seed=0, lockstep=True)
    mission = p['guidance']['mission']
    assert mission['wind_forecast_speed_mps'] == list(scenario.wind_forecast.speed_mps)
    assert all(type(v) is float for v in mission['wind_forecast_height_m'])
    back = from_mapping(Mission, _unflatten(flat_parameters(p['guidance']), 'mission.'))
    assert back == config.mission and back.wind_forecast() is not None
    plain = node_parameters(preset='gpdas', scenario_ref='calm', params=params,
                            scenario=setup[1], config=setup[2], seed=0, lockstep=True)
    assert 'wind_forecast_height_m' not in plain['guidance']['mission']
