"""Physics sanity of the 9-DoF canopy + payload model.

Each check recomputes the physics in the test, with its own rotations (scipy) and its
own mass properties (``mass_properties``), and compares with what the kernel returns:

1. the joint holds, and the joint force and accelerations the 12x12 solve returns
   satisfy every body's Newton-Euler equations with independently recomputed loads;
2. free fall with every air load off: everything falls with g from rest, the system
   mass centre falls with g and the angular momentum about it is conserved when
   tumbling, the enclosed air is weightless but has inertia;
3. energy: the mechanical energy (+ apparent-mass energy) changes by exactly the work
   of the air loads and the joint spring-damper the kernel reports;
4. asymmetric brake gives a steady turn of the right sign, growing with deflection;
5. the trim of ``trim_glide`` is an equilibrium.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from airdrop_sim.analysis.trim import trim_glide
from airdrop_sim.model import packed as pk
from airdrop_sim.model import state as st
from airdrop_sim.model.kernel import canopy_air_loads
from airdrop_sim.model.mass_properties import mass_properties
from airdrop_sim.model.params import CanopyAero
from airdrop_sim.model.presets import load_params
from airdrop_sim.model.rotations import euler_from_quat, quat_from_euler
from airdrop_sim.model.simulate import Plant, simulate

PRESETS = ('gpdas', 'cimsa_p1', 'snowflake')
DOWN = np.array([0.0, 0.0, 1.0])
PERTURBED_BRAKES = (0.1, 0.35)


# --- helpers -------------------------------------------------------------------------------


def body_to_ned(q) -> np.ndarray:
    """Rotation matrix of a scalar-first quaternion, through scipy (not the kernel's)."""
    w, x, y, z = np.asarray(q, float)
    return Rotation.from_quat([x, y, z, w]).as_matrix()


@dataclasses.dataclass(frozen=True)
class Bodies:
    """Mass properties recomputed from ``mass_properties`` (not read from the packed vector)."""

    m_s: float            # canopy structure (fabric + lines), weighs
    cg_s: np.ndarray
    i_s: np.ndarray
    volume: float         # enclosed air, weightless, m = rho * volume
    cg_air: np.ndarray
    j_air: np.ndarray     # inertia per density about the air centroid
    am_t: np.ndarray      # apparent mass per density (diagonal)
    am_r: np.ndarray
    am_center: np.ndarray
    aero_point: np.ndarray
    m_b: float
    cg_b: np.ndarray
    i_b: np.ndarray
    drag_area_b: float
    stiffness: np.ndarray
    damping: np.ndarray
    g: float

    @classmethod
    def of(cls, plant: Plant) -> 'Bodies':
        par = plant.params
        mp = mass_properties(par)
        aero_point = plant.packed[pk.AERO_POINT_AT:pk.AERO_POINT_AT + 3].copy()
        return cls(mp.structure_mass_kg, mp.structure_cg_m, mp.structure_inertia_kgm2,
                   mp.enclosed_volume_m3, mp.air_centroid_m, mp.air_inertia_per_density_m5,
                   np.diag(mp.apparent_mass_per_density_m3),
                   np.diag(mp.apparent_inertia_per_density_m5), mp.apparent_mass_center_m,
                   aero_point, par.payload.mass_kg, mp.payload_cg_m, mp.payload_inertia_kgm2,
                   par.payload.drag_area_m2, np.array(par.joint.stiffness_nm_per_rad),
                   np.array(par.joint.damping_nms_per_rad), par.gravity_mps2)

    def canopy(self, rho: float):
        """Canopy mass, mass centre (canopy frame, from the joint) and inertia about it."""
        m_air = rho * self.volume
        m_c = self.m_s + m_air
        cg_c = (self.m_s * self.cg_s + m_air * self.cg_air) / m_c

        def shift(m, d):
            return m * (d @ d * np.eye(3) - np.outer(d, d))

        i_c = (self.i_s + shift(self.m_s, self.cg_s - cg_c)
               + rho * self.j_air + shift(m_air, self.cg_air - cg_c))
        return m_c, cg_c, i_c


def joint_torque_on_payload(b: Bodies, x) -> np.ndarray:
    """Spring-damper torque on the payload (payload frame), from scipy's rotation vector."""
    rc, rb = body_to_ned(x[st.CANOPY_QUAT]), body_to_ned(x[st.PAYLOAD_QUAT])
    r_rel = rc.T @ rb
    phi = Rotation.from_matrix(r_rel).as_rotvec()
    w_rel = x[st.PAYLOAD_RATES_FRD] - r_rel.T @ x[st.CANOPY_RATES_FRD]
    return -(b.stiffness * phi + b.damping * w_rel)


def point_acceleration(x, xdot, quat, rates, rates_dot, r_body):
    """Inertial acceleration of a point fixed in a body: a_J + R (dw x r + w x w x r)."""
    r = body_to_ned(x[quat])
    w, dw = x[rates], xdot[rates_dot]
    return xdot[st.JOINT_VELOCITY_NED] + r @ (np.cross(dw, r_body)
                                              + np.cross(w, np.cross(w, r_body)))


def canopy_cg_acceleration(x, xdot, r_body):
    return point_acceleration(x, xdot, st.CANOPY_QUAT, st.CANOPY_RATES_FRD,
                              st.CANOPY_RATES_FRD, r_body)


def payload_cg_acceleration(x, xdot, r_body):
    return point_acceleration(x, xdot, st.PAYLOAD_QUAT, st.PAYLOAD_RATES_FRD,
                              st.PAYLOAD_RATES_FRD, r_body)


def with_canopy(params, **changes):
    return dataclasses.replace(params, canopy=dataclasses.replace(params.canopy, **changes))


def kicked_trim(plant: Plant, altitude_m: float = 1000.0) -> np.ndarray:
    """The straight-glide trim with a roll/yaw kick on the canopy and a swing of the payload."""
    x = trim_glide(plant, altitude_m, 0.0).state.copy()
    x[st.CANOPY_RATES_FRD] += [0.3, 0.0, 0.2]
    x[st.PAYLOAD_RATES_FRD] += [-0.2, 0.1, -0.3]
    return x


class ShearWind:
    """A sheared, slowly varying wind, so canopy and payload see different air."""

    def velocity_ned(self, t_s, position_ned):
        h = -float(position_ned[2])
        return np.array([3.0 + 0.004 * h, -2.0 + 0.002 * h, 0.4 * math.sin(0.2 * t_s)])


# --- 1. the joint holds and the 12x12 solve is the physical one ------------------------------


@pytest.fixture(scope='module', params=PRESETS)
def perturbed_flight(request):
    """60 s of a kicked glide with asymmetric brake in a sheared wind, compiled kernel."""
    params = load_params(request.param)
    plant = Plant.build(params, compiled=True)
    wind = ShearWind()
    traj = simulate(plant, kicked_trim(plant), 60.0, controls=PERTURBED_BRAKES, wind=wind,
                    stop_at_touchdown=False)
    assert traj.t_s[-1] == pytest.approx(60.0)
    samples = range(0, len(traj.t_s), 50)          # every 0.5 s
    return plant, wind, traj, samples


def test_perturbed_flight_is_really_perturbed(perturbed_flight):
    """Guard for the checks below: rates, relative attitude and joint force all vary."""
    plant, wind, traj, _ = perturbed_flight
    wc = traj.x[:, st.CANOPY_RATES_FRD]
    wb = traj.x[:, st.PAYLOAD_RATES_FRD]
    assert np.ptp(wc[:, 0]) > 0.1 and np.ptp(wc[:, 2]) > 0.05
    assert np.max(np.linalg.norm(wb - wc, axis=1)) > 0.1


def test_mass_centres_keep_their_distance_to_the_joint(perturbed_flight):
    plant, _, traj, _ = perturbed_flight
    b = Bodies.of(plant)
    _, cg_c_fixed, _ = b.canopy(1.0)              # combined canopy CG at a fixed density
    for x in traj.x:
        joint = x[st.JOINT_POSITION_NED]
        rc, rb = body_to_ned(x[st.CANOPY_QUAT]), body_to_ned(x[st.PAYLOAD_QUAT])
        for r_body, rot in ((b.cg_s, rc), (b.cg_air, rc), (cg_c_fixed, rc), (b.cg_b, rb)):
            centre = joint + rot @ r_body
            assert abs(np.linalg.norm(centre - joint) - np.linalg.norm(r_body)) < 1e-9
    # the payload hangs joint_to_cg_m below the joint along its own z axis
    assert np.allclose(b.cg_b, [0.0, 0.0, plant.params.payload.joint_to_cg_m])


def test_payload_translation_matches_recomputed_loads(perturbed_flight):
    """m_b a_b = D_b + m_b g + F_J, drag recomputed from C_D S, density and air velocity."""
    plant, wind, traj, samples = perturbed_flight
    b = Bodies.of(plant)
    for i in samples:
        t, x, u = traj.t_s[i], traj.x[i], traj.controls[i]
        env = plant.env(t, x, wind)
        xdot, aux = plant.derivative(x, u, env)
        rho = env[st.ENV_DENSITY_AT]
        rb = body_to_ned(x[st.PAYLOAD_QUAT])
        wind_b = wind.velocity_ned(t, x[st.JOINT_POSITION_NED] + rb @ b.cg_b)
        v_air = (x[st.JOINT_VELOCITY_NED] + rb @ np.cross(x[st.PAYLOAD_RATES_FRD], b.cg_b)
                 - wind_b)
        drag = -0.5 * rho * b.drag_area_b * np.linalg.norm(v_air) * v_air
        f_joint = aux[pk.AUX_JOINT_FORCE_NED_AT:pk.AUX_JOINT_FORCE_NED_AT + 3]
        expected = (drag + b.m_b * b.g * DOWN + f_joint) / b.m_b
        got = payload_cg_acceleration(x, xdot, b.cg_b)
        scale = (np.linalg.norm(drag) + b.m_b * b.g + np.linalg.norm(f_joint)) / b.m_b
        assert np.linalg.norm(got - expected) <= 1e-9 * scale, (t, got, expected)


def test_payload_rotation_matches_joint_force_moment_and_joint_torque(perturbed_flight):
    """I_b dw_b + w_b x I_b w_b = (-rho_b) x R_b^T F_J + tau_joint (drag acts at the CG)."""
    plant, wind, traj, samples = perturbed_flight
    b = Bodies.of(plant)
    for i in samples:
        t, x, u = traj.t_s[i], traj.x[i], traj.controls[i]
        xdot, aux = plant.derivative(x, u, plant.env(t, x, wind))
        rb = body_to_ned(x[st.PAYLOAD_QUAT])
        wb, dwb = x[st.PAYLOAD_RATES_FRD], xdot[st.PAYLOAD_RATES_FRD]
        f_joint = rb.T @ aux[pk.AUX_JOINT_FORCE_NED_AT:pk.AUX_JOINT_FORCE_NED_AT + 3]
        arm = -b.cg_b                                  # joint seen from the payload CG
        tau = joint_torque_on_payload(b, x)
        lhs = b.i_b @ dwb + np.cross(wb, b.i_b @ wb)
        rhs = np.cross(arm, f_joint) + tau
        scale = np.linalg.norm(np.cross(arm, f_joint)) + np.linalg.norm(tau)
        assert np.linalg.norm(lhs - rhs) <= 1e-9 * scale, (t, lhs, rhs)


def _line_loads(plant, x, wind_c, wind_b, rho, cg_c):
    """Line drag force and its moment about cg_c, canopy frame (the kernel's quadrature)."""
    p = plant.packed
    rc = body_to_ned(x[st.CANOPY_QUAT])
    e = p[pk.LINE_DIRECTION_AT:pk.LINE_DIRECTION_AT + 3]
    length = p[pk.LINE_LENGTH_AT]
    wc = x[st.CANOPY_RATES_FRD]
    force, moment = np.zeros(3), np.zeros(3)
    for k in range(pk.LINE_POINTS):
        s, cds = p[pk.LINE_STATIONS_AT + k], p[pk.LINE_WEIGHTS_AT + k]
        r = s * e
        frac = s / length
        local_wind = rc.T @ ((1.0 - frac) * wind_b + frac * wind_c)
        v = rc.T @ x[st.JOINT_VELOCITY_NED] + np.cross(wc, r) - local_wind
        v_normal = v - (v @ e) * e
        f = -0.5 * rho * cds * np.linalg.norm(v_normal) * v_normal
        force += f
        moment += np.cross(r - cg_c, f)
    return force, moment


@pytest.mark.parametrize('variant', ['preset', 'munk', 'barrows', 'no_apparent_mass'])
def test_canopy_equations_close_the_12x12_solve(perturbed_flight, variant):
    """The other six rows: canopy Newton-Euler with the Kirchhoff apparent-mass loads.

    m_c a_c = F_aero + F_lines + m_s g - F_J + F_am,  F_am = -(I_F dv_M/dt + w x I_F v_M)
    I_c dw + w x I_c w = moments about the canopy CG of all of these, the joint torque and
    M_am = -(I_M dw + w x I_M w [+ v_M x I_F v_M with munk_moment]).
    The canopy coefficient model is the kernel's ``canopy_air_loads`` (it is the model,
    not the solve); everything else is rebuilt here.
    """
    plant0, wind, traj, samples = perturbed_flight
    params = plant0.params
    if variant == 'munk':
        params = with_canopy(params, munk_moment=True)
    elif variant == 'barrows':
        params = with_canopy(params, apparent_mass_model='barrows')
    elif variant == 'no_apparent_mass':
        params = with_canopy(params, apparent_mass_model='none')
    plant = Plant.build(params)
    b = Bodies.of(plant)
    munk = params.canopy.munk_moment
    biggest_am_share = 0.0
    for i in samples:
        t, x, u = traj.t_s[i], traj.x[i], traj.controls[i]
        env = plant.env(t, x, wind)
        xdot, aux = plant.derivative(x, u, env)
        rho = env[st.ENV_DENSITY_AT]
        wind_c = env[st.ENV_WIND_CANOPY_NED_AT:st.ENV_WIND_CANOPY_NED_AT + 3]
        wind_b = env[st.ENV_WIND_PAYLOAD_NED_AT:st.ENV_WIND_PAYLOAD_NED_AT + 3]
        m_c, cg_c, i_c = b.canopy(rho)
        assert aux[pk.AUX_CANOPY_MASS_AT] == pytest.approx(m_c, rel=1e-14)
        rc = body_to_ned(x[st.CANOPY_QUAT])
        wc, dwc = x[st.CANOPY_RATES_FRD], xdot[st.CANOPY_RATES_FRD]
        a_j = rc.T @ xdot[st.JOINT_VELOCITY_NED]
        v_rel = rc.T @ (x[st.JOINT_VELOCITY_NED] - wind_c)
        f_joint = rc.T @ aux[pk.AUX_JOINT_FORCE_NED_AT:pk.AUX_JOINT_FORCE_NED_AT + 3]

        f_aero, m_aero, *_ = canopy_air_loads(v_rel + np.cross(wc, b.aero_point), wc,
                                              u[0], u[1], rho, plant.packed)
        f_aero, m_aero = np.asarray(f_aero, float), np.asarray(m_aero, float)
        f_lines, m_lines = _line_loads(plant, x, wind_c, wind_b, rho, cg_c)
        weight = b.m_s * b.g * (rc.T @ DOWN)

        i_f, i_m = rho * b.am_t, rho * b.am_r
        v_m = v_rel + np.cross(wc, b.am_center)
        dv_m = a_j - np.cross(wc, v_rel) + np.cross(dwc, b.am_center)   # still-wind derivative
        mom = i_f @ v_m
        f_am = -(i_f @ dv_m + np.cross(wc, mom))
        m_am = -(i_m @ dwc + np.cross(wc, i_m @ wc) + (np.cross(v_m, mom) if munk else 0.0))

        r_rel = rc.T @ body_to_ned(x[st.PAYLOAD_QUAT])
        tau_c = -r_rel @ joint_torque_on_payload(b, x)

        a_c = a_j + np.cross(dwc, cg_c) + np.cross(wc, np.cross(wc, cg_c))
        forces = f_aero + f_lines + weight - f_joint + f_am
        scale_f = (np.linalg.norm(f_aero) + np.linalg.norm(weight) + np.linalg.norm(f_joint)
                   + np.linalg.norm(f_am))
        assert np.linalg.norm(m_c * a_c - forces) <= 1e-9 * scale_f, (variant, t)

        moments = (m_aero + np.cross(b.aero_point - cg_c, f_aero) + m_lines
                   + np.cross(b.cg_s - cg_c, weight) + np.cross(-cg_c, -f_joint) + tau_c
                   + m_am + np.cross(b.am_center - cg_c, f_am))
        lhs = i_c @ dwc + np.cross(wc, i_c @ wc)
        scale_m = np.linalg.norm(np.cross(cg_c, f_joint)) + np.linalg.norm(m_aero)
        assert np.linalg.norm(lhs - moments) <= 1e-9 * scale_m, (variant, t)
        if variant == 'no_apparent_mass':
            assert np.linalg.norm(f_am) == 0.0 and aux[pk.AUX_FLUID_ENERGY_AT] == 0.0
        biggest_am_share = max(biggest_am_share, np.linalg.norm(f_am) / scale_f)
    if variant != 'no_apparent_mass':
        assert biggest_am_share > 1e-3                   # the apparent mass is really exercised


# --- 2. free fall ------------------------------------------------------------------------------


def vacuum(params, keep_enclosed_air=False):
    """No canopy aerodynamics, no line or payload drag, no apparent mass (optionally no air)."""
    aero = CanopyAero(**{f.name: 0.0 for f in dataclasses.fields(CanopyAero)})
    changes = dict(aero=aero, apparent_mass_model='none', line_drag_coefficient=0.0)
    if not keep_enclosed_air:
        changes['cell_volume_factor'] = 0.0
    params = with_canopy(params, **changes)
    return dataclasses.replace(params, payload=dataclasses.replace(params.payload,
                                                                   drag_area_m2=0.0))


def system_centre(b: Bodies, x, rho=0.0):
    """Mass centre, its velocity and the angular momentum about it (NED) of both bodies."""
    m_c, cg_c, i_c = b.canopy(rho)
    joint, v_j = x[st.JOINT_POSITION_NED], x[st.JOINT_VELOCITY_NED]
    parts = []
    for m, r_body, inertia, quat, rates in ((m_c, cg_c, i_c, st.CANOPY_QUAT, st.CANOPY_RATES_FRD),
                                             (b.m_b, b.cg_b, b.i_b, st.PAYLOAD_QUAT,
                                              st.PAYLOAD_RATES_FRD)):
        rot, w = body_to_ned(x[quat]), x[rates]
        parts.append((m, joint + rot @ r_body, v_j + rot @ np.cross(w, r_body), rot @ inertia @ w))
    mass = sum(m for m, *_ in parts)
    centre = sum(m * r for m, r, _, _ in parts) / mass
    velocity = sum(m * v for m, _, v, _ in parts) / mass
    momentum = sum(h + m * np.cross(r - centre, v - velocity) for m, r, v, h in parts)
    return centre, velocity, momentum


@pytest.mark.parametrize('name', PRESETS)
def test_free_fall_from_rest_everything_falls_with_g(name):
    """At rest, with the payload swung about a horizontal axis (roll/pitch swivel is free)."""
    plant = Plant.build(vacuum(load_params(name)))
    b = Bodies.of(plant)
    assert b.stiffness[0] == b.stiffness[1] == 0.0          # the swivel this relies on
    q_c = quat_from_euler(0.3, -0.2, 1.1)
    swing = Rotation.from_rotvec(0.4 * np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0))
    w, xq, yq, zq = (Rotation.from_quat([*q_c[1:], q_c[0]]) * swing).as_quat()[[3, 0, 1, 2]]
    x0 = st.make_state([10.0, -5.0, -3000.0], [0.0, 0.0, 0.0], q_c, [w, xq, yq, zq])

    xdot, aux = plant.derivative(x0)
    assert np.max(np.abs(xdot[st.JOINT_VELOCITY_NED] - b.g * DOWN)) < 1e-12
    assert np.max(np.abs(xdot[st.CANOPY_RATES_FRD])) < 1e-12
    assert np.max(np.abs(xdot[st.PAYLOAD_RATES_FRD])) < 1e-12
    assert np.max(np.abs(aux[pk.AUX_JOINT_FORCE_NED_AT:pk.AUX_JOINT_FORCE_NED_AT + 3])) < 1e-9

    traj = simulate(plant, x0, 10.0, stop_at_touchdown=False)
    fall = 0.5 * b.g * traj.t_s ** 2
    rc0, rb0 = body_to_ned(x0[st.CANOPY_QUAT]), body_to_ned(x0[st.PAYLOAD_QUAT])
    for x, drop in zip(traj.x, fall):
        joint = x[st.JOINT_POSITION_NED]
        canopy_cg = joint + body_to_ned(x[st.CANOPY_QUAT]) @ b.cg_s
        payload_cg = joint + body_to_ned(x[st.PAYLOAD_QUAT]) @ b.cg_b
        for now, start in ((joint, x0[st.JOINT_POSITION_NED]),
                           (canopy_cg, x0[st.JOINT_POSITION_NED] + rc0 @ b.cg_s),
                           (payload_cg, x0[st.JOINT_POSITION_NED] + rb0 @ b.cg_b)):
            assert np.max(np.abs(now - (start + drop * DOWN))) < 1e-9
    assert traj.t_s[-1] == pytest.approx(10.0)
    assert np.max(np.abs(traj.x[:, st.CANOPY_RATES_FRD.start:])) < 1e-12


# A tumble that stays clear of 180 deg relative twist, where the rotation-vector spring flips.
TUMBLES = {
    'gpdas': ((0.8, -1.2, 0.6), (-0.9, 0.7, 1.5)),
    'cimsa_p1': ((0.8, -1.2, 0.6), (-0.9, 0.7, 1.5)),
    'snowflake': ((0.3, -0.4, 0.2), (-0.3, 0.2, 0.5)),
}


@pytest.mark.parametrize('name', PRESETS)
def test_free_fall_tumbling_conserves_momentum(name):
    """Tumbling with no air loads: the system mass centre falls with g (each body's mass
    centre does not: the joint force supplies their centripetal accelerations) and the
    angular momentum about it is conserved (gravity exerts no torque about it, the
    joint spring-damper is internal)."""
    plant = Plant.build(vacuum(load_params(name)))
    b = Bodies.of(plant)
    w_c, w_b = TUMBLES[name]
    x0 = st.make_state([0.0, 0.0, -3000.0], [5.0, -2.0, 1.0], quat_from_euler(0.4, -0.3, 1.0),
                       quat_from_euler(-0.5, 0.6, 0.9), w_c, w_b)
    centre0, velocity0, h0 = system_centre(b, x0)
    traj = simulate(plant, x0, 10.0, step_s=0.005, stop_at_touchdown=False)

    twist = [Rotation.from_matrix(body_to_ned(x[st.CANOPY_QUAT]).T
                                  @ body_to_ned(x[st.PAYLOAD_QUAT])).magnitude() for x in traj.x]
    assert max(twist) < 3.0                                  # precondition, see TUMBLES
    biggest_joint_force = 0.0
    for k, x in enumerate(traj.x):
        centre, _, h = system_centre(b, x)
        t = traj.t_s[k]
        assert np.linalg.norm(h - h0) <= 1e-8 * np.linalg.norm(h0), t
        assert np.max(np.abs(centre - (centre0 + velocity0 * t + 0.5 * b.g * t * t * DOWN))) \
            < 1e-6, t
        if k % 20 == 0:
            xdot, aux = plant.derivative(x)
            a_c = canopy_cg_acceleration(x, xdot, b.cg_s)
            a_b = payload_cg_acceleration(x, xdot, b.cg_b)
            a_sys = (b.m_s * a_c + b.m_b * a_b) / (b.m_s + b.m_b)
            assert np.max(np.abs(a_sys - b.g * DOWN)) < 1e-9 * b.g, t
            f_joint = aux[pk.AUX_JOINT_FORCE_NED_AT:pk.AUX_JOINT_FORCE_NED_AT + 3]
            # each body is accelerated by its weight and the joint force only
            assert np.max(np.abs(b.m_b * a_b - (b.m_b * b.g * DOWN + f_joint))) \
                < 1e-9 * b.m_b * b.g
            assert np.max(np.abs(b.m_s * a_c - (b.m_s * b.g * DOWN - f_joint))) \
                < 1e-9 * b.m_b * b.g
            biggest_joint_force = max(biggest_joint_force, np.linalg.norm(f_joint))
    assert biggest_joint_force > 1e-3 * b.m_b * b.g        # the tumble is not trivial


@pytest.mark.parametrize('name', PRESETS)
def test_enclosed_air_has_inertia_but_no_weight(name):
    """With the enclosed air kept, total momentum changes at the weight of structure and
    payload only, so the system (air included) falls slower than g."""
    plant = Plant.build(vacuum(load_params(name), keep_enclosed_air=True))
    b = Bodies.of(plant)
    rho = 1.1
    env = st.make_env(rho)
    m_air = rho * b.volume
    assert m_air > 0.0
    x0 = st.make_state([0.0, 0.0, -3000.0], [5.0, -2.0, 1.0], quat_from_euler(0.4, -0.3, 1.0),
                       quat_from_euler(-0.5, 0.6, 0.9), *TUMBLES[name])
    m_c, cg_c, _ = b.canopy(rho)
    total = m_c + b.m_b
    weight = (b.m_s + b.m_b) * b.g * DOWN
    # the air is a noticeable part of the system, so giving it weight would show
    assert m_air / total > 1e-3
    x = x0.copy()
    for _ in range(20):
        xdot, aux = plant.derivative(x, (0.0, 0.0), env)
        assert aux[pk.AUX_CANOPY_MASS_AT] == pytest.approx(b.m_s + m_air, rel=1e-14)
        rate_of_momentum = (m_c * canopy_cg_acceleration(x, xdot, cg_c)
                            + b.m_b * payload_cg_acceleration(x, xdot, b.cg_b))
        assert np.max(np.abs(rate_of_momentum - weight)) < 1e-9 * np.linalg.norm(weight)
        # i.e. the system mass centre, air included, falls at g (m_s + m_b) / (m_c + m_b)
        a_centre = rate_of_momentum / total
        assert a_centre[2] == pytest.approx(b.g * (b.m_s + b.m_b) / total, rel=1e-9)
        x = plant.kernel.rk4_steps(x, np.zeros(2), env, plant.packed, 0.01, 25)


# --- 3. energy ---------------------------------------------------------------------------------


def mechanical_energy(b: Bodies, x, rho, fluid_energy):
    """Kinetic energy of structure, enclosed air and payload, potential energy of the
    weight-bearing masses only (structure and payload), plus the apparent-mass energy."""
    joint, v_j = x[st.JOINT_POSITION_NED], x[st.JOINT_VELOCITY_NED]
    rc, rb = body_to_ned(x[st.CANOPY_QUAT]), body_to_ned(x[st.PAYLOAD_QUAT])
    wc, wb = x[st.CANOPY_RATES_FRD], x[st.PAYLOAD_RATES_FRD]
    energy = fluid_energy
    for m, r_body, inertia, rot, w, weighs in (
            (b.m_s, b.cg_s, b.i_s, rc, wc, True),
            (rho * b.volume, b.cg_air, rho * b.j_air, rc, wc, False),
            (b.m_b, b.cg_b, b.i_b, rb, wb, True)):
        v = v_j + rot @ np.cross(w, r_body)
        energy += 0.5 * m * v @ v + 0.5 * w @ inertia @ w
        if weighs:
            energy -= m * b.g * (joint + rot @ r_body)[2]
    return energy


def energy_budget(plant, x0, controls, rho, dt, n_steps, extra_power=None):
    """Classical RK4 on (x, W) with W' = aero power + joint power (+ extra): the same
    stages for both, so the balance closes to the integrator's error of the augmented
    system.  Returns (E0, E_end, W, x_end)."""
    env = st.make_env(rho)
    b = Bodies.of(plant)

    def f(x):
        xdot, aux = plant.derivative(x, controls, env)
        power = aux[pk.AUX_AERO_POWER_AT] + aux[pk.AUX_JOINT_POWER_AT]
        if extra_power is not None:
            power += extra_power(x)
        return xdot, power

    def energy(x):
        _, aux = plant.derivative(x, controls, env)
        return mechanical_energy(b, x, rho, aux[pk.AUX_FLUID_ENERGY_AT])

    x, work = np.array(x0, float), 0.0
    for _ in range(n_steps):
        k1, p1 = f(x)
        k2, p2 = f(x + 0.5 * dt * k1)
        k3, p3 = f(x + 0.5 * dt * k2)
        k4, p4 = f(x + dt * k3)
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        for q in (st.CANOPY_QUAT, st.PAYLOAD_QUAT):
            x[q] /= np.linalg.norm(x[q])
        work += dt / 6.0 * (p1 + 2 * p2 + 2 * p3 + p4)
    return energy(x0), energy(x), work, x


ENERGY_TOLERANCE = 1e-6      # of the energy lost in 30 s; seen <= 5e-8 at 0.01 s steps


@pytest.mark.parametrize('name', PRESETS)
@pytest.mark.parametrize('apparent_mass', ['kirchhoff_with_munk', 'none'])
def test_energy_lost_equals_work_of_air_loads_and_joint(name, apparent_mass):
    params = load_params(name)
    if apparent_mass == 'none':
        params = with_canopy(params, apparent_mass_model='none')
    else:
        params = with_canopy(params, munk_moment=True)
    plant = Plant.build(params)
    trim = trim_glide(plant, 1000.0, 0.0)
    x0 = kicked_trim(plant)
    u = np.array(PERTURBED_BRAKES)
    dt, n = 0.01, 3000
    e0, e1, work, x_end = energy_budget(plant, x0, u, trim.density_kgpm3, dt, n)
    # the augmented integrator is the simulator's RK4
    x_kernel = plant.kernel.rk4_steps(x0, u, st.make_env(trim.density_kgpm3), plant.packed, dt, n)
    assert np.max(np.abs(x_kernel - x_end)) < 1e-9 * np.max(np.abs(x_end))
    lost = e1 - e0
    assert lost < 0.0 and work < 0.0                          # a glide dissipates energy
    assert abs(lost - work) <= ENERGY_TOLERANCE * abs(lost), (lost, work)


@pytest.mark.parametrize('name', ['gpdas', 'snowflake'])
def test_energy_without_munk_moment_misses_exactly_its_power(name):
    """The presets drop the steady Munk moment -v_M x P; the balance then misses by the
    work of (v_M x P) . w, which this test finds, and it is much more than the tolerance
    (so the balance above can fail)."""
    params = load_params(name)
    assert not params.canopy.munk_moment
    plant = Plant.build(params)
    b = Bodies.of(plant)
    trim = trim_glide(plant, 1000.0, 0.0)
    rho = trim.density_kgpm3

    def munk_power(x):
        rc = body_to_ned(x[st.CANOPY_QUAT])
        wc = x[st.CANOPY_RATES_FRD]
        v_m = rc.T @ x[st.JOINT_VELOCITY_NED] + np.cross(wc, b.am_center)
        return np.cross(v_m, rho * b.am_t @ v_m) @ wc

    u = np.array(PERTURBED_BRAKES)
    x0 = kicked_trim(plant)
    e0, e1, work, _ = energy_budget(plant, x0, u, rho, 0.01, 3000)
    assert abs((e1 - e0) - work) > 1e2 * ENERGY_TOLERANCE * abs(e1 - e0)
    e0, e1, work, _ = energy_budget(plant, x0, u, rho, 0.01, 3000, extra_power=munk_power)
    assert abs((e1 - e0) - work) <= ENERGY_TOLERANCE * abs(e1 - e0)


# --- 4. turns ------------------------------------------------------------------------------------


def steady_yaw_rate(plant, x0, controls, duration_s=60.0, window_s=20.0):
    """(heading rate, course rate, body yaw rate std) over the last window [rad/s]."""
    traj = simulate(plant, x0, duration_s, controls=controls, stop_at_touchdown=False)
    late = traj.t_s >= duration_s - window_s
    heading = np.unwrap([euler_from_quat(q)[2] for q in traj.x[:, st.CANOPY_QUAT]])
    v = traj.x[:, st.JOINT_VELOCITY_NED]
    course = np.unwrap(np.arctan2(v[:, 1], v[:, 0]))
    heading_rate = np.polyfit(traj.t_s[late], heading[late], 1)[0]
    course_rate = np.polyfit(traj.t_s[late], course[late], 1)[0]
    r = traj.x[late, st.CANOPY_RATES_FRD.start + 2]
    return heading_rate, course_rate, float(np.std(r)), traj


@pytest.mark.parametrize('name', ['gpdas', 'snowflake'])
def test_right_brake_turns_right_and_turn_rate_grows_with_deflection(name):
    plant = Plant.build(load_params(name))
    x0 = trim_glide(plant, 1500.0, 0.0).state
    rates = []
    for deflection in (0.1, 0.2, 0.4):
        heading_rate, course_rate, r_std, _ = steady_yaw_rate(plant, x0, (0.0, deflection))
        assert heading_rate > math.radians(0.3)             # right brake: clockwise from above
        assert course_rate == pytest.approx(heading_rate, rel=1e-2)   # the track turns too
        assert r_std < 1e-2 * heading_rate                  # steady
        rates.append(heading_rate)
    assert rates[0] * 1.5 < rates[1] and rates[1] * 1.5 < rates[2], rates
    # mirror image: the left brake gives the opposite turn, exactly
    left, _, _, _ = steady_yaw_rate(plant, x0, (0.2, 0.0))
    assert left == pytest.approx(-rates[1], rel=1e-9)


@pytest.mark.parametrize('name', PRESETS)
def test_symmetric_brake_gives_no_turn(name):
    plant = Plant.build(load_params(name))
    x0 = trim_glide(plant, 1500.0, 0.0).state
    heading_rate, course_rate, _, traj = steady_yaw_rate(plant, x0, (0.3, 0.3))
    assert abs(heading_rate) < 1e-12 and abs(course_rate) < 1e-12
    lateral = traj.x[:, [st.JOINT_POSITION_NED_AT + 1, st.JOINT_VELOCITY_NED_AT + 1,
                         st.CANOPY_RATES_FRD_AT, st.CANOPY_RATES_FRD_AT + 2,
                         st.PAYLOAD_RATES_FRD_AT, st.PAYLOAD_RATES_FRD_AT + 2]]
    assert np.max(np.abs(lateral)) < 1e-9
    # the symmetric brake did act: the longitudinal state moved
    assert np.linalg.norm(traj.final[st.JOINT_VELOCITY_NED] - x0[st.JOINT_VELOCITY_NED]) > 0.1


# --- 5. trim -----------------------------------------------------------------------------------


@pytest.mark.parametrize('name', PRESETS)
@pytest.mark.parametrize('brake', [0.0, 0.5])
def test_trim_is_an_equilibrium(name, brake):
    """30 s from the trim at the trim's (constant) density: nothing moves but the position."""
    plant = Plant.build(load_params(name))
    trim = trim_glide(plant, 1000.0, brake)
    env = st.make_env(trim.density_kgpm3)
    u = np.array([brake, brake])
    x = plant.kernel.rk4_steps(trim.state, u, env, plant.packed, plant.step_s, 3000)
    assert np.max(np.abs(x[st.JOINT_VELOCITY_NED] - trim.state[st.JOINT_VELOCITY_NED])) < 1e-6
    assert np.max(np.abs(x[st.CANOPY_QUAT.start:st.PAYLOAD_QUAT.stop]
                         - trim.state[st.CANOPY_QUAT.start:st.PAYLOAD_QUAT.stop])) < 1e-9
    assert np.max(np.abs(x[st.CANOPY_RATES_FRD.start:])) < 1e-9
    travelled = x[st.JOINT_POSITION_NED] - trim.state[st.JOINT_POSITION_NED]
    assert np.allclose(travelled, 30.0 * trim.state[st.JOINT_VELOCITY_NED], rtol=0, atol=1e-5)
    # a state 1 % faster is not an equilibrium: the test can tell
    faster = trim.state.copy()
    faster[st.JOINT_VELOCITY_NED] *= 1.01
    y = plant.kernel.rk4_steps(faster, u, env, plant.packed, plant.step_s, 3000)
    assert np.max(np.abs(y[st.JOINT_VELOCITY_NED] - faster[st.JOINT_VELOCITY_NED])) > 1e-3


@pytest.mark.parametrize('name', PRESETS)
def test_glide_in_standard_atmosphere_stays_quasi_steady(name):
    """simulate() samples ISA density: 30 s down from 2000 m the glide is the trim at the
    new altitude (to 1 cm/s), although the speed itself changed by far more."""
    plant = Plant.build(load_params(name))
    trim = trim_glide(plant, 2000.0, 0.0)
    traj = simulate(plant, trim.state, 30.0, stop_at_touchdown=False)
    speed = np.linalg.norm(traj.final[st.JOINT_VELOCITY_NED])
    later = trim_glide(plant, -traj.final[st.JOINT_POSITION_NED_AT + 2], 0.0)
    assert abs(speed - trim.airspeed_mps) > 0.05
    assert speed == pytest.approx(later.airspeed_mps, abs=1e-2)
