# Still air, release 1200 m above the drop zone, 1 km from the target: both the gpdas
# (L/D ~4) and snowflake (L/D ~1.7) systems arrive with altitude to spend.
name: calm
description: still air, release 1200 m high 1 km south-west of the target
release:
  offset_from_target_ne_m: [-700.0, -700.0]
  height_m: 1200.0
  heading_deg: 45.0
target_ne_m: [0.0, 0.0]
wind:
  speed_mps: 0.0
max_duration_s: 1500.0
