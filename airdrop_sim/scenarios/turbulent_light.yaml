# `turbulent` with *light* MIL-F-8785C Dryden turbulence (W20 = 15 kt): the same 7 m/s
# from the west at 300 m, shear, gust, release and noisy sensors.  The README's
# light-turbulence figures ("In turbulence") are flown on it.
name: turbulent_light
description: 7 m/s from the west, light Dryden turbulence, shear and a gust
release:
  offset_from_target_ne_m: [0.0, -1200.0]
  height_m: 1200.0
  heading_deg: 90.0
target_ne_m: [0.0, 0.0]
wind:
  speed_mps: 7.0
  from_deg: 270.0
  shear: true
  reference_height_m: 300.0   # 7 m/s at the boundary-layer top, less below
  turbulence: light
  gusts:
    - {start_s: 60.0, duration_s: 4.0, amplitude_ned_mps: [2.0, 2.0, 0.5]}
max_duration_s: 1500.0
