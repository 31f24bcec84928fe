"""The installed params files are what airdrop-graph writes for the default drop."""

from pathlib import Path

import yaml

from airdrop_gnc.graph.config import NODES, default_parameters, write_params_files

CONFIG = Path(__file__).resolve().parents[3] / 'airdrop_gnc' / 'config'


def test_installed_configs_are_up_to_date(tmp_path):
    fresh = write_params_files(default_parameters(), tmp_path)
    for name in NODES:
        installed = yaml.safe_load((CONFIG / f'{name}.yaml').read_text())
        assert installed == yaml.safe_load(fresh[name].read_text()), (
            f'{name}.yaml is stale: run python tools/make_configs.py')
        assert installed[name]['ros__parameters']['use_sim_time'] is (name != 'dynamics')
