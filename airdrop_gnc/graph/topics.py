"""Every topic of the node graph: name, type, publisher, rate, frame and QoS.

The README's topic table is generated from ``TOPICS`` (a test checks they agree), the
nodes create their publishers and subscriptions from it, the recorder records it.

QoS: ``'lockstep'`` is reliable, transient-local, keep-last 200: nothing is lost
between the nodes of a lockstep run, and a subscriber that matches late still gets what
was published before (the start handshake waits for discovery, this covers the rest).
``'latched'`` is reliable, transient-local, keep-last 1, for state published on change.
``'clock'`` is the ROS default for ``/clock`` (reliable, volatile, keep-last 10).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ['Topic', 'TOPICS', 'BY_NAME', 'topics_published_by', 'LOCKSTEP_TICK',
           'LOCKSTEP_ACK', 'CLOCK', 'DIAGNOSTICS', 'README_TOPIC_TABLE']

QOS_DEPTH = {'lockstep': 200, 'latched': 1, 'clock': 10}


@dataclass(frozen=True)
class Topic:
    name: str
    type: str          # ROS type name, 'pkg/msg/Name'
    publisher: str     # node name
    rate: str          # human-readable rate
    frame: str
    qos: str           # key of QOS_DEPTH
    what: str

    @property
    def short_type(self) -> str:
        pkg, _, name = self.type.split('/')
        return f'{pkg}/{name}'


CLOCK = '/clock'
DIAGNOSTICS = '/diagnostics'
LOCKSTEP_TICK = '/lockstep/tick'
LOCKSTEP_ACK = '/lockstep/ack'

TOPICS: tuple[Topic, ...] = (
    Topic(CLOCK, 'rosgraph_msgs/msg/Clock', 'dynamics', 'every tick (100 Hz sim)', '-',
          'clock', 'simulated time; 0 at release'),
    Topic('/sim/truth/odom', 'nav_msgs/msg/Odometry', 'dynamics', 'every tick', 'map / base_link',
          'lockstep', 'true payload pose (ENU) and twist (FLU)'),
    Topic('/sim/truth/wind', 'geometry_msgs/msg/Vector3Stamped', 'dynamics', 'every tick', 'map',
          'lockstep', 'true wind at the payload, ENU [m/s]'),
    Topic('/sim/truth/dynamic_pressure', 'sensor_msgs/msg/FluidPressure', 'dynamics',
          'every tick', 'canopy', 'lockstep', 'canopy dynamic pressure [Pa]: the load simulator input'),
    Topic('/sim/truth/lines', 'sensor_msgs/msg/JointState', 'winch', 'every tick', '-',
          'lockstep', 'true line pulls left/right: position [m], velocity [m/s], effort = tension [N]'),
    Topic('/sensors/imu', 'sensor_msgs/msg/Imu', 'dynamics', '100 Hz', 'imu_link (FLU)',
          'lockstep', 'angular rate and specific force (REP-145), no orientation'),
    Topic('/sensors/gnss/fix', 'sensor_msgs/msg/NavSatFix', 'dynamics', '5 Hz', 'gnss',
          'lockstep', 'WGS-84 about the drop-zone origin; stamp = epoch (delivered 0.1 s later)'),
    Topic('/sensors/gnss/vel', 'geometry_msgs/msg/TwistWithCovarianceStamped', 'dynamics',
          '5 Hz', 'map (ENU)', 'lockstep', 'GNSS velocity, same epoch as the fix'),
    Topic('/sensors/baro', 'sensor_msgs/msg/FluidPressure', 'dynamics', '25 Hz', 'baro',
          'lockstep', 'static pressure [Pa]'),
    Topic('/sensors/mag', 'sensor_msgs/msg/MagneticField', 'dynamics', '50 Hz', 'imu_link (FLU)',
          'lockstep', 'magnetic field [T]'),
    Topic('/nav/odom', 'nav_msgs/msg/Odometry', 'navigation', 'every tick', 'map / base_link',
          'lockstep', 'estimated pose and twist with covariance'),
    Topic('/nav/wind', 'geometry_msgs/msg/Vector3Stamped', 'navigation', '5 Hz (GNSS)', 'map',
          'lockstep', 'wind estimate, ENU [m/s]'),
    Topic('/nav/air_data', 'sensor_msgs/msg/JointState', 'navigation', '5 Hz (GNSS)', '-',
          'lockstep', 'names airspeed [m/s], converged [0/1], wind_north_var, wind_east_var, '
          'wind_north_east_cov [(m/s)^2], airspeed_var; values in position'),
    Topic('/guidance/command', 'sensor_msgs/msg/JointState', 'guidance', '4 Hz', '-',
          'lockstep', 'names turn_rate_demand_enu [rad/s, + left], symmetric_brake [0-1], '
          'heading_demand_enu [rad, NaN if none], release_cluster [0/1], phase_index; '
          'values in position'),
    Topic('/guidance/phase', 'std_msgs/msg/String', 'guidance', 'on change', '-', 'latched',
          'current phase: homing, energy_management, final_approach, flare, landed'),
    Topic('/master/mission', 'sensor_msgs/msg/JointState', 'master_controller', 'on change', 'map',
          'latched', 'names target_east, target_north, loiter_east, loiter_north [m ENU], '
          'loiter_radius, final_approach_length, flare_height [m], expected_glide_ratio'),
    Topic('/master/line_setpoint', 'sensor_msgs/msg/JointState', 'master_controller', '4 Hz', '-',
          'lockstep', 'control quantity: left/right line pull setpoints [m] (position)'),
    Topic('/master/cluster_release', 'std_msgs/msg/Bool', 'master_controller', 'on change', '-',
          'latched', 'landing-cluster release requested (latched true)'),
    Topic('/actuator/motor_command', 'sensor_msgs/msg/JointState', 'actuator', 'every tick', '-',
          'lockstep', 'drive-box motor commands left/right: effort = drive fraction [-1, 1]'),
    Topic('/winch/state', 'sensor_msgs/msg/JointState', 'winch', 'every tick', '-', 'lockstep',
          'measured line pulls left/right: position = potentiometer [m], velocity [m/s], '
          'effort = tension [N]'),
    Topic('/ground/operator', 'std_msgs/msg/String', 'ground_station (send mode)', 'on demand', '-',
          'lockstep', 'an operator command as JSON: {"kind": ..., fields}'),
    Topic('/ground/uplink', 'std_msgs/msg/String', 'ground_station', 'on demand', '-',
          'lockstep', 'a ground command over the radio emulator, JSON with kind, seq, sent_s'),
    Topic(DIAGNOSTICS, 'diagnostic_msgs/msg/DiagnosticArray', 'every node', '1 Hz wall + events',
          '-', 'lockstep', 'health, faults, refused commands, deadline misses, stale nodes'),
    Topic(LOCKSTEP_TICK, 'diagnostic_msgs/msg/DiagnosticArray', 'dynamics', 'every tick', '-',
          'lockstep', 'lockstep handshake: step, and the message count each topic must reach'),
    Topic(LOCKSTEP_ACK, 'diagnostic_msgs/msg/DiagnosticArray', 'every lockstep node', 'every tick',
          '-', 'lockstep', 'lockstep handshake: step done, and the node\'s published counts'),
)

BY_NAME = {t.name: t for t in TOPICS}

# handshake internals: not counted by the handshake itself, not recorded by default
HANDSHAKE = (LOCKSTEP_TICK, LOCKSTEP_ACK)


def topics_published_by(node: str) -> tuple[Topic, ...]:
    return tuple(t for t in TOPICS if t.publisher == node)


def README_TOPIC_TABLE() -> str:
    """The README's topic table, in markdown."""
    rows = ['| topic | type | publisher | rate | frame | QoS | what |',
            '|---|---|---|---|---|---|---|']
    for t in TOPICS:
        rows.append(f'| `{t.name}` | {t.short_type} | {t.publisher} | {t.rate} | {t.frame} '
                    f'| {t.qos} | {t.what} |')
    return '\n'.join(rows)
