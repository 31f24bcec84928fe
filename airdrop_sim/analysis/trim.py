"""Steady straight glide of the 9-DoF model at an altitude and symmetric brake."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from airdrop_sim.environment import isa_density_kgpm3
from airdrop_sim.model import state as st
from airdrop_sim.model.rotations import quat_from_euler
from airdrop_sim.model.simulate import Plant


class TrimError(RuntimeError):
    """No steady glide was found for the requested condition."""


@dataclass(frozen=True)
class Trim:
    """A steady glide.  u, w: joint velocity in the canopy frame (seed 000 Table 3)."""

    altitude_m: float
    brake_sym: float
    density_kgpm3: float
    airspeed_mps: float
    u_mps: float
    w_mps: float
    horizontal_speed_mps: float
    descent_speed_mps: float
    glide_ratio: float
    alpha_deg: float
    theta_deg: float            # canopy pitch
    payload_theta_deg: float
    state: np.ndarray
    residual: float

    def summary(self) -> dict:
        keys = ('airspeed_mps', 'u_mps', 'w_mps', 'horizontal_speed_mps',
                'descent_speed_mps', 'glide_ratio', 'alpha_deg', 'theta_deg')
        return {k: float(getattr(self, k)) for k in keys}


def glide_state(speed_mps, path_angle_rad, canopy_pitch_rad, payload_pitch_rad,
                altitude_m, heading_rad=0.0) -> np.ndarray:
    """State of a straight glide northwards-rotated by heading; path angle > 0 descends."""
    ch, sh = math.cos(heading_rad), math.sin(heading_rad)
    vh = speed_mps * math.cos(path_angle_rad)
    return st.make_state([0.0, 0.0, -altitude_m],
                         [vh * ch, vh * sh, speed_mps * math.sin(path_angle_rad)],
                         quat_from_euler(0.0, canopy_pitch_rad, heading_rad),
                         quat_from_euler(0.0, payload_pitch_rad, heading_rad))


def trim_glide(plant: Plant, altitude_m: float = 0.0, brake_sym: float = 0.0) -> Trim:
    """Solve for speed, path angle and both pitch angles of a steady glide.

    The ground altitude of the plant is taken as zero for this (altitude is MSL).
    """
    if not 0.0 <= brake_sym <= 1.0:
        raise ValueError(f'brake_sym must be in [0, 1], got {brake_sym}')
    rho = isa_density_kgpm3(altitude_m)
    env = st.make_env(rho)
    u = (brake_sym, brake_sym)
    par = plant.params
    weight = par.total_mass_kg * par.gravity_mps2
    v0 = math.sqrt(2 * weight / (rho * par.canopy.area_m2 * 0.75))
    mu = math.radians(par.canopy.rigging_angle_deg)

    def residual(z):
        x = glide_state(z[0], z[1], z[2], z[3], altitude_m)
        xdot, _ = plant.derivative(x, u, env)
        a = xdot[st.JOINT_VELOCITY_NED]
        return np.array([a[0], a[2], xdot[st.CANOPY_RATES_FRD][1],
                         xdot[st.PAYLOAD_RATES_FRD][1]])

    best = None
    for gamma0 in (0.25, 0.4, 0.6):
        sol = least_squares(residual, [v0, gamma0, -mu - 0.05, 0.0], xtol=1e-14,
                            ftol=1e-14, gtol=1e-14,
                            bounds=([0.5, 0.0, -1.2, -1.2], [200.0, 1.5, 1.2, 1.2]))
        if best is None or sol.cost < best.cost:
            best = sol
        if sol.cost < 1e-20:
            break
    res = float(np.max(np.abs(best.fun)))
    if res > 1e-7:
        raise TrimError(f'no steady glide at {altitude_m} m, brake {brake_sym}: '
                        f'residual {res:.3g}')
    speed, gamma, theta_c, theta_b = best.x
    x = glide_state(speed, gamma, theta_c, theta_b, altitude_m)
    alpha = theta_c + gamma         # canopy pitch minus flight-path elevation (-gamma)
    horiz = speed * math.cos(gamma)
    desc = speed * math.sin(gamma)
    return Trim(altitude_m, brake_sym, rho, speed, speed * math.cos(alpha),
                speed * math.sin(alpha), horiz, desc, horiz / desc, math.degrees(alpha),
                math.degrees(theta_c), math.degrees(theta_b), x, res)
