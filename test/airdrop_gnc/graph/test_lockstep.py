"""Lockstep handshake bookkeeping (Follower, Leader) on plain data: readiness, exact
hand-over by counts, early messages kept for the next step, old ticks ignored, and a
simulated interleaving that must process the same batches whatever the delivery order."""

import random

import pytest

from airdrop_gnc.graph.lockstep import READY_STEP, Follower, Leader, Tick

A, B, C = '/a', '/b', '/c'


def follower(*inputs, **kw):
    return Follower('f', tuple(inputs), **kw)


# ------------------------------------------------------------------------------ Follower

def test_new_follower_has_empty_inboxes_and_no_tick():
    f = follower(A, B)
    assert f.last_step == READY_STEP == -1
    assert f.tick is None
    assert not f.ready()
    assert f.missing() == {}
    assert f.consumed == {A: 0, B: 0}
    assert {t: list(q) for t, q in f.inbox.items()} == {A: [], B: []}


def test_not_ready_until_every_input_delivered_its_count():
    f = follower(A, B)
    f.on_tick(Tick(0, 0.01, {A: 2, B: 1}))
    assert not f.ready()
    assert f.missing() == {A: 2, B: 1}
    f.on_message(A, 'a0')
    assert f.missing() == {A: 1, B: 1}
    assert not f.ready()
    f.on_message(B, 'b0')
    assert f.missing() == {A: 1}
    assert not f.ready()
    f.on_message(A, 'a1')
    assert f.missing() == {}
    assert f.ready()


def test_topics_absent_from_tick_count_as_zero_and_unrelated_counts_are_ignored():
    f = follower(A, B)
    f.on_tick(Tick(0, 0.0, {A: 1, '/not_mine': 7}))
    assert f.missing() == {A: 1}
    f.on_message(A, 'a0')
    assert f.ready()
    tick, batch = f.take()
    assert batch == {A: ['a0'], B: []}


def test_take_hands_exactly_the_counted_messages_in_arrival_order_and_keeps_the_rest():
    f = follower(A, B)
    for m in ('a0', 'a1', 'a2', 'a3'):
        f.on_message(A, m)
    f.on_message(B, 'b0')
    f.on_message(B, 'b1')
    tick0 = Tick(0, 0.25, {A: 2, B: 1})
    f.on_tick(tick0)
    assert f.ready()
    tick, batch = f.take()
    assert tick is tick0
    assert batch == {A: ['a0', 'a1'], B: ['b0']}
    assert f.consumed == {A: 2, B: 1}
    assert f.tick is None and f.last_step == 0
    assert not f.ready()
    # early (next-step) messages stay queued for the next tick, in order
    assert list(f.inbox[A]) == ['a2', 'a3'] and list(f.inbox[B]) == ['b1']
    f.on_message(A, 'a4')
    f.on_tick(Tick(1, 0.5, {A: 5, B: 2}))   # totals, not increments
    assert f.ready()
    _, batch = f.take()
    assert batch == {A: ['a2', 'a3', 'a4'], B: ['b1']}
    assert f.consumed == {A: 5, B: 2}
    assert all(not q for q in f.inbox.values())


def test_totals_are_cumulative_a_step_without_new_messages_gets_empty_batches():
    f = follower(A)
    f.on_message(A, 'x')
    f.on_tick(Tick(0, 0.0, {A: 1}))
    assert f.take()[1] == {A: ['x']}
    f.on_tick(Tick(1, 0.01, {A: 1}))
    assert f.ready() and f.missing() == {}
    assert f.take()[1] == {A: []}
    f.on_message(A, 'early')
    f.on_tick(Tick(2, 0.02, {A: 1}))
    assert f.take()[1] == {A: []}
    assert list(f.inbox[A]) == ['early']


def test_missing_counts_only_what_is_still_to_arrive():
    f = follower(A)
    f.on_message(A, 1)
    f.on_tick(Tick(0, 0.0, {A: 1}))
    f.take()
    f.on_tick(Tick(1, 0.1, {A: 4}))
    assert f.missing() == {A: 3}
    f.on_message(A, 2)
    assert f.missing() == {A: 2}


def test_non_lockstep_take_hands_everything_that_arrived():
    f = follower(A, B)
    for i in range(5):
        f.on_message(A, i)
    f.on_message(B, 'b')
    f.on_tick(Tick(3, 0.3, {A: 1}))
    tick, batch = f.take(lockstep=False)
    assert tick.step == 3
    assert batch == {A: [0, 1, 2, 3, 4], B: ['b']}
    assert f.consumed == {A: 5, B: 1}
    assert all(not q for q in f.inbox.values())
    assert f.last_step == 3 and f.tick is None


def test_lockstep_take_never_hands_more_than_arrived():
    f = follower(A)
    f.on_message(A, 'only')
    f.on_tick(Tick(0, 0.0, {A: 3}))
    assert not f.ready()
    _, batch = f.take()     # forced (a node would not): what is there, counters consistent
    assert batch == {A: ['only']}
    assert f.consumed == {A: 1}


def test_old_and_repeated_ticks_are_ignored():
    f = follower(A)
    f.on_tick(Tick(0, 0.0, {A: 0}))
    f.take()
    f.on_tick(Tick(0, 0.0, {A: 9}))          # repeated, already processed
    assert f.tick is None
    f.on_tick(Tick(READY_STEP, -1.0, {}))     # older
    assert f.tick is None
    t2 = Tick(2, 0.02, {A: 0})
    f.on_tick(t2)
    assert f.tick is t2
    f.on_tick(Tick(1, 0.01, {A: 5}))          # older than the pending one
    assert f.tick is t2
    f.on_tick(Tick(2, 0.02, {A: 5}))          # same step again
    assert f.tick is t2
    t3 = Tick(3, 0.03, {A: 0})
    f.on_tick(t3)                             # newer replaces the pending one
    assert f.tick is t3


def test_on_publish_counts_per_topic():
    f = follower(A)
    assert f.published == {}
    for t in (B, B, C, B):
        f.on_publish(t)
    assert f.published == {B: 3, C: 1}


def test_untracked_inputs_are_not_waited_for_and_hand_over_what_arrived():
    # e.g. the ground station's /ground/operator: published by a non-participant, so no
    # tick counts it; a lockstep step must still see those messages
    f = Follower('ground_station', (A, C), untracked=(C,))
    f.on_message(C, 'op0')
    f.on_tick(Tick(0, 0.0, {A: 1}))
    assert f.missing() == {A: 1}
    f.on_message(A, 'a0')
    assert f.ready()
    _, batch = f.take()
    assert batch == {A: ['a0'], C: ['op0']}
    f.on_tick(Tick(1, 0.01, {A: 1}))
    assert f.ready()
    assert f.take()[1] == {A: [], C: []}
    f.on_message(C, 'op1')
    f.on_message(C, 'op2')
    f.on_tick(Tick(2, 0.02, {A: 1}))
    assert f.take()[1] == {A: [], C: ['op1', 'op2']}
    assert f.consumed == {A: 1, C: 3}


# ------------------------------------------------------------------------------ Leader

def test_leader_waits_for_every_participant():
    ld = Leader(('nav', 'gui'))
    assert ld.waiting_for(READY_STEP) == ('nav', 'gui')
    assert ld.on_ack('gui', READY_STEP, {}) is True
    assert ld.waiting_for(READY_STEP) == ('nav',)
    assert ld.on_ack('nav', READY_STEP, {}) is True
    assert ld.waiting_for(READY_STEP) == ()
    assert ld.waiting_for(0) == ('nav', 'gui')
    ld.on_ack('nav', 0, {'/nav/odom': 1})
    assert ld.waiting_for(0) == ('gui',)
    ld.on_ack('gui', 0, {'/guidance/command': 1})
    assert ld.waiting_for(0) == ()
    # an ack of a later step also covers the earlier ones
    ld.on_ack('nav', 5, {'/nav/odom': 6})
    assert ld.waiting_for(3) == ('gui',)


def test_leader_ignores_non_participants():
    ld = Leader(('nav',))
    assert ld.on_ack('intruder', 10, {'/x': 99}) is False
    assert ld.acked_step == {} and ld.acked_counts == {}
    assert ld.waiting_for(READY_STEP) == ('nav',)
    assert ld.totals({'/clock': 1}) == {'/clock': 1}


def test_leader_keeps_the_latest_ack_an_older_one_does_not_roll_back():
    ld = Leader(('nav',))
    ld.on_ack('nav', 3, {'/nav/odom': 4})
    assert ld.on_ack('nav', 2, {'/nav/odom': 3}) is True   # participant, but stale
    assert ld.acked_step == {'nav': 3}
    assert ld.acked_counts == {'nav': {'/nav/odom': 4}}
    assert ld.waiting_for(3) == ()
    ld.on_ack('nav', 3, {'/nav/odom': 4, '/nav/wind': 1})   # same step again: replaced
    assert ld.acked_counts == {'nav': {'/nav/odom': 4, '/nav/wind': 1}}


def test_leader_copies_the_acked_counts():
    ld = Leader(('nav',))
    counts = {'/nav/odom': 1}
    ld.on_ack('nav', 0, counts)
    counts['/nav/odom'] = 50
    assert ld.totals({}) == {'/nav/odom': 1}


def test_totals_sum_own_and_acked_counts():
    ld = Leader(('nav', 'gui', 'diag'))
    own = {'/clock': 10, '/diagnostics': 2, '/sensors/imu': 10}
    ld.on_ack('nav', 9, {'/nav/odom': 10, '/diagnostics': 3})
    ld.on_ack('gui', 9, {'/guidance/command': 3, '/diagnostics': 1})
    assert ld.totals(own) == {'/clock': 10, '/diagnostics': 6, '/sensors/imu': 10,
                              '/nav/odom': 10, '/guidance/command': 3}
    assert own == {'/clock': 10, '/diagnostics': 2, '/sensors/imu': 10}   # not mutated
    assert ld.totals({}) == {'/diagnostics': 4, '/nav/odom': 10, '/guidance/command': 3}


# ------------------------------------------------------------------------------ simulation

def _simulate(shuffle_seed, steps=60):
    """A leader and two followers exchanging messages over a transport that keeps each
    (writer, topic) in order but interleaves everything else, including ticks.

    Leader publishes /s (sensor) every step, node p consumes /s and /q, publishes /p every
    step; node q consumes /s and /p, publishes /q on even steps and two on multiples of 3.
    Returns every batch each node processed, per step.
    """
    rng = random.Random(shuffle_seed) if shuffle_seed is not None else None
    names = ('p', 'q')
    followers = {'p': Follower('p', ('/s', '/q')), 'q': Follower('q', ('/s', '/p'))}
    subscribers = {'/s': ('p', 'q'), '/p': ('q',), '/q': ('p',)}
    leader = Leader(names)
    own = {}
    channels = {}     # (writer, kind) -> FIFO of deliveries (dest, kind, payload)
    processed = {n: [] for n in names}
    acks = []         # (name, step, counts) waiting to reach the leader

    def send(writer, key, dest, kind, payload):
        channels.setdefault((writer, key, dest), []).append((dest, kind, payload))

    def publish(writer, topic, payload):
        for dest in subscribers[topic]:
            send(writer, topic, dest, 'msg', (topic, payload))

    def issue(step):
        s_payload = f's{step}'
        own['/s'] = own.get('/s', 0) + 1
        publish('leader', '/s', s_payload)
        tick = Tick(step, step * 0.01, leader.totals(own))
        for n in names:
            send('leader', 'tick', n, 'tick', tick)

    def run(n):
        f = followers[n]
        while f.ready():
            tick, batch = f.take()
            processed[n].append((tick.step, {t: list(v) for t, v in batch.items()}))
            k = tick.step
            if n == 'p':
                f.on_publish('/p')
                publish('p', '/p', f'p{k}')
            else:
                reps = (1 if k % 2 == 0 else 0) + (1 if k % 3 == 0 else 0)
                for r in range(reps):
                    f.on_publish('/q')
                    publish('q', '/q', f'q{k}.{r}')
            acks.append((n, k, dict(f.published)))

    for n in names:
        leader.on_ack(n, READY_STEP, {})
    step = 0
    issue(step)
    while step < steps:
        pending = [c for c in channels.values() if c]
        if not pending and not acks:
            raise AssertionError(f'deadlock at step {step}')
        if pending:
            chan = rng.choice(pending) if rng else pending[0]
            dest, kind, payload = chan.pop(0)
            f = followers[dest]
            if kind == 'tick':
                f.on_tick(payload)
            else:
                f.on_message(*payload)
            run(dest)
        while acks and (not pending or rng is None or rng.random() < 0.5):
            leader.on_ack(*acks.pop(0))
            if not leader.waiting_for(step):
                step += 1
                if step < steps:
                    issue(step)
            pending = [c for c in channels.values() if c]
    return processed


def test_reference_run_is_what_lockstep_promises():
    ref = _simulate(None, steps=6)
    # p at step k sees s_k and the /q q published during step k-1
    assert ref['p'][0] == (0, {'/s': ['s0'], '/q': []})
    assert ref['p'][1] == (1, {'/s': ['s1'], '/q': ['q0.0', 'q0.1']})
    assert ref['p'][2] == (2, {'/s': ['s2'], '/q': []})
    assert ref['p'][3] == (3, {'/s': ['s3'], '/q': ['q2.0']})
    assert ref['q'][0] == (0, {'/s': ['s0'], '/p': []})
    assert ref['q'][4] == (4, {'/s': ['s4'], '/p': ['p3']})
    assert [s for s, _ in ref['p']] == list(range(6))
    assert [s for s, _ in ref['q']] == list(range(6))


@pytest.mark.parametrize('seed', range(25))
def test_shuffled_delivery_processes_identical_batches(seed):
    ref = _simulate(None)
    got = _simulate(seed)
    assert got == ref
    assert len(got['p']) == len(got['q']) == 60
