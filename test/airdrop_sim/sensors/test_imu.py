"""IMU model: ideal output, specific-force convention, noise and bias statistics,
quantisation, saturation, faults, lever arm, rate, latency, dropouts, reproducibility."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from airdrop_sim.model import packed as pk
from airdrop_sim.model import state as st
from airdrop_sim.model.kinematics import payload_truth
from airdrop_sim.model.mass_properties import pack
from airdrop_sim.model.presets import load_params
from airdrop_sim.model.rotations import quat_from_euler
from airdrop_sim.sensors import imu

G = 9.80665


def quiet(**overrides) -> imu.ImuParams:
    """Ideal IMU with some error sources switched back on."""
    return dataclasses.replace(imu.ImuParams.ideal(), **overrides)


def gyro(samples):
    return np.array([s.angular_velocity_frd_radps for _, s in samples])


def accel(samples):
    return np.array([s.specific_force_frd_mps2 for _, s in samples])


# --- ideal sensor and the specific-force convention ---------------------------------------


def test_ideal_imu_reproduces_truth_exactly(truth_factory, runner):
    rng_truth = np.random.default_rng(7)
    truths = {}

    def truth_at(t):
        tr = truth_factory(t, acceleration_ned_mps2=rng_truth.normal(0, 5, 3),
                           quat_frd_to_ned=quat_from_euler(*rng_truth.uniform(-1, 1, 3)),
                           rates_frd_radps=rng_truth.normal(0, 1, 3))
        truths[t] = tr
        return tr

    params = imu.ImuParams.ideal()
    state = imu.initial_state(params, np.random.default_rng(1))
    _, out = runner(imu.step, state, params, np.random.default_rng(2), 200, 0.01,
                    truth_at=truth_at)
    assert len(out) == 200
    for t, s in out:
        assert s.t_s == t
        assert np.array_equal(s.angular_velocity_frd_radps, truths[t].rates_frd_radps)
        assert np.array_equal(s.specific_force_frd_mps2, truths[t].specific_force_frd_mps2)


def _payload_truth_at_rest(quat, joint_acceleration_ned):
    """Truth from the model's own ``payload_truth`` (payload at rest, no rotation)."""
    packed = pack(load_params('gpdas'))
    x = st.make_state([0.0, 0.0, -500.0], [0.0, 0.0, 0.0], quat, quat)
    xdot = np.zeros_like(x)
    xdot[st.JOINT_VELOCITY_NED] = joint_acceleration_ned
    return payload_truth(packed, 0.0, x, xdot), packed[pk.GRAVITY_AT]


@pytest.mark.parametrize('case, euler, acc_ned, expected', [
    ('level at rest', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, -1.0)),
    ('level at rest, heading 1 rad', (0.0, 0.0, 1.0), (0.0, 0.0, 0.0), (0.0, 0.0, -1.0)),
    ('rolled 90 deg right at rest', (math.pi / 2, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, -1.0, 0.0)),
    ('pitched 90 deg up at rest', (0.0, math.pi / 2, 0.0), (0.0, 0.0, 0.0), (1.0, 0.0, 0.0)),
    ('free fall, tilted', (0.3, -0.4, 2.0), (0.0, 0.0, G), (0.0, 0.0, 0.0)),
])
def test_specific_force_convention(case, euler, acc_ned, expected):
    truth, g = _payload_truth_at_rest(quat_from_euler(*euler), np.array(acc_ned))
    assert g == pytest.approx(G)
    params = imu.ImuParams.ideal()
    state = imu.initial_state(params, np.random.default_rng(0))
    _, out = imu.step(state, truth, params, np.random.default_rng(0))
    assert np.allclose(out[0].specific_force_frd_mps2, np.array(expected) * g, atol=1e-12), case


# --- noise and bias statistics -------------------------------------------------------------


@pytest.mark.parametrize('rate_hz', [100.0, 50.0])
def test_white_noise_sigma_is_density_times_root_rate(runner, rate_hz):
    n_g, n_a = 8.7e-5, 6.0e-4
    params = quiet(rate_hz=rate_hz, gyro_noise_density_radps_per_rthz=n_g,
                   accel_noise_density_mps2_per_rthz=n_a)
    state = imu.initial_state(params, np.random.default_rng(3))
    _, out = runner(imu.step, state, params, np.random.default_rng(4), 20_000, 1.0 / rate_hz)
    assert len(out) == 20_000
    sg = gyro(out).std(axis=0)
    sa = (accel(out) - np.array([0.0, 0.0, -G])).std(axis=0)
    assert np.allclose(sg, n_g * math.sqrt(rate_hz), rtol=0.05), sg
    assert np.allclose(sa, n_a * math.sqrt(rate_hz), rtol=0.05), sa
    assert np.all(np.abs(gyro(out).mean(axis=0)) < 4 * n_g * math.sqrt(rate_hz) / math.sqrt(2e4))


def test_turn_on_bias_sigma_over_many_seeds():
    params = quiet(gyro_bias_initial_sigma_radps=1e-3, accel_bias_initial_sigma_mps2=0.02)
    states = [imu.initial_state(params, np.random.default_rng(seed)) for seed in range(400)]
    bg = np.array([s.gyro_bias_frd_radps for s in states])
    ba = np.array([s.accel_bias_frd_mps2 for s in states])
    assert bg.std() == pytest.approx(1e-3, rel=0.1)
    assert ba.std() == pytest.approx(0.02, rel=0.1)


def test_bias_random_walk_grows_like_root_t(runner):
    k_g, k_a = 2e-6, 1e-5
    params = quiet(rate_hz=10.0, gyro_bias_random_walk_radps_per_rts=k_g,
                   accel_bias_random_walk_mps2_per_rts=k_a)
    state = imu.initial_state(params, np.random.default_rng(5))
    _, out = runner(imu.step, state, params, np.random.default_rng(6), 40_000, 0.1)
    bg = gyro(out)                                   # noise off: the output is the bias
    ba = accel(out) - np.array([0.0, 0.0, -G])
    for bias, k in ((bg, k_g), (ba, k_a)):
        spread = {}
        for lag_s in (1.0, 100.0):
            lag = int(lag_s * 10)
            spread[lag_s] = (bias[lag:] - bias[:-lag]).std()
            assert spread[lag_s] == pytest.approx(k * math.sqrt(lag_s), rel=0.3)
        # 100x the lag, 10x the spread (a constant drift rate would give 100x).
        assert 7.0 < spread[100.0] / spread[1.0] < 14.0


# --- quantisation, saturation, faults, lever arm -------------------------------------------


def test_quantisation_rounds_to_the_step(truth_factory):
    params = quiet(gyro_quantisation_radps=0.01, accel_quantisation_mps2=0.05)
    truth = truth_factory(rates_frd_radps=(0.123, -0.456, 0.0051),
                          acceleration_ned_mps2=(0.37, 0.0, 0.0))
    state = imu.initial_state(params, np.random.default_rng(0))
    _, (s,) = imu.step(state, truth, params, np.random.default_rng(0))
    assert np.allclose(s.angular_velocity_frd_radps, [0.12, -0.46, 0.01], atol=1e-15)
    assert np.allclose(s.specific_force_frd_mps2, [0.35, 0.0, -9.8], atol=1e-12)


def test_quantisation_of_default_resolution_with_noise(runner):
    params = imu.ImuParams(gyro_bias_initial_sigma_radps=0.0, accel_bias_initial_sigma_mps2=0.0)
    state = imu.initial_state(params, np.random.default_rng(0))
    _, out = runner(imu.step, state, params, np.random.default_rng(1), 200, 0.01)
    counts = gyro(out) / params.gyro_quantisation_radps
    assert np.allclose(counts, np.round(counts), atol=1e-6)
    assert len(np.unique(counts)) > 10          # the noise spans many counts


def test_saturation_clips_at_full_scale(truth_factory):
    params = imu.ImuParams.ideal()
    full_g, full_a = math.radians(2000.0), 16 * G
    assert params.gyro_range_radps == pytest.approx(full_g)
    assert params.accel_range_mps2 == pytest.approx(full_a)
    truth = truth_factory(rates_frd_radps=(50.0, -40.0, 1.0),
                          acceleration_ned_mps2=(300.0, 0.0, 0.0))
    state = imu.initial_state(params, np.random.default_rng(0))
    _, (s,) = imu.step(state, truth, params, np.random.default_rng(0))
    assert np.array_equal(s.angular_velocity_frd_radps, [full_g, -full_g, 1.0])
    assert s.specific_force_frd_mps2[0] == full_a
    assert s.specific_force_frd_mps2[2] == pytest.approx(-G)


def test_saturation_after_quantisation_never_exceeds_full_scale(truth_factory):
    params = quiet(gyro_quantisation_radps=0.3, gyro_range_radps=1.0)
    state = imu.initial_state(params, np.random.default_rng(0))
    _, (s,) = imu.step(state, truth_factory(rates_frd_radps=(1.1, -5.0, 0.95)), params,
                       np.random.default_rng(0))
    w = s.angular_velocity_frd_radps
    assert w[0] == 1.0 and w[1] == -1.0          # 1.1 rounds to 1.2, clipped to 1.0
    assert w[2] == pytest.approx(0.9, abs=1e-15)


def test_gyro_bias_step_fault(runner):
    step_radps = (0.01, -0.02, 0.005)
    params = quiet(gyro_bias_step_time_s=1.5, gyro_bias_step_frd_radps=step_radps)
    state = imu.initial_state(params, np.random.default_rng(0))
    _, out = runner(imu.step, state, params, np.random.default_rng(1), 300, 0.01)
    w = gyro(out)
    t = np.array([s.t_s for _, s in out])
    assert np.all(w[t < 1.5 - 1e-9] == 0.0)
    assert np.allclose(w[t >= 1.5 - 1e-9], step_radps, atol=1e-15)
    assert np.count_nonzero(t >= 1.5 - 1e-9) == 150


def test_fault_is_off_by_default():
    params = imu.ImuParams()
    assert params.gyro_bias_step_frd_radps == (0.0, 0.0, 0.0)


def test_lever_arm_adds_centripetal_and_tangential_acceleration(truth_factory):
    w, dw = 2.0, 0.5
    params = quiet(lever_arm_frd_m=(0.5, 0.0, 0.0))
    truth = truth_factory(rates_frd_radps=(0.0, 0.0, w),
                          angular_acceleration_frd_radps2=(0.0, 0.0, dw))
    state = imu.initial_state(params, np.random.default_rng(0))
    _, (s,) = imu.step(state, truth, params, np.random.default_rng(0))
    # alpha x r = (0, dw r, 0); w x (w x r) = (-w^2 r, 0, 0); gravity on z.
    assert np.allclose(s.specific_force_frd_mps2, [-w * w * 0.5, dw * 0.5, -G], atol=1e-12)


# --- rate, latency, dropouts, reproducibility ----------------------------------------------


@pytest.mark.parametrize('accumulate', [False, True])
def test_1000_samples_in_10_s(runner, accumulate):
    params = imu.ImuParams()
    state = imu.initial_state(params, np.random.default_rng(0))
    _, out = runner(imu.step, state, params, np.random.default_rng(1), 1000, 0.01,
                    accumulate=accumulate)
    assert len(out) == 1000
    assert all(t == s.t_s for t, s in out)


def test_rate_below_loop_rate(runner):
    params = imu.ImuParams(rate_hz=20.0)
    state = imu.initial_state(params, np.random.default_rng(0))
    _, out = runner(imu.step, state, params, np.random.default_rng(1), 1000, 0.01)
    assert len(out) == 200
    assert np.allclose(np.diff([s.t_s for _, s in out]), 0.05)


def test_latency_delays_delivery_but_keeps_the_epoch(runner):
    params = imu.ImuParams(latency_s=0.03)
    state = imu.initial_state(params, np.random.default_rng(0))
    _, out = runner(imu.step, state, params, np.random.default_rng(1), 100, 0.01)
    assert len(out) == 97
    for t, s in out:
        assert t == pytest.approx(s.t_s + 0.03, abs=1e-12)


def test_dropouts_thin_the_stream(runner):
    p = 0.2
    params = imu.ImuParams(dropout_probability=p)
    state = imu.initial_state(params, np.random.default_rng(0))
    _, out = runner(imu.step, state, params, np.random.default_rng(1), 10_000, 0.01)
    n = 10_000
    assert abs(len(out) - (1 - p) * n) < 4.5 * math.sqrt(n * p * (1 - p))


def test_same_seed_same_stream_different_seed_different(runner):
    def stream(seed):
        rng = np.random.default_rng(seed)
        params = imu.ImuParams(dropout_probability=0.1)
        state = imu.initial_state(params, rng)
        _, out = runner(imu.step, state, params, rng, 300, 0.01)
        return [(s.t_s, *s.angular_velocity_frd_radps, *s.specific_force_frd_mps2)
                for _, s in out]

    assert stream(11) == stream(11)
    assert stream(11) != stream(12)


def test_state_and_samples_are_immutable(truth_factory):
    params = imu.ImuParams()
    state = imu.initial_state(params, np.random.default_rng(0))
    new_state, (s,) = imu.step(state, truth_factory(), params, np.random.default_rng(0))
    with pytest.raises(ValueError):
        s.angular_velocity_frd_radps[0] = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        new_state.schedule = state.schedule
    assert state.schedule.next_index == 0 and new_state.schedule.next_index == 1
