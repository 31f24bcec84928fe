"""The forecast floor: checked against the closed form of a first-order (u) filter's
integral, and for the order of the three knowledges on a descent."""
import math

import numpy as np
import pytest

from airdrop_sim.drop.forecast_floor import forecast_residual_wind_axes_m
from airdrop_sim.environment.dryden import DrydenTurbulence, dryden_scales
from airdrop_sim.environment.turbulence_field import TURBULENCE_HEIGHTS_M

TURB = DrydenTurbulence(level='moderate', airspeed_mps=7.8, duration_s=100.0)
H_NODE = TURBULENCE_HEIGHTS_M[3]          # on a reference height: no interpolation
T_S = 12.0
N_STEPS = int(round(T_S / TURB.sample_period_s))


def _u_scale():
    s = dryden_scales('moderate', H_NODE)
    return s.sigma_u_mps, s.length_u_m / TURB.airspeed_mps


def _var_from_zero(sigma, tau, t):
    """Var of the integral over t of an exponentially correlated process started at 0."""
    return 2 * sigma**2 * tau * (t - 2 * tau * (1 - math.exp(-t / tau))
                                 + 0.5 * tau * (1 - math.exp(-2 * t / tau)))


def _var_stationary(sigma, tau, t):
    return 2 * sigma**2 * tau * (t - tau * (1 - math.exp(-t / tau)))


@pytest.mark.parametrize('knowledge, closed_form', [
    ('field_state', _var_from_zero), ('payload_wind', _var_from_zero),
    ('nothing', _var_stationary)])
def test_along_wind_variance_matches_the_closed_form(knowledge, closed_form):
    # at one height the u filter's state is the wind itself, so knowing the payload's
    # wind is knowing the state; the integral is sampled with the rectangle rule
    miss = forecast_residual_wind_axes_m(np.full(N_STEPS, H_NODE), TURB, knowledge,
                                         n_draws=6000, rng=np.random.default_rng(1))
    sigma, tau = _u_scale()
    want = closed_form(sigma, tau, T_S)
    assert np.var(miss[:, 0]) == pytest.approx(want, rel=0.08)


def test_knowing_the_state_takes_back_what_the_closed_forms_say():
    # the two closed forms differ by more than the tolerance above, so a swap of the
    # knowledges would fail there; here the ratio itself is checked on the draws
    def var(knowledge):
        miss = forecast_residual_wind_axes_m(np.full(N_STEPS, H_NODE), TURB, knowledge,
                                             n_draws=6000, rng=np.random.default_rng(2))
        return np.var(miss[:, 0])
    sigma, tau = _u_scale()
    want = _var_from_zero(sigma, tau, T_S) / _var_stationary(sigma, tau, T_S)
    assert want < 0.6
    assert var('field_state') / var('nothing') == pytest.approx(want, rel=0.12)


def _descent_miss(knowledge, **kw):
    heights = np.linspace(60.0, 0.5, 300)          # 15 s at about 4 m/s
    miss = forecast_residual_wind_axes_m(heights, TURB, knowledge, n_draws=3000,
                                         rng=np.random.default_rng(7), **kw)
    return float(np.median(np.hypot(miss[:, 0], miss[:, 1])))


def test_more_knowledge_leaves_less_on_a_descent():
    nothing, payload, state = (_descent_miss(k) for k in
                               ('nothing', 'payload_wind', 'field_state'))
    assert state <= payload * 1.03
    assert payload < 0.85 * nothing


def test_vertical_gusts_move_the_landing_through_the_flight_time():
    heights = np.linspace(60.0, 0.5, 300)
    def spread(vg):
        miss = forecast_residual_wind_axes_m(heights, TURB, 'field_state',
                                             ground_velocity_uv_mps=vg, sink_mps=4.0,
                                             n_draws=3000, rng=np.random.default_rng(7))
        return miss.std(axis=0)
    still, moving = spread((0.0, 0.0)), spread((-10.0, 0.0))
    assert moving[0] > 1.3 * still[0]            # along the ground velocity
    assert moving[1] == pytest.approx(still[1])  # not across it


def test_no_turbulence_leaves_nothing():
    calm = DrydenTurbulence(level='none', airspeed_mps=7.8, duration_s=100.0)
    miss = forecast_residual_wind_axes_m(np.linspace(50, 1, 100), calm, 'nothing',
                                         n_draws=50)
    assert np.all(miss == 0.0)


@pytest.mark.parametrize('kwargs, field', [
    ({'knowledge': 'oracle'}, 'knowledge'),
    ({'heights_agl_m': [10.0, float('nan')]}, 'heights_agl_m'),
    ({'heights_agl_m': [10.0]}, 'heights_agl_m'),
    ({'sink_mps': 0.0}, 'sink_mps'),
    ({'ground_velocity_uv_mps': (1.0,)}, 'ground_velocity_uv_mps'),
    ({'n_draws': 5}, 'n_draws'),
])
def test_bad_input_is_named(kwargs, field):
    args = {'heights_agl_m': [20.0, 10.0], 'turbulence': TURB, 'knowledge': 'nothing'}
    args.update(kwargs)
    with pytest.raises(ValueError, match=field):
        forecast_residual_wind_axes_m(**args)
