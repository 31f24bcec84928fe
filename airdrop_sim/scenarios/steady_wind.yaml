# A steady 5 m/s westerly (from 270 deg), no shear; release
# upwind (west) of the target so the small snowflake, 7.8 m/s horizontal airspeed, still reaches it.
name: steady_wind
description: 5 m/s from the west, release 1200 m high 1 km upwind
release:
  offset_from_target_ne_m: [0.0, -1000.0]
  height_m: 1200.0
  heading_deg: 90.0
target_ne_m: [0.0, 0.0]
wind:
  speed_mps: 5.0
  from_deg: 270.0
  shear: false
sensors: {}                   # default sensor figures
max_duration_s: 1500.0
