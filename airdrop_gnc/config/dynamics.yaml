dynamics:
  ros__parameters:
    lockstep: true
    use_sim_time: false
    preset: gpdas
    scenario: steady_wind
    seed: 0
    tick_s: 0.01
    participants:
    - navigation
    - guidance
    - master_controller
    - actuator
    - winch
    - ground_station
    stale_after_s: 3.0
