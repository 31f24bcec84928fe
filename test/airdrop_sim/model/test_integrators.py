"""Fixed-step RK4 against scipy's adaptive DOP853, and touchdown as an event."""

import numpy as np
import pytest

from airdrop_sim.analysis.trim import trim_glide
from airdrop_sim.model import state as st
from airdrop_sim.model.presets import load_params
from airdrop_sim.model.simulate import Plant, simulate, simulate_adaptive


@pytest.fixture(scope='module')
def snowflake():
    plant = Plant.build(load_params('snowflake'))
    return plant, trim_glide(plant, 60.0).state


def _turning(t, x):
    return (0.0, 0.3) if t >= 2.0 else (0.0, 0.0)


def test_rk4_converges_to_the_adaptive_solution(snowflake):
    plant, x0 = snowflake
    ref = simulate_adaptive(plant, x0, 8.0, controls=_turning)
    errors = []
    for dt in (0.02, 0.01, 0.005):
        traj = simulate(plant, x0, 8.0, controls=_turning, step_s=dt)
        errors.append(np.max(np.abs(traj.final[st.JOINT_POSITION_NED]
                                    - ref.final[st.JOINT_POSITION_NED])))
    # The brake step at t = 2 s falls on a step boundary for all three steps.  RK4 holds
    # the environment (here: the density at the step's start) over each step, so the
    # error is first order in the step, and small: ~1e-4 m at 0.02 s after 8 s.
    assert errors[-1] < 5e-5
    assert 1.7 < errors[0] / errors[1] < 2.3 and 1.7 < errors[1] / errors[2] < 2.3


def test_touchdown_event_agrees_between_integrators(snowflake):
    plant, x0 = snowflake
    rk4 = simulate(plant, x0, 60.0, step_s=0.005)
    ref = simulate_adaptive(plant, x0, 60.0)
    assert rk4.touchdown_s is not None and ref.touchdown_s is not None
    assert rk4.touchdown_s == pytest.approx(ref.touchdown_s, abs=2e-3)
    assert plant.payload_bottom_height_m(rk4.final) == pytest.approx(0.0, abs=1e-6)
    assert plant.payload_bottom_height_m(ref.final) == pytest.approx(0.0, abs=1e-6)
    assert rk4.t_s[-1] == pytest.approx(rk4.touchdown_s)


def test_bad_brake_input_is_refused(snowflake):
    plant, x0 = snowflake
    with pytest.raises(ValueError, match='brake inputs must be two fractions'):
        simulate(plant, x0, 1.0, controls=(0.0, float('nan')))
    with pytest.raises(ValueError, match='brake inputs must be two fractions'):
        simulate(plant, x0, 1.0, controls=lambda t, x: (0.0, 1.5) if t > 0.5 else (0.0, 0.0))
