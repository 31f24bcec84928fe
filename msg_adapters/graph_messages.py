"""Messages of the node graph beyond the sensor set: GNC links, ground link, handshake.

Standard messages only; where no standard type fits a record, a ``sensor_msgs/JointState``
carries it as named values (``name[i]`` -> ``position[i]``, velocity and effort zeros), so
every value keeps full float64 precision and a header stamp, and ``ros2 topic echo``
shows the names.  The names of each record are fixed here and in the README's topic table.

Frames: NED / FRD in the GNC code, ENU / FLU on the wire (REP-103): a turn-rate demand
(+ clockwise from above, NED) travels as a yaw rate about up (+ counter-clockwise), a
heading (clockwise from north) as an ENU yaw (counter-clockwise from east), points as
(east, north).

Every reader checks what it reads and raises ValueError saying what is wrong; the nodes
report that on ``/diagnostics`` and keep their previous data.
"""

from __future__ import annotations

import json
import math
from typing import Mapping, NamedTuple, Sequence

import numpy as np

from airdrop_gnc.control.ground_command import GROUND_KINDS, GroundCommand
from airdrop_gnc.guidance.command import PHASES, GuidanceCommand
from airdrop_gnc.guidance.mission import Mission
from airdrop_gnc.navigation.estimate import NavEstimate, WindEstimate
from airdrop_gnc.graph.lockstep import Tick
from msg_adapters import frames, messages, stamps
from msg_adapters.messages import MessageTypes

__all__ = [
    'named_values_msg', 'named_values_from_msg',
    'GUIDANCE_NAMES', 'guidance_command_msg', 'guidance_command_from_msg',
    'MISSION_NAMES', 'mission_msg', 'mission_from_msg',
    'LINE_NAMES', 'line_setpoint_msg', 'line_setpoint_from_msg',
    'MOTOR_NAMES', 'motor_command_msg', 'motor_command_from_msg',
    'AIR_DATA_NAMES', 'air_data_msg', 'wind_estimate_from_msgs',
    'nav_estimate_from_odometry', 'NavSensorSample', 'GnssPair', 'gnss_sample_from_msgs',
    'mag_sample_from_msg', 'imu_sample_from_msg', 'baro_sample_from_msg',
    'ground_command_to_json', 'ground_command_from_json', 'operator_request_from_json',
    'string_msg', 'bool_msg', 'clock_msg', 'clock_from_msg',
    'diagnostic_status', 'diagnostic_array_msg', 'diagnostic_level', 'DIAGNOSTIC_LEVELS',
    'lockstep_tick_msg', 'lockstep_tick_from_msg', 'lockstep_ack_msg', 'lockstep_ack_from_msg',
]

DIAGNOSTIC_LEVELS = {'ok': 0, 'warn': 1, 'error': 2, 'stale': 3}


# =========================================================================== named values

def named_values_msg(types: MessageTypes, t_s: float, names: Sequence[str], values,
                     frame_id: str = ''):
    """JointState carrying ``values`` under ``names`` (position field)."""
    v = np.asarray(values, dtype=float).reshape(-1)
    if v.size != len(names):
        raise ValueError(f'{len(names)} names but {v.size} values')
    zeros = np.zeros(v.size)
    return messages.joint_state_msg(types, t_s, names, v, zeros, zeros, frame_id, finite=False)


def named_values_from_msg(msg, names: Sequence[str], *, finite: bool = True) -> tuple[float, dict]:
    """(t_s, {name: value}) for ``names`` from a named-values JointState.

    Raises ValueError naming a missing name or a non-finite value (when ``finite``).
    """
    s = messages.joint_state_from_msg(msg)
    if s.positions.size != len(s.names):
        raise ValueError(f'JointState needs one position per name, got {s.positions.size} '
                         f'for {len(s.names)} names')
    out = {}
    for n in names:
        if n not in s.names:
            raise ValueError(f'JointState has no {n!r} (names: {list(s.names)})')
        value = float(s.positions[s.names.index(n)])
        if finite and not math.isfinite(value):
            raise ValueError(f'{n} is not finite: {value}')
        out[n] = value
    return s.t_s, out


# =========================================================================== guidance

GUIDANCE_NAMES = ('turn_rate_demand_enu', 'symmetric_brake', 'heading_demand_enu',
                  'release_cluster', 'phase_index')


def guidance_command_msg(types: MessageTypes, cmd: GuidanceCommand):
    """/guidance/command from a GuidanceCommand (NED turn rate -> ENU yaw rate)."""
    heading = (math.nan if cmd.heading_demand_rad is None
               else float(frames.heading_ned_to_yaw_enu(cmd.heading_demand_rad)))
    return named_values_msg(types, cmd.t_s, GUIDANCE_NAMES, [
        -float(cmd.turn_rate_demand_radps), float(cmd.brake_sym), heading,
        1.0 if cmd.release_cluster else 0.0, float(PHASES.index(cmd.phase))])


def guidance_command_from_msg(msg) -> GuidanceCommand:
    t_s, v = named_values_from_msg(msg, GUIDANCE_NAMES, finite=False)
    for n in ('turn_rate_demand_enu', 'symmetric_brake', 'phase_index', 'release_cluster'):
        if not math.isfinite(v[n]):
            raise ValueError(f'guidance command {n} is not finite: {v[n]}')
    index = v['phase_index']
    if index != int(index) or not 0 <= int(index) < len(PHASES):
        raise ValueError(f'guidance command phase_index {index} is not one of 0..{len(PHASES) - 1}')
    yaw = v['heading_demand_enu']
    heading = None if not math.isfinite(yaw) else float(frames.yaw_enu_to_heading_ned(yaw))
    return GuidanceCommand(t_s=t_s, phase=PHASES[int(index)],
                           turn_rate_demand_radps=-v['turn_rate_demand_enu'],
                           brake_sym=v['symmetric_brake'], heading_demand_rad=heading,
                           release_cluster=v['release_cluster'] != 0.0)


# =========================================================================== mission

MISSION_NAMES = ('target_east', 'target_north', 'loiter_east', 'loiter_north', 'loiter_radius',
                 'final_approach_length', 'flare_height', 'expected_glide_ratio')


def mission_msg(types: MessageTypes, t_s: float, mission: Mission):
    m = mission
    return named_values_msg(types, t_s, MISSION_NAMES, [
        m.target_ne_m[1], m.target_ne_m[0], m.loiter_ne_m[1], m.loiter_ne_m[0],
        m.loiter_radius_m, m.final_approach_length_m, m.flare_height_m,
        m.expected_glide_ratio], frame_id='map')


def mission_from_msg(msg, base: Mission) -> Mission:
    """``base`` with the numeric fields of the message (modes are not on the wire)."""
    from airdrop_sim.params_io import ParameterError, validate
    import dataclasses
    _, v = named_values_from_msg(msg, MISSION_NAMES)
    mission = dataclasses.replace(
        base, target_ne_m=(v['target_north'], v['target_east']),
        loiter_ne_m=(v['loiter_north'], v['loiter_east']), loiter_radius_m=v['loiter_radius'],
        final_approach_length_m=v['final_approach_length'], flare_height_m=v['flare_height'],
        expected_glide_ratio=v['expected_glide_ratio'])
    try:
        validate(mission)
    except ParameterError as err:
        raise ValueError(f'mission {err}') from None
    return mission


# =========================================================================== lines and motors

LINE_NAMES = ('left_line', 'right_line')
MOTOR_NAMES = ('left_motor', 'right_motor')


def line_setpoint_msg(types: MessageTypes, t_s: float, setpoints_m):
    return named_values_msg(types, t_s, LINE_NAMES, setpoints_m)


def line_setpoint_from_msg(msg) -> tuple[float, tuple[float, float]]:
    """(t_s, (left, right)) line-pull setpoints [m]; NaN is passed on (the drive box
    holds its last setpoint and reports it)."""
    t_s, v = named_values_from_msg(msg, LINE_NAMES, finite=False)
    return t_s, (v['left_line'], v['right_line'])


def motor_command_msg(types: MessageTypes, t_s: float, commands):
    c = np.asarray(commands, dtype=float)
    zeros = np.zeros(2)
    return messages.joint_state_msg(types, t_s, MOTOR_NAMES, zeros, zeros, c, finite=False)


def motor_command_from_msg(msg) -> tuple[float, np.ndarray]:
    """(t_s, (left, right) drive fractions); NaN is passed on (the winch coasts and
    reports it)."""
    s = messages.joint_state_from_msg(msg)
    try:
        idx = [s.names.index(n) for n in MOTOR_NAMES]
    except ValueError:
        raise ValueError(f'motor command must name {MOTOR_NAMES}, got {s.names}') from None
    if s.efforts.size != len(s.names):
        raise ValueError('motor command needs one effort per name')
    return s.t_s, s.efforts[idx]


# =========================================================================== navigation

AIR_DATA_NAMES = ('airspeed', 'converged', 'wind_north_var', 'wind_east_var',
                  'wind_north_east_cov', 'airspeed_var')


def air_data_msg(types: MessageTypes, wind: WindEstimate):
    c = np.asarray(wind.covariance, dtype=float)
    return named_values_msg(types, wind.t_s, AIR_DATA_NAMES, [
        wind.airspeed_mps, 1.0 if wind.converged else 0.0, c[0, 0], c[1, 1], c[0, 1], c[2, 2]])


def wind_estimate_from_msgs(wind_vector_msg, air_data) -> WindEstimate:
    """A WindEstimate from /nav/wind and the /nav/air_data of the same stamp."""
    w = messages.wind_from_msg(wind_vector_msg)
    t_s, v = named_values_from_msg(air_data, AIR_DATA_NAMES)
    if abs(t_s - w.t_s) > 1e-6:
        raise ValueError(f'wind ({w.t_s:.3f} s) and air data ({t_s:.3f} s) stamps differ')
    cov = np.array([[v['wind_north_var'], v['wind_north_east_cov'], 0.0],
                    [v['wind_north_east_cov'], v['wind_east_var'], 0.0],
                    [0.0, 0.0, v['airspeed_var']]])
    wind = np.array([w.wind_ned_mps[0], w.wind_ned_mps[1], 0.0])
    return WindEstimate(t_s=w.t_s, wind_ned_mps=wind, airspeed_mps=v['airspeed'],
                        covariance=cov, converged=v['converged'] != 0.0)


def nav_estimate_from_odometry(msg) -> NavEstimate:
    """A NavEstimate from /nav/odom (covariance: position, velocity, attitude blocks;
    the position/velocity cross terms are not on the wire and read as zero)."""
    s = messages.odometry_to_ned(msg)
    for name in ('position_ned_m', 'velocity_ned_mps', 'quat_frd_ned', 'rates_frd_radps'):
        if not np.all(np.isfinite(getattr(s, name))):
            raise ValueError(f'navigation odometry {name} is not finite')
    c = messages.odometry_covariances_ned(msg)
    cov = np.zeros((9, 9))
    cov[0:3, 0:3] = c.pose_covariance_ned[0:3, 0:3]
    cov[3:6, 3:6] = c.velocity_covariance_ned
    cov[6:9, 6:9] = c.pose_covariance_ned[3:6, 3:6]
    cov[0:3, 6:9] = c.pose_covariance_ned[0:3, 3:6]
    cov[6:9, 0:3] = c.pose_covariance_ned[3:6, 0:3]
    q = s.quat_frd_ned
    heading = math.atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] ** 2 + q[3] ** 2))
    return NavEstimate(t_s=s.t_s, position_ned_m=s.position_ned_m,
                       velocity_ned_mps=s.velocity_ned_mps, quat_frd_to_ned=q,
                       rates_frd_radps=s.rates_frd_radps, heading_rad=heading, covariance=cov)


class NavSensorSample(NamedTuple):
    """IMU / baro / magnetometer sample in the names the navigation filter reads."""

    t_s: float
    angular_velocity_frd_radps: np.ndarray | None = None
    specific_force_frd_mps2: np.ndarray | None = None
    pressure_pa: float | None = None
    temperature_k: float | None = None
    field_frd_t: np.ndarray | None = None


def imu_sample_from_msg(msg) -> NavSensorSample:
    s = messages.imu_from_msg(msg)
    return NavSensorSample(s.t_s, angular_velocity_frd_radps=s.angular_velocity_frd_radps,
                           specific_force_frd_mps2=s.specific_force_frd_mps2)


def baro_sample_from_msg(msg) -> NavSensorSample:
    s = messages.baro_from_msg(msg)
    return NavSensorSample(s.t_s, pressure_pa=s.pressure_pa, temperature_k=math.nan)


def mag_sample_from_msg(msg) -> NavSensorSample:
    s = messages.magnetic_field_from_msg(msg)
    return NavSensorSample(s.t_s, field_frd_t=s.magnetic_field_frd_t)


class GnssPair(NamedTuple):
    """A GNSS solution from its fix and velocity messages (same epoch)."""

    t_s: float
    position_ned_m: np.ndarray
    velocity_ned_mps: np.ndarray
    position_sigma_m: tuple[float, float]
    velocity_sigma_mps: tuple[float, float]
    fix: bool


def gnss_sample_from_msgs(fix_msg, vel_msg, origin) -> GnssPair:
    """Pair /sensors/gnss/fix and /sensors/gnss/vel of one epoch into one solution."""
    f = messages.navsatfix_to_ned(fix_msg, origin)
    v = messages.gnss_velocity_from_msg(vel_msg)
    if abs(f.t_s - v.t_s) > 1e-6:
        raise ValueError(f'GNSS fix ({f.t_s:.3f} s) and velocity ({v.t_s:.3f} s) epochs differ')
    sigma = ((f.sigma_h_m, f.sigma_v_m) if f.fix else (math.inf, math.inf))
    return GnssPair(f.t_s, f.position_ned_m,
                    v.velocity_ned_mps if f.fix else np.full(3, np.nan), sigma,
                    (v.sigma_h_mps, v.sigma_v_mps), f.fix)


# =========================================================================== ground link

def _finite_number(kind: str, name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f'{kind}: {name} must be a finite number, got {value!r}')
    return float(value)


def ground_command_to_json(cmd: GroundCommand) -> str:
    """The uplink text of a ground command; targets travel as (east, north)."""
    d = {'kind': cmd.kind, 'seq': cmd.seq, 'sent_s': cmd.sent_s}
    if cmd.target_ne_m is not None:
        d['target_enu_m'] = [cmd.target_ne_m[1], cmd.target_ne_m[0]]
    if cmd.turn_rate_radps is not None:
        d['turn_rate_enu_radps'] = -cmd.turn_rate_radps
    if cmd.duration_s is not None:
        d['duration_s'] = cmd.duration_s
    return json.dumps(d)


def _fields(kind: str, d: Mapping) -> dict:
    out = {}
    if 'target_enu_m' in d:
        t = d['target_enu_m']
        if not isinstance(t, (list, tuple)) or len(t) != 2:
            raise ValueError(f'{kind}: target_enu_m must be [east, north], got {t!r}')
        east, north = (_finite_number(kind, 'target_enu_m', x) for x in t)
        out['target_ne_m'] = (north, east)
    if 'turn_rate_enu_radps' in d:
        out['turn_rate_radps'] = -_finite_number(kind, 'turn_rate_enu_radps',
                                                 d['turn_rate_enu_radps'])
    if 'duration_s' in d:
        out['duration_s'] = _finite_number(kind, 'duration_s', d['duration_s'])
    return out


def _parse(text) -> dict:
    if not isinstance(text, str):
        raise ValueError(f'ground command must be JSON text, got {type(text).__name__}')
    try:
        d = json.loads(text)
    except json.JSONDecodeError as err:
        raise ValueError(f'ground command is not valid JSON: {err}') from None
    if not isinstance(d, dict):
        raise ValueError(f'ground command must be a JSON object, got {text!r}')
    if d.get('kind') not in GROUND_KINDS:
        raise ValueError(f'ground command kind must be one of {GROUND_KINDS}, got {d.get("kind")!r}')
    return d


def ground_command_from_json(text) -> GroundCommand:
    """Parse an uplink text (the master then validates the command itself)."""
    d = _parse(text)
    kind = d['kind']
    unknown = set(d) - {'kind', 'seq', 'sent_s', 'target_enu_m', 'turn_rate_enu_radps',
                        'duration_s'}
    if unknown:
        raise ValueError(f'{kind}: unknown field(s) {sorted(unknown)}')
    seq = d.get('seq')
    if isinstance(seq, bool) or not isinstance(seq, int):
        raise ValueError(f'{kind}: seq must be an integer, got {seq!r}')
    sent = _finite_number(kind, 'sent_s', d.get('sent_s'))
    return GroundCommand(kind=kind, sent_s=sent, seq=seq, **_fields(kind, d))


def operator_request_from_json(text) -> tuple[str, dict]:
    """(kind, fields in GNC conventions) of an operator's request to the ground station."""
    d = _parse(text)
    kind = d['kind']
    unknown = set(d) - {'kind', 'target_enu_m', 'turn_rate_enu_radps', 'duration_s',
                        'request_id'}
    if unknown:
        raise ValueError(f'{kind}: unknown field(s) {sorted(unknown)}')
    _request_id(kind, d)
    return kind, _fields(kind, d)


def operator_request_id(text) -> str:
    """The sender's ``request_id`` of an operator request ('' when it has none); a sender
    that repeats a request until it is confirmed gives every copy the same id."""
    d = _parse(text)
    return _request_id(d['kind'], d)


def _request_id(kind: str, d: Mapping) -> str:
    rid = d.get('request_id', '')
    if not isinstance(rid, str) or len(rid) > 64 or ('request_id' in d and not rid):
        raise ValueError(f'{kind}: request_id must be a non-empty string of at most 64 '
                         f'characters, got {rid!r}')
    return rid


# =========================================================================== small ones

def string_msg(types: MessageTypes, text: str):
    return types.String(data=str(text))


def bool_msg(types: MessageTypes, value: bool):
    return types.Bool(data=bool(value))


def clock_msg(types: MessageTypes, t_s: float):
    sec, nanosec = stamps.seconds_to_stamp(t_s)
    return types.Clock(clock=types.Time(sec=sec, nanosec=nanosec))


def clock_from_msg(msg) -> float:
    return stamps.stamp_to_seconds(msg.clock.sec, msg.clock.nanosec)


def diagnostic_status(types: MessageTypes, level: str, name: str, message: str,
                      values: Mapping[str, object] = (), hardware_id: str = ''):
    """One DiagnosticStatus; ``level`` is 'ok', 'warn', 'error' or 'stale'."""
    if level not in DIAGNOSTIC_LEVELS:
        raise ValueError(f'level must be one of {tuple(DIAGNOSTIC_LEVELS)}, got {level!r}')
    kvs = [types.KeyValue(key=str(k), value=str(v)) for k, v in dict(values).items()]
    code = DIAGNOSTIC_LEVELS[level]
    # rclpy's byte fields are bytes of length 1, rosbags' are ints
    rclpy_backend = hasattr(types.DiagnosticStatus, 'get_fields_and_field_types')
    return types.DiagnosticStatus(level=code.to_bytes(1, 'little') if rclpy_backend else code,
                                  name=name, message=message, hardware_id=hardware_id,
                                  values=kvs)


def diagnostic_array_msg(types: MessageTypes, t_s: float, statuses: Sequence):
    return types.DiagnosticArray(header=messages._header(types, t_s, ''), status=list(statuses))


def diagnostic_level(status) -> str:
    """'ok', 'warn', 'error' or 'stale' of a DiagnosticStatus of either backend."""
    raw = status.level
    code = raw[0] if isinstance(raw, (bytes, bytearray)) else int(raw)
    for name, value in DIAGNOSTIC_LEVELS.items():
        if value == code:
            return name
    raise ValueError(f'unknown diagnostic level {code}')


def _counts_text(counts: Mapping[str, int]) -> str:
    # one string, not a KeyValue per topic: building and parsing nested messages is what
    # costs in rclpy, and this message goes to every node on every tick
    return ';'.join(f'{k}={int(v)}' for k, v in sorted(counts.items()))


def _counts_from_text(text: str) -> dict:
    out = {}
    for item in filter(None, text.split(';')):
        topic, _, n = item.rpartition('=')
        out[topic] = int(n)
    return out


def lockstep_tick_msg(types: MessageTypes, tick: Tick):
    """/lockstep/tick: values step, t_s (exact repr) and counts ('topic=n;...')."""
    values = {'step': tick.step, 't_s': repr(float(tick.t_s)), 'counts': _counts_text(tick.counts)}
    return diagnostic_array_msg(types, tick.t_s, [diagnostic_status(types, 'ok', 'lockstep',
                                                                    'tick', values)])


def _kv(msg) -> dict:
    if len(msg.status) != 1:
        raise ValueError(f'lockstep message needs one status, got {len(msg.status)}')
    return {kv.key: kv.value for kv in msg.status[0].values}


def lockstep_tick_from_msg(msg) -> Tick:
    kv = _kv(msg)
    try:
        return Tick(step=int(kv['step']), t_s=float(kv['t_s']),
                    counts=_counts_from_text(kv['counts']))
    except (KeyError, ValueError) as err:
        raise ValueError(f'malformed lockstep tick: {err}') from None


def lockstep_ack_msg(types: MessageTypes, node: str, step: int, t_s: float,
                     published: Mapping[str, int]):
    """/lockstep/ack: the node (status name), step, and its published counts."""
    values = {'step': step, 'counts': _counts_text(published)}
    return diagnostic_array_msg(types, max(t_s, 0.0), [diagnostic_status(types, 'ok', node,
                                                                         'ack', values)])


def lockstep_ack_from_msg(msg) -> tuple[str, int, dict]:
    kv = _kv(msg)
    try:
        return msg.status[0].name, int(kv['step']), _counts_from_text(kv['counts'])
    except (KeyError, ValueError) as err:
        raise ValueError(f'malformed lockstep ack: {err}') from None
