actuator:
  ros__parameters:
    lockstep: true
    use_sim_time: true
    drive:
      full_stroke_m: 1.3
      kp_per_m: 10.0
      ki_per_m_s: 8.0
      deadband_m: 0.002
      command_limit: 1.0
    tick_s: 0.01
