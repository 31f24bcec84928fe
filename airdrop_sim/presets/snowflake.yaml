# Snowflake PADS, a small research parafoil (Naval Postgraduate School).  Mass,
# geometry and aerodynamic derivatives are the identified six-DoF parameters of
# "TABLE 5.3 Identified parameters of a six-DoF model of Snowflake PADS" (Yakimenko
# (ed.), Precision Aerial Delivery Systems, AIAA 2015, as transcribed in
# ../shared/reference/notes-physics.md 2(b)): m 2.4 kg, b 1.35 m, c 0.75 m, t 0.075 m,
# rigging -12 deg (nose-down), apparent-mass centre 1.11 m above the mass centre.
# The identified C_D0 (0.25) covers the whole system; here the lines and the payload
# carry their own drag and the canopy gets the rest.  "assumed" marks the split of the
# 2.4 kg into canopy and payload and other figures the table does not give.
name: snowflake
description: Snowflake PADS, 2.4 kg research parafoil (identified six-DoF set)
canopy:
  span_m: 1.35
  chord_m: 0.75
  thickness_m: 0.075
  line_length_m: 1.2          # from the 1.11 m apparent-mass offset plus the joint-to-cg distance
  rigging_angle_deg: 12.0     # the table's -12 deg, this package counts nose-down positive
  mass_kg: 0.25               # assumed
  line_mass_fraction: 0.2     # assumed
  line_count: 16              # assumed
  line_diameter_m: 0.0015     # assumed
  line_drag_coefficient: 0.8  # seed 001 section IV-B
  cell_volume_factor: 0.68
  apparent_mass_model: lissaman_brown
  munk_moment: false
  aero:
    c_lift_0: 0.091
    c_lift_alpha_per_rad: 0.90
    c_lift_brake_sym: 0.21        # not identified; the heavy-parafoil value (notes 2(d))
    c_drag_0: 0.20                # 0.25 identified, less the lines' and payload's share
    c_drag_alpha2_per_rad2: 0.12
    c_drag_brake_sym: 0.05        # not identified; the heavy-parafoil value (notes 2(d))
    c_side_beta_per_rad: -0.23
    c_roll_beta_per_rad: -0.036
    c_roll_p: -0.84
    c_roll_r: -0.082
    c_roll_brake_asym: -0.0035
    c_pitch_0: 0.35
    c_pitch_alpha_per_rad: -0.72
    c_pitch_q: -1.49
    c_pitch_brake_sym: 0.0
    c_yaw_beta_per_rad: -0.0015
    c_yaw_p: -0.082
    c_yaw_r: -0.27
    c_yaw_brake_asym: 0.0115      # ~26 deg/s at full asymmetric brake: the published 15.2 m minimum turn radius at 7.2 m/s
payload:
  mass_kg: 2.15               # 2.4 kg system less the canopy
  size_m: [0.25, 0.20, 0.15]  # assumed
  joint_to_cg_m: 0.15         # assumed
  drag_area_m2: 0.02          # assumed: C_D ~1 on 0.02 m^2 frontal area
joint:
  stiffness_nm_per_rad: [0.0, 0.0, 0.3]    # Slegers & Costello 2003 small system: 0.47 for 4.5 kg
  damping_nms_per_rad: [0.0, 0.0, 0.03]
integration:
  step_s: 0.01
steering:
  # Servo-class winches on the published 0.13 m maximum brake stroke (the table's
  # delta_s,max); a line rate of 0.3 m/s pulls the full stroke in ~0.4 s.  Assumed figures.
  winch:
    full_stroke_m: 0.13
    capstan_radius_m: 0.01
    gear_ratio: 20.0
    motor_stall_torque_nm: 0.05
    motor_no_load_speed_rad_s: 700.0
    motor_time_constant_s: 0.05
    max_line_rate_mps: 0.3
    backlash_m: 0.001
    pot_noise_sigma_m: 0.0001
  drive:
    full_stroke_m: 0.13
    kp_per_m: 100.0
    ki_per_m_s: 80.0
    deadband_m: 0.0005
