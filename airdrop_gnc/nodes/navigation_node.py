"""navigation: the error-state EKF and the wind filter on the sensor topics.

Publishes ``/nav/odom`` every tick once the filter runs (valid estimates only), and
``/nav/wind`` with ``/nav/air_data`` on each wind update.  Parameters: ``nav.*``
(NavParams), ``wind.*`` (the wind filter), ``drop_zone.*`` (the WGS-84 origin).
"""

from __future__ import annotations

import numpy as np

from airdrop_gnc.navigation.ekf import NavParams
from airdrop_gnc.navigation.samples import NavSamples
from airdrop_gnc.navigation.wind import WindParams
from airdrop_gnc.nodes.base import GraphNode, run_node
from airdrop_gnc.nodes.parameters import declare_dataclass_parameters, read_dataclass_parameters
from airdrop_sim.drop.stages.navigation import NavigationStage
from airdrop_sim.scenario import DropZone
from msg_adapters import geodesy, messages as mm
from msg_adapters import graph_messages as gm

IMU, FIX, VEL, BARO, MAG = ('/sensors/imu', '/sensors/gnss/fix', '/sensors/gnss/vel',
                            '/sensors/baro', '/sensors/mag')


class NavigationNode(GraphNode):
    def __init__(self, **node_kwargs):
        super().__init__('navigation', inputs=(IMU, FIX, VEL, BARO, MAG), **node_kwargs)
        for cls, prefix in ((NavParams, 'nav.'), (WindParams, 'wind.'), (DropZone, 'drop_zone.')):
            declare_dataclass_parameters(self, cls, prefix=prefix)
        nav = read_dataclass_parameters(self, NavParams, 'nav.')
        wind = read_dataclass_parameters(self, WindParams, 'wind.')
        dz = read_dataclass_parameters(self, DropZone, 'drop_zone.')
        self.origin = geodesy.GeoOrigin.from_ground(dz.latitude_deg, dz.longitude_deg,
                                                    dz.ground_altitude_m)
        self.stage = NavigationStage(nav, wind)
        self.set_status('ok', 'waiting for the first GNSS fix')

    def _read(self, batch, topic, reader):
        out = []
        for msg in batch[topic]:
            try:
                out.append(reader(msg))
            except ValueError as err:
                self.report('warn', f'refused a {topic} message: {err}')
        return out

    def step(self, tick, batch) -> None:
        fixes, vels = batch[FIX], batch[VEL]
        gnss = []
        for f, v in zip(fixes, vels):
            try:
                gnss.append(gm.gnss_sample_from_msgs(f, v, self.origin))
            except ValueError as err:
                self.report('warn', f'refused a GNSS solution: {err}')
        if len(fixes) != len(vels):
            self.report('warn', f'{len(fixes)} GNSS fixes but {len(vels)} velocities this tick')
        samples = NavSamples(self._read(batch, IMU, gm.imu_sample_from_msg), tuple(gnss),
                             self._read(batch, BARO, gm.baro_sample_from_msg),
                             self._read(batch, MAG, gm.mag_sample_from_msg))
        was_running = self.stage.nav_state is not None
        out = self.stage.on_tick(samples)
        T = self.types
        if out.nav is not None and out.nav.valid:
            n = out.nav
            c = 0.5 * (np.asarray(n.covariance) + np.asarray(n.covariance).T)
            pose = np.zeros((6, 6))
            pose[:3, :3], pose[3:, 3:] = c[0:3, 0:3], c[6:9, 6:9]
            pose[:3, 3:], pose[3:, :3] = c[0:3, 6:9], c[6:9, 0:3]
            self.publish('/nav/odom', mm.odometry_msg(
                T, n.t_s, n.position_ned_m, n.velocity_ned_mps, n.quat_frd_to_ned,
                n.rates_frd_radps, pose_covariance_ned=pose, velocity_covariance_ned=c[3:6, 3:6]))
        elif out.nav is not None:
            self.set_status('error', 'navigation estimate invalid: not published')
        if out.wind is not None:
            self.publish('/nav/wind', mm.wind_msg(T, out.wind.t_s, out.wind.wind_ned_mps))
            self.publish('/nav/air_data', gm.air_data_msg(T, out.wind))
        if not was_running and self.stage.nav_state is not None:
            self.set_status('ok', 'running')
            self.report('ok', f'navigation initialised at {tick.t_s:.2f} s')
        if self.stage.counters is not None and tick.step % 100 == 0:
            level, message, _ = self._status
            self.set_status(level, message, **{k: str(v) for k, v in
                                               vars(self.stage.counters).items()})


def main(args=None) -> int:
    return run_node(NavigationNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
