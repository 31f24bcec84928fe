guidance:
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
    guidance:
      airspeed_mps: 15.705333565966056
      sink_rate_mps: 3.8475983820645605
      max_turn_rate_radps: 0.08485371455898028
      turn_rate_limit_radps: 0.08485371455898028
      airspeed_change_full_brake: -0.12553083409597232
      sink_change_full_brake: -0.13466322511252993
      brake_lag_s: 0.5
      turn_lag_s: 3.5500000000000003
      turn_rate_filter_s: 1.0
      adapt_glide: true
      glide_adapt_time_s: 20.0
      glide_adapt_limit: 0.3
      plan_turn_fraction: 0.8
      loiter_turn_fraction: 0.7
      loiter_direction: clockwise
      arrival_height_margin_m: 6.0
      calm_wind_mps: 1.0
      final_leg_min_fraction: 0.25
      final_leg_max_factor: 3.0
      entry_clearance_turn_radii: 1.0
      homing_capture_turn_radii: 1.0
      brake_sym_max: 0.5
      final_brake_sym_nominal: 0.2
      capture_heading_rad: 0.35
      commit_final_turn: true
      capture_cross_track_turn_radii: 0.3
      capture_cross_track_min_m: 5.0
      line_lookahead_turn_radii: 1.0
      line_course_feedback: true
      glide_trim_gain: 0.05
      s_turn_trigger_ratio: 1.03
      s_turn_max_angle_rad: 1.4
      s_turn_half_width_turn_radii: 0.5
      s_turn_min_distance_turn_radii: 2.0
      s_turn_room_turn_radii: 2.0
      weave_final: false
      weave_angle_rad: 0.8
      weave_final_turn_radii: 1.0
      weave_room_turn_radii: 1.0
      weave_trigger_height_m: 2.0
      weave_height_margin_m: 1.0
      loop_min_distance_turn_radii: 2.0
      flare_brake_sym: 1.0
      flare_ramp_s: 0.5
      landed_height_m: 0.5
      landed_vertical_speed_mps: 0.3
      landed_confirm_s: 1.0
      heading_gain_per_s: 0.3
      orbit_gain: 2.0
    control_rate_hz: 4.0
