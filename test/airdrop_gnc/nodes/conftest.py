"""Whole lockstep drops on the process graph, shared by the graph and trace tests: each
costs a minute or two of wall time, so each is flown once per session."""

from __future__ import annotations

import os

import pytest

PRESET, SCENARIO = 'snowflake', 'short_hop'


def _domain(k: int) -> int:
    return (int(os.environ.get('ROS_DOMAIN_ID', '5')) + 131 + 23 * k) % 200 + 1


@pytest.fixture(scope='session')
def plain_drop(tmp_path_factory):
    """The short_hop drop, seed 0, lockstep, seven nodes: the summary."""
    from airdrop_gnc.nodes.graph_runner import run_graph
    return run_graph(preset=PRESET, scenario_ref=SCENARIO, seed=0, mode='lockstep',
                     run_dir=tmp_path_factory.mktemp('graph_plain'), timeout_s=600,
                     domain_id=_domain(1))


@pytest.fixture(scope='session')
def recorded_drop(tmp_path_factory):
    """The same drop recorded twice at once, mcap (the default) and sqlite3:
    (summary, mcap bag, sqlite3 bag)."""
    from airdrop_gnc.nodes.graph_runner import run_graph
    bags = tmp_path_factory.mktemp('bags')
    summary = run_graph(preset=PRESET, scenario_ref=SCENARIO, seed=0, mode='lockstep',
                        bag=str(bags / 'drop'),
                        more_bags=[(str(bags / 'drop_sqlite'), 'sqlite3')],
                        run_dir=tmp_path_factory.mktemp('graph_recorded'), timeout_s=600,
                        domain_id=_domain(2))
    return summary, bags / 'drop', bags / 'drop_sqlite'
