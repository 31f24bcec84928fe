"""The suite's setup (test/conftest.py): DDS tests share one xdist worker, and
constraints.txt pins the numerics build the quoted figures are of."""

import importlib.util
import re

import pytest
from pathlib import Path

HERE = Path(__file__).parent


def _conftest():
    spec = importlib.util.spec_from_file_location('suite_conftest', HERE / 'conftest.py')
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_groups_of_test_files():
    group = _conftest().xdist_group_of
    assert group(HERE / 'airdrop_gnc' / 'nodes' / 'test_player.py') == 'dds'
    assert group(HERE / 'package' / 'test_colcon_layout.py') == 'dds'
    assert group(HERE / 'airdrop_sim' / 'drop' / 'test_drops.py') is None
    assert group(HERE / 'airdrop_sim' / 'model' / 'test_presets.py') == 'airdrop_sim/model'
    assert group(HERE / 'test_suite_layout.py') == '.'


def test_every_test_that_starts_dds_runs_in_the_dds_group():
    """A test file outside the DDS folders that starts rclpy, a node or a node process
    would run beside the DDS group on the other worker, where its domain id could meet
    theirs."""
    group = _conftest().xdist_group_of
    starts_dds = re.compile(r'rclpy\.init\(|create_node\(|Node\(|graph_runner|run_graph\(')
    offenders = [p.relative_to(HERE).as_posix() for p in sorted(HERE.rglob('*.py'))
                 if p.name != Path(__file__).name and group(p) != 'dds'
                 and starts_dds.search(p.read_text())]
    assert offenders == []
    # and the pattern does find the DDS tests themselves
    assert starts_dds.search((HERE / 'airdrop_gnc' / 'nodes' / 'test_graph_bag.py').read_text())


def test_the_pins_name_the_numerics_and_parse(tmp_path):
    pinned = _conftest().pinned_numerics
    assert {'numpy', 'scipy', 'numba', 'llvmlite'} <= set(pinned())
    bad = tmp_path / 'constraints.txt'
    bad.write_text('numpy>=2\n')
    with pytest.raises(ValueError, match='numpy>=2'):
        pinned(bad)


def test_the_venv_installs_with_the_pins():
    venv = (HERE.parent / 'tools' / '_venv.sh').read_text()
    assert '-r requirements.txt -c constraints.txt' in venv
    assert 'constraints.txt' in venv.split('WANT=', 1)[1].splitlines()[0]
