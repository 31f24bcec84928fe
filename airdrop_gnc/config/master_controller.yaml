master_controller:
  ros__parameters:
    lockstep: true
    use_sim_time: true
    mission:
      target_ne_m:
      - 0.0
      - 0.0
      loiter_ne_m:
      - 0.0
      - 0.0
      loiter_radius_m: 241
      expected_glide_ratio: 4.0818536672579695
      final_approach_length_m: 371
      flare_height_m: 7.695196764129121
      navigation_mode: ins_gnss
      control_mode: auto
    master:
      control_rate_hz: 4.0
      max_command_age_s: 2.0
      max_command_future_s: 0.1
      mission_radius_m: 20000.0
      max_manual_duration_s: 120.0
      max_guidance_age_s: 2.0
      nominal_airspeed_mps: 15.705333565966056
      loiter_turn_fraction: 0.8
      abort_brake_sym: 1.0
      abort_releases_cluster: true
      max_log_entries: 1000
      turn:
        turn_rate_per_delta_a_radps: 0.14544338877457086
        yaw_time_constant_s: 2.5500000000000003
        kp: 1.0
        ki_per_s: 1.0
        delta_a_max: 1.0
        delta_a_nominal: 0.6
        nominal_turn_rate_radps: 0.08485371455898028
        turn_rate_limit_radps: 0.1397538828640395
        heading_gain_per_s: 0.3
        measurement_filter_s: 1.0
      allocation:
        full_stroke_m: 1.3
        max_line_rate_mps: 0.4
    tick_s: 0.01
