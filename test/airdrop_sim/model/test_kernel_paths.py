"""The numba-compiled kernel and the pure-numpy kernel compute the same model.

Both are built from the same source (``airdrop_sim.model.accelerate``); these tests
catch anything numba types or rounds differently (integer division, in-place aliasing,
branches the compiled path takes differently, FMA contraction, ...).
"""
from __future__ import annotations

import math
import zlib

import numpy as np
import pytest

from airdrop_sim.analysis.trim import trim_glide
from airdrop_sim.model import accelerate
from airdrop_sim.model import packed as pk
from airdrop_sim.model import state as st
from airdrop_sim.model.presets import load_params, preset_names
from airdrop_sim.model.simulate import Plant, simulate

pytestmark = pytest.mark.skipif(
    accelerate.COMPILED is None,
    reason='numba kernel unavailable (numba not installed, failed to compile, or '
           'AIRDROP_NO_NUMBA set): nothing to compare the numpy kernel with')

RHS_TOLERANCE = 1e-12
SIMULATION_TOLERANCE = 1e-9


def plants(name):
    params = load_params(name)
    compiled = Plant.build(params, compiled=True)
    numpy_ = Plant.build(params, compiled=False)
    assert compiled.kernel is accelerate.COMPILED
    assert numpy_.kernel is accelerate.NUMPY
    assert np.array_equal(compiled.packed, numpy_.packed)
    return compiled, numpy_


def random_case(rng, kind):
    """(x, controls, env) of a given kind; all attitudes and rates random."""
    q_c, q_b = rng.normal(size=4), rng.normal(size=4)
    rates_c, rates_b = rng.normal(scale=1.0, size=3), rng.normal(scale=1.0, size=3)
    velocity = rng.normal(scale=10.0, size=3)
    wind_c, wind_b = rng.normal(scale=5.0, size=3), rng.normal(scale=5.0, size=3)
    if kind == 'aligned':               # relative rotation zero: the small-angle branch
        q_b = q_c.copy()
    elif kind == 'still_air_at_rest':   # zero airspeed at the canopy: the speed < 1e-9 branch
        velocity = np.zeros(3)
        rates_c = np.zeros(3)
        wind_c = np.zeros(3)
        wind_b = np.zeros(3)
    elif kind == 'slow':                # airspeed below MIN_AIRSPEED_MPS
        wind_c = velocity + rng.normal(scale=0.02, size=3)
        rates_c = np.zeros(3)
    elif kind == 'fast_tumble':
        rates_c, rates_b = rng.normal(scale=5.0, size=3), rng.normal(scale=5.0, size=3)
    x = st.make_state(rng.normal(scale=200.0, size=3), velocity, q_c, q_b, rates_c, rates_b)
    env = st.make_env(rng.uniform(0.3, 1.3), wind_c, wind_b)
    controls = rng.uniform(0.0, 1.0, size=2)
    return x, controls, env


def assert_close(a, b, tolerance, what):
    """|a - b| <= tolerance * max|a| over the vector (relative to its own size)."""
    scale = max(np.max(np.abs(a)), 1e-300)
    err = np.max(np.abs(a - b))
    assert err <= tolerance * scale, f'{what}: max diff {err:.3g}, scale {scale:.3g}'


BLOCKS = {
    'joint acceleration': st.JOINT_VELOCITY_NED,
    'quaternion rates': slice(st.CANOPY_QUAT.start, st.PAYLOAD_QUAT.stop),
    'canopy angular acceleration': st.CANOPY_RATES_FRD,
    'payload angular acceleration': st.PAYLOAD_RATES_FRD,
}


@pytest.mark.parametrize('name', preset_names())
@pytest.mark.parametrize('kind', ['random', 'aligned', 'still_air_at_rest', 'slow',
                                  'fast_tumble'])
def test_rhs_agrees_at_random_states(name, kind):
    compiled, numpy_ = plants(name)
    rng = np.random.default_rng(zlib.crc32(f'{name}/{kind}'.encode()))
    for _ in range(40):
        x, u, env = random_case(rng, kind)
        xdot_c, aux_c = compiled.derivative(x, u, env)
        xdot_n, aux_n = numpy_.derivative(x, u, env)
        assert np.all(np.isfinite(xdot_c)) and np.all(np.isfinite(aux_c))
        assert np.array_equal(xdot_c[st.JOINT_POSITION_NED], x[st.JOINT_VELOCITY_NED])
        for what, block in BLOCKS.items():
            assert_close(xdot_c[block], xdot_n[block], RHS_TOLERANCE, what)
        assert_close(aux_c[pk.AUX_JOINT_FORCE_NED_AT:pk.AUX_JOINT_FORCE_NED_AT + 3],
                     aux_n[pk.AUX_JOINT_FORCE_NED_AT:pk.AUX_JOINT_FORCE_NED_AT + 3],
                     RHS_TOLERANCE, 'joint force')
        for at in range(pk.AUX_AIRSPEED_AT, pk.AUX_SIZE):
            assert aux_c[at] == pytest.approx(aux_n[at], rel=RHS_TOLERANCE,
                                              abs=RHS_TOLERANCE * 1e-6), at


@pytest.mark.parametrize('name', preset_names())
def test_rk4_step_agrees(name):
    compiled, numpy_ = plants(name)
    rng = np.random.default_rng(7)
    for _ in range(20):
        x, u, env = random_case(rng, 'random')
        a = compiled.kernel.rk4_step(x, u, env, compiled.packed, 0.01)
        b = numpy_.kernel.rk4_step(x, u, env, numpy_.packed, 0.01)
        assert_close(a, b, RHS_TOLERANCE, 'rk4 step')
        # both leave unit quaternions
        for q in (st.CANOPY_QUAT, st.PAYLOAD_QUAT):
            assert np.linalg.norm(a[q]) == pytest.approx(1.0, abs=1e-15)
            assert np.linalg.norm(b[q]) == pytest.approx(1.0, abs=1e-15)


class SwirlWind:
    """A wind that varies in time and space, so both paths see changing environments."""

    def velocity_ned(self, t_s, position_ned):
        n, e, d = position_ned
        return np.array([4.0 + 0.01 * e + math.sin(0.3 * t_s), -3.0 - 0.01 * n,
                         0.5 * math.cos(0.5 * t_s + 0.001 * d)])


def steering(t_s, x):
    """A control law reading the state: turn right, then flare on a schedule."""
    right = 0.5 if t_s > 4.0 else 0.1
    both = 0.4 if t_s > 14.0 else 0.0
    yaw_rate = x[st.CANOPY_RATES_FRD_AT + 2]
    return (min(1.0, both + max(0.0, -yaw_rate)), min(1.0, right + both))


@pytest.mark.parametrize('name', preset_names())
def test_twenty_second_simulation_agrees(name):
    compiled, numpy_ = plants(name)
    trim = trim_glide(compiled, 1200.0, 0.1)
    x0 = trim.state.copy()
    x0[st.CANOPY_RATES_FRD] += [0.2, 0.05, -0.1]
    x0[st.PAYLOAD_RATES_FRD] += [-0.1, 0.2, 0.3]
    wind = SwirlWind()
    a = simulate(compiled, x0, 20.0, controls=steering, wind=wind, stop_at_touchdown=False)
    b = simulate(numpy_, x0, 20.0, controls=steering, wind=wind, stop_at_touchdown=False)
    assert a.x.shape == b.x.shape == (2001, st.STATE_SIZE)
    assert np.array_equal(a.t_s, b.t_s)
    assert_close(a.controls, b.controls, SIMULATION_TOLERANCE, 'controls')
    travelled = np.max(np.abs(a.x[:, st.JOINT_POSITION_NED] - x0[st.JOINT_POSITION_NED]))
    position_err = np.max(np.abs(a.x[:, st.JOINT_POSITION_NED] - b.x[:, st.JOINT_POSITION_NED]))
    assert position_err <= SIMULATION_TOLERANCE * travelled
    for what, block in (('joint velocity', st.JOINT_VELOCITY_NED),
                        ('quaternions', slice(st.CANOPY_QUAT.start, st.PAYLOAD_QUAT.stop)),
                        ('rates', slice(st.CANOPY_RATES_FRD.start, st.PAYLOAD_RATES_FRD.stop))):
        assert_close(a.x[:, block], b.x[:, block], SIMULATION_TOLERANCE, what)
    # the run did steer: a real turn and a real flare happened
    assert np.ptp(a.controls[:, 1]) > 0.3
    assert abs(a.final[st.CANOPY_RATES_FRD_AT + 2]) > 1e-3
