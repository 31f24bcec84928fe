ground_station:
  ros__parameters:
    lockstep: true
    use_sim_time: true
    latency_s: 0.3
    loss_probability: 0.0
    seed: 0
    schedule:
    - ''
    stale_after_s: 3.0
