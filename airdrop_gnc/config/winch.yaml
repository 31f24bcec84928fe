winch:
  ros__parameters:
    lockstep: true
    use_sim_time: true
    steering:
      winch:
        full_stroke_m: 1.3
        capstan_radius_m: 0.04
        gear_ratio: 50.0
        motor_stall_torque_nm: 0.8
        motor_no_load_speed_rad_s: 625.0
        motor_time_constant_s: 0.1
        max_line_rate_mps: 0.4
        backlash_m: 0.005
        pot_noise_sigma_m: 0.0005
        pot_adc_bits: 12
      drive:
        full_stroke_m: 1.3
        kp_per_m: 10.0
        ki_per_m_s: 8.0
        deadband_m: 0.002
        command_limit: 1.0
      line_load:
        c_tension_0: 0.011
        c_tension_per_deflection: 0.018
      substep_max_s: 0.005
    canopy_area_m2: 90.75
    seed: 0
    tick_s: 0.01
