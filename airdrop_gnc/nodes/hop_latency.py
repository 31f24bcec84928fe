"""DDS hop latency: a ping process and a pong process bounce a message (rclpy)."""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np

__all__ = ['measure_hop_latency_us']


def _serve(role: str, count: int) -> int:
    import rclpy
    from rclpy.node import Node
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Header

    from airdrop_gnc.nodes.base import make_executor
    rclpy.init()
    node = Node(f'hop_{role}')
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.VOLATILE)
    out, back = ('/bench/ping', '/bench/pong') if role == 'ping' else ('/bench/pong', '/bench/ping')
    pub = node.create_publisher(Header, out, qos)
    trips: list[float] = []
    sent = [0.0]

    def on_msg(msg):
        if role == 'pong':
            pub.publish(msg)
            return
        trips.append(time.perf_counter() - sent[0])
        if len(trips) < count:
            sent[0] = time.perf_counter()
            pub.publish(msg)

    node.create_subscription(Header, back, on_msg, qos)
    executor = make_executor()
    executor.add_node(node)
    end = time.monotonic() + 60.0
    try:
        if role == 'ping':
            while pub.get_subscription_count() == 0 or node.count_publishers(back) == 0:
                executor.spin_once(timeout_sec=0.05)
            time.sleep(0.5)
            sent[0] = time.perf_counter()
            pub.publish(Header(frame_id='hop'))
            while len(trips) < count and time.monotonic() < end:
                executor.spin_once(timeout_sec=0.1)
            half = np.asarray(trips[10:]) / 2.0 * 1e6
            print(f'{np.median(half):.1f} {np.percentile(half, 99):.1f}', flush=True)
        else:
            while time.monotonic() < end:
                executor.spin_once(timeout_sec=0.1)
    finally:
        rclpy.try_shutdown()
    return 0


def measure_hop_latency_us(env: dict, count: int = 1000) -> tuple[float, float]:
    """(median, p99) one-way latency [us] between two processes, half the round trip."""
    cmd = [sys.executable, '-m', 'airdrop_gnc.nodes.hop_latency']
    pong = subprocess.Popen(cmd + ['pong', str(count)], env=env, stdout=subprocess.DEVNULL)
    try:
        res = subprocess.run(cmd + ['ping', str(count)], env=env, capture_output=True, text=True,
                             timeout=120)
        p50, p99 = (float(v) for v in res.stdout.split()[-2:])
        return p50, p99
    finally:
        pong.kill()
        pong.wait()


if __name__ == '__main__':
    raise SystemExit(_serve(sys.argv[1], int(sys.argv[2])))
