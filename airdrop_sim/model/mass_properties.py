"""From ``ModelParams`` to the packed constants of the kernel: geometry, masses, inertias.

Canopy frame (FRD) with its origin at the confluence point.  The canopy is a circular
arc of radius ``line_length_m`` centred on the confluence point (projected span
``span_m``), tilted nose-down by the rigging angle: the lines point from the joint
along ``e = (-sin mu, 0, -cos mu)`` to the mid-chord of the centre cell.  Fabric mass
spreads evenly over the arc surface, line mass evenly along lines from the joint to the
arc, enclosed air (``cell_volume_factor * chord * thickness * arc length``) like the
fabric.  Inertias are integrated numerically over that geometry once, at load.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from airdrop_sim.model import packed as pk
from airdrop_sim.model.apparent_mass import arc_geometry, barrows, lissaman_brown
from airdrop_sim.model.params import CanopyAero, ModelParams

_ARC_SAMPLES = 61
_CHORD_SAMPLES = 11
_LINE_SAMPLES = 24


@dataclass(frozen=True)
class CanopyGeometry:
    """Derived canopy geometry, canopy frame from the confluence point [m]."""

    line_unit_vector: np.ndarray      # joint -> centre of the arc (mid-chord)
    half_angle_rad: float
    anhedral_deg: float
    arc_length_m: float
    arc_height_m: float
    arc_centroid_m: np.ndarray        # mass centre of the fabric
    aero_point_m: np.ndarray          # where the canopy air loads act


def canopy_geometry(params: ModelParams) -> CanopyGeometry:
    can = params.canopy
    mu = math.radians(can.rigging_angle_deg)
    e = np.array([-math.sin(mu), 0.0, -math.cos(mu)])
    arc = arc_geometry(can.span_m, can.line_length_m)
    centroid = e * arc.centroid_from_center_m
    return CanopyGeometry(e, arc.half_angle_rad, math.degrees(arc.anhedral_rad), arc.arc_length_m,
                          arc.arc_height_m, centroid, centroid.copy())


def _surface_points(params: ModelParams, geo: CanopyGeometry) -> np.ndarray:
    """Evenly weighted points on the canopy surface, two layers thickness apart."""
    can = params.canopy
    r = can.line_length_m
    y_hat = np.array([0.0, 1.0, 0.0])
    x_hat = np.array([1.0, 0.0, 0.0])
    phis = (np.arange(_ARC_SAMPLES) + 0.5) / _ARC_SAMPLES * 2 - 1
    xis = (np.arange(_CHORD_SAMPLES) + 0.5) / _CHORD_SAMPLES - 0.5
    pts = []
    for phi in phis * geo.half_angle_rad:
        radial = math.cos(phi) * geo.line_unit_vector + math.sin(phi) * y_hat
        for xi in xis * can.chord_m:
            for layer in (-0.5, 0.5):
                pts.append((r + layer * can.thickness_m) * radial + xi * x_hat)
    return np.array(pts)


def _line_points(params: ModelParams, geo: CanopyGeometry) -> np.ndarray:
    can = params.canopy
    r = can.line_length_m
    y_hat = np.array([0.0, 1.0, 0.0])
    ts = (np.arange(_LINE_SAMPLES) + 0.5) / _LINE_SAMPLES
    pts = []
    for phi in np.linspace(-geo.half_angle_rad, geo.half_angle_rad, 9):
        end = r * (math.cos(phi) * geo.line_unit_vector + math.sin(phi) * y_hat)
        pts.extend(t * end for t in ts)
    return np.array(pts)


def _inertia_about_centroid(points: np.ndarray, mass: float):
    """Centroid and inertia tensor of equal point masses summing to ``mass``."""
    centroid = points.mean(axis=0)
    d = points - centroid
    w = mass / len(points)
    r2 = np.einsum('ij,ij->i', d, d)
    inertia = w * (np.eye(3) * r2.sum() - d.T @ d)
    return centroid, inertia


@dataclass(frozen=True)
class MassProperties:
    """Mass properties at sea-level density, for reports and tests."""

    structure_mass_kg: float
    structure_cg_m: np.ndarray
    structure_inertia_kgm2: np.ndarray
    enclosed_volume_m3: float
    air_centroid_m: np.ndarray
    air_inertia_per_density_m5: np.ndarray
    apparent_mass_per_density_m3: tuple
    apparent_inertia_per_density_m5: tuple
    apparent_mass_center_m: np.ndarray
    payload_cg_m: np.ndarray
    payload_inertia_kgm2: np.ndarray


def mass_properties(params: ModelParams) -> MassProperties:
    can, pay = params.canopy, params.payload
    geo = canopy_geometry(params)
    surface = _surface_points(params, geo)
    lines = _line_points(params, geo)
    m_lines = can.mass_kg * can.line_mass_fraction
    m_fabric = can.mass_kg - m_lines
    c_f, i_f = _inertia_about_centroid(surface, m_fabric)
    if m_lines > 0:
        c_l, i_l = _inertia_about_centroid(lines, m_lines)
    else:
        c_l, i_l = np.zeros(3), np.zeros((3, 3))
    cg = (m_fabric * c_f + m_lines * c_l) / can.mass_kg
    inertia = np.zeros((3, 3))
    for m, c, i in ((m_fabric, c_f, i_f), (m_lines, c_l, i_l)):
        d = c - cg
        inertia += i + m * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
    volume = can.cell_volume_factor * can.chord_m * can.thickness_m * geo.arc_length_m
    _, j_air = _inertia_about_centroid(surface, volume)

    if can.apparent_mass_model == 'none':
        am_t, am_r, am_center = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), geo.arc_centroid_m
    else:
        model = lissaman_brown if can.apparent_mass_model == 'lissaman_brown' else barrows
        am = model(can.span_m, can.chord_m, can.thickness_m, geo.arc_height_m)
        am_t, am_r = am.translational_m3, am.rotational_m5
        am_center = geo.line_unit_vector * (can.line_length_m - am.pitch_center_below_arc_top_m)

    box = np.asarray(pay.size_m)
    i_box = pay.mass_kg / 12.0 * np.diag([box[1] ** 2 + box[2] ** 2,
                                          box[0] ** 2 + box[2] ** 2,
                                          box[0] ** 2 + box[1] ** 2])
    return MassProperties(can.mass_kg, cg, inertia, volume, c_f, j_air, tuple(am_t),
                          tuple(am_r), am_center, np.array([0.0, 0.0, pay.joint_to_cg_m]), i_box)


def _coefficients(aero: CanopyAero) -> np.ndarray:
    order = ('c_lift_0', 'c_lift_alpha_per_rad', 'c_lift_brake_sym',
             'c_drag_0', 'c_drag_alpha2_per_rad2', 'c_drag_brake_sym',
             'c_side_beta_per_rad',
             'c_roll_beta_per_rad', 'c_roll_p', 'c_roll_r', 'c_roll_brake_asym',
             'c_pitch_0', 'c_pitch_alpha_per_rad', 'c_pitch_q', 'c_pitch_brake_sym',
             'c_yaw_beta_per_rad', 'c_yaw_p', 'c_yaw_r', 'c_yaw_brake_asym')
    return np.array([getattr(aero, name) for name in order])


def pack(params: ModelParams) -> np.ndarray:
    """The kernel's flat parameter vector for ``params``."""
    can, pay, joint = params.canopy, params.payload, params.joint
    geo = canopy_geometry(params)
    mp = mass_properties(params)
    p = np.zeros(pk.PACKED_SIZE)
    p[pk.STRUCT_MASS_AT] = mp.structure_mass_kg
    p[pk.STRUCT_CG_AT:pk.STRUCT_CG_AT + 3] = mp.structure_cg_m
    p[pk.STRUCT_INERTIA_AT:pk.STRUCT_INERTIA_AT + 9] = mp.structure_inertia_kgm2.ravel()
    p[pk.AIR_VOLUME_AT] = mp.enclosed_volume_m3
    p[pk.AIR_CENTROID_AT:pk.AIR_CENTROID_AT + 3] = mp.air_centroid_m
    p[pk.AIR_INERTIA_PER_RHO_AT:pk.AIR_INERTIA_PER_RHO_AT + 9] = \
        mp.air_inertia_per_density_m5.ravel()
    p[pk.AM_TRANS_PER_RHO_AT:pk.AM_TRANS_PER_RHO_AT + 3] = mp.apparent_mass_per_density_m3
    p[pk.AM_ROT_PER_RHO_AT:pk.AM_ROT_PER_RHO_AT + 3] = mp.apparent_inertia_per_density_m5
    p[pk.AM_CENTER_AT:pk.AM_CENTER_AT + 3] = mp.apparent_mass_center_m
    p[pk.MUNK_AT] = 1.0 if can.munk_moment else 0.0
    p[pk.AERO_POINT_AT:pk.AERO_POINT_AT + 3] = geo.aero_point_m
    p[pk.AREA_AT] = can.area_m2
    p[pk.SPAN_AT] = can.span_m
    p[pk.CHORD_AT] = can.chord_m
    p[pk.COEFF_AT:pk.COEFF_AT + 19] = _coefficients(can.aero)
    p[pk.LINE_DIRECTION_AT:pk.LINE_DIRECTION_AT + 3] = geo.line_unit_vector
    nodes, weights = np.polynomial.legendre.leggauss(pk.LINE_POINTS)
    length = can.line_length_m
    drag_area = can.line_count * can.line_diameter_m * can.line_drag_coefficient * length
    p[pk.LINE_STATIONS_AT:pk.LINE_STATIONS_AT + pk.LINE_POINTS] = 0.5 * length * (nodes + 1.0)
    p[pk.LINE_WEIGHTS_AT:pk.LINE_WEIGHTS_AT + pk.LINE_POINTS] = 0.5 * weights * drag_area
    p[pk.LINE_LENGTH_AT] = length
    p[pk.PAYLOAD_MASS_AT] = pay.mass_kg
    p[pk.PAYLOAD_CG_AT:pk.PAYLOAD_CG_AT + 3] = mp.payload_cg_m
    p[pk.PAYLOAD_INERTIA_AT:pk.PAYLOAD_INERTIA_AT + 9] = mp.payload_inertia_kgm2.ravel()
    p[pk.PAYLOAD_DRAG_AREA_AT] = pay.drag_area_m2
    p[pk.JOINT_STIFFNESS_AT:pk.JOINT_STIFFNESS_AT + 3] = joint.stiffness_nm_per_rad
    p[pk.JOINT_DAMPING_AT:pk.JOINT_DAMPING_AT + 3] = joint.damping_nms_per_rad
    p[pk.GRAVITY_AT] = params.gravity_mps2
    return p
