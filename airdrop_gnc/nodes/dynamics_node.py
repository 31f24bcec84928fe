"""dynamics: the 9-DoF model, wind and sensors; owner of simulated time.

Lockstep (default): the lockstep leader.  It issues step k + 1 when every participant
acked step k and the winch's line positions of step k have arrived, so the run is
deterministic whatever loads the machine.  Real time (``lockstep:=false``): a thread
paces the ticks on the steady clock and reports step jitter and missed deadlines.

Parameters: ``preset``, ``scenario`` (names or YAML paths), ``seed``, ``tick_s``,
``participants`` (the nodes the lockstep waits for), ``stale_after_s`` (wall time
without an ack before a participant is reported stale), ``lockstep``,
``wait_for_inputs`` (real time: start only once the winch is discovered; false to run
the dynamics alone, e.g. to measure its jitter), ``publish_period_s`` (real time: step
the physics every tick but publish the frames, with every sensor sample, at this period;
0 = every tick), ``realtime_priority`` (real time: the pacing thread's SCHED_FIFO
priority, 1-99, 0 = normal scheduling).  In real time a frame's messages are not
published in one burst, which would make the next step late: they queue and go out in
order in the slack after the following steps (``airdrop_gnc.graph.publish_queue``);
touchdown and a stop send all.
"""

from __future__ import annotations

import math
import os
import sys
import threading
import time
from functools import partial

import numpy as np

from airdrop_gnc.graph import topics as tp
from airdrop_gnc.graph.jitter import JitterStats
from airdrop_gnc.graph.lockstep import READY_STEP, Leader, Tick
from airdrop_gnc.graph.publish_queue import PublishQueue
from airdrop_gnc.nodes.base import GraphNode, run_node
from airdrop_sim.drop.run import RECORD_PERIOD_S, default_tick_s
from airdrop_sim.drop.stages.dynamics import DynamicsStage
from airdrop_sim.drop.summary import drop_summary
from airdrop_sim.model.presets import load_params
from airdrop_sim.scenario import load_scenario
from msg_adapters import geodesy, messages as mm
from msg_adapters import graph_messages as gm

LINES = '/sim/truth/lines'
_TIMING = {} if os.environ.get('AIRDROP_TIMING') else None
# real time: a queued message waits at most this long before it is sent whatever the step's
# slack [s]; a send is expected to end this long before the next deadline [s]
PUBLISH_MAX_DELAY_S = 0.02
PUBLISH_GUARD_S = 0.0001
DEFAULT_PARTICIPANTS = ['navigation', 'guidance', 'master_controller', 'actuator', 'winch',
                        'ground_station']


class DynamicsNode(GraphNode):
    def __init__(self, **node_kwargs):
        super().__init__('dynamics', inputs=(LINES,), participant=False, leader=True,
                         **node_kwargs)
        self.declare_parameter('preset', 'gpdas')
        self.declare_parameter('scenario', 'calm')
        self.declare_parameter('seed', 0)
        self.declare_parameter('tick_s', 0.0)
        self.declare_parameter('participants', DEFAULT_PARTICIPANTS)
        self.declare_parameter('stale_after_s', 3.0)
        self.declare_parameter('wait_for_inputs', True)
        self.declare_parameter('publish_period_s', 0.0)
        self.declare_parameter('realtime_priority', 0)
        g = lambda n: self.get_parameter(n).value   # noqa: E731
        self.params = load_params(g('preset'))
        self.scenario = load_scenario(g('scenario'))
        seed = int(g('seed'))
        tick = float(g('tick_s')) or default_tick_s(self.params.integration.step_s)
        self.stale_after_s = float(g('stale_after_s'))
        self.wait_for_inputs = bool(g('wait_for_inputs'))
        self.publish_period_s = float(g('publish_period_s'))
        if not 0.0 <= self.publish_period_s <= 1.0:
            raise ValueError(f'publish_period_s must be in [0, 1] s, got {self.publish_period_s}')
        self.realtime_priority = int(g('realtime_priority'))
        if not 0 <= self.realtime_priority <= 99:
            raise ValueError(f'realtime_priority must be 0 (off) or a SCHED_FIFO priority '
                             f'1-99, got {self.realtime_priority}')
        self.stage = DynamicsStage(self.params, self.scenario, seed, tick)
        dz = self.scenario.drop_zone
        self.origin = geodesy.GeoOrigin.from_ground(dz.latitude_deg, dz.longitude_deg,
                                                    dz.ground_altitude_m)
        self.leader = Leader(tuple(g('participants')))
        self.own = self.follower          # the leader's own inputs: the true line positions
        self.step_index = READY_STEP
        self.lines_m = np.zeros(2)
        self.lock = threading.Lock()
        self.track_t, self.track_v = [], []
        self.next_track_s = 0.0
        self.waiting_since = time.monotonic()
        # whole-run lateness of the real-time steps, to the microsecond
        self.jitter = JitterStats(deadline_ms=self.stage.tick_s * 1e3, resolution_ms=0.001,
                                  max_ms=50.0)
        self.create_subscription(mm_ack_class(), tp.LOCKSTEP_ACK, self._on_ack,
                                 _qos(tp.LOCKSTEP_ACK))
        self.create_timer(0.5, self._watchdog, clock=self.steady)
        self.set_status('ok', f'waiting for {", ".join(self.leader.participants)}'
                        if self.lockstep else 'real time')
        self._thread = None
        if not self.lockstep:
            self._thread = threading.Thread(target=self._realtime_loop, daemon=True)
            self._thread.start()

    # ------------------------------------------------------------------ inputs

    def step(self, tick: Tick, batch: dict) -> None:
        """The leader's own input step: take the winch's latest true line positions."""
        for msg in batch.get(LINES, ()):
            try:
                self.lines_m = np.asarray(mm.winch_state_from_msg(msg).position_m, float)
            except ValueError as err:
                self.report('warn', f'refused line positions: {err}; previous ones kept')
        if tick.step >= 0:
            self._advance()

    def _on_ack(self, msg) -> None:
        try:
            name, step, counts = gm.lockstep_ack_from_msg(msg)
        except ValueError as err:
            self.report('error', f'refused an ack: {err}')
            return
        if not self.leader.on_ack(name, step, counts) or not self.lockstep:
            return
        if _TIMING is not None and step >= 0:
            _TIMING.setdefault(name, []).append(time.monotonic() - self._issued_at)
        self._maybe_issue()

    def _maybe_issue(self) -> None:
        if self.stage.landed or self.own.tick is not None:
            return
        if self.leader.waiting_for(self.step_index):
            return
        self.waiting_since = time.monotonic()
        if self.step_index == READY_STEP:
            self.set_status('ok', 'running (lockstep)')
            self._publish_frame(self.stage.start())
            return
        # own inputs first: the tick's counts without the frame still to come
        self.own.on_tick(Tick(self.step_index + 1, self.stage.t_s,
                              self.leader.totals(self.own.published)))
        self._try_run()

    def _try_run(self) -> None:
        f = self.own
        while f.tick is not None and (not self.lockstep or f.ready()):
            tick, batch = f.take(self.lockstep)
            try:
                self.step(tick, batch)
            except Exception as err:
                self.set_status('error', f'dynamics stopped: {err}')
                self.report('error', f'dynamics stopped at {self.stage.t_s:.3f} s: {err}')
                self.stage.touchdown_s = self.stage.touchdown_s or math.nan

    def _advance(self, publish: bool = True):
        if not self.lockstep:       # real time: the latest line positions that arrived
            q = self.own.inbox[LINES]
            while q:
                self.step(Tick(READY_STEP, self.t_s, {}), {LINES: [q.popleft()]})
        with self.lock:
            lines = self.lines_m.copy()
        frame = self.stage.advance(lines)
        if publish:
            self._publish_frame(frame)
        return frame

    # ------------------------------------------------------------------ outputs

    def _publish_frame(self, frame, out=None) -> None:
        """Publish the frame's messages now, or hand each to ``out(topic, build)`` (the
        real-time publish queue) to be built and sent later, in the same order."""
        self._frame_started = time.monotonic()
        if out is None:
            out = self._send_now
        T = self.types
        self.step_index += 1
        self.t_s = frame.t_s
        for s in frame.imu:
            out('/sensors/imu', partial(mm.imu_msg, T, s.t_s, s.angular_velocity_frd_radps,
                                        s.specific_force_frd_mps2))
        for s in frame.gnss:
            pos = s.position_ned_m if s.fix else None
            sh, sv = s.position_sigma_m
            out('/sensors/gnss/fix', partial(
                mm.navsatfix_msg, T, s.t_s, pos, self.origin, sh if s.fix else None,
                sv if s.fix else None, bool(s.fix)))
            vh, vv = _pair(s.velocity_sigma_mps)
            vel = s.velocity_ned_mps if s.fix else np.zeros(3)
            out('/sensors/gnss/vel', partial(mm.gnss_velocity_msg, T, s.t_s, vel, vh, vv))
        for s in frame.baro:
            out('/sensors/baro', partial(mm.baro_msg, T, s.t_s, s.pressure_pa))
        for s in frame.magnetometer:
            out('/sensors/mag', partial(mm.magnetic_field_msg, T, s.t_s, s.field_frd_t))
        tr = frame.truth
        out('/sim/truth/odom', partial(mm.odometry_msg, T, tr.t_s, tr.position_ned_m,
                                       tr.velocity_ned_mps, tr.quat_frd_to_ned,
                                       tr.rates_frd_radps))
        out('/sim/truth/wind', partial(mm.wind_msg, T, tr.t_s, frame.wind_payload_ned_mps))
        out('/sim/truth/dynamic_pressure',
            partial(mm.baro_msg, T, tr.t_s, frame.q_bar_pa, frame_id='canopy'))
        if tr.t_s >= self.next_track_s - 1e-9:
            self.track_t.append(tr.t_s)
            self.track_v.append(np.array(tr.velocity_ned_mps))
            self.next_track_s += RECORD_PERIOD_S
        if frame.touchdown_s is not None:
            self._touchdown(frame)
        out(tp.CLOCK, partial(gm.clock_msg, T, frame.t_s))
        step = self.step_index
        # the counts when the tick is sent: every message queued before it is out by then
        out(tp.LOCKSTEP_TICK, lambda: gm.lockstep_tick_msg(
            T, Tick(step, frame.t_s, self.leader.totals(self.own.published))))
        if _TIMING is not None:
            now = time.monotonic()
            _TIMING.setdefault('cycle', []).append(now - getattr(self, '_issued_at', now))
            _TIMING.setdefault('publish_frame', []).append(now - self._frame_started)
            self._issued_at = now
            if self.step_index % 500 == 0:
                self.get_logger().info('timing ms: ' + ', '.join(
                    f'{k} {1e3 * float(np.median(v[-500:])):.2f}' for k, v in _TIMING.items()))

    def _send_now(self, topic: str, build) -> None:
        self._send(topic, build())

    def _send(self, topic: str, msg) -> None:
        if topic == tp.LOCKSTEP_TICK:      # the handshake itself is not counted
            self._pubs[topic].publish(msg)
        else:
            self.publish(topic, msg)

    def _touchdown(self, frame) -> None:
        tr = frame.truth
        sc = self.scenario
        s = drop_summary(target_ne_m=sc.target_ne_m, wind_speed_mps=sc.wind.speed_mps,
                         wind_from_deg=sc.wind.from_deg, position_ned_m=tr.position_ned_m,
                         velocity_ned_mps=tr.velocity_ned_mps, track_t_s=self.track_t,
                         track_velocity_ned_mps=self.track_v, phases=[],
                         touchdown_s=frame.touchdown_s, wall_s=0.0)
        values = {'touchdown_s': repr(float(frame.touchdown_s)),
                  'landing_east_m': repr(float(s['landing_enu_m'][0])),
                  'landing_north_m': repr(float(s['landing_enu_m'][1])),
                  'miss_m': repr(float(s['miss_m'])),
                  'final_heading_to_wind_deg': repr(s['final_heading_to_wind_deg']),
                  'touchdown_vertical_mps': repr(s['touchdown_vertical_mps']),
                  'touchdown_horizontal_mps': repr(s['touchdown_horizontal_mps']),
                  'target_east_m': repr(float(sc.target_ne_m[1])),
                  'target_north_m': repr(float(sc.target_ne_m[0])),
                  'wind_speed_mps': repr(float(sc.wind.speed_mps)),
                  'wind_from_deg': repr(float(sc.wind.from_deg))}
        if self.jitter.count:
            values.update(self._jitter_values())
        self.set_status('ok', f'landed at {frame.touchdown_s:.2f} s, miss {s["miss_m"]:.1f} m',
                        **values)
        self.report('ok', 'touchdown', **values)

    # ------------------------------------------------------------------ health

    def _watchdog(self) -> None:
        if not self.lockstep or self.stage.landed:
            return
        late = time.monotonic() - self.waiting_since
        if late > self.stale_after_s:
            for name in self.leader.waiting_for(max(self.step_index, READY_STEP)):
                self.report('stale', f'{name}: no ack of step {self.step_index} for '
                                     f'{late:.1f} s', node=name)
            if self.own.tick is not None and self.own.missing():
                self.report('warn', f'waiting for inputs {self.own.missing()}')

    # ------------------------------------------------------------------ real time

    def _realtime_loop(self) -> None:
        # start once the winch is there and every participant has had a moment to match
        while not self.stopped and self.wait_for_inputs and not self.discovered():
            time.sleep(0.05)
        time.sleep(1.0)
        self._raise_priority()
        period = self.stage.tick_s
        every = max(1, round(self.publish_period_s / period))
        # a frame's messages go out in the slack after the following steps, never in one
        # burst that would make the next step late (see airdrop_gnc.graph.publish_queue)
        queue = PublishQueue(self._send, max_delay_s=max(PUBLISH_MAX_DELAY_S, 2 * every * period))
        held = []
        self._publish_frame(self.stage.start())
        t0 = time.monotonic()
        k = 0
        try:
            while not self.stopped and not self.stage.landed:
                k += 1
                deadline = t0 + k * period
                while True:      # sleep most of the wait, spin the last 0.3 ms
                    left = deadline - time.monotonic()
                    if left <= 0.0:
                        break
                    if left > 0.0003:
                        time.sleep(left - 0.0003)
                self.jitter.add((time.monotonic() - deadline) * 1e3)
                held.append(self._advance(publish=False))
                if self.stage.landed:          # everything pending, then the touchdown frame
                    queue.flush()
                    self._publish_frame(_merged(held))
                    held = []
                    break
                if len(held) >= every:
                    self._publish_frame(_merged(held), out=queue.put)
                    held = []
                if k % round(1.0 / period) == 0:
                    self.set_status('ok' if self.jitter.missed == 0 else 'warn',
                                    'running (real time)', **self._jitter_values(),
                                    publish_delay_max_ms=f'{queue.max_delay_seen_s * 1e3:.2f}')
                queue.drain(deadline + period - PUBLISH_GUARD_S)
        except Exception as err:
            if not self.context.ok():      # shut down under us: nothing can be published
                return
            self.report('error', f'dynamics stopped at {self.stage.t_s:.3f} s: {err}')
        # stopped before touchdown (or failed): what was stepped still goes out, while
        # ROS is up
        if held:
            self._publish_frame(_merged(held), out=queue.put)
        if len(queue) and self.context.ok():
            try:
                queue.flush()
            except Exception as err:
                self.get_logger().error(f'{len(queue)} messages not published at the stop: '
                                        f'{err}')

    def _jitter_values(self) -> dict:
        """Step lateness since the start: p50, p99, max [ms] and missed deadlines."""
        j = self.jitter
        return {'jitter_p50_ms': f'{j.percentile_ms(50):.4f}',
                'jitter_p99_ms': f'{j.percentile_ms(99):.4f}',
                'jitter_max_ms': f'{j.max_ms:.4f}', 'missed_deadlines': str(j.missed),
                'steps': str(j.count)}

    def _raise_priority(self) -> None:
        """Put the pacing thread under SCHED_FIFO at ``realtime_priority`` (Linux; needs
        CAP_SYS_NICE): other processes then no longer preempt the steps.  Refused, it
        says so and runs at normal priority."""
        if not self.realtime_priority:
            return
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(self.realtime_priority))
        except (AttributeError, OSError) as err:
            self.report('warn', f'realtime_priority {self.realtime_priority} refused ({err}): '
                                f'stepping at normal priority')
            return
        # a waiting step must get the GIL from the executor thread within a step
        sys.setswitchinterval(min(sys.getswitchinterval(), 0.2 * self.stage.tick_s))
        self.report('ok', f'pacing thread at SCHED_FIFO priority {self.realtime_priority}')

    def on_shutdown(self) -> None:
        self.stopped = True
        if self._thread is not None:       # let the real-time loop send what it holds
            self._thread.join(timeout=2.0)


def _merged(frames):
    """One frame holding the sensor readings of several ticks and the last truth."""
    import dataclasses
    last = frames[-1]
    if len(frames) == 1:
        return last
    return dataclasses.replace(last, **{kind: tuple(s for f in frames for s in getattr(f, kind))
                                        for kind in ('imu', 'gnss', 'baro', 'magnetometer')})


def _pair(sigma) -> tuple[float, float]:
    s = np.atleast_1d(np.asarray(sigma, dtype=float))
    return (float(s[0]), float(s[-1])) if np.all(np.isfinite(s)) else (0.0, 0.0)


def mm_ack_class():
    from airdrop_gnc.nodes.base import message_class
    return message_class(tp.BY_NAME[tp.LOCKSTEP_ACK].type)


def _qos(topic: str):
    from airdrop_gnc.nodes.base import qos_for
    return qos_for(tp.BY_NAME[topic])


def main(args=None) -> int:
    return run_node(DynamicsNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
