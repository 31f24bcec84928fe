"""The real-time publish queue on plain data with a fake clock: nothing dropped, nothing
reordered (within a topic or across), the budget kept, overdue messages sent anyway,
messages built when sent, a failed send kept at the head, flush sends everything."""

import random

import pytest

from airdrop_gnc.graph.publish_queue import PublishQueue

TOPICS = ('/sensors/imu', '/sensors/baro', '/sensors/mag', '/sim/truth/odom', '/clock')


class FakeClock:
    def __init__(self):
        self.now_s = 0.0

    def __call__(self) -> float:
        return self.now_s


class Wire:
    """Records what is sent; each send costs ``cost_s(topic)`` of fake time."""

    def __init__(self, clock, cost_s=lambda topic: 0.2e-3):
        self.clock = clock
        self.cost_s = cost_s
        self.sent = []

    def __call__(self, topic, msg):
        self.clock.now_s += self.cost_s(topic)
        self.sent.append((topic, msg))


def queue(clock, wire, **kw):
    return PublishQueue(wire, clock, **kw)


def test_flush_sends_everything_in_the_order_put():
    clock = FakeClock()
    wire = Wire(clock)
    q = queue(clock, wire)
    items = [(TOPICS[i % len(TOPICS)], i) for i in range(20)]
    for topic, i in items:
        q.put(topic, lambda i=i: i)
    assert len(q) == 20 and wire.sent == []
    assert q.flush() == 20
    assert wire.sent == items and len(q) == 0 and q.sent == 20


def test_drain_sends_only_what_fits_before_the_deadline():
    clock = FakeClock()
    wire = Wire(clock, cost_s=lambda topic: 0.3e-3)
    q = queue(clock, wire, first_cost_s=0.3e-3)
    for i in range(10):
        q.put('/a', lambda i=i: i)
    # 1 ms of room at 0.3 ms a send: three fit, the fourth would end at 1.2 ms
    assert q.drain(until_s=1e-3) == 3
    assert clock.now_s == pytest.approx(0.9e-3)
    assert [m for _, m in wire.sent] == [0, 1, 2]
    assert q.drain(until_s=clock.now_s) == 0        # no room: nothing (none overdue)
    clock.now_s = 5e-3
    assert q.drain(until_s=6e-3) == 3
    assert [m for _, m in wire.sent] == list(range(6))


def test_the_estimate_is_the_topics_recent_cost_and_a_rare_slow_send_does_not_stick():
    clock = FakeClock()
    costs = {'/fast': 0.1e-3, '/slow': 0.6e-3}
    wire = Wire(clock, cost_s=lambda topic: costs[topic])
    q = queue(clock, wire, first_cost_s=1.0, max_delay_s=1.0)
    assert q.cost_s('/fast') == 1.0                 # never sent: the assumed first cost
    for topic in ('/fast', '/slow') * 40:
        q.put(topic, lambda: None)
    q.flush()
    assert q.cost_s('/fast') == pytest.approx(0.1e-3)
    assert q.cost_s('/slow') == pytest.approx(0.6e-3)
    costs['/fast'] = 5e-3                           # one preempted send
    q.put('/fast', lambda: None)
    q.flush()
    assert q.cost_s('/fast') == pytest.approx(0.1e-3)


def test_a_message_waiting_longer_than_max_delay_is_sent_past_the_budget():
    clock = FakeClock()
    wire = Wire(clock, cost_s=lambda topic: 0.5e-3)
    q = queue(clock, wire, max_delay_s=0.01, first_cost_s=0.5e-3)
    q.put('/a', lambda: 'old')
    clock.now_s = 0.005
    q.put('/a', lambda: 'new')
    assert q.drain(until_s=clock.now_s) == 0
    clock.now_s = 0.010
    # the old one is overdue and goes whatever the budget; the new one waits its turn
    assert q.drain(until_s=clock.now_s) == 1
    assert wire.sent == [('/a', 'old')]
    assert q.max_delay_seen_s == pytest.approx(0.010)


def test_messages_are_built_when_sent_not_when_put():
    clock = FakeClock()
    wire = Wire(clock)
    q = queue(clock, wire)
    built = []
    q.put('/a', lambda: built.append('a') or 'a')
    assert built == []
    q.flush()
    assert built == ['a'] and wire.sent == [('/a', 'a')]


def test_a_send_that_raises_keeps_the_message_for_the_next_try():
    clock = FakeClock()
    fail = {'left': 1}
    sent = []

    def send(topic, msg):
        if msg == 1 and fail['left']:
            fail['left'] -= 1
            raise RuntimeError('publisher gone')
        sent.append(msg)

    q = PublishQueue(send, clock)
    for i in range(3):
        q.put('/a', lambda i=i: i)
    with pytest.raises(RuntimeError):
        q.flush()
    assert sent == [0] and len(q) == 2
    q.flush()
    assert sent == [0, 1, 2]


@pytest.mark.parametrize('seed', range(20))
def test_paced_loop_drops_and_reorders_nothing(seed):
    """A 1 kHz loop: a frame of several topics every 10 ticks, random send costs (some
    longer than a tick), random step costs; drained after every step, flushed at the end.
    Every topic's messages arrive exactly once, in order, and the global order is the
    order put; a message never waits much longer than max_delay_s."""
    rng = random.Random(seed)
    clock = FakeClock()
    wire = Wire(clock, cost_s=lambda topic: rng.choice((0.1e-3, 0.3e-3, 0.6e-3, 1.5e-3)))
    q = queue(clock, wire, max_delay_s=0.02)
    period = 1e-3
    put = []
    for k in range(1, 2000):
        deadline = k * period
        clock.now_s = max(clock.now_s, deadline)          # the step starts (maybe late)
        clock.now_s += rng.uniform(0.05e-3, 0.4e-3)       # the physics step
        if k % 10 == 0:
            for topic in rng.sample(TOPICS, rng.randint(1, len(TOPICS))):
                seq = sum(1 for t, _ in put if t == topic)
                put.append((topic, seq))
                q.put(topic, lambda m=(topic, seq): m)
        q.drain(deadline + period - 0.1e-3)
    q.flush()
    assert [m for _, m in wire.sent] == put
    for topic in TOPICS:
        seqs = [s for t, (_, s) in wire.sent if t == topic]
        assert seqs == list(range(len(seqs)))
    assert q.sent == len(put) and len(q) == 0
    assert q.max_delay_seen_s < 0.02 + 2e-3 * len(TOPICS)


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match='max_delay_s'):
        PublishQueue(lambda t, m: None, max_delay_s=-1.0)
    with pytest.raises(ValueError, match='history'):
        PublishQueue(lambda t, m: None, history=0)
