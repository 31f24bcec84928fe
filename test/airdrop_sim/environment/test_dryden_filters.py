"""Exact discretisation of the Dryden forming filters."""
import numpy as np
import pytest
from scipy.linalg import expm

from airdrop_sim.environment.dryden_filters import (
    lateral_autocorrelation, lateral_filter, longitudinal_autocorrelation, longitudinal_filter,
    stationary_cross_covariance)

TAUS = [1e-6, 1e-3, 0.05, 0.5, 3.0]


def _van_loan(a, b, tau):
    """(phi, Qd) of dx = A x dt + B dW by Van Loan's matrix exponential."""
    n = a.shape[0]
    m = np.zeros((2 * n, 2 * n))
    m[:n, :n] = -a
    m[:n, n:] = b @ b.T
    m[n:, n:] = a.T
    e = expm(m * tau)
    phi = e[n:, n:].T
    return phi, phi @ e[:n, n:]


@pytest.mark.parametrize('tau', TAUS)
def test_lateral_filter_matches_van_loan(tau):
    f = lateral_filter(tau)
    phi, qd = _van_loan(np.array([[0.0, 1.0], [-1.0, -2.0]]), np.array([[0.0], [1.0]]), tau)
    np.testing.assert_allclose(f.phi, phi, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(f.g @ f.g.T, qd, rtol=1e-6, atol=1e-22)


@pytest.mark.parametrize('tau', TAUS)
def test_longitudinal_filter_matches_van_loan(tau):
    f = longitudinal_filter(tau)
    phi, qd = _van_loan(np.array([[-1.0]]), np.array([[np.sqrt(2.0)]]), tau)
    np.testing.assert_allclose(f.phi, phi, rtol=1e-12)
    np.testing.assert_allclose(f.g @ f.g.T, qd, rtol=1e-8)


@pytest.mark.parametrize('tau', TAUS)
@pytest.mark.parametrize('make, acf', [(longitudinal_filter, longitudinal_autocorrelation),
                                       (lateral_filter, lateral_autocorrelation)])
def test_unit_variance_and_dryden_correlation(tau, make, acf):
    f = make(tau)
    p = stationary_cross_covariance(f, f)
    np.testing.assert_allclose(p, f.p, atol=1e-9)
    assert f.c @ f.p @ f.c == pytest.approx(1.0, abs=1e-12)
    x = f.p
    for k in range(4):          # R(k tau) = c phi^k P c^T
        assert f.c @ x @ f.c == pytest.approx(float(acf(k * tau)), abs=1e-10)
        x = f.phi @ x


def test_lateral_autocorrelation_shape():
    assert float(lateral_autocorrelation(0.0)) == 1.0
    assert float(lateral_autocorrelation(2.0)) == 0.0        # (1 - x/2) e^-x crosses zero at 2 T
    assert float(lateral_autocorrelation(1.0)) == pytest.approx(0.5 * np.exp(-1.0))


@pytest.mark.parametrize('tau', [3e-6, 0.01, 0.8])
@pytest.mark.parametrize('make', [longitudinal_filter, lateral_filter])
def test_lfilter_path_equals_state_space_loop(tau, make):
    f = make(tau)
    rng = np.random.default_rng(11)
    noise = rng.standard_normal((3000, f.order))
    x0 = rng.standard_normal(f.order) * 0.5
    fast = f.forced_response(noise) + f.free_response(x0, 3000)
    np.testing.assert_allclose(fast, f.simulate_loop(x0, noise), rtol=0, atol=1e-8)
