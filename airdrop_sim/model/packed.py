"""Layout of the flat float64 parameter vector the compiled kernel reads.

``ModelParams`` is turned into this vector once (``airdrop_sim.model.mass_properties``);
the kernel reads it through these named offsets only.  Vectors are in the canopy frame
(FRD) measured from the confluence point unless the name says payload; 3x3 tensors
are stored row-major.
"""

from __future__ import annotations

_names = []


def _block(name: str, size: int) -> int:
    at = sum(s for _, s in _names)
    _names.append((name, size))
    return at


STRUCT_MASS_AT = _block('canopy_structure_mass_kg', 1)
STRUCT_CG_AT = _block('canopy_structure_cg_m', 3)
STRUCT_INERTIA_AT = _block('canopy_structure_inertia_kgm2', 9)
AIR_VOLUME_AT = _block('enclosed_air_volume_m3', 1)
AIR_CENTROID_AT = _block('enclosed_air_centroid_m', 3)
AIR_INERTIA_PER_RHO_AT = _block('enclosed_air_inertia_per_density_m5', 9)
AM_TRANS_PER_RHO_AT = _block('apparent_mass_per_density_m3', 3)
AM_ROT_PER_RHO_AT = _block('apparent_inertia_per_density_m5', 3)
AM_CENTER_AT = _block('apparent_mass_center_m', 3)
MUNK_AT = _block('munk_moment_on', 1)
AERO_POINT_AT = _block('aero_reference_point_m', 3)
AREA_AT = _block('reference_area_m2', 1)
SPAN_AT = _block('span_m', 1)
CHORD_AT = _block('chord_m', 1)
COEFF_AT = _block('canopy_coefficients', 19)
LINE_DIRECTION_AT = _block('line_unit_vector', 3)
LINE_POINTS = 3
LINE_STATIONS_AT = _block('line_quadrature_stations_m', LINE_POINTS)
LINE_WEIGHTS_AT = _block('line_quadrature_drag_m2', LINE_POINTS)
LINE_LENGTH_AT = _block('line_length_m', 1)
PAYLOAD_MASS_AT = _block('payload_mass_kg', 1)
PAYLOAD_CG_AT = _block('payload_cg_payload_frame_m', 3)
PAYLOAD_INERTIA_AT = _block('payload_inertia_kgm2', 9)
PAYLOAD_DRAG_AREA_AT = _block('payload_drag_area_m2', 1)
JOINT_STIFFNESS_AT = _block('joint_stiffness_nm_per_rad', 3)
JOINT_DAMPING_AT = _block('joint_damping_nms_per_rad', 3)
GRAVITY_AT = _block('gravity_mps2', 1)
PACKED_SIZE = sum(s for _, s in _names)
PACKED_NAMES = tuple(_names)
del _names

# Order of the canopy coefficients inside the COEFF block (matches CanopyAero's fields).
C_LIFT_0, C_LIFT_ALPHA, C_LIFT_BRAKE = 0, 1, 2
C_DRAG_0, C_DRAG_ALPHA2, C_DRAG_BRAKE = 3, 4, 5
C_SIDE_BETA = 6
C_ROLL_BETA, C_ROLL_P, C_ROLL_R, C_ROLL_BRAKE = 7, 8, 9, 10
C_PITCH_0, C_PITCH_ALPHA, C_PITCH_Q, C_PITCH_BRAKE = 11, 12, 13, 14
C_YAW_BETA, C_YAW_P, C_YAW_R, C_YAW_BRAKE = 15, 16, 17, 18

# Auxiliary outputs of the right-hand side.
AUX_JOINT_FORCE_NED_AT = 0     # [N] force the canopy exerts on the payload at the joint
AUX_AIRSPEED_AT = 3            # [m/s] at the canopy reference point
AUX_ALPHA_AT = 4               # [rad]
AUX_BETA_AT = 5                # [rad]
AUX_DYNAMIC_PRESSURE_AT = 6    # [Pa]
AUX_AERO_POWER_AT = 7          # [W] power of canopy, line and payload air loads (inertial velocities)
AUX_JOINT_POWER_AT = 8         # [W] power of the joint spring-damper
AUX_FLUID_ENERGY_AT = 9        # [J] kinetic energy of the apparent (added) mass
AUX_CANOPY_MASS_AT = 10        # [kg] structure + enclosed air
AUX_SIZE = 11
