"""The installed params files are what airdrop-graph writes for the default drop.

Vehicle figures come from a trim solve whose last digits move with the numpy/scipy
build, so floats compare to 1e-9 relative; every key, string and flag exactly.
"""

from pathlib import Path

import pytest
import yaml

from airdrop_gnc.graph.config import NODES, default_parameters, write_params_files

CONFIG = Path(__file__).resolve().parents[3] / 'airdrop_gnc' / 'config'


def same(a, b) -> bool:
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float):
        return a == pytest.approx(b, rel=1e-9, abs=1e-12)
    return type(a) is type(b) and a == b


def test_the_comparison_sees_a_changed_figure_but_not_its_last_digits():
    assert same({'a': [1.0, 'x', True]}, {'a': [1.0 + 1e-15, 'x', True]})
    assert not same({'a': [1.0, 'x', True]}, {'a': [1.001, 'x', True]})
    assert not same({'a': 1.0}, {'a': 1.0, 'b': 2})
    assert not same({'a': True}, {'a': 1})


def test_installed_configs_are_up_to_date(tmp_path):
    fresh = write_params_files(default_parameters(), tmp_path)
    for name in NODES:
        installed = yaml.safe_load((CONFIG / f'{name}.yaml').read_text())
        assert same(installed, yaml.safe_load(fresh[name].read_text())), (
            f'{name}.yaml is stale: run python tools/make_configs.py')
        assert installed[name]['ros__parameters']['use_sim_time'] is (name != 'dynamics')
