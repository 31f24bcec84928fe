"""Fixed-step RK4 integration of the 9-DoF model, with touchdown as an event.

Each step samples the environment once — ISA density at the confluence point, wind at
the canopy reference point and at the payload mass centre — and holds it, with the
brake inputs, over the step.  Touchdown is the moment the bottom of the payload reaches
the ground (height above ground zero); it is located inside the step by re-integrating
from the step's start with a shorter step (secant iterations to 1e-6 s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from airdrop_sim.environment import isa_density_kgpm3
from airdrop_sim.model import packed as pk
from airdrop_sim.model import state as st
from airdrop_sim.model.accelerate import NUMPY, best
from airdrop_sim.model.mass_properties import pack
from airdrop_sim.model.params import ModelParams

ControlLaw = Callable[[float, np.ndarray], tuple]   # (t_s, x) -> (brake_left, brake_right)


@dataclass(frozen=True)
class Plant:
    """A model ready to integrate: parameters, packed constants and the kernel to use."""

    params: ModelParams
    packed: np.ndarray
    kernel: object
    ground_altitude_m: float = 0.0

    @classmethod
    def build(cls, params: ModelParams, *, compiled: bool = True,
              ground_altitude_m: float = 0.0) -> 'Plant':
        return cls(params, pack(params), best() if compiled else NUMPY, ground_altitude_m)

    @property
    def _payload_depth_m(self) -> float:
        return self.params.payload.joint_to_cg_m + 0.5 * self.params.payload.size_m[2]

    @property
    def step_s(self) -> float:
        return self.params.integration.step_s

    def env(self, t_s: float, x: np.ndarray, wind=None) -> np.ndarray:
        """Environment vector (density, wind at canopy and payload) for state x."""
        pos = x[st.JOINT_POSITION_NED]
        rho = isa_density_kgpm3(self.ground_altitude_m - pos[2])
        if wind is None:
            env = np.zeros(st.ENV_SIZE)
            env[st.ENV_DENSITY_AT] = rho
            return env
        dcm = self.kernel.quat_to_dcm
        rc = dcm(x[st.CANOPY_QUAT])
        rb = dcm(x[st.PAYLOAD_QUAT])
        p = self.packed
        canopy_at = pos + rc @ p[pk.AERO_POINT_AT:pk.AERO_POINT_AT + 3]
        payload_at = pos + rb @ p[pk.PAYLOAD_CG_AT:pk.PAYLOAD_CG_AT + 3]
        return st.make_env(rho, wind.velocity_ned(t_s, canopy_at),
                           wind.velocity_ned(t_s, payload_at))

    def derivative(self, x, controls=(0.0, 0.0), env=None):
        """(xdot, aux) at state x; env defaults to still air at the state's altitude."""
        env = self.env(0.0, x) if env is None else env
        xdot = np.empty(st.STATE_SIZE)
        aux = np.empty(pk.AUX_SIZE)
        self.kernel.rhs_into(np.asarray(x, float), np.asarray(controls, float), env,
                             self.packed, xdot, aux)
        return xdot, aux

    def payload_bottom_height_m(self, x: np.ndarray) -> float:
        """Height above ground of the payload's lowest point along its z axis [m]."""
        at = st.PAYLOAD_QUAT_AT
        qw, qx, qy, qz = x[at], x[at + 1], x[at + 2], x[at + 3]
        r22 = 1.0 - 2.0 * (qx * qx + qy * qy) / (qw * qw + qx * qx + qy * qy + qz * qz)
        return -(x[st.JOINT_POSITION_NED_AT + 2] + r22 * self._payload_depth_m)


@dataclass(frozen=True)
class Trajectory:
    """Recorded samples: times [s], states (N, 20), brake inputs (N, 2)."""

    t_s: np.ndarray
    x: np.ndarray
    controls: np.ndarray
    touchdown_s: Optional[float]

    @property
    def final(self) -> np.ndarray:
        return self.x[-1]


def _constant(controls):
    u = (float(controls[0]), float(controls[1]))
    return lambda t, x: u


def simulate(plant: Plant, x0: np.ndarray, duration_s: float, *, controls=(0.0, 0.0),
             wind=None, step_s: Optional[float] = None, record_every: int = 1,
             stop_at_touchdown: bool = True, t0_s: float = 0.0,
             progress: Optional[Callable[[float], None]] = None) -> Trajectory:
    """Integrate from x0 for duration_s (or until touchdown).

    ``controls`` is a pair of brake fractions or a callable ``(t, x) -> (left, right)``
    evaluated once per step.  ``wind`` is anything with ``velocity_ned(t, position)``.
    """
    dt = plant.step_s if step_s is None else float(step_s)
    if not (dt > 0 and math.isfinite(dt)):
        raise ValueError(f'step_s must be a positive number, got {step_s!r}')
    law = controls if callable(controls) else _constant(controls)
    x = np.array(x0, dtype=float)
    if x.shape != (st.STATE_SIZE,) or not np.all(np.isfinite(x)):
        raise ValueError('x0 must be a finite state vector of size 20')
    n_steps = int(math.ceil(duration_s / dt - 1e-9))
    ts, xs, us = [t0_s], [x.copy()], []
    k = plant.kernel
    p = plant.packed
    touchdown = None
    t = t0_s
    last = None
    u = None
    for i in range(n_steps):
        lr = tuple(law(t, x))
        if lr != last:
            u = _checked_controls(lr, t)
            last = lr
        env = plant.env(t, x, wind)
        x_new = k.rk4_step(x, u, env, p, dt)
        if not math.isfinite(x_new.sum()):
            raise FloatingPointError(f'state became non-finite at t = {t + dt:.3f} s')
        if stop_at_touchdown and plant.payload_bottom_height_m(x_new) <= 0.0:
            tau = touchdown_step_s(plant, x, u, env, dt)
            x = k.rk4_step(x, u, env, p, tau)
            t += tau
            touchdown = t
            ts.append(t)
            xs.append(x.copy())
            us.append(u)
            break
        x = x_new
        t = t0_s + (i + 1) * dt
        if (i + 1) % record_every == 0:
            ts.append(t)
            xs.append(x.copy())
            us.append(u)
        if progress is not None and (i + 1) % 1000 == 0:
            progress(t)
    if u is None:
        u = _checked_controls(law(t, x), t)
    us.insert(0, us[0] if us else u)
    return Trajectory(np.array(ts), np.array(xs), np.array(us[:len(ts)]), touchdown)


def _checked_controls(lr, t) -> np.ndarray:
    u = np.asarray(lr, dtype=float)
    # NaN fails both comparisons, so it is refused too.
    if u.shape != (2,) or not (0.0 <= u[0] <= 1.0 and 0.0 <= u[1] <= 1.0):
        raise ValueError(f'brake inputs must be two fractions in [0, 1], got {lr!r} at t = {t} s')
    return u


def touchdown_step_s(plant: Plant, x, u, env, dt) -> float:
    """Step length in (0, dt] at which the payload bottom reaches the ground."""
    k, p = plant.kernel, plant.packed
    h0 = plant.payload_bottom_height_m(x)
    lo, hi = 0.0, dt
    h_lo, h_hi = h0, plant.payload_bottom_height_m(k.rk4_step(x, u, env, p, dt))
    tau = dt
    for _ in range(30):
        tau = lo + (hi - lo) * h_lo / (h_lo - h_hi) if h_lo != h_hi else 0.5 * (lo + hi)
        tau = min(max(tau, lo + 1e-12), hi)
        h = plant.payload_bottom_height_m(k.rk4_step(x, u, env, p, tau))
        if abs(h) < 1e-9 or hi - lo < 1e-6:
            break
        if h > 0:
            lo, h_lo = tau, h
        else:
            hi, h_hi = tau, h
    return tau


def simulate_adaptive(plant: Plant, x0: np.ndarray, duration_s: float, *,
                      controls=(0.0, 0.0), wind=None, method: str = 'DOP853',
                      rtol: float = 1e-9, atol: float = 1e-9, t0_s: float = 0.0,
                      max_step_s: float = np.inf) -> Trajectory:
    """Integrate with one of scipy's adaptive integrators, touchdown as a terminal event.

    The environment is sampled at every evaluation (no hold over a step), so this is
    also the reference the fixed-step RK4 is checked against.  Quaternions are
    renormalised only inside the kernel's rotation matrices, so keep the tolerances tight.
    """
    from scipy.integrate import solve_ivp

    law = controls if callable(controls) else _constant(controls)
    xdot = np.empty(st.STATE_SIZE)
    aux = np.empty(pk.AUX_SIZE)

    def f(t, x):
        u = _checked_controls(law(t, x), t)
        plant.kernel.rhs_into(x, u, plant.env(t, x, wind), plant.packed, xdot, aux)
        return xdot.copy()

    def ground(t, x):
        return plant.payload_bottom_height_m(x)
    ground.terminal = True
    ground.direction = -1

    sol = solve_ivp(f, (t0_s, t0_s + duration_s), np.asarray(x0, float), method=method,
                    rtol=rtol, atol=atol, events=ground, max_step=max_step_s)
    if sol.status == -1:
        raise RuntimeError(f'{method} failed: {sol.message}')
    xs = sol.y.T.copy()
    for at in (st.CANOPY_QUAT_AT, st.PAYLOAD_QUAT_AT):
        xs[:, at:at + 4] /= np.linalg.norm(xs[:, at:at + 4], axis=1, keepdims=True)
    us = np.array([_checked_controls(law(t, x), t) for t, x in zip(sol.t, xs)])
    touchdown = float(sol.t_events[0][0]) if len(sol.t_events[0]) else None
    return Trajectory(sol.t.copy(), xs, us, touchdown)
