"""Shared helpers of the sensor tests: truth records and a loop that steps one sensor."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from airdrop_sim.model.kernel import quat_to_dcm
from airdrop_sim.model.kinematics import PayloadTruth

G_MPS2 = 9.80665


def make_truth(t_s=0.0, position_ned_m=(0.0, 0.0, -1000.0), velocity_ned_mps=(0.0, 0.0, 0.0),
               acceleration_ned_mps2=(0.0, 0.0, 0.0), quat_frd_to_ned=(1.0, 0.0, 0.0, 0.0),
               rates_frd_radps=(0.0, 0.0, 0.0), angular_acceleration_frd_radps2=(0.0, 0.0, 0.0),
               gravity_mps2=G_MPS2) -> PayloadTruth:
    """A truth record; the specific force is R^T (a - g) as in ``kinematics.payload_truth``."""
    q = np.asarray(quat_frd_to_ned, float)
    a = np.asarray(acceleration_ned_mps2, float)
    f = quat_to_dcm(q).T @ (a - np.array([0.0, 0.0, gravity_mps2]))
    return PayloadTruth(float(t_s), np.asarray(position_ned_m, float),
                        np.asarray(velocity_ned_mps, float), a, q,
                        np.asarray(rates_frd_radps, float),
                        np.asarray(angular_acceleration_frd_radps2, float), f, gravity_mps2)


def run_sensor(step, state, params, rng, n_steps, dt_s, truth=None, truth_at=None,
               accumulate=False, **step_kw):
    """Step a sensor ``n_steps`` times at loop step ``dt_s`` from t = 0.

    The loop time is ``k * dt_s`` or, with ``accumulate``, ``t += dt_s`` (drifting by
    round-off like a naive simulation loop). The truth is ``truth`` with its time
    replaced, or ``truth_at(t)``.

    Returns:
        (final state, list of (loop time, sample) in delivery order).
    """
    base = truth if truth is not None else make_truth()
    out = []
    t = 0.0
    for k in range(n_steps):
        if not accumulate:
            t = k * dt_s
        tr = truth_at(t) if truth_at is not None else dataclasses.replace(base, t_s=t)
        state, samples = step(state, tr, params, rng, **step_kw)
        out.extend((t, s) for s in samples)
        if accumulate:
            t += dt_s
    return state, out


@pytest.fixture
def truth_factory():
    return make_truth


@pytest.fixture
def runner():
    return run_sensor
