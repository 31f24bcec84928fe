"""Builders and readers of the standard ROS messages the airdrop nodes exchange.

Inputs and outputs on this side are plain numpy data in the physics/GNC conventions (NED
world, FRD body, scalar-first FRD->NED quaternions, times in seconds); the messages follow
REP-103/105/145 (``map`` ENU, ``base_link`` / ``imu_link`` FLU).  See `frames` for the axis
changes and `geodesy` for WGS-84.

Message classes are passed in as a `MessageTypes` namespace, so the same code builds rclpy
messages (`rclpy_types`) and rosbags' typestore dataclasses (`rosbags_types`).  There is one
construction path: every field is passed by keyword (rosbags dataclasses have no defaults),
floats as Python floats, fixed and unbounded float64 arrays as float64 numpy arrays (both
backends accept them), strings as ``str``.  Readers only use attribute access and
``numpy.asarray``, so they take either kind of message, including rosbags' deserialised ones.

Conventions chosen here (the README's topic table should match):

* Stamps: ``header.stamp`` from `stamps.seconds_to_stamp` (nearest ns; t < 0 refused).
* Frame ids: ``imu_link`` (Imu, MagneticField), ``gnss`` (NavSatFix: the antenna),
  ``map`` (GNSS velocity, wind, Odometry header), ``base_link`` (Odometry child),
  ``baro`` (FluidPressure), ``''`` (JointState: joints are named, not framed).
* GNSS velocity (TwistWithCovarianceStamped): ``twist.linear`` is the ENU ground velocity in
  the world frame ``map`` (as nmea_navsat_driver / robot_localization do; REP-105's "twist in
  the child frame" is a rule of nav_msgs/Odometry, which has a child frame; this message has
  none).  ``twist.angular`` is not measured: zeros with zero (= unknown) covariance.
* Covariances: all zeros means "unknown" (the message definitions).  Imu covariances are
  about the ``imu_link`` (FLU) axes: inputs are given about FRD body axes, including the
  orientation one (small-angle attitude error about body axes).  Odometry pose covariance is
  about the ``map`` (ENU) axes (input: about NED axes; order x, y, z, rotX, rotY, rotZ);
  its twist covariance is about ``base_link`` (FLU) axes, built from a NED velocity
  covariance (rotated into the body with the given attitude; attitude uncertainty is not
  propagated) and an FRD rate covariance; the velocity/rate cross blocks are zero.
* Imu without orientation: identity quaternion, ``orientation_covariance[0] = -1`` (Imu.msg).
* NavSatFix: ``position_covariance`` diag(σh², σh², σv²) in ENU m², type DIAGONAL_KNOWN;
  status STATUS_FIX or STATUS_NO_FIX (always set explicitly; a newer definition defaults to
  STATUS_UNKNOWN), service SERVICE_GPS.  Altitude is ellipsoidal (see `geodesy`).
* Non-finite inputs raise ValueError naming the argument, except where a message definition
  allows NaN: a NavSatFix without a fix may carry no position (latitude, longitude and
  altitude NaN) and no covariance (type UNKNOWN).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, NamedTuple, Sequence

import numpy as np

from msg_adapters import _checks, frames, geodesy, stamps

__all__ = [
    'MessageTypes', 'rclpy_types', 'rosbags_types',
    'message_type_name', 'message_fields', 'to_plain',
    'imu_msg', 'imu_from_msg', 'imu_orientation_from_msg', 'imu_covariances_from_msg',
    'ImuSample', 'ImuCovariances',
    'navsatfix_msg', 'navsatfix_to_ned', 'GnssFix',
    'gnss_velocity_msg', 'gnss_velocity_from_msg', 'GnssVelocity',
    'baro_msg', 'baro_from_msg', 'BaroSample',
    'magnetic_field_msg', 'magnetic_field_from_msg', 'MagSample',
    'odometry_msg', 'odometry_to_ned', 'odometry_covariances_ned',
    'OdometryState', 'OdometryCovariances',
    'wind_msg', 'wind_from_msg', 'WindSample',
    'joint_state_msg', 'joint_state_from_msg', 'JointStateSample',
    'WINCH_JOINT_NAMES', 'winch_state_msg', 'winch_state_from_msg', 'WinchState',
]


# =========================================================================== type namespaces

@dataclasses.dataclass(frozen=True)
class MessageTypes:
    """The message classes the adapters build; any backend with these shapes will do."""

    Header: Any
    Time: Any
    Imu: Any
    NavSatFix: Any
    NavSatStatus: Any
    FluidPressure: Any
    Odometry: Any
    TwistWithCovarianceStamped: Any
    Vector3Stamped: Any
    JointState: Any
    Quaternion: Any
    Vector3: Any
    Point: Any
    Pose: Any
    PoseWithCovariance: Any
    Twist: Any
    TwistWithCovariance: Any
    MagneticField: Any
    String: Any = None
    Bool: Any = None
    Clock: Any = None
    KeyValue: Any = None
    DiagnosticStatus: Any = None
    DiagnosticArray: Any = None


def rclpy_types() -> MessageTypes:
    """The rclpy (rosidl-generated) classes; imports the ROS message packages on call."""
    from builtin_interfaces.msg import Time
    from geometry_msgs.msg import (Point, Pose, PoseWithCovariance, Quaternion, Twist,
                                   TwistWithCovariance, TwistWithCovarianceStamped, Vector3,
                                   Vector3Stamped)
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import (FluidPressure, Imu, JointState, MagneticField, NavSatFix,
                                 NavSatStatus)
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Bool, Header, String
    return MessageTypes(
        String=String, Bool=Bool, Clock=Clock, KeyValue=KeyValue,
        DiagnosticStatus=DiagnosticStatus, DiagnosticArray=DiagnosticArray,
        Header=Header, Time=Time, Imu=Imu, NavSatFix=NavSatFix, NavSatStatus=NavSatStatus,
        FluidPressure=FluidPressure, Odometry=Odometry,
        TwistWithCovarianceStamped=TwistWithCovarianceStamped, Vector3Stamped=Vector3Stamped,
        JointState=JointState, Quaternion=Quaternion, Vector3=Vector3, Point=Point, Pose=Pose,
        PoseWithCovariance=PoseWithCovariance, Twist=Twist,
        TwistWithCovariance=TwistWithCovariance, MagneticField=MagneticField)


_ROSBAGS_NAMES = {
    'Header': 'std_msgs/msg/Header', 'Time': 'builtin_interfaces/msg/Time',
    'Imu': 'sensor_msgs/msg/Imu', 'NavSatFix': 'sensor_msgs/msg/NavSatFix',
    'NavSatStatus': 'sensor_msgs/msg/NavSatStatus',
    'FluidPressure': 'sensor_msgs/msg/FluidPressure', 'Odometry': 'nav_msgs/msg/Odometry',
    'TwistWithCovarianceStamped': 'geometry_msgs/msg/TwistWithCovarianceStamped',
    'Vector3Stamped': 'geometry_msgs/msg/Vector3Stamped',
    'JointState': 'sensor_msgs/msg/JointState', 'Quaternion': 'geometry_msgs/msg/Quaternion',
    'Vector3': 'geometry_msgs/msg/Vector3', 'Point': 'geometry_msgs/msg/Point',
    'Pose': 'geometry_msgs/msg/Pose', 'PoseWithCovariance': 'geometry_msgs/msg/PoseWithCovariance',
    'Twist': 'geometry_msgs/msg/Twist',
    'TwistWithCovariance': 'geometry_msgs/msg/TwistWithCovariance',
    'MagneticField': 'sensor_msgs/msg/MagneticField',
    'String': 'std_msgs/msg/String', 'Bool': 'std_msgs/msg/Bool',
    'Clock': 'rosgraph_msgs/msg/Clock', 'KeyValue': 'diagnostic_msgs/msg/KeyValue',
    'DiagnosticStatus': 'diagnostic_msgs/msg/DiagnosticStatus',
    'DiagnosticArray': 'diagnostic_msgs/msg/DiagnosticArray',
}


def rosbags_types(typestore=None) -> MessageTypes:
    """rosbags' dataclasses from `typestore` (default: a fresh ``Stores.ROS2_JAZZY`` store).

    Building the default store takes a little while; a caller that builds many messages
    should call this once and keep the result (it is immutable).
    """
    if typestore is None:
        from rosbags.typesys import Stores, get_typestore
        typestore = get_typestore(Stores.ROS2_JAZZY)
    return MessageTypes(**{field: typestore.types[name] for field, name in _ROSBAGS_NAMES.items()})


# =========================================================================== generic helpers

def message_type_name(msg_or_class) -> str:
    """``pkg/msg/Name`` of a rosbags or rclpy message (instance or class)."""
    cls = msg_or_class if isinstance(msg_or_class, type) else type(msg_or_class)
    name = getattr(cls, '__msgtype__', None)
    if isinstance(name, str):
        return name
    package = cls.__module__.split('.')[0]
    return f'{package}/msg/{cls.__name__}'


def message_fields(msg) -> tuple[str, ...]:
    """Names of a message's data fields (not its constants), for either backend."""
    getter = getattr(msg, 'get_fields_and_field_types', None)
    if getter is not None:
        return tuple(getter())
    if dataclasses.is_dataclass(msg):
        return tuple(f.name for f in dataclasses.fields(msg)
                     if not str(f.type).startswith(('ClassVar', 'typing.ClassVar')))
    raise ValueError(f'{type(msg).__name__} is not a ROS message')


def to_plain(msg):
    """A message as nested dicts / lists / Python scalars, the same for both backends.

    Arrays of numbers become lists of floats or ints; comparing ``to_plain`` outputs compares
    field values (use a NaN-aware comparison where NaN may occur).
    """
    if isinstance(msg, (str, bytes, bool, int, float)):
        return msg
    if isinstance(msg, (np.generic,)):
        return msg.item()
    if isinstance(msg, (list, tuple)):
        return [to_plain(v) for v in msg]
    if isinstance(msg, np.ndarray) or type(msg).__name__ == 'array':
        return np.asarray(msg).tolist()
    return {name: to_plain(getattr(msg, name)) for name in message_fields(msg)}


# =========================================================================== building blocks

def _vec3(name: str, value) -> np.ndarray:
    return _checks.array(name, value, shape=(3,))


def _header(types: MessageTypes, t_s: float, frame_id: str):
    sec, nanosec = stamps.seconds_to_stamp(t_s)
    if not isinstance(frame_id, str):
        raise ValueError(f'frame_id must be a str, got {frame_id!r}')
    return types.Header(stamp=types.Time(sec=sec, nanosec=nanosec), frame_id=frame_id)


def _vector3(types: MessageTypes, v) -> Any:
    return types.Vector3(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _quaternion(types: MessageTypes, q_wxyz) -> Any:
    return types.Quaternion(x=float(q_wxyz[1]), y=float(q_wxyz[2]), z=float(q_wxyz[3]),
                            w=float(q_wxyz[0]))


def _flat(cov: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(cov, dtype=np.float64).reshape(-1).copy()


def _cov_or_zeros(name: str, cov, n: int) -> np.ndarray:
    return np.zeros((n, n)) if cov is None else _checks.covariance(name, cov, n)


def _t_s(msg) -> float:
    return stamps.stamp_to_seconds(msg.header.stamp.sec, msg.header.stamp.nanosec)


def _read_vec3(v) -> np.ndarray:
    return np.array([v.x, v.y, v.z], dtype=float)


def _read_quat_wxyz(q) -> np.ndarray:
    return np.array([q.w, q.x, q.y, q.z], dtype=float)


def _read_cov(c, n: int) -> np.ndarray:
    return np.asarray(c, dtype=float).reshape(n, n).copy()


def _nonnegative(name: str, value) -> float:
    out = _checks.finite_float(name, value)
    if out < 0.0:
        raise ValueError(f'{name} must be >= 0, got {out}')
    return out


# =========================================================================== IMU

class ImuSample(NamedTuple):
    t_s: float
    angular_velocity_frd_radps: np.ndarray
    specific_force_frd_mps2: np.ndarray


class ImuCovariances(NamedTuple):
    orientation_covariance_frd_rad2: np.ndarray | None   #: None: no orientation reported
    angular_velocity_covariance_frd: np.ndarray          #: [(rad/s)^2]
    specific_force_covariance_frd: np.ndarray            #: [(m/s^2)^2]


def imu_msg(types: MessageTypes, t_s: float, angular_velocity_frd_radps, specific_force_frd_mps2,
            quat_frd_ned=None, frame_id: str = 'imu_link', *,
            angular_velocity_covariance_frd=None, specific_force_covariance_frd=None,
            orientation_covariance_frd_rad2=None):
    """sensor_msgs/Imu in ``imu_link`` (FLU), REP-145.

    Args:
        t_s: time [s].
        angular_velocity_frd_radps: body rates (p, q, r) about FRD axes [rad/s].
        specific_force_frd_mps2: accelerometer specific force along FRD [m/s^2]
            (at rest and level it is (0, 0, -g); the message then reads +g along z-up).
        quat_frd_ned: attitude (w, x, y, z) rotating FRD into NED, or None when the IMU
            reports no orientation (then ``orientation_covariance[0] = -1``).
        angular_velocity_covariance_frd, specific_force_covariance_frd,
        orientation_covariance_frd_rad2: 3x3 about FRD axes; None = unknown (zeros).
    """
    gyro = frames.frd_to_flu(_vec3('angular_velocity_frd_radps', angular_velocity_frd_radps))
    accel = frames.frd_to_flu(_vec3('specific_force_frd_mps2', specific_force_frd_mps2))
    gyro_cov = frames.covariance_frd_to_flu(
        _cov_or_zeros('angular_velocity_covariance_frd', angular_velocity_covariance_frd, 3))
    accel_cov = frames.covariance_frd_to_flu(
        _cov_or_zeros('specific_force_covariance_frd', specific_force_covariance_frd, 3))
    if quat_frd_ned is None:
        if orientation_covariance_frd_rad2 is not None:
            raise ValueError('orientation_covariance_frd_rad2 given without quat_frd_ned')
        q_enu = np.array([1.0, 0.0, 0.0, 0.0])
        orient_cov = np.zeros((3, 3))
        orient_cov[0, 0] = -1.0
    else:
        q_enu = frames.quat_frd_ned_to_flu_enu(frames.quat_normalize(quat_frd_ned, 'quat_frd_ned'))
        orient_cov = frames.covariance_frd_to_flu(
            _cov_or_zeros('orientation_covariance_frd_rad2', orientation_covariance_frd_rad2, 3))
    return types.Imu(
        header=_header(types, t_s, frame_id),
        orientation=_quaternion(types, q_enu),
        orientation_covariance=_flat(orient_cov),
        angular_velocity=_vector3(types, gyro),
        angular_velocity_covariance=_flat(gyro_cov),
        linear_acceleration=_vector3(types, accel),
        linear_acceleration_covariance=_flat(accel_cov))


def imu_from_msg(msg) -> ImuSample:
    """(t_s, angular_velocity_frd_radps, specific_force_frd_mps2) of an FLU Imu message."""
    return ImuSample(_t_s(msg), frames.flu_to_frd(_read_vec3(msg.angular_velocity)),
                     frames.flu_to_frd(_read_vec3(msg.linear_acceleration)))


def imu_orientation_from_msg(msg) -> np.ndarray | None:
    """quat_frd_ned (w, x, y, z) of an Imu message, or None if it reports no orientation."""
    if float(msg.orientation_covariance[0]) == -1.0:
        return None
    return frames.quat_flu_enu_to_frd_ned(_read_quat_wxyz(msg.orientation))


def imu_covariances_from_msg(msg) -> ImuCovariances:
    """The three Imu covariances about FRD axes (orientation None if not reported)."""
    orient = None
    if float(msg.orientation_covariance[0]) != -1.0:
        orient = frames.covariance_flu_to_frd(_read_cov(msg.orientation_covariance, 3))
    return ImuCovariances(
        orient,
        frames.covariance_flu_to_frd(_read_cov(msg.angular_velocity_covariance, 3)),
        frames.covariance_flu_to_frd(_read_cov(msg.linear_acceleration_covariance, 3)))


# =========================================================================== GNSS position

class GnssFix(NamedTuple):
    t_s: float
    position_ned_m: np.ndarray   #: NaN where the message has no position
    sigma_h_m: float             #: NaN when the covariance is unknown
    sigma_v_m: float
    fix: bool


def navsatfix_msg(types: MessageTypes, t_s: float, position_ned_m, origin: geodesy.GeoOrigin,
                  sigma_h_m, sigma_v_m, fix: bool, frame_id: str = 'gnss'):
    """sensor_msgs/NavSatFix of a local NED position about `origin`.

    Args:
        position_ned_m: antenna position (north, east, down) about `origin` [m].  With
            ``fix=False`` it may be None or non-finite: the message then carries NaN
            latitude, longitude and altitude (no position).
        sigma_h_m, sigma_v_m: 1-sigma horizontal (per axis) and vertical errors [m]; with
            ``fix=False`` they may be None / NaN (covariance type UNKNOWN, zeros).
        fix: True -> STATUS_FIX, False -> STATUS_NO_FIX; service SERVICE_GPS.
    """
    if not isinstance(fix, (bool, np.bool_)):
        raise ValueError(f'fix must be a bool, got {fix!r}')
    if not isinstance(origin, geodesy.GeoOrigin):
        raise ValueError(f'origin must be a GeoOrigin, got {type(origin).__name__}')
    fix = bool(fix)
    if fix:
        ned = _vec3('position_ned_m', position_ned_m)
        sh = _nonnegative('sigma_h_m', sigma_h_m)
        sv = _nonnegative('sigma_v_m', sigma_v_m)
    else:
        ned = (np.full(3, np.nan) if position_ned_m is None else
               _checks.array('position_ned_m', position_ned_m, shape=(3,), finite=False))
        sh = math.nan if sigma_h_m is None else float(sigma_h_m)
        sv = math.nan if sigma_v_m is None else float(sigma_v_m)
        for name, s in (('sigma_h_m', sh), ('sigma_v_m', sv)):
            if s < 0.0:
                raise ValueError(f'{name} must be >= 0, got {s}')
    if np.all(np.isfinite(ned)):
        lat, lon, alt = geodesy.ned_to_geodetic(ned, origin)
    else:
        lat = lon = alt = math.nan
    cov_type_known = math.isfinite(sh) and math.isfinite(sv)
    cov = np.diag([sh * sh, sh * sh, sv * sv]) if cov_type_known else np.zeros((3, 3))
    cov_type = (types.NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN if cov_type_known
                else types.NavSatFix.COVARIANCE_TYPE_UNKNOWN)
    status = types.NavSatStatus(
        status=int(types.NavSatStatus.STATUS_FIX if fix else types.NavSatStatus.STATUS_NO_FIX),
        service=int(types.NavSatStatus.SERVICE_GPS))
    return types.NavSatFix(
        header=_header(types, t_s, frame_id), status=status,
        latitude=float(lat), longitude=float(lon), altitude=float(alt),
        position_covariance=_flat(cov), position_covariance_type=int(cov_type))


def navsatfix_to_ned(msg, origin: geodesy.GeoOrigin) -> GnssFix:
    """(t_s, position_ned_m, sigma_h_m, sigma_v_m, fix) of a NavSatFix about `origin`.

    ``fix`` is True for STATUS_FIX and better (SBAS, GBAS).  Without latitude/longitude the
    position is NaN.  With a NaN altitude only (a 2-D fix) north/east are computed at the
    origin's height and down is NaN (north/east then err by ~height x distance / R_earth).
    Sigmas are NaN for COVARIANCE_TYPE_UNKNOWN; otherwise sigma_h is the RMS of the east
    and north standard deviations and sigma_v that of up.
    """
    if not isinstance(origin, geodesy.GeoOrigin):
        raise ValueError(f'origin must be a GeoOrigin, got {type(origin).__name__}')
    lat, lon, alt = float(msg.latitude), float(msg.longitude), float(msg.altitude)
    if not (math.isfinite(lat) and math.isfinite(lon)):
        ned = np.full(3, np.nan)
    elif not math.isfinite(alt):
        ned = geodesy.geodetic_to_ned(lat, lon, origin.altitude_m, origin)
        ned[2] = np.nan
    else:
        ned = geodesy.geodetic_to_ned(lat, lon, alt, origin)
    cov = _read_cov(msg.position_covariance, 3)
    if int(msg.position_covariance_type) == int(type(msg).COVARIANCE_TYPE_UNKNOWN):
        sh = sv = math.nan
    else:
        sh = math.sqrt(max(0.5 * (cov[0, 0] + cov[1, 1]), 0.0))
        sv = math.sqrt(max(cov[2, 2], 0.0))
    fix = int(msg.status.status) >= int(type(msg.status).STATUS_FIX)
    return GnssFix(_t_s(msg), ned, sh, sv, fix)


# =========================================================================== GNSS velocity

class GnssVelocity(NamedTuple):
    t_s: float
    velocity_ned_mps: np.ndarray
    sigma_h_mps: float   #: 0 = unknown (covariance zeros)
    sigma_v_mps: float


def gnss_velocity_msg(types: MessageTypes, t_s: float, velocity_ned_mps, sigma_h_mps=0.0,
                      sigma_v_mps=0.0, frame_id: str = 'map'):
    """geometry_msgs/TwistWithCovarianceStamped: GNSS ground velocity, linear in ENU.

    ``header.frame_id`` is the ENU world frame (default ``map``); the message has no child
    frame.  Covariance (6x6, x y z rotX rotY rotZ): linear diag(σh², σh², σv²) [(m/s)²],
    angular block zero (not measured; twist.angular is zero).  Sigmas 0 = unknown.
    """
    v = frames.ned_to_enu(_vec3('velocity_ned_mps', velocity_ned_mps))
    sh = _nonnegative('sigma_h_mps', sigma_h_mps)
    sv = _nonnegative('sigma_v_mps', sigma_v_mps)
    cov = np.zeros((6, 6))
    cov[0, 0] = cov[1, 1] = sh * sh
    cov[2, 2] = sv * sv
    twist = types.Twist(linear=_vector3(types, v), angular=_vector3(types, np.zeros(3)))
    return types.TwistWithCovarianceStamped(
        header=_header(types, t_s, frame_id),
        twist=types.TwistWithCovariance(twist=twist, covariance=_flat(cov)))


def gnss_velocity_from_msg(msg) -> GnssVelocity:
    """(t_s, velocity_ned_mps, sigma_h_mps, sigma_v_mps) of a GNSS velocity message."""
    cov = _read_cov(msg.twist.covariance, 6)
    return GnssVelocity(_t_s(msg), frames.enu_to_ned(_read_vec3(msg.twist.twist.linear)),
                        math.sqrt(max(0.5 * (cov[0, 0] + cov[1, 1]), 0.0)),
                        math.sqrt(max(cov[2, 2], 0.0)))


# =========================================================================== barometer

class BaroSample(NamedTuple):
    t_s: float
    pressure_pa: float
    variance_pa2: float


def baro_msg(types: MessageTypes, t_s: float, pressure_pa: float, variance_pa2: float = 0.0,
             frame_id: str = 'baro'):
    """sensor_msgs/FluidPressure: absolute static pressure [Pa], variance [Pa²] (0 = unknown)."""
    p = _nonnegative('pressure_pa', pressure_pa)
    var = _nonnegative('variance_pa2', variance_pa2)
    return types.FluidPressure(header=_header(types, t_s, frame_id), fluid_pressure=p,
                               variance=var)


def baro_from_msg(msg) -> BaroSample:
    """(t_s, pressure_pa, variance_pa2) of a FluidPressure message."""
    return BaroSample(_t_s(msg), float(msg.fluid_pressure), float(msg.variance))


# =========================================================================== magnetometer

class MagSample(NamedTuple):
    t_s: float
    magnetic_field_frd_t: np.ndarray
    covariance_frd_t2: np.ndarray


def magnetic_field_msg(types: MessageTypes, t_s: float, magnetic_field_frd_t,
                       covariance_frd_t2=None, frame_id: str = 'imu_link'):
    """sensor_msgs/MagneticField in FLU [T] from a field along FRD axes [T]."""
    b = frames.frd_to_flu(_vec3('magnetic_field_frd_t', magnetic_field_frd_t))
    cov = frames.covariance_frd_to_flu(_cov_or_zeros('covariance_frd_t2', covariance_frd_t2, 3))
    return types.MagneticField(header=_header(types, t_s, frame_id),
                               magnetic_field=_vector3(types, b),
                               magnetic_field_covariance=_flat(cov))


def magnetic_field_from_msg(msg) -> MagSample:
    """(t_s, magnetic_field_frd_t, covariance_frd_t2) of an FLU MagneticField message."""
    return MagSample(_t_s(msg), frames.flu_to_frd(_read_vec3(msg.magnetic_field)),
                     frames.covariance_flu_to_frd(_read_cov(msg.magnetic_field_covariance, 3)))


# =========================================================================== odometry

class OdometryState(NamedTuple):
    t_s: float
    position_ned_m: np.ndarray
    velocity_ned_mps: np.ndarray
    quat_frd_ned: np.ndarray
    rates_frd_radps: np.ndarray


class OdometryCovariances(NamedTuple):
    pose_covariance_ned: np.ndarray       #: 6x6 about NED axes (x y z rotX rotY rotZ)
    velocity_covariance_ned: np.ndarray   #: 3x3 [(m/s)^2]
    rates_covariance_frd: np.ndarray      #: 3x3 [(rad/s)^2]


def _flu_from_ned(quat_frd_ned: np.ndarray) -> np.ndarray:
    """Matrix taking NED world vectors into the FLU body: T_frd2flu @ R_ned_frd^T."""
    return frames.T_FRD2FLU @ frames.quat_to_matrix(quat_frd_ned).T


def odometry_msg(types: MessageTypes, t_s: float, position_ned_m, velocity_ned_mps, quat_frd_ned,
                 rates_frd_radps, *, pose_covariance_ned=None, velocity_covariance_ned=None,
                 rates_covariance_frd=None, frame_id: str = 'map',
                 child_frame_id: str = 'base_link'):
    """nav_msgs/Odometry: pose of the child in ``frame_id`` (ENU), twist in the child (FLU).

    Args:
        position_ned_m: body position (north, east, down) about the origin [m].
        velocity_ned_mps: inertial velocity in NED [m/s]; the message carries it rotated
            into the body (FLU), as REP-105 / Odometry.msg require.
        quat_frd_ned: attitude (w, x, y, z), FRD -> NED.
        rates_frd_radps: body rates about FRD axes [rad/s].
        pose_covariance_ned: 6x6 about NED axes (x, y, z, rotX, rotY, rotZ); None = unknown.
        velocity_covariance_ned, rates_covariance_frd: 3x3; None = unknown.
    """
    pos = frames.ned_to_enu(_vec3('position_ned_m', position_ned_m))
    vel_ned = _vec3('velocity_ned_mps', velocity_ned_mps)
    q = frames.quat_normalize(quat_frd_ned, 'quat_frd_ned')
    rates = frames.frd_to_flu(_vec3('rates_frd_radps', rates_frd_radps))
    a = _flu_from_ned(q)
    pose_cov = frames.covariance_ned_to_enu(
        _cov_or_zeros('pose_covariance_ned', pose_covariance_ned, 6))
    twist_cov = np.zeros((6, 6))
    twist_cov[:3, :3] = a @ _cov_or_zeros('velocity_covariance_ned', velocity_covariance_ned,
                                          3) @ a.T
    twist_cov[3:, 3:] = frames.covariance_frd_to_flu(
        _cov_or_zeros('rates_covariance_frd', rates_covariance_frd, 3))
    if not isinstance(child_frame_id, str):
        raise ValueError(f'child_frame_id must be a str, got {child_frame_id!r}')
    pose = types.Pose(position=types.Point(x=float(pos[0]), y=float(pos[1]), z=float(pos[2])),
                      orientation=_quaternion(types, frames.quat_frd_ned_to_flu_enu(q)))
    twist = types.Twist(linear=_vector3(types, a @ vel_ned), angular=_vector3(types, rates))
    return types.Odometry(
        header=_header(types, t_s, frame_id), child_frame_id=child_frame_id,
        pose=types.PoseWithCovariance(pose=pose, covariance=_flat(pose_cov)),
        twist=types.TwistWithCovariance(twist=twist, covariance=_flat(twist_cov)))


def odometry_to_ned(msg) -> OdometryState:
    """(t_s, position_ned_m, velocity_ned_mps, quat_frd_ned, rates_frd_radps) of an Odometry."""
    q_frd_ned = frames.quat_flu_enu_to_frd_ned(_read_quat_wxyz(msg.pose.pose.orientation))
    v_flu = _read_vec3(msg.twist.twist.linear)
    return OdometryState(
        _t_s(msg), frames.enu_to_ned(_read_vec3(msg.pose.pose.position)),
        _flu_from_ned(q_frd_ned).T @ v_flu, q_frd_ned,
        frames.flu_to_frd(_read_vec3(msg.twist.twist.angular)))


def odometry_covariances_ned(msg) -> OdometryCovariances:
    """Covariances of an Odometry in the GNC conventions (inverse of `odometry_msg`'s).

    The twist's linear/angular cross blocks are ignored.
    """
    q_frd_ned = frames.quat_flu_enu_to_frd_ned(_read_quat_wxyz(msg.pose.pose.orientation))
    a = _flu_from_ned(q_frd_ned)
    twist_cov = _read_cov(msg.twist.covariance, 6)
    return OdometryCovariances(
        frames.covariance_enu_to_ned(_read_cov(msg.pose.covariance, 6)),
        a.T @ twist_cov[:3, :3] @ a,
        frames.covariance_flu_to_frd(twist_cov[3:, 3:]))


# =========================================================================== wind

class WindSample(NamedTuple):
    t_s: float
    wind_ned_mps: np.ndarray


def wind_msg(types: MessageTypes, t_s: float, wind_ned_mps, frame_id: str = 'map'):
    """geometry_msgs/Vector3Stamped: the wind velocity (air motion over ground) in ENU [m/s]."""
    w = frames.ned_to_enu(_vec3('wind_ned_mps', wind_ned_mps))
    return types.Vector3Stamped(header=_header(types, t_s, frame_id), vector=_vector3(types, w))


def wind_from_msg(msg) -> WindSample:
    """(t_s, wind_ned_mps) of a wind Vector3Stamped in ENU."""
    return WindSample(_t_s(msg), frames.enu_to_ned(_read_vec3(msg.vector)))


# =========================================================================== joint states

class JointStateSample(NamedTuple):
    t_s: float
    names: tuple[str, ...]
    positions: np.ndarray
    velocities: np.ndarray
    efforts: np.ndarray


def _joint_values(name: str, values, n: int, finite: bool = True) -> np.ndarray:
    out = _checks.array(name, [] if values is None else values, finite=finite)
    if out.ndim != 1 or out.size not in (0, n):
        raise ValueError(f'{name} must be empty or have one value per name ({n}), '
                         f'got shape {out.shape}')
    return np.ascontiguousarray(out, dtype=np.float64).copy()


def joint_state_msg(types: MessageTypes, t_s: float, names: Sequence[str], positions,
                    velocities=None, efforts=None, frame_id: str = '', *, finite: bool = True):
    """sensor_msgs/JointState; each of positions/velocities/efforts is empty or one per name.

    ``finite=False`` lets NaN through (a record whose field may be "none", or a faulty
    command the receiver must see and refuse).

    Caveat (rmw_fastrtps, Jazzy): rclpy's serialised form of an *empty* float64[] carries 4
    trailing bytes that rosbags (which tolerates 3) rejects when reading a bag, so a message
    with two empty fields recorded via rclpy cannot be read back by rosbags.  Fill every field
    for topics that are recorded (`winch_state_msg` does).
    """
    if isinstance(names, str) or not all(isinstance(n, str) for n in names):
        raise ValueError(f'names must be a sequence of str, got {names!r}')
    names = list(names)
    if len(set(names)) != len(names):
        raise ValueError(f'names must be unique, got {names!r}')
    n = len(names)
    return types.JointState(
        header=_header(types, t_s, frame_id), name=names,
        position=_joint_values('positions', positions, n, finite),
        velocity=_joint_values('velocities', velocities, n, finite),
        effort=_joint_values('efforts', efforts, n, finite))


def joint_state_from_msg(msg) -> JointStateSample:
    """(t_s, names, positions, velocities, efforts) of a JointState."""
    return JointStateSample(_t_s(msg), tuple(str(n) for n in msg.name),
                            np.asarray(msg.position, dtype=float).copy(),
                            np.asarray(msg.velocity, dtype=float).copy(),
                            np.asarray(msg.effort, dtype=float).copy())


#: Joint names of the two winch lines, in the (left, right) order of the array arguments.
WINCH_JOINT_NAMES = ('left_line', 'right_line')


class WinchState(NamedTuple):
    t_s: float
    position_m: np.ndarray     #: (left, right) line position [m]
    velocity_mps: np.ndarray   #: (left, right) [m/s]
    tension_n: np.ndarray      #: (left, right) line tension [N] (JointState effort)


def winch_state_msg(types: MessageTypes, t_s: float, position_m, velocity_mps, tension_n):
    """JointState of the two winch lines (`WINCH_JOINT_NAMES`): position [m], velocity [m/s],
    effort = tension [N]; each argument is (left, right)."""
    return joint_state_msg(types, t_s, WINCH_JOINT_NAMES,
                           _checks.array('position_m', position_m, shape=(2,)),
                           _checks.array('velocity_mps', velocity_mps, shape=(2,)),
                           _checks.array('tension_n', tension_n, shape=(2,)))


def winch_state_from_msg(msg) -> WinchState:
    """(t_s, position_m, velocity_mps, tension_n) as (left, right) from a JointState.

    Joints are looked up by name, so their order in the message does not matter; a missing
    line or a missing field (empty array) raises ValueError.
    """
    s = joint_state_from_msg(msg)
    try:
        idx = [s.names.index(n) for n in WINCH_JOINT_NAMES]
    except ValueError:
        raise ValueError(f'JointState must name {WINCH_JOINT_NAMES}, got {s.names}') from None
    out = []
    for field, values in (('position', s.positions), ('velocity', s.velocities),
                          ('effort', s.efforts)):
        if values.size != len(s.names):
            raise ValueError(f'JointState {field} must have one value per name')
        out.append(values[idx])
    return WinchState(s.t_s, *out)
