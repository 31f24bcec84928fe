# GPDAS high-glide cargo parafoil with a 1000 kg rigged cargo.
# Sources: seed 000 (Dynamic Response Analysis of a High Glide Ratio Parachute System),
# Table 2 for geometry and masses; Table 3 for the sea-level trim the aerodynamics are
# calibrated to (u = 15.49 m/s, w = 2.61 m/s in the canopy frame); Table 4 for the
# canopy pitch near that trim (theta ~ -4.2 deg between line/span 0.6 and 1.0).
# "assumed" marks figures the seed does not give.
name: gpdas
description: GPDAS high-glide cargo parafoil, 1000 kg payload (seed 000)
canopy:
  span_m: 16.5                # Table 2
  chord_m: 5.5                # Table 2
  thickness_m: 0.825          # assumed: 15 % of chord, a usual ram-air section
  line_length_m: 14.025       # Table 2: line length / span 0.85
  rigging_angle_deg: 2.0      # Table 2: rigging angle 2 deg (canopy nose-down)
  mass_kg: 32.0               # Table 2: parachute mass, lines included
  line_mass_fraction: 0.25    # assumed
  line_count: 40              # Table 2: number of main lines
  line_diameter_m: 0.003      # Table 2 prints 0.003 mm; 3 mm is the physical reading
  line_drag_coefficient: 0.8  # seed 001 section IV-B: slender cylinders in each other's wake
  cell_volume_factor: 0.68    # assumed: section area of a 15 % airfoil is ~0.68 c t
  apparent_mass_model: lissaman_brown   # seed 000 [10]
  munk_moment: false          # static pitching-moment data already contain it
  aero:
    # Longitudinal: lift slope and alpha^2 drag of the widely used X-38-derived parafoil
    # set (notes-physics 2(f)); c_lift_0, c_drag_0 and c_pitch_0 calibrated so the trim at
    # sea level reproduces Table 3 (15.49 / 2.61 m/s) and Table 4 canopy pitch -4.2 deg
    # (tools/calibrate_glide.py).
    c_lift_0: 0.3857
    c_lift_alpha_per_rad: 2.0
    c_lift_brake_sym: 0.21     # heavy-parafoil set, notes-physics 2(d)
    c_drag_0: 0.1222
    c_drag_alpha2_per_rad2: 1.0
    c_drag_brake_sym: 0.05     # heavy-parafoil set, notes-physics 2(d)
    # Lateral-directional: the identified Snowflake / X-38 derivatives (notes-physics 2(b)).
    c_side_beta_per_rad: -0.23
    c_roll_beta_per_rad: -0.036
    c_roll_p: -0.84
    c_roll_r: -0.082
    c_roll_brake_asym: -0.0035
    c_pitch_0: 0.0105             # calibrated (see c_lift_0)
    c_pitch_alpha_per_rad: -0.2   # notes-physics 2(f)
    c_pitch_q: -1.49              # notes-physics 2(b)
    c_pitch_brake_sym: 0.0        # assumed: no published figure
    c_yaw_beta_per_rad: -0.0015
    c_yaw_p: -0.082
    c_yaw_r: -0.27
    c_yaw_brake_asym: 0.02        # assumed: ~8 deg/s at full asymmetric brake, the X-38 class turn-rate limit (notes-gnc 4)
payload:
  mass_kg: 1000.0             # Table 2: maximum rigged cargo
  size_m: [1.0, 1.0, 1.0]     # Table 2
  joint_to_cg_m: 2.0          # assumed: 1.5 m of risers above a 1 m cube
  drag_area_m2: 1.05          # cube broadside C_D ~1.05 (Hoerner) on 1 m^2
joint:
  # Free swivel in roll and pitch; twisted-riser yaw spring (Slegers & Costello 2003)
  # scaled to the payload weight: ~W d^2 / (4 L) for riser spread d = 1 m, length 1.5 m.
  stiffness_nm_per_rad: [0.0, 0.0, 1600.0]
  damping_nms_per_rad: [0.0, 0.0, 300.0]
integration:
  step_s: 0.01
