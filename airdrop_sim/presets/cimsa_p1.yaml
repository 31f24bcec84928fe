# CIMSA P1: 900 ft^2 (83.6 m^2) rectangular ram-air canopy, payloads up to 600 kg,
# PARAPLANE flight tests (seed 001: Simulation of Ram-Air Parachute Systems with the
# Panel Method and Staggered Fluid-Structure Coupling).  Flight test, steady glide with
# no steering deflection, corrected to standard sea level: 14.5 m/s horizontal,
# 5.6 m/s descent, glide slope 21.1 deg, global C_L 0.40 and C_D 0.15.
# The system mass follows from those: W = q S sqrt(C_L^2 + C_D^2) ~ 5.28 kN, ~538 kg.
# "assumed" marks figures the seed does not give.
name: cimsa_p1
description: CIMSA P1 900 ft^2 ram-air parafoil, PARAPLANE drop unit (seed 001)
canopy:
  span_m: 15.0                # assumed aspect ratio 2.7 on the seed's 83.6 m^2
  chord_m: 5.573              # 83.6 / 15.0
  thickness_m: 0.836          # assumed: 15 % of chord
  line_length_m: 10.5         # assumed: line length / span 0.7
  rigging_angle_deg: 6.0      # assumed
  mass_kg: 18.0               # assumed for a 900 ft^2 cargo canopy with lines
  line_mass_fraction: 0.25    # assumed
  line_count: 48              # assumed
  line_diameter_m: 0.0025     # assumed
  line_drag_coefficient: 0.8  # seed 001 section IV-B
  cell_volume_factor: 0.68    # assumed: section area of a 15 % airfoil ~0.68 c t
  apparent_mass_model: lissaman_brown
  munk_moment: false
  aero:
    # c_lift_0, c_drag_0 and c_pitch_0 calibrated so the sea-level trim gives the flight
    # test's 14.5 / 5.6 m/s (tools/calibrate_glide.py); slopes as for gpdas.
    c_lift_0: 0.1173
    c_lift_alpha_per_rad: 2.0
    # Symmetric brake: lift and drag rise in the ratio of the unbraked C_D / C_L (0.15 /
    # 0.40), so speeds fall while the glide slope barely moves, as the seed's test data
    # show for 15-80 % of the 1.30 m stroke (Fig. 6).
    c_lift_brake_sym: 0.40
    c_drag_0: 0.1124
    c_drag_alpha2_per_rad2: 1.0
    c_drag_brake_sym: 0.15
    c_side_beta_per_rad: -0.23
    c_roll_beta_per_rad: -0.036
    c_roll_p: -0.84
    c_roll_r: -0.082
    c_roll_brake_asym: -0.0035
    c_pitch_0: -0.0318            # calibrated with c_lift_0 (canopy pitch -13 deg, assumed)
    c_pitch_alpha_per_rad: -0.2
    c_pitch_q: -1.49
    c_pitch_brake_sym: 0.0
    c_yaw_beta_per_rad: -0.0015
    c_yaw_p: -0.082
    c_yaw_r: -0.27
    c_yaw_brake_asym: 0.02
payload:
  mass_kg: 520.0              # with the canopy: the ~538 kg the flight-test glide implies
  size_m: [1.0, 0.8, 0.8]     # assumed dummy payload with the ACRIDS guidance unit
  joint_to_cg_m: 1.6          # assumed
  drag_area_m2: 0.85          # assumed: C_D ~1.05 on 0.8 m^2
joint:
  stiffness_nm_per_rad: [0.0, 0.0, 800.0]   # scaled from gpdas by payload weight
  damping_nms_per_rad: [0.0, 0.0, 120.0]
integration:
  step_s: 0.01
