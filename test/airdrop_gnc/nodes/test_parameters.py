"""ROS parameters declared from dataclasses: defaults, overrides, and refused bad values."""

import os

import pytest

rclpy = pytest.importorskip('rclpy')
from rclpy.context import Context  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402

from airdrop_gnc.guidance.mission import Mission  # noqa: E402
from airdrop_sim.hardware.steering import SteeringParams  # noqa: E402
from airdrop_gnc.nodes.parameters import (  # noqa: E402
    declare_dataclass_parameters, read_dataclass_parameters)
from airdrop_sim.params_io import ParameterError  # noqa: E402


@pytest.fixture
def make_node():
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    ctx = Context()
    rclpy.init(context=ctx, domain_id=int(os.environ.get('ROS_DOMAIN_ID', '42')) % 100 + 1)
    nodes = []

    def make(overrides=()):
        node = rclpy.create_node('params_test', context=ctx, parameter_overrides=list(overrides),
                                 start_parameter_services=False)
        nodes.append(node)
        return node
    yield make
    for n in nodes:
        n.destroy_node()
    rclpy.try_shutdown(context=ctx)


def test_defaults_round_trip(make_node):
    node = make_node()
    names = declare_dataclass_parameters(node, SteeringParams)
    assert 'winch.full_stroke_m' in names and 'drive.kp_per_m' in names
    assert read_dataclass_parameters(node, SteeringParams) == SteeringParams()


def test_overrides_are_read_and_tuples_become_arrays(make_node):
    node = make_node([Parameter('target_ne_m', value=[120.0, -40.0]),
                      Parameter('loiter_radius_m', value=250.0)])
    declare_dataclass_parameters(node, Mission)
    m = read_dataclass_parameters(node, Mission)
    assert m.target_ne_m == (120.0, -40.0) and m.loiter_radius_m == 250.0


@pytest.mark.parametrize('name, value, field', [
    ('loiter_radius_m', -5.0, 'loiter_radius_m'),
    ('navigation_mode', 'dead_reckoning', 'navigation_mode'),
    ('target_ne_m', [1.0, 2.0, 3.0], 'target_ne_m'),
])
def test_bad_values_name_the_field(make_node, name, value, field):
    node = make_node([Parameter(name, value=value)])
    declare_dataclass_parameters(node, Mission)
    with pytest.raises(ParameterError) as err:
        read_dataclass_parameters(node, Mission)
    assert err.value.field_path == field


def test_prefix_and_nested_names(make_node):
    node = make_node([Parameter('hw.winch.max_line_rate_mps', value=0.25)])
    declare_dataclass_parameters(node, SteeringParams, prefix='hw.')
    assert read_dataclass_parameters(node, SteeringParams, prefix='hw.').winch.max_line_rate_mps \
        == 0.25
