navigation:
  ros__parameters:
    lockstep: true
    use_sim_time: true
    nav:
      ground_altitude_msl_m: 0.0
      earth_field_ned_t:
      - 2.0e-05
      - 0.0
      - 4.5e-05
      gravity_mps2: 9.80665
      gyro_noise_radps_rthz: 0.005
      accel_noise_mps2_rthz: 0.05
      gyro_bias_walk_radps_rts: 0.0001
      accel_bias_walk_mps2_rts: 0.001
      imu_max_step_s: 0.02
      gnss_position_sigma_floor_m: 0.3
      gnss_velocity_sigma_floor_mps: 0.03
      gnss_latency_handling: replay
      gnss_max_age_s: 2.0
      gnss_extrapolation_accel_sigma_mps2: 0.3
      gnss_vertical_error_time_s: 100.0
      gnss_rate_hz: 5.0
      baro_reference: drop_zone
      baro_sigma_m: 0.5
      baro_bias_walk_m_rts: 0.024972641581001227
      mag_sigma_t: 1.0e-06
      mag_heading_sigma_floor_rad: 0.01
      mag_corrects_tilt: false
      mag_norm_tolerance: 0.3
      gate_probability: 0.9999
      gnss_reset_after_rejections: 25
      history_s: 1.0
      init_tilt_sigma_rad: 0.26
      init_heading_sigma_rad: 0.35
      init_gyro_bias_sigma_radps: 0.02
      init_accel_bias_sigma_mps2: 0.2
      init_baro_bias_sigma_m: 1.6648427720667485
      valid_position_sigma_max_m: 30.0
    wind:
      wind_walk_mps_rts: 0.05
      airspeed_walk_mps_rts: 0.05
      model_sigma_mps: 0.5
      initial_wind_sigma_mps: 10.0
      initial_airspeed_mps: 16.16977166591804
      initial_airspeed_sigma_mps: 6.0
      update_interval_s: 0.2
      heading_error_correlation_s: 5.0
      max_heading_sigma_rad: 0.1
      gate_probability: 0.9999
      reopen_after_rejections: 25
      converged_heading_span_rad: 3.141592653589793
      converged_sigma_mps: 0.5
    drop_zone:
      latitude_deg: 47.0
      longitude_deg: 8.0
      ground_altitude_m: 0.0
