"""Graph messages on plain data, through both backends (rclpy, rosbags): GNC links, ground
link, diagnostics and the lockstep handshake.  Every rosbags message is also serialised
and read back with the Jazzy typestore, so it is valid on the wire."""

import json
import math

import numpy as np
import pytest

from airdrop_gnc.control.ground_command import GROUND_KINDS, GroundCommand
from airdrop_gnc.graph.lockstep import Tick
from airdrop_gnc.guidance.command import PHASES, GuidanceCommand
from airdrop_gnc.guidance.mission import Mission
from airdrop_gnc.navigation.estimate import WindEstimate
from msg_adapters import frames, graph_messages as gm, messages as m
from msg_adapters.geodesy import GeoOrigin

ORIGIN = GeoOrigin(47.0, 8.0, 500.0)
STAMP_TOL = 0.6e-9


@pytest.fixture(scope='module')
def typestore():
    from rosbags.typesys import Stores, get_typestore
    return get_typestore(Stores.ROS2_JAZZY)


@pytest.fixture(scope='module')
def backends(typestore):
    return {'rclpy': m.rclpy_types(), 'rosbags': m.rosbags_types(typestore)}


@pytest.fixture(params=['rclpy', 'rosbags'])
def backend(request, backends):
    return request.param


@pytest.fixture
def types(backend, backends):
    return backends[backend]


@pytest.fixture
def wire(backend, typestore):
    """Identity for rclpy; CDR serialise + deserialise for rosbags."""
    def through(msg):
        if backend == 'rclpy':
            return msg
        t = msg.__msgtype__
        return typestore.deserialize_cdr(typestore.serialize_cdr(msg, t), t)
    return through


def stamp_close(t_read, t_written):
    assert t_read == pytest.approx(t_written, abs=STAMP_TOL)


def wrap_pi(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


# ------------------------------------------------------------------------------ guidance

GUIDANCE_CASES = [
    GuidanceCommand(t_s=12.25, phase='homing', turn_rate_demand_radps=0.05, brake_sym=0.0),
    GuidanceCommand(t_s=100.0, phase='energy_management', turn_rate_demand_radps=-0.0848,
                    brake_sym=0.2, heading_demand_rad=0.3),
    GuidanceCommand(t_s=301.5, phase='final_approach', turn_rate_demand_radps=0.0,
                    brake_sym=0.25, heading_demand_rad=4.5, release_cluster=True),
    GuidanceCommand(t_s=400.125, phase='flare', turn_rate_demand_radps=1e-17, brake_sym=1.0,
                    heading_demand_rad=0.0),
    GuidanceCommand(t_s=0.0, phase='landed', turn_rate_demand_radps=0.0, brake_sym=0.0,
                    release_cluster=True),
]


@pytest.mark.parametrize('cmd', GUIDANCE_CASES, ids=lambda c: c.phase)
def test_guidance_command_round_trip(types, wire, cmd):
    msg = wire(gm.guidance_command_msg(types, cmd))
    t_s, v = gm.named_values_from_msg(msg, gm.GUIDANCE_NAMES, finite=False)
    assert list(msg.name) == list(gm.GUIDANCE_NAMES)
    # + clockwise NED turn rate -> + left (CCW) ENU yaw rate on the wire
    assert v['turn_rate_demand_enu'] == -cmd.turn_rate_demand_radps
    assert v['symmetric_brake'] == cmd.brake_sym
    assert v['release_cluster'] == (1.0 if cmd.release_cluster else 0.0)
    assert v['phase_index'] == PHASES.index(cmd.phase)
    if cmd.heading_demand_rad is None:
        assert math.isnan(v['heading_demand_enu'])
    else:
        assert v['heading_demand_enu'] == pytest.approx(
            wrap_pi(math.pi / 2 - cmd.heading_demand_rad), abs=1e-15)
    back = gm.guidance_command_from_msg(msg)
    stamp_close(back.t_s, cmd.t_s)
    assert back.phase == cmd.phase
    assert back.turn_rate_demand_radps == cmd.turn_rate_demand_radps
    assert back.brake_sym == cmd.brake_sym
    assert back.release_cluster is cmd.release_cluster
    if cmd.heading_demand_rad is None:
        assert back.heading_demand_rad is None
    else:
        assert 0.0 <= back.heading_demand_rad < 2 * math.pi
        assert back.heading_demand_rad == pytest.approx(cmd.heading_demand_rad, abs=1e-14)


def test_guidance_turn_rate_sign_on_the_wire(types):
    right = GuidanceCommand(t_s=1.0, phase='homing', turn_rate_demand_radps=0.1, brake_sym=0.0,
                            heading_demand_rad=math.pi / 2)      # due east, turning right
    _, v = gm.named_values_from_msg(gm.guidance_command_msg(types, right), gm.GUIDANCE_NAMES)
    assert v['turn_rate_demand_enu'] == -0.1                     # clockwise: negative about up
    assert v['heading_demand_enu'] == pytest.approx(0.0, abs=1e-15)   # east: ENU yaw 0


@pytest.mark.parametrize('name,value,match', [
    ('phase_index', 5.0, 'phase_index'), ('phase_index', 1.5, 'phase_index'),
    ('phase_index', -1.0, 'phase_index'), ('symmetric_brake', math.nan, 'symmetric_brake'),
    ('turn_rate_demand_enu', math.inf, 'turn_rate_demand_enu'),
    ('release_cluster', math.nan, 'release_cluster'),
])
def test_guidance_command_refuses_bad_values(types, name, value, match):
    values = dict(zip(gm.GUIDANCE_NAMES, [0.0, 0.0, math.nan, 0.0, 0.0]))
    values[name] = value
    msg = gm.named_values_msg(types, 1.0, gm.GUIDANCE_NAMES, list(values.values()))
    with pytest.raises(ValueError, match=match):
        gm.guidance_command_from_msg(msg)


def test_named_values_refusals(types):
    with pytest.raises(ValueError, match='2 names but 3 values'):
        gm.named_values_msg(types, 0.0, ('a', 'b'), [1.0, 2.0, 3.0])
    msg = gm.named_values_msg(types, 0.0, ('a', 'b'), [1.0, math.nan])
    with pytest.raises(ValueError, match="no 'c'"):
        gm.named_values_from_msg(msg, ('a', 'c'))
    with pytest.raises(ValueError, match='b is not finite'):
        gm.named_values_from_msg(msg, ('a', 'b'))
    _, v = gm.named_values_from_msg(msg, ('b', 'a'), finite=False)
    assert v['a'] == 1.0 and math.isnan(v['b'])


# ------------------------------------------------------------------------------ mission

MISSIONS = [
    Mission(),
    Mission(target_ne_m=(1234.5, -678.25), loiter_ne_m=(-10.0, 20.0), loiter_radius_m=241,
            expected_glide_ratio=4.0818536672579695, final_approach_length_m=371,
            flare_height_m=7.695196764129121, navigation_mode='gnss_only', control_mode='ground'),
]


@pytest.mark.parametrize('mission', MISSIONS)
def test_mission_round_trip_east_north_order(types, wire, mission):
    msg = wire(gm.mission_msg(types, 42.5, mission))
    assert msg.header.frame_id == 'map'
    _, v = gm.named_values_from_msg(msg, gm.MISSION_NAMES)
    assert (v['target_east'], v['target_north']) == (mission.target_ne_m[1], mission.target_ne_m[0])
    assert (v['loiter_east'], v['loiter_north']) == (mission.loiter_ne_m[1], mission.loiter_ne_m[0])
    back = gm.mission_from_msg(msg, Mission(navigation_mode=mission.navigation_mode,
                                            control_mode=mission.control_mode))
    assert back == mission
    assert tuple(map(float, back.target_ne_m)) == tuple(map(float, mission.target_ne_m))


def test_mission_modes_come_from_the_base(types):
    sent = Mission(target_ne_m=(5.0, 6.0), navigation_mode='gnss_only')
    back = gm.mission_from_msg(gm.mission_msg(types, 0.0, sent), Mission())
    assert back.target_ne_m == (5.0, 6.0)
    assert back.navigation_mode == 'ins_gnss'


def test_mission_wind_forecast_comes_from_the_base(types):
    """The forecast is not on the wire: the receiver keeps its own."""
    base = Mission(wind_forecast_height_m=(0.0, 300.0), wind_forecast_from_deg=(270.0, 270.0),
                   wind_forecast_speed_mps=(4.0, 7.0))
    sent = Mission(target_ne_m=(5.0, 6.0))
    back = gm.mission_from_msg(gm.mission_msg(types, 0.0, sent), base)
    assert back.target_ne_m == (5.0, 6.0)
    assert back.wind_forecast() == base.wind_forecast() is not None


def test_mission_refuses_invalid_values(types):
    values = [0.0, 0.0, 0.0, 0.0, -5.0, 300.0, 8.0, 4.0]          # loiter_radius <= 0
    msg = gm.named_values_msg(types, 0.0, gm.MISSION_NAMES, values)
    with pytest.raises(ValueError, match='mission .*loiter_radius_m'):
        gm.mission_from_msg(msg, Mission())
    values[4] = math.nan
    msg = gm.named_values_msg(types, 0.0, gm.MISSION_NAMES, values)
    with pytest.raises(ValueError, match='loiter_radius is not finite'):
        gm.mission_from_msg(msg, Mission())


# ------------------------------------------------------------------------------ lines, motors

@pytest.mark.parametrize('setpoints', [(0.0, 0.0), (0.125, 1.3), (-0.01, 0.6499999999999999),
                                       (math.nan, 0.5), (math.nan, math.nan)])
def test_line_setpoint_round_trip_nan_passes(types, wire, setpoints):
    msg = wire(gm.line_setpoint_msg(types, 7.75, setpoints))
    t_s, (left, right) = gm.line_setpoint_from_msg(msg)
    stamp_close(t_s, 7.75)
    for got, want in zip((left, right), setpoints):
        assert (math.isnan(got) and math.isnan(want)) or got == want
    assert list(msg.name) == list(gm.LINE_NAMES)


@pytest.mark.parametrize('commands', [(0.0, 0.0), (1.0, -1.0), (0.3333333333333333, -0.75),
                                      (math.nan, 0.25)])
def test_motor_command_round_trip(types, wire, commands):
    msg = wire(gm.motor_command_msg(types, 3.0, commands))
    t_s, c = gm.motor_command_from_msg(msg)
    stamp_close(t_s, 3.0)
    assert c.shape == (2,)
    np.testing.assert_array_equal(c, np.asarray(commands))   # NaN == NaN here
    np.testing.assert_array_equal(np.asarray(msg.position), [0.0, 0.0])


def test_motor_command_refusals(types):
    msg = m.joint_state_msg(types, 0.0, ['left_motor', 'x'], [0, 0], [0, 0], [0, 0])
    with pytest.raises(ValueError, match='motor command must name'):
        gm.motor_command_from_msg(msg)
    msg = m.joint_state_msg(types, 0.0, list(gm.MOTOR_NAMES), [0, 0], [0, 0], [])
    with pytest.raises(ValueError, match='one effort per name'):
        gm.motor_command_from_msg(msg)


def test_motor_command_reads_by_name_not_order(types):
    msg = m.joint_state_msg(types, 0.0, ['right_motor', 'left_motor'], [0, 0], [0, 0],
                            [0.75, -0.5])
    np.testing.assert_array_equal(gm.motor_command_from_msg(msg)[1], [-0.5, 0.75])


# ------------------------------------------------------------------------------ wind

WINDS = [
    WindEstimate(t_s=10.2, wind_ned_mps=np.array([3.0, -4.5, 0.0]), airspeed_mps=15.7,
                 covariance=np.array([[0.5, 0.125, 0.0], [0.125, 0.75, 0.0], [0.0, 0.0, 0.0625]]),
                 converged=True),
    WindEstimate(t_s=0.0, wind_ned_mps=np.zeros(3), airspeed_mps=16.16977166591804,
                 covariance=np.diag([100.0, 100.0, 36.0]), converged=False),
]


@pytest.mark.parametrize('wind', WINDS)
def test_air_data_and_wind_vector_make_a_wind_estimate(types, wire, wind):
    vec = wire(m.wind_msg(types, wind.t_s, wind.wind_ned_mps))
    air = wire(gm.air_data_msg(types, wind))
    assert list(air.name) == list(gm.AIR_DATA_NAMES)
    back = gm.wind_estimate_from_msgs(vec, air)
    stamp_close(back.t_s, wind.t_s)
    np.testing.assert_array_equal(back.wind_ned_mps, wind.wind_ned_mps)
    assert back.wind_ned_mps[2] == 0.0
    assert back.airspeed_mps == wind.airspeed_mps
    assert back.converged is wind.converged
    np.testing.assert_array_equal(back.covariance, wind.covariance)
    # the wire is ENU: east first
    assert (vec.vector.x, vec.vector.y) == (wind.wind_ned_mps[1], wind.wind_ned_mps[0])


def test_wind_estimate_refuses_mismatched_stamps(types):
    w = WINDS[0]
    with pytest.raises(ValueError, match='stamps differ'):
        gm.wind_estimate_from_msgs(m.wind_msg(types, w.t_s + 0.2, w.wind_ned_mps),
                                   gm.air_data_msg(types, w))


# ------------------------------------------------------------------------------ nav estimate

def _quat_from_euler(roll, pitch, yaw):
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])


NAV_CASES = [(0.0, 0.0, 0.0), (0.1, -0.05, 1.2), (-0.3, 0.2, -2.8), (0.0, 0.0, math.pi * 0.999),
             (0.05, 0.4, -1.0)]


@pytest.mark.parametrize('roll,pitch,yaw', NAV_CASES)
def test_nav_estimate_from_odometry(types, wire, roll, pitch, yaw):
    rng = np.random.default_rng(int(1000 * (yaw + 4)))
    pos = np.array([1234.5, -567.25, -2500.0])
    vel = np.array([12.0, -3.5, 4.25])
    q = _quat_from_euler(roll, pitch, yaw)
    rates = np.array([0.01, -0.02, 0.05])
    a = rng.normal(size=(6, 6))
    pose_cov = a @ a.T
    b = rng.normal(size=(3, 3))
    vel_cov = b @ b.T
    msg = wire(m.odometry_msg(types, 55.5, pos, vel, q, rates, pose_covariance_ned=pose_cov,
                              velocity_covariance_ned=vel_cov))
    nav = gm.nav_estimate_from_odometry(msg)
    stamp_close(nav.t_s, 55.5)
    np.testing.assert_allclose(nav.position_ned_m, pos, rtol=0, atol=1e-12)
    np.testing.assert_allclose(nav.velocity_ned_mps, vel, rtol=0, atol=1e-12)
    qb = np.asarray(nav.quat_frd_to_ned)
    np.testing.assert_allclose(qb * np.sign(qb[0] * q[0] or 1.0), q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(nav.rates_frd_radps, rates, rtol=0, atol=1e-15)
    assert nav.heading_rad == pytest.approx(yaw, abs=1e-12)
    # heading consistent with the attitude: the body x axis in NED points along it
    x_ned = frames.quat_to_matrix(qb)[:, 0]
    assert math.atan2(x_ned[1], x_ned[0]) == pytest.approx(nav.heading_rad, abs=1e-12)
    assert nav.covariance.shape == (9, 9)
    np.testing.assert_allclose(nav.covariance[0:3, 0:3], pose_cov[0:3, 0:3], atol=1e-12)
    np.testing.assert_allclose(nav.covariance[3:6, 3:6], vel_cov, atol=1e-12)
    np.testing.assert_allclose(nav.covariance[6:9, 6:9], pose_cov[3:6, 3:6], atol=1e-12)
    np.testing.assert_allclose(nav.covariance[0:3, 6:9], pose_cov[0:3, 3:6], atol=1e-12)
    np.testing.assert_array_equal(nav.covariance[0:3, 3:6], np.zeros((3, 3)))
    np.testing.assert_allclose(nav.covariance, nav.covariance.T, atol=1e-12)
    assert nav.valid is True


def test_nav_estimate_refuses_non_finite(types):
    msg = m.odometry_msg(types, 1.0, [0, 0, -100], [1, 0, 0], [1, 0, 0, 0], [0, 0, 0])
    msg.pose.pose.position.x = math.nan
    with pytest.raises(ValueError, match='position_ned_m is not finite'):
        gm.nav_estimate_from_odometry(msg)


# ------------------------------------------------------------------------------ GNSS

def test_gnss_pair_round_trip(types, wire):
    pos = np.array([150.0, -75.5, -1200.0])
    vel = np.array([10.0, -2.0, 3.5])
    fix = wire(m.navsatfix_msg(types, 20.2, pos, ORIGIN, 1.5, 3.0, True))
    v = wire(m.gnss_velocity_msg(types, 20.2, vel, 0.1, 0.25))
    pair = gm.gnss_sample_from_msgs(fix, v, ORIGIN)
    stamp_close(pair.t_s, 20.2)
    assert pair.fix is True
    np.testing.assert_allclose(pair.position_ned_m, pos, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(pair.velocity_ned_mps, vel)
    assert pair.position_sigma_m == pytest.approx((1.5, 3.0), abs=1e-12)
    assert pair.velocity_sigma_mps == pytest.approx((0.1, 0.25), abs=1e-15)


def test_gnss_pair_without_fix(types, wire):
    fix = wire(m.navsatfix_msg(types, 5.0, None, ORIGIN, None, None, False))
    v = wire(m.gnss_velocity_msg(types, 5.0, [1.0, 2.0, 3.0]))
    pair = gm.gnss_sample_from_msgs(fix, v, ORIGIN)
    assert pair.fix is False
    assert np.all(np.isnan(pair.position_ned_m)) and np.all(np.isnan(pair.velocity_ned_mps))
    assert pair.position_sigma_m == (math.inf, math.inf)


def test_gnss_pair_refuses_different_epochs(types):
    fix = m.navsatfix_msg(types, 20.2, [0, 0, 0], ORIGIN, 1.0, 1.0, True)
    v = m.gnss_velocity_msg(types, 20.4, [0, 0, 0])
    with pytest.raises(ValueError, match='epochs differ'):
        gm.gnss_sample_from_msgs(fix, v, ORIGIN)


# ------------------------------------------------------------------------------ ground link

GROUND_CASES = [
    GroundCommand(kind='new_target', sent_s=12.5, seq=0, target_ne_m=(1500.25, -320.0)),
    GroundCommand(kind='manual_turn', sent_s=100.0, seq=7, turn_rate_radps=0.05,
                  duration_s=12.0),
    GroundCommand(kind='manual_turn', sent_s=0.1, seq=8, turn_rate_radps=-0.1399999999999999,
                  duration_s=0.3),
    GroundCommand(kind='abort', sent_s=250.75, seq=2 ** 40),
    GroundCommand(kind='resume_auto', sent_s=0.0, seq=3),
]


@pytest.mark.parametrize('cmd', GROUND_CASES, ids=lambda c: f'{c.kind}-{c.seq}')
def test_ground_command_json_round_trip(types, wire, cmd):
    text = gm.ground_command_to_json(cmd)
    d = json.loads(text)
    assert (d['kind'], d['seq'], d['sent_s']) == (cmd.kind, cmd.seq, cmd.sent_s)
    if cmd.target_ne_m is not None:
        assert d['target_enu_m'] == [cmd.target_ne_m[1], cmd.target_ne_m[0]]
    if cmd.turn_rate_radps is not None:
        assert d['turn_rate_enu_radps'] == -cmd.turn_rate_radps
    msg = wire(gm.string_msg(types, text))
    assert msg.data == text
    assert gm.ground_command_from_json(msg.data) == cmd


def test_ground_command_integers_become_floats():
    cmd = gm.ground_command_from_json(
        '{"kind": "new_target", "seq": 1, "sent_s": 3, "target_enu_m": [10, -20]}')
    assert cmd == GroundCommand(kind='new_target', sent_s=3.0, seq=1, target_ne_m=(-20.0, 10.0))
    assert type(cmd.sent_s) is float and all(type(x) is float for x in cmd.target_ne_m)


@pytest.mark.parametrize('text,match', [
    (b'{"kind": "abort"}', 'must be JSON text, got bytes'),
    (None, 'must be JSON text, got NoneType'),
    ('{kind: abort}', 'not valid JSON'),
    ('', 'not valid JSON'),
    ('[1, 2]', 'must be a JSON object'),
    ('"abort"', 'must be a JSON object'),
    ('{"kind": "explode", "seq": 1, "sent_s": 0}', "kind must be one of .*'explode'"),
    ('{"seq": 1, "sent_s": 0}', 'kind must be one of .*None'),
    ('{"kind": "abort", "seq": 1, "sent_s": 0, "extra": 1}', r"abort: unknown field\(s\) \['extra'\]"),
    ('{"kind": "abort", "sent_s": 0}', 'abort: seq must be an integer, got None'),
    ('{"kind": "abort", "seq": 1.0, "sent_s": 0}', 'seq must be an integer, got 1.0'),
    ('{"kind": "abort", "seq": "1", "sent_s": 0}', "seq must be an integer, got '1'"),
    ('{"kind": "abort", "seq": true, "sent_s": 0}', 'seq must be an integer, got True'),
    ('{"kind": "abort", "seq": 1}', 'sent_s must be a finite number, got None'),
    ('{"kind": "abort", "seq": 1, "sent_s": NaN}', 'sent_s must be a finite number, got nan'),
    ('{"kind": "abort", "seq": 1, "sent_s": Infinity}', 'sent_s must be a finite number, got inf'),
    ('{"kind": "abort", "seq": 1, "sent_s": false}', 'sent_s must be a finite number, got False'),
    ('{"kind": "abort", "seq": 1, "sent_s": "0"}', "sent_s must be a finite number, got '0'"),
    ('{"kind": "new_target", "seq": 1, "sent_s": 0, "target_enu_m": [1]}',
     r'new_target: target_enu_m must be \[east, north\]'),
    ('{"kind": "new_target", "seq": 1, "sent_s": 0, "target_enu_m": {"e": 1}}',
     r'target_enu_m must be \[east, north\]'),
    ('{"kind": "new_target", "seq": 1, "sent_s": 0, "target_enu_m": [1, NaN]}',
     'target_enu_m must be a finite number, got nan'),
    ('{"kind": "new_target", "seq": 1, "sent_s": 0, "target_enu_m": [true, 2]}',
     'target_enu_m must be a finite number, got True'),
    ('{"kind": "manual_turn", "seq": 1, "sent_s": 0, "turn_rate_enu_radps": -Infinity}',
     'turn_rate_enu_radps must be a finite number, got -inf'),
    ('{"kind": "manual_turn", "seq": 1, "sent_s": 0, "duration_s": true}',
     'duration_s must be a finite number, got True'),
])
def test_ground_command_refusals(text, match):
    with pytest.raises(ValueError, match=match):
        gm.ground_command_from_json(text)


@pytest.mark.parametrize('text,expected', [
    ('{"kind": "new_target", "target_enu_m": [300.5, -40]}',
     ('new_target', {'target_ne_m': (-40.0, 300.5)})),
    ('{"kind": "manual_turn", "turn_rate_enu_radps": 0.05, "duration_s": 10}',
     ('manual_turn', {'turn_rate_radps': -0.05, 'duration_s': 10.0})),
    ('{"kind": "abort"}', ('abort', {})),
    ('{"kind": "resume_auto"}', ('resume_auto', {})),
])
def test_operator_requests(text, expected):
    assert gm.operator_request_from_json(text) == expected
    assert gm.operator_request_id(text) == ''


def test_an_operator_request_carries_its_senders_id():
    text = '{"kind": "abort", "request_id": "host-12-ab"}'
    assert gm.operator_request_from_json(text) == ('abort', {})
    assert gm.operator_request_id(text) == 'host-12-ab'


@pytest.mark.parametrize('text,match', [
    ('{"kind": "abort", "seq": 1}', r"abort: unknown field\(s\) \['seq'\]"),
    ('{"kind": "abort", "sent_s": 1}', r"unknown field\(s\) \['sent_s'\]"),
    ('{"kind": "nope"}', 'kind must be one of'),
    ('not json', 'not valid JSON'),
    ('3', 'must be a JSON object'),
    ('{"kind": "manual_turn", "turn_rate_enu_radps": NaN, "duration_s": 1}', 'finite number'),
    ('{"kind": "abort", "request_id": 7}', 'request_id must be a non-empty string'),
    ('{"kind": "abort", "request_id": ""}', 'request_id must be a non-empty string'),
    ('{"kind": "abort", "request_id": "%s"}' % ('x' * 65), 'at most 64'),
])
def test_operator_request_refusals(text, match):
    with pytest.raises(ValueError, match=match):
        gm.operator_request_from_json(text)


def test_every_ground_kind_is_accepted():
    for kind in GROUND_KINDS:
        text = json.dumps({'kind': kind, 'seq': 0, 'sent_s': 0.0})
        assert gm.ground_command_from_json(text).kind == kind
        assert gm.operator_request_from_json(json.dumps({'kind': kind}))[0] == kind


# ------------------------------------------------------------------------------ small ones

def test_string_bool_clock(types, wire):
    assert wire(gm.string_msg(types, 'flare')).data == 'flare'
    assert wire(gm.bool_msg(types, 1)).data is True
    assert wire(gm.bool_msg(types, False)).data is False
    msg = wire(gm.clock_msg(types, 123.456789))
    assert (msg.clock.sec, msg.clock.nanosec) == (123, 456789000)
    stamp_close(gm.clock_from_msg(msg), 123.456789)
    assert gm.clock_from_msg(wire(gm.clock_msg(types, 0.0))) == 0.0


@pytest.mark.parametrize('level', ['ok', 'warn', 'error', 'stale'])
def test_diagnostic_status_levels(types, wire, backend, level):
    status = gm.diagnostic_status(types, level, 'navigation', 'msg text',
                                  {'a': 1, 'b': 'two'}, hardware_id='hw')
    code = gm.DIAGNOSTIC_LEVELS[level]
    if backend == 'rclpy':
        assert status.level == bytes([code])
    else:
        assert status.level == code and type(status.level) is int
    arr = wire(gm.diagnostic_array_msg(types, 9.5, [status]))
    stamp_close(m._t_s(arr), 9.5)
    (s,) = arr.status
    assert gm.diagnostic_level(s) == level
    assert (s.name, s.message, s.hardware_id) == ('navigation', 'msg text', 'hw')
    assert [(kv.key, kv.value) for kv in s.values] == [('a', '1'), ('b', 'two')]


def test_diagnostic_level_reads_both_representations():
    class S:
        def __init__(self, level):
            self.level = level
    assert gm.DIAGNOSTIC_LEVELS == {'ok': 0, 'warn': 1, 'error': 2, 'stale': 3}
    for name, code in gm.DIAGNOSTIC_LEVELS.items():
        assert gm.diagnostic_level(S(bytes([code]))) == name
        assert gm.diagnostic_level(S(bytearray([code]))) == name
        assert gm.diagnostic_level(S(code)) == name
        assert gm.diagnostic_level(S(np.uint8(code))) == name
    with pytest.raises(ValueError, match='unknown diagnostic level 7'):
        gm.diagnostic_level(S(7))
    with pytest.raises(ValueError, match='unknown diagnostic level 4'):
        gm.diagnostic_level(S(b'\x04'))


def test_diagnostic_status_refuses_unknown_level(types):
    with pytest.raises(ValueError, match='level must be one of'):
        gm.diagnostic_status(types, 'fatal', 'x', 'y')


# ------------------------------------------------------------------------------ lockstep

TICKS = [
    Tick(0, 0.01, {}),
    Tick(1, 0.1 + 0.2, {'/clock': 1, '/sensors/imu': 1}),
    Tick(12345, 123.45000000000002, {'/sim/truth/odom': 12345, '/nav/odom': 12344,
                                     '/diagnostics': 77, '/lockstep/x_y': 0}),
    Tick(7, 1e-9, {'/a/b/c/d': 2 ** 40, 'plain_name': 3}),
    Tick(99, 2.0 ** -30, {'/ground/uplink': 1}),
]


@pytest.mark.parametrize('tick', TICKS, ids=lambda t: str(t.step))
def test_lockstep_tick_round_trip(types, wire, tick):
    msg = wire(gm.lockstep_tick_msg(types, tick))
    back = gm.lockstep_tick_from_msg(msg)
    assert back.step == tick.step
    assert back.t_s == tick.t_s               # exact: repr of the float travels
    assert back.counts == tick.counts
    assert all(type(n) is int for n in back.counts.values())
    assert back == tick
    assert gm.diagnostic_level(msg.status[0]) == 'ok'


@pytest.mark.parametrize('counts', [{}, {'/nav/odom': 3, '/nav/wind': 1, '/diagnostics': 5},
                                    {'/a/b': 0, 'x': 2 ** 33}])
@pytest.mark.parametrize('step', [-1, 0, 41])
def test_lockstep_ack_round_trip(types, wire, step, counts):
    msg = wire(gm.lockstep_ack_msg(types, 'master_controller', step, 0.25 * max(step, 0),
                                   counts))
    assert gm.lockstep_ack_from_msg(msg) == ('master_controller', step, counts)


def test_lockstep_ack_before_start_has_a_valid_stamp(types, wire):
    msg = wire(gm.lockstep_ack_msg(types, 'nav', -1, -0.5, {}))
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (0, 0)


def _diag(types, values, n=1, name='lockstep'):
    statuses = [gm.diagnostic_status(types, 'ok', name, 'tick', values) for _ in range(n)]
    return gm.diagnostic_array_msg(types, 1.0, statuses)


@pytest.mark.parametrize('values,n,match', [
    ({'step': '1', 't_s': '0.1', 'counts': ''}, 0, 'needs one status, got 0'),
    ({'step': '1', 't_s': '0.1', 'counts': ''}, 2, 'needs one status, got 2'),
    ({'t_s': '0.1', 'counts': ''}, 1, "malformed lockstep tick: 'step'"),
    ({'step': '1', 'counts': ''}, 1, "malformed lockstep tick: 't_s'"),
    ({'step': '1', 't_s': '0.1'}, 1, "malformed lockstep tick: 'counts'"),
    ({'step': 'one', 't_s': '0.1', 'counts': ''}, 1, 'malformed lockstep tick'),
    ({'step': '1.5', 't_s': '0.1', 'counts': ''}, 1, 'malformed lockstep tick'),
    ({'step': '1', 't_s': 'soon', 'counts': ''}, 1, 'malformed lockstep tick'),
    ({'step': '1', 't_s': '0.1', 'counts': '/a=x'}, 1, 'malformed lockstep tick'),
    ({'step': '1', 't_s': '0.1', 'counts': '/a'}, 1, 'malformed lockstep tick'),
    ({'step': '1', 't_s': '0.1', 'counts': '/a=1.5'}, 1, 'malformed lockstep tick'),
])
def test_malformed_tick_refused(types, values, n, match):
    with pytest.raises(ValueError, match=match):
        gm.lockstep_tick_from_msg(_diag(types, values, n))


@pytest.mark.parametrize('values,n,match', [
    ({'step': '1', 'counts': ''}, 0, 'needs one status, got 0'),
    ({'step': '1', 'counts': ''}, 3, 'needs one status, got 3'),
    ({'counts': ''}, 1, "malformed lockstep ack: 'step'"),
    ({'step': '1'}, 1, "malformed lockstep ack: 'counts'"),
    ({'step': 'x', 'counts': ''}, 1, 'malformed lockstep ack'),
    ({'step': '1', 'counts': '/nav/odom=three'}, 1, 'malformed lockstep ack'),
    ({'step': '1', 'counts': 'noequals'}, 1, 'malformed lockstep ack'),
])
def test_malformed_ack_refused(types, values, n, match):
    with pytest.raises(ValueError, match=match):
        gm.lockstep_ack_from_msg(_diag(types, values, n, name='navigation'))
