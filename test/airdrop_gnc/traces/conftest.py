"""Builders of synthetic bags for the trace tests (rosbags messages via msg_adapters)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from airdrop_gnc.traces.writer import SegmentedBagWriter, default_typestore, topics_from_table
from msg_adapters import graph_messages as gm
from msg_adapters import messages as mm


@pytest.fixture(scope='session')
def store():
    ts = default_typestore()
    return ts, mm.rosbags_types(ts)


def cdr(ts, msg) -> bytes:
    return bytes(ts.serialize_cdr(msg, msg.__msgtype__))


def ns(t_s: float) -> int:
    return int(round(t_s * 1e9))


def yaw_quat(heading_deg: float):
    a = math.radians(heading_deg) / 2
    return [math.cos(a), 0.0, 0.0, math.sin(a)]


TOUCHDOWN_S = 20.0


def truth_state(t):
    """Straight-in landing: flying west at 5 m/s, sinking 5 m/s, touchdown at (N 3, E 4)."""
    pos = np.array([3.0, 4.0 + 5.0 * (TOUCHDOWN_S - t), -5.0 * (TOUCHDOWN_S - t)])
    vel = np.array([0.0, -5.0, 5.0])
    return pos, vel


def write_drop_bag(path, store, *, storage='mcap', skip=(), segment_s=5.0):
    """A 20 s synthetic drop with every analysed topic (minus ``skip``)."""
    ts, T = store
    names = [n for n, _, _ in topics_from_table()]
    out = []

    def put(topic, t, msg):
        if topic not in skip:
            out.append((ns(t), len(out), topic, cdr(ts, msg)))

    if True:
        for k in range(201):                     # 10 Hz truth, nav, winch
            t = k * 0.1
            pos, vel = truth_state(t)
            put('/sim/truth/odom', t, mm.odometry_msg(T, t, pos, vel, yaw_quat(270.0), [0, 0, 0]))
            put('/nav/odom', t + 0.001, mm.odometry_msg(T, t + 0.001, pos + [1.0, 0.0, 0.5], vel,
                                                        yaw_quat(272.0), [0, 0, 0]))
            put('/sim/truth/wind', t, mm.wind_msg(T, t, [0.0, 5.0, 0.0]))
            put('/winch/state', t, mm.winch_state_msg(T, t, [0.2 if t >= 10.5 else 0.0, 0.0],
                                                      [0, 0], [50, 50]))
        for k in range(101):                     # 5 Hz wind estimate and air data
            t = k * 0.2
            est = [0.3, 5.0, 0.0] if t >= 5.0 else [2.0, 5.0, 0.0]
            put('/nav/wind', t, mm.wind_msg(T, t, est))
            put('/nav/air_data', t, gm.named_values_msg(
                T, t, gm.AIR_DATA_NAMES, [8.8, 1.0 if t >= 5.0 else 0.0, 0.1, 0.1, 0.0, 0.1]))
        for k in range(81):                      # 4 Hz guidance and setpoints
            t = k * 0.25
            phase = 0.0 if t < 10.0 else 2.0
            put('/guidance/command', t, gm.named_values_msg(
                T, t, gm.GUIDANCE_NAMES, [0.0, 0.5 if t >= 10.0 else 0.0, 0.0, 0.0, phase]))
            put('/master/line_setpoint', t, gm.line_setpoint_msg(
                T, t, [0.2 if t >= 10.0 else 0.0, 0.0]))
        for k in range(21):                      # 1 Hz diagnostics
            t = float(k)
            phase = 'homing' if t < 10.0 else 'final_approach'
            start = 0.0 if t < 10.0 else 10.0
            st = [gm.diagnostic_status(T, 'ok', 'guidance', 'ok',
                                       {'phase': phase, 't_s': repr(start)})]
            if t == TOUCHDOWN_S:
                st.append(gm.diagnostic_status(T, 'ok', 'dynamics', 'landed', {
                    'touchdown_s': repr(TOUCHDOWN_S), 'target_east_m': '0.0',
                    'target_north_m': '0.0', 'wind_from_deg': '270.0',
                    'wind_speed_mps': '5.0', 'final_heading_to_wind_deg': 'None'}))
            put('/diagnostics', t, gm.diagnostic_array_msg(T, t, st))
        put('/master/mission', 0.0, gm.named_values_msg(T, 0.0, gm.MISSION_NAMES,
                                                        [0, 0, 0, 0, 150, 300, 8, 4]))
    counts = {}
    with SegmentedBagWriter(path, topics_from_table([n for n in names if n not in skip]),
                            storage=storage, segment_s=segment_s, fsync=False) as w:
        for t_ns, _, topic, raw in sorted(out):
            w.write(topic, t_ns, raw)
            counts[topic] = counts.get(topic, 0) + 1
    return counts


@pytest.fixture(scope='session')
def kit(store):
    """The builders above (test modules cannot import conftest under importlib mode)."""
    import types
    return types.SimpleNamespace(store=store, cdr=cdr, ns=ns, truth_state=truth_state,
                                 TOUCHDOWN_S=TOUCHDOWN_S, write_drop_bag=write_drop_bag,
                                 yaw_quat=yaw_quat)
