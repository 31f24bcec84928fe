"""Message adapters on plain data: round trips over both backends (rclpy, rosbags), frame
sanity, REP-145, and the wire: both backends serialise to bytes the other reads back."""

import math
import subprocess
import sys

import numpy as np
import pytest

from msg_adapters import frames, messages as m
from msg_adapters.geodesy import GeoOrigin

RNG = np.random.default_rng(2026)
N_CASES = 12
ORIGIN = GeoOrigin(47.0, 8.0, 500.0)
G = 9.80665


@pytest.fixture(scope='module')
def typestore():
    from rosbags.typesys import Stores, get_typestore
    return get_typestore(Stores.ROS2_JAZZY)


@pytest.fixture(scope='module')
def backends(typestore):
    return {'rclpy': m.rclpy_types(), 'rosbags': m.rosbags_types(typestore)}


@pytest.fixture(params=['rclpy', 'rosbags'])
def types(request, backends):
    return backends[request.param]


def unit_quat(rng):
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


def spd(rng, n, scale=1.0):
    a = rng.normal(size=(n, n)) * scale
    return a @ a.T


def case(i):
    """A reproducible random state: positions up to +-20 km, any attitude."""
    rng = np.random.default_rng(1000 + i)
    pos = rng.uniform(-20e3, 20e3, 3)
    pos[2] = rng.uniform(-8e3, 0.0)
    return dict(t_s=float(rng.uniform(0.0, 1e5)), pos=pos, vel=rng.normal(size=3) * 20,
                q=unit_quat(rng), rates=rng.normal(size=3), gyro=rng.normal(size=3),
                accel=rng.normal(size=3) * 5, rng=rng)


CASES = range(N_CASES)


def stamp_close(t_read, t_written):
    assert t_read == pytest.approx(t_written, abs=0.6e-9)


def assert_same(a, b, path='msg'):
    """Exact equality of to_plain outputs, NaN equal to NaN."""
    assert type(a) is type(b) or {type(a), type(b)} <= {int, float}, (path, a, b)
    if isinstance(a, dict):
        assert a.keys() == b.keys(), path
        for k in a:
            assert_same(a[k], b[k], f'{path}.{k}')
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for k, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f'{path}[{k}]')
    elif isinstance(a, float) and math.isnan(a):
        assert isinstance(b, float) and math.isnan(b), (path, a, b)
    else:
        assert a == b, (path, a, b)


# ------------------------------------------------------------------------------ IMU

@pytest.mark.parametrize('i', CASES)
def test_imu_round_trip(types, i):
    c = case(i)
    cg, ca, co = spd(c['rng'], 3, 1e-2), spd(c['rng'], 3, 1e-1), spd(c['rng'], 3, 1e-3)
    msg = m.imu_msg(types, c['t_s'], c['gyro'], c['accel'], c['q'],
                    angular_velocity_covariance_frd=cg, specific_force_covariance_frd=ca,
                    orientation_covariance_frd_rad2=co)
    assert msg.header.frame_id == 'imu_link'
    t, gyro, accel = m.imu_from_msg(msg)
    stamp_close(t, c['t_s'])
    np.testing.assert_array_equal(gyro, c['gyro'])
    np.testing.assert_array_equal(accel, c['accel'])
    np.testing.assert_allclose(m.imu_orientation_from_msg(msg), c['q'], atol=1e-15)
    covs = m.imu_covariances_from_msg(msg)
    np.testing.assert_array_equal(covs.orientation_covariance_frd_rad2, co)
    np.testing.assert_array_equal(covs.angular_velocity_covariance_frd, cg)
    np.testing.assert_array_equal(covs.specific_force_covariance_frd, ca)


def test_imu_without_orientation(types):
    msg = m.imu_msg(types, 1.0, [0.1, 0.2, 0.3], [0.0, 0.0, -G])
    assert msg.orientation_covariance[0] == -1.0
    assert list(msg.orientation_covariance[1:]) == [0.0] * 8
    assert (msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w) == \
        (0.0, 0.0, 0.0, 1.0)
    assert list(msg.angular_velocity_covariance) == [0.0] * 9       # unknown
    assert m.imu_orientation_from_msg(msg) is None
    assert m.imu_covariances_from_msg(msg).orientation_covariance_frd_rad2 is None


def test_imu_rep145_specific_force_at_rest(types):
    """Level at rest the accelerometer reads +g along the FLU z (up) axis."""
    msg = m.imu_msg(types, 0.0, [0.0, 0.0, 0.0], [0.0, 0.0, -G], [1.0, 0.0, 0.0, 0.0])
    a = msg.linear_acceleration
    assert (a.x, a.y, a.z) == (0.0, 0.0, G)
    # ...and the orientation of a north-pointing level body is ENU yaw +90 deg about z.
    q = msg.orientation
    assert (q.x, q.y) == (0.0, 0.0)
    assert 2 * math.atan2(q.z, q.w) == pytest.approx(math.pi / 2, abs=1e-15)


def test_imu_rate_signs(types):
    # A right turn (positive FRD yaw rate r) is a negative FLU yaw rate.
    w = m.imu_msg(types, 0.0, [0.1, 0.2, 0.3], [0, 0, 0]).angular_velocity
    assert (w.x, w.y, w.z) == (0.1, -0.2, -0.3)


# ------------------------------------------------------------------------------ GNSS

@pytest.mark.parametrize('i', CASES)
def test_navsatfix_round_trip(types, i):
    c = case(i)
    msg = m.navsatfix_msg(types, c['t_s'], c['pos'], ORIGIN, 1.5, 3.0, True)
    assert msg.header.frame_id == 'gnss'
    assert msg.status.status == types.NavSatStatus.STATUS_FIX == 0
    assert msg.status.service == types.NavSatStatus.SERVICE_GPS == 1
    assert msg.position_covariance_type == types.NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN == 2
    np.testing.assert_array_equal(np.asarray(msg.position_covariance).reshape(3, 3),
                                  np.diag([2.25, 2.25, 9.0]))
    t, pos, sh, sv, fix = m.navsatfix_to_ned(msg, ORIGIN)
    stamp_close(t, c['t_s'])
    np.testing.assert_allclose(pos, c['pos'], rtol=0, atol=1e-6)
    assert (sh, sv, fix) == (1.5, 3.0, True)


def test_navsatfix_origin_values(types):
    msg = m.navsatfix_msg(types, 5.0, [0.0, 0.0, -100.0], ORIGIN, 1.0, 2.0, True)
    assert msg.latitude == pytest.approx(47.0, abs=1e-12)
    assert msg.longitude == pytest.approx(8.0, abs=1e-12)
    assert msg.altitude == pytest.approx(600.0, abs=1e-6)     # 100 m above the origin


def test_navsatfix_no_fix(types):
    msg = m.navsatfix_msg(types, 5.0, None, ORIGIN, None, None, False)
    assert msg.status.status == types.NavSatStatus.STATUS_NO_FIX == -1
    assert math.isnan(msg.latitude) and math.isnan(msg.longitude) and math.isnan(msg.altitude)
    assert msg.position_covariance_type == types.NavSatFix.COVARIANCE_TYPE_UNKNOWN
    fix = m.navsatfix_to_ned(msg, ORIGIN)
    assert not fix.fix and np.all(np.isnan(fix.position_ned_m))
    assert math.isnan(fix.sigma_h_m) and math.isnan(fix.sigma_v_m)
    # A no-fix message may still carry a (stale) position.
    msg = m.navsatfix_msg(types, 5.0, [10.0, 20.0, -30.0], ORIGIN, 50.0, 80.0, False)
    back = m.navsatfix_to_ned(msg, ORIGIN)
    assert not back.fix
    np.testing.assert_allclose(back.position_ned_m, [10, 20, -30], atol=1e-6)


def test_navsatfix_without_altitude_reads_horizontal(types):
    msg = m.navsatfix_msg(types, 5.0, [1000.0, -500.0, 0.0], ORIGIN, 1.0, 2.0, True)
    msg.altitude = math.nan
    pos = m.navsatfix_to_ned(msg, ORIGIN).position_ned_m
    np.testing.assert_allclose(pos[:2], [1000.0, -500.0], atol=1e-3)
    assert math.isnan(pos[2])


@pytest.mark.parametrize('kwargs, name', [
    ({'position_ned_m': [0.0, math.nan, 0.0]}, 'position_ned_m'),
    ({'sigma_h_m': math.nan}, 'sigma_h_m'),
    ({'sigma_v_m': -1.0}, 'sigma_v_m'),
    ({'t_s': -1.0}, 't_s'),
    ({'fix': 1}, 'fix'),
])
def test_navsatfix_refusals(types, kwargs, name):
    args = dict(t_s=1.0, position_ned_m=[0.0, 0.0, 0.0], origin=ORIGIN, sigma_h_m=1.0,
                sigma_v_m=1.0, fix=True)
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        m.navsatfix_msg(types, **args)


@pytest.mark.parametrize('i', CASES)
def test_gnss_velocity_round_trip(types, i):
    c = case(i)
    msg = m.gnss_velocity_msg(types, c['t_s'], c['vel'], 0.1, 0.3)
    assert msg.header.frame_id == 'map'
    t, vel, sh, sv = m.gnss_velocity_from_msg(msg)
    stamp_close(t, c['t_s'])
    np.testing.assert_array_equal(vel, c['vel'])
    assert sh == pytest.approx(0.1, rel=1e-15) and sv == pytest.approx(0.3, rel=1e-15)


def test_gnss_velocity_enu_layout(types):
    msg = m.gnss_velocity_msg(types, 1.0, [1.0, 2.0, 3.0], 0.5, 1.0)
    lin = msg.twist.twist.linear
    assert (lin.x, lin.y, lin.z) == (2.0, 1.0, -3.0)
    cov = np.asarray(msg.twist.covariance).reshape(6, 6)
    np.testing.assert_array_equal(cov, np.diag([0.25, 0.25, 1.0, 0, 0, 0]))


# ------------------------------------------------------------------------------ baro, mag, wind

def test_baro_round_trip(types):
    msg = m.baro_msg(types, 12.25, 101325.0, 4.0)
    assert (msg.fluid_pressure, msg.variance, msg.header.frame_id) == (101325.0, 4.0, 'baro')
    assert m.baro_from_msg(msg) == (12.25, 101325.0, 4.0)
    with pytest.raises(ValueError, match='pressure_pa'):
        m.baro_msg(types, 1.0, math.nan)
    with pytest.raises(ValueError, match='pressure_pa'):
        m.baro_msg(types, 1.0, -5.0)
    with pytest.raises(ValueError, match='variance_pa2'):
        m.baro_msg(types, 1.0, 1e5, -1.0)


def test_magnetic_field_round_trip(types):
    b = np.array([2.1e-5, -1.0e-6, 4.3e-5])
    cov = np.diag([1e-14, 2e-14, 3e-14])
    msg = m.magnetic_field_msg(types, 3.0, b, cov)
    assert (msg.magnetic_field.y, msg.magnetic_field.z) == (1.0e-6, -4.3e-5)
    t, b2, cov2 = m.magnetic_field_from_msg(msg)
    np.testing.assert_array_equal(b2, b)
    np.testing.assert_array_equal(cov2, cov)


@pytest.mark.parametrize('i', CASES)
def test_wind_round_trip(types, i):
    c = case(i)
    msg = m.wind_msg(types, c['t_s'], c['vel'])
    t, w = m.wind_from_msg(msg)
    stamp_close(t, c['t_s'])
    np.testing.assert_array_equal(w, c['vel'])


def test_wind_ned_to_enu(types):
    v = m.wind_msg(types, 0.0, [1.0, 2.0, 3.0]).vector
    assert (v.x, v.y, v.z) == (2.0, 1.0, -3.0)


# ------------------------------------------------------------------------------ odometry

@pytest.mark.parametrize('i', CASES)
def test_odometry_round_trip(types, i):
    c = case(i)
    pose_cov, vel_cov, rate_cov = spd(c['rng'], 6), spd(c['rng'], 3), spd(c['rng'], 3, 0.1)
    msg = m.odometry_msg(types, c['t_s'], c['pos'], c['vel'], c['q'], c['rates'],
                         pose_covariance_ned=pose_cov, velocity_covariance_ned=vel_cov,
                         rates_covariance_frd=rate_cov)
    assert (msg.header.frame_id, msg.child_frame_id) == ('map', 'base_link')
    t, pos, vel, q, rates = m.odometry_to_ned(msg)
    stamp_close(t, c['t_s'])
    np.testing.assert_array_equal(pos, c['pos'])
    np.testing.assert_allclose(vel, c['vel'], rtol=0, atol=1e-12)
    np.testing.assert_allclose(q, c['q'], atol=1e-15)
    np.testing.assert_array_equal(rates, c['rates'])
    covs = m.odometry_covariances_ned(msg)
    np.testing.assert_array_equal(covs.pose_covariance_ned, pose_cov)
    np.testing.assert_allclose(covs.velocity_covariance_ned, vel_cov, atol=1e-12)
    np.testing.assert_array_equal(covs.rates_covariance_frd, rate_cov)


@pytest.mark.parametrize('i', CASES)
def test_odometry_twist_is_body_velocity(types, i):
    """twist.linear rotated by the pose orientation gives the ENU velocity (REP-105)."""
    c = case(i)
    msg = m.odometry_msg(types, c['t_s'], c['pos'], c['vel'], c['q'], c['rates'])
    o = msg.pose.pose.orientation
    r_enu_flu = frames.quat_to_matrix([o.w, o.x, o.y, o.z])
    lin = msg.twist.twist.linear
    np.testing.assert_allclose(r_enu_flu @ [lin.x, lin.y, lin.z], frames.ned_to_enu(c['vel']),
                               atol=1e-12)
    p = msg.pose.pose.position
    assert (p.x, p.y, p.z) == (c['pos'][1], c['pos'][0], -c['pos'][2])


def test_odometry_heading_east_moving_north(types):
    # Heading east (NED yaw +90 deg), moving north: the body slides to its left (+y FLU).
    q = np.array([math.cos(math.pi / 4), 0.0, 0.0, math.sin(math.pi / 4)])
    msg = m.odometry_msg(types, 1.0, [0, 0, -100], [10.0, 0.0, 0.0], q, [0, 0, 0.1])
    lin = msg.twist.twist.linear
    np.testing.assert_allclose([lin.x, lin.y, lin.z], [0.0, 10.0, 0.0], atol=1e-12)
    o = msg.pose.pose.orientation
    assert 2 * math.atan2(o.z, o.w) == pytest.approx(0.0, abs=1e-15)   # ENU yaw 0 = east
    assert msg.twist.twist.angular.z == -0.1
    assert list(msg.pose.covariance) == [0.0] * 36


@pytest.mark.parametrize('arg', ['position_ned_m', 'velocity_ned_mps', 'quat_frd_ned',
                                 'rates_frd_radps'])
def test_odometry_refuses_non_finite(types, arg):
    args = dict(position_ned_m=[0, 0, 0], velocity_ned_mps=[0, 0, 0],
                quat_frd_ned=[1, 0, 0, 0], rates_frd_radps=[0, 0, 0])
    args[arg] = [math.nan] * len(args[arg])
    with pytest.raises(ValueError, match=arg):
        m.odometry_msg(types, 1.0, **args)


def test_imu_refuses_non_finite_and_bad_covariance(types):
    with pytest.raises(ValueError, match='specific_force_frd_mps2'):
        m.imu_msg(types, 1.0, [0, 0, 0], [0, math.inf, 0])
    with pytest.raises(ValueError, match='angular_velocity_frd_radps'):
        m.imu_msg(types, 1.0, [0, 0], [0, 0, 0])
    with pytest.raises(ValueError, match='angular_velocity_covariance_frd'):
        m.imu_msg(types, 1.0, [0, 0, 0], [0, 0, 0],
                  angular_velocity_covariance_frd=[[0, 1, 0], [0, 0, 0], [0, 0, 0]])


# ------------------------------------------------------------------------------ joint states

def test_joint_state_round_trip(types):
    msg = m.joint_state_msg(types, 2.5, ['a', 'b', 'c'], [1.0, 2.0, 3.0], [], [7.0, 8.0, 9.0])
    t, names, pos, vel, eff = m.joint_state_from_msg(msg)
    assert (t, names) == (2.5, ('a', 'b', 'c'))
    np.testing.assert_array_equal(pos, [1, 2, 3])
    assert vel.size == 0
    np.testing.assert_array_equal(eff, [7, 8, 9])
    with pytest.raises(ValueError, match='positions'):
        m.joint_state_msg(types, 1.0, ['a', 'b'], [1.0])
    with pytest.raises(ValueError, match='efforts'):
        m.joint_state_msg(types, 1.0, ['a'], [1.0], [1.0], [math.nan])
    with pytest.raises(ValueError, match='names'):
        m.joint_state_msg(types, 1.0, ['a', 'a'], [1.0, 2.0])


def test_winch_state_round_trip_and_lookup_by_name(types):
    msg = m.winch_state_msg(types, 4.0, [0.12, -0.05], [0.3, -0.1], [410.0, 395.5])
    assert list(msg.name) == ['left_line', 'right_line']
    w = m.winch_state_from_msg(msg)
    np.testing.assert_array_equal(w.position_m, [0.12, -0.05])
    np.testing.assert_array_equal(w.velocity_mps, [0.3, -0.1])
    np.testing.assert_array_equal(w.tension_n, [410.0, 395.5])
    swapped = m.joint_state_msg(types, 4.0, ['right_line', 'left_line'], [2.0, 1.0],
                                [4.0, 3.0], [6.0, 5.0])
    np.testing.assert_array_equal(m.winch_state_from_msg(swapped).position_m, [1.0, 2.0])
    with pytest.raises(ValueError, match='left_line'):
        m.winch_state_from_msg(m.joint_state_msg(types, 1.0, ['x'], [1.0]))


# ------------------------------------------------------------------------------ both backends

def build_all(types, i):
    """One message of every builder for case i (with covariances and NaN where allowed)."""
    c = case(i)
    rng = c['rng']
    return [
        m.imu_msg(types, c['t_s'], c['gyro'], c['accel'], c['q'],
                  angular_velocity_covariance_frd=spd(rng, 3),
                  specific_force_covariance_frd=spd(rng, 3),
                  orientation_covariance_frd_rad2=spd(rng, 3)),
        m.imu_msg(types, c['t_s'], c['gyro'], c['accel']),
        m.navsatfix_msg(types, c['t_s'], c['pos'], ORIGIN, 2.0, 4.0, True),
        m.navsatfix_msg(types, c['t_s'], None, ORIGIN, None, None, False),
        m.gnss_velocity_msg(types, c['t_s'], c['vel'], 0.2, 0.4),
        m.baro_msg(types, c['t_s'], 85000.0 + 1000 * i, 9.0),
        m.magnetic_field_msg(types, c['t_s'], rng.normal(size=3) * 5e-5, spd(rng, 3, 1e-7)),
        m.odometry_msg(types, c['t_s'], c['pos'], c['vel'], c['q'], c['rates'],
                       pose_covariance_ned=spd(rng, 6), velocity_covariance_ned=spd(rng, 3),
                       rates_covariance_frd=spd(rng, 3)),
        m.wind_msg(types, c['t_s'], c['vel']),
        m.winch_state_msg(types, c['t_s'], rng.normal(size=2), rng.normal(size=2),
                          rng.uniform(0, 1e3, 2)),
        m.joint_state_msg(types, c['t_s'], ['a'], [1.0], [], []),
    ]


@pytest.mark.parametrize('i', range(4))
def test_backends_give_identical_fields(backends, i):
    for a, b in zip(build_all(backends['rclpy'], i), build_all(backends['rosbags'], i)):
        assert m.message_type_name(a) == m.message_type_name(b)
        assert_same(m.to_plain(a), m.to_plain(b), m.message_type_name(a))


@pytest.mark.parametrize('i', range(3))
def test_rosbags_messages_serialise_and_come_back_equal(backends, typestore, i):
    for msg in build_all(backends['rosbags'], i):
        name = m.message_type_name(msg)
        raw = typestore.serialize_cdr(msg, name)
        back = typestore.deserialize_cdr(raw, name)
        assert_same(m.to_plain(back), m.to_plain(msg), name)


def n_empty_float_sequences(msg):
    """How many empty float64[] fields a JointState has (see the rmw quirk test below)."""
    if m.message_type_name(msg) != 'sensor_msgs/msg/JointState':
        return 0
    return sum(len(getattr(msg, f)) == 0 for f in ('position', 'velocity', 'effort'))


@pytest.mark.parametrize('i', range(3))
def test_rclpy_bytes_read_by_rosbags_and_back(backends, typestore, i):
    from rclpy.serialization import deserialize_message, serialize_message
    rclpy_msgs = build_all(backends['rclpy'], i)
    rosbags_msgs = build_all(backends['rosbags'], i)
    for rc, rb in zip(rclpy_msgs, rosbags_msgs):
        name = m.message_type_name(rc)
        raw = bytes(serialize_message(rc))
        ours = bytes(typestore.serialize_cdr(rb, name))
        extra = 4 * n_empty_float_sequences(rc)
        assert len(raw) == len(ours) + extra, name
        raw = raw[:len(ours)]   # drop the trailing reserve of empty float64[] (quirk test)
        from_rclpy_wire = typestore.deserialize_cdr(raw, name)
        assert_same(m.to_plain(from_rclpy_wire), m.to_plain(rc), name)
        # The two backends put the same content on the wire.  (Not byte-for-byte: the rmw
        # serialiser leaves CDR alignment padding uninitialised where rosbags writes zeros,
        # so compare after re-serialising what rosbags read from rclpy's bytes.)
        assert bytes(typestore.serialize_cdr(from_rclpy_wire, name)) == ours, name
        # And rclpy reads rosbags' bytes back to the message it built.
        back = deserialize_message(ours, type(rc))
        assert_same(m.to_plain(back), m.to_plain(rc), name)


def test_rmw_quirk_empty_float64_sequences(backends, typestore):
    """rmw_fastrtps pads each empty float64[] with 4 bytes it then leaves at the end.

    rosbags tolerates at most 3 trailing bytes, so a JointState with two empty fields,
    serialised by rclpy, does not deserialise with rosbags as is.  Fill every field (as
    `winch_state_msg` does) for messages that go through rclpy into a bag read by rosbags.
    """
    from rclpy.serialization import serialize_message
    from rosbags.serde import SerdeError
    rc = m.joint_state_msg(backends['rclpy'], 1.0, ['a'], [1.0], [], [])
    raw = bytes(serialize_message(rc))
    with pytest.raises(SerdeError):
        typestore.deserialize_cdr(raw, 'sensor_msgs/msg/JointState')
    full = m.winch_state_msg(backends['rclpy'], 1.0, [1.0, 2.0], [0.0, 0.0], [0.0, 0.0])
    back = typestore.deserialize_cdr(bytes(serialize_message(full)), 'sensor_msgs/msg/JointState')
    assert list(back.position) == [1.0, 2.0]


def test_readers_take_deserialised_rosbags_messages(backends, typestore):
    from rclpy.serialization import serialize_message
    c = case(0)
    msg = m.odometry_msg(backends['rclpy'], c['t_s'], c['pos'], c['vel'], c['q'], c['rates'])
    back = typestore.deserialize_cdr(serialize_message(msg), 'nav_msgs/msg/Odometry')
    state = m.odometry_to_ned(back)
    np.testing.assert_array_equal(state.position_ned_m, c['pos'])
    np.testing.assert_allclose(state.quat_frd_ned, c['q'], atol=1e-15)


def test_message_type_names(backends):
    for types in backends.values():
        assert m.message_type_name(types.Imu) == 'sensor_msgs/msg/Imu'
        assert m.message_type_name(types.TwistWithCovarianceStamped) == \
            'geometry_msgs/msg/TwistWithCovarianceStamped'


def test_no_ros_import_at_module_level():
    code = ('import sys, msg_adapters, msg_adapters.frames, msg_adapters.geodesy, '
            'msg_adapters.stamps, msg_adapters.messages\n'
            'bad = [k for k in sys.modules if k.split(".")[0] in '
            '("rclpy", "rosbags", "sensor_msgs", "geometry_msgs", "nav_msgs", "std_msgs")]\n'
            'assert not bad, bad\n')
    subprocess.run([sys.executable, '-c', code], check=True)
