# A one-minute drop for timing the node graph (airdrop-bench --graph) and its tests:
# 250 m high, 400 m from the target, 3 m/s wind.  Too close for accurate guidance (it
# lands ~120 m off): it exercises the graph, not the accuracy.
name: short_hop
description: test drop, release 250 m high 400 m south-west of the target
release:
  offset_from_target_ne_m: [-280.0, -280.0]
  height_m: 250.0
  heading_deg: 45.0
target_ne_m: [0.0, 0.0]
wind:
  speed_mps: 3.0
  from_deg: 270.0
max_duration_s: 600.0
