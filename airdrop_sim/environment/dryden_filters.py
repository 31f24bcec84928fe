"""Exactly discretised Dryden forming filters, in time scaled by T = L / V.

With the dimensionless time s' = s T (T = L / V, L the scale length, V the
nominal airspeed), the Dryden shapes driven by unit-intensity white noise are

* longitudinal (u):   H(s) = sqrt(2) / (1 + s)
* lateral/vertical (v, w): H(s) = (1 + sqrt(3) s) / (1 + s)^2,
  realised as A = [[0, 1], [-1, -2]], B = [0, 1]^T, C = [1, sqrt(3)],

both with unit stationary variance and autocorrelations

* u: R(x) = exp(-x),   v, w: R(x) = (1 - x/2) exp(-x),   x = lag / T,

which are the MIL-F-8785C Dryden correlation functions. Multiplying by sigma
gives the physical velocity.

Each filter is sampled exactly at step tau = dt / T (zero-order hold is not
involved: the continuous process is sampled, so variance and correlation at
the sample instants are exact for any tau):

    x[k+1] = phi x[k] + g n[k],   y[k] = c . x[k],   n[k] ~ N(0, I),

phi = expm(A tau) and g a Cholesky factor of the exact noise covariance
Qd = integral_0^tau expm(A s) B B^T expm(A^T s) ds (closed form through the
regularised incomplete gamma function, accurate for tiny tau).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import cholesky
from scipy.signal import lfilter
from scipy.special import gammainc

__all__ = [
    'FormingFilter',
    'lateral_autocorrelation',
    'lateral_filter',
    'longitudinal_autocorrelation',
    'longitudinal_filter',
    'stationary_cross_covariance',
]

_SQRT3 = math.sqrt(3.0)


@dataclass(frozen=True, eq=False)
class FormingFilter:
    """One exactly sampled forming filter with unit-variance stationary output.

    Attributes:
        tau: sample step over time constant, dt / T [-].
        phi: state transition over one step, shape (n, n).
        g: noise input matrix, shape (n, n); g g^T is the exact step noise covariance.
        c: output row, shape (n,).
        p: stationary state covariance, shape (n, n); c p c^T = 1.
        nilpotent: N = A + I (so expm(A t) = exp(-t) (I + t N) exactly), shape (n, n).
    """

    tau: float
    phi: np.ndarray
    g: np.ndarray
    c: np.ndarray
    p: np.ndarray
    nilpotent: np.ndarray

    @property
    def order(self) -> int:
        return self.phi.shape[0]

    def transfer_coefficients(self) -> tuple[list[np.ndarray], np.ndarray]:
        """Numerators (one per noise input) and common denominator in z^-1 for `lfilter`."""
        n = self.order
        if n == 1:
            den = np.array([1.0, -self.phi[0, 0]])
            return [np.array([0.0, self.c[0] * self.g[0, 0]])], den
        phi, c = self.phi, self.c
        den = np.array([1.0, -np.trace(phi), np.linalg.det(phi)])
        # c adj(zI - phi) g_i = z (c g_i) + c [[-phi11, phi01], [phi10, -phi00]] g_i
        adj0 = np.array([[-phi[1, 1], phi[0, 1]], [phi[1, 0], -phi[0, 0]]])
        nums = [np.array([0.0, c @ self.g[:, i], c @ adj0 @ self.g[:, i]]) for i in range(n)]
        return nums, den

    def forced_response(self, noise: np.ndarray) -> np.ndarray:
        """Output y[0..N-1] from zero initial state for noise of shape (N, n).

        y[k] depends on noise[0..k-1] only (y[0] = 0).
        """
        nums, den = self.transfer_coefficients()
        out = np.zeros(noise.shape[0])
        for i, num in enumerate(nums):
            out += lfilter(num, den, noise[:, i])
        return out

    def free_response(self, x0: np.ndarray, n_steps: int) -> np.ndarray:
        """Output c phi^k x0 for k = 0..n_steps-1, in closed form (no recursion)."""
        k_tau = self.tau * np.arange(n_steps)
        decay = np.exp(-k_tau)
        if self.order == 1:
            return decay * (self.c[0] * x0[0])
        return decay * (self.c @ x0 + k_tau * (self.c @ self.nilpotent @ x0))

    def simulate_loop(self, x0: np.ndarray, noise: np.ndarray) -> np.ndarray:
        """Reference state-space recursion (slow; for tests): y[k] = c x[k]."""
        x = np.array(x0, dtype=float)
        out = np.empty(noise.shape[0])
        for k in range(noise.shape[0]):
            out[k] = self.c @ x
            x = self.phi @ x + self.g @ noise[k]
        return out


def longitudinal_filter(tau: float) -> FormingFilter:
    """Exactly sampled u filter sqrt(2)/(1+s) for step tau = dt/T > 0."""
    a = math.exp(-tau)
    q = -math.expm1(-2.0 * tau)         # 1 - a^2, accurate for small tau
    return FormingFilter(
        tau=tau, phi=np.array([[a]]), g=np.array([[math.sqrt(q)]]),
        c=np.array([1.0]), p=np.array([[1.0]]), nilpotent=np.zeros((1, 1)))


def lateral_filter(tau: float) -> FormingFilter:
    """Exactly sampled v/w filter (1 + sqrt(3) s)/(1 + s)^2 for step tau = dt/T > 0."""
    nil = np.array([[1.0, 1.0], [-1.0, -1.0]])          # A + I, nilpotent
    phi = math.exp(-tau) * (np.eye(2) + tau * nil)
    # expm(A s) B = exp(-s) [s, 1 - s]^T, so Qd needs I_m = int_0^tau s^m e^{-2s} ds
    # = m! / 2^(m+1) * P(m+1, 2 tau) with P the regularised lower incomplete gamma.
    i0 = 0.5 * gammainc(1.0, 2.0 * tau)
    i1 = 0.25 * gammainc(2.0, 2.0 * tau)
    i2 = 0.25 * gammainc(3.0, 2.0 * tau)
    qd = np.array([[i2, i1 - i2], [i1 - i2, i0 - 2.0 * i1 + i2]])
    g = cholesky(qd, lower=True)
    return FormingFilter(
        tau=tau, phi=phi, g=g, c=np.array([1.0, _SQRT3]), p=0.25 * np.eye(2),
        nilpotent=nil)


def longitudinal_autocorrelation(lag_over_time_constant):
    """Dryden u autocorrelation exp(-x) at x = lag / T (scalar or array)."""
    return np.exp(-np.asarray(lag_over_time_constant, dtype=float))


def lateral_autocorrelation(lag_over_time_constant):
    """Dryden v/w autocorrelation (1 - x/2) exp(-x) at x = lag / T (scalar or array)."""
    x = np.abs(np.asarray(lag_over_time_constant, dtype=float))
    return (1.0 - 0.5 * x) * np.exp(-x)


def stationary_cross_covariance(f1: FormingFilter, f2: FormingFilter) -> np.ndarray:
    """Stationary E[x1 x2^T] of two filters driven by the SAME noise sequence.

    Solves the Stein equation X = phi1 X phi2^T + g1 g2^T, shape (n1, n2).
    With f1 is f2 this returns the stationary covariance of the filter.
    """
    n1, n2 = f1.order, f2.order
    rhs = (f1.g @ f2.g.T).reshape(-1, order='F')
    lhs = np.eye(n1 * n2) - np.kron(f2.phi, f1.phi)
    return np.linalg.solve(lhs, rhs).reshape((n1, n2), order='F')
