"""GNC parameters for a drop: the vehicle figures measured on the model, the mission."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from airdrop_gnc.control.allocation import AllocationParams
from airdrop_gnc.control.master_controller import MasterParams
from airdrop_gnc.control.turn_controller import TurnControllerParams
from airdrop_gnc.guidance.mission import Mission
from airdrop_gnc.guidance.params import GuidanceParams
from airdrop_gnc.navigation.ekf import NavParams
from airdrop_gnc.navigation.wind import WindParams as WindEstimatorParams
from airdrop_sim.drop.vehicle import DELTA_A_PLAN, VehicleFigures
from airdrop_sim.environment import isa_density_kgpm3
from airdrop_sim.environment.atmosphere import G0_MPS2
from airdrop_sim.hardware.steering import SteeringParams
from airdrop_sim.scenario import Scenario

SMALL_CANOPY_RADIUS_M = 100.0      # planned turn radius under which a canopy is 'small'
SMALL_CANOPY_BRAKE_SYM_MAX = 0.8   # symmetric brake a small canopy may use
SMALL_CANOPY_DRIFT_DOWN_WIND_RATIO = 0.4   # wind / airspeed from which it drifts down
CARGO_DRIFT_DOWN_WIND_RATIO = 0.7          # the same for a cargo canopy
DRIFT_DOWN_MARGIN_REF_SIGMA_MPS = 0.9     # measured vertical-speed sigma the margins are sized for
MIN_BARO_BIAS_SIGMA_M = 0.1   # the filter's prior on a perfect barometer's bias [m]


@dataclass(frozen=True)
class GncConfig:
    mission: Mission
    guidance: GuidanceParams
    master: MasterParams
    nav: NavParams
    wind: WindEstimatorParams
    steering: SteeringParams


def gnc_config(scenario: Scenario, vehicle: VehicleFigures,
               steering: SteeringParams | None = None) -> GncConfig:
    steering = steering or SteeringParams()
    turn_limit = vehicle.max_turn_rate_radps
    radius = vehicle.horizontal_speed_mps / turn_limit
    guidance = GuidanceParams(
        airspeed_mps=vehicle.horizontal_speed_mps, sink_rate_mps=vehicle.sink_rate_mps,
        max_turn_rate_radps=turn_limit, turn_rate_limit_radps=turn_limit,
        airspeed_change_full_brake=vehicle.braked_airspeed_factor - 1.0,
        sink_change_full_brake=vehicle.braked_sink_factor - 1.0,
        # the canopy's own turn lag plus the winches' travel (0.4 m/s over the stroke)
        turn_lag_s=vehicle.turn_time_constant_s + 1.0,
        # S-turns narrow enough to be flown back onto the line before its last stretch
        # (a cargo canopy's turn radius is some 230 m), started on a small excess: the
        # brake of these canopies hardly steepens the still-air glide
        s_turn_half_width_turn_radii=0.5, s_turn_min_distance_turn_radii=2.0,
        s_turn_room_turn_radii=2.0, entry_clearance_turn_radii=1.0,
        s_turn_trigger_ratio=1.03,
        # the turn onto the final line lags the plan (canopy + winches): commit to it
        commit_final_turn=True,
        # energy management on the racetrack: one turn final whose timing is a single
        # crossing of the height left and the need, not a re-planned Dubins intercept
        # (seeds 0-7 of calm and steady_wind land nearer on both presets)
        terminal_pattern=True,
        # in gusty air the final line is flown on a law re-solved every step on a fast
        # wind (gpdas turbulent seeds 0-19: median miss 109 m instead of 206 m)
        final_crab=True,
        # in gusty air: homing leaves for the final approach on the racetrack's need, not
        # the loiter approach's (which a strong wind inflates); it turns for the wind
        # estimate before the racetrack is planned (planned in still air, a 7 m/s wind
        # carried it hundreds of metres off); heading up the final line downwind of the
        # target, it passes over it rather than turn away from it
        pattern_homing_need=True, wind_id_turn=True, pattern_upwind_pass=True,
        # the crab, too high even at its widest offset with time to spare, widens its
        # corridor (fewer reversals, each of which gains upwind), and it keeps half a
        # gust sigma's random walk of height in hand (gpdas turbulent seeds 0-39, on the
        # build before the pinned one: median miss 92 m instead of 106 m)
        crab_width_time_fraction=0.1, crab_reserve_sigmas=0.5,
        # a small canopy (S-turns end four radii, under 400 m, out) in calm air: too high
        # there, the crab to the end, its last stretch what the largest offset takes to
        # turn back (snowflake calm seeds 0-7: median 7 m instead of 20 m; on gpdas,
        # whose S-turns end 900 m out, it made them worse: 18 m worst instead of 11 m)
        crab_when_close=radius < SMALL_CANOPY_RADIUS_M,
        # on a cargo canopy's final line in calm air, the little height the brake cannot
        # burn (the barometer's few metres are four times that along the glide) is burnt
        # on a detour off the line: gpdas calm seeds 0-7, median 2.5 m, worst 12 m instead
        # of 5 m, 34 m; in a steady 5 m/s its way back came short (median 11 m, not 8 m)
        weave_final=radius >= SMALL_CANOPY_RADIUS_M, weave_max_wind_mps=2.0,
        # a small canopy reaches its final line in wind too high for half brakes (snowflake
        # steady_wind seed 3: 30 m up over the flare point); it may brake to 0.8 (seeds
        # 0-7: median 4.5 m, worst 6.3 m instead of 10.8 m, 13.1 m; calm and turbulent
        # unchanged within a metre of median); gpdas, not measured so, keeps 0.5
        brake_sym_max=SMALL_CANOPY_BRAKE_SYM_MAX if radius < SMALL_CANOPY_RADIUS_M else 0.5,
        # gusty air with a wind of 0.7 of the airspeed or more (snowflake in the turbulent
        # scenario: 7 m/s on 7.8 m/s): no pattern and no final leg into it; hold station
        # upwind, then the last 15 s into the wind; the hold never runs downwind faster
        # than the wind near its station, the final starts 20 m further upwind (short is
        # not made up) and may turn off the wind as far as keeps the ground speed within
        # 1.25 airspeeds: far enough across a lull to drift back onto a target it was
        # about to overfly upwind (snowflake turbulent seeds 0-39: of the 20 drops this
        # moved, 17 landed nearer; median 27 m instead of 33 m with ratio 1).  A small
        # canopy engages it from 0.4 of its airspeed: at 0.7 it flew the racetrack in a
        # lighter wind aloft, whose downwind leg took it past the target before the mean
        # wind reached 0.7, and a drift-down engaged downwind never gets back (snowflake
        # turbulent seeds 0-119: of the 9 drops this moved, 7 landed nearer, 62-189 m off
        # before, 17-150 m after, and 2 farther, 14 and 13 m before, 22 and 37 m after);
        # gpdas keeps 0.7: at 0.4 its turbulent seeds 0-39 landed a median 289 m off,
        # against 101 m on the racetrack
        drift_down_wind_ratio=(SMALL_CANOPY_DRIFT_DOWN_WIND_RATIO
                               if radius < SMALL_CANOPY_RADIUS_M
                               else CARGO_DRIFT_DOWN_WIND_RATIO),
        drift_down_max_offset_rad=math.pi / 2,
        drift_down_final_bias_m=20.0, drift_down_final_ground_speed_ratio=1.25,
        # the upwind margins were sized in moderate turbulence, where guidance measures a
        # vertical-speed sigma of 0.9-1.2 m/s; in light turbulence (0.45-0.65 m/s) they
        # shrink with it (snowflake, light, seeds 0-119: median 27.4 m instead of 31.5 m,
        # per seed -1.9 m, 72 of the 107 drops it moved nearer, landing a median 7 m short
        # instead of 14 m; moderate seeds 0-199: 58 drops moved, 31 nearer, median 32.5 m
        # against 32.0 m)
        drift_down_margin_ref_sigma_mps=DRIFT_DOWN_MARGIN_REF_SIGMA_MPS,
        # everything else is flown on the turn rate of the plans' share of the stroke; the
        # drift-down's heading loop, against gusts, may turn on all of it (snowflake
        # turbulent seeds 0-199: median 32.0 m instead of 36.4 m, 120 of the 187 it moved
        # nearer; held out, 200-279: 32.4 m instead of 35.5 m; on 0.8 of the stroke seeds
        # 40-79 kept half the gain; given to every loop it broke gpdas in steady wind)
        drift_down_turn_rate_limit_radps=vehicle.full_turn_rate_radps)
    guidance = dataclasses.replace(guidance, crab_calm_straight_s=round(
        guidance.s_turn_max_angle_rad / guidance.plan_turn_rate_radps, 1))
    turn = TurnControllerParams(turn_rate_per_delta_a_radps=vehicle.turn_rate_per_delta_a_radps,
                                yaw_time_constant_s=vehicle.turn_time_constant_s,
                                # demands within the plans' rate on their share of
                                # the stroke; beyond it (the drift-down) the rest
                                delta_a_max=1.0, delta_a_nominal=DELTA_A_PLAN,
                                nominal_turn_rate_radps=turn_limit,
                                turn_rate_limit_radps=vehicle.full_turn_rate_radps)
    allocation = AllocationParams(full_stroke_m=steering.winch.full_stroke_m,
                                  max_line_rate_mps=steering.winch.max_line_rate_mps)
    master = MasterParams(nominal_airspeed_mps=vehicle.horizontal_speed_mps, turn=turn,
                          allocation=allocation)
    mission = Mission(target_ne_m=tuple(scenario.target_ne_m),
                      loiter_ne_m=tuple(scenario.target_ne_m),
                      loiter_radius_m=math.ceil(1.3 * radius),
                      expected_glide_ratio=min(10.0, vehicle.glide_ratio),
                      final_approach_length_m=max(100.0, math.ceil(2.0 * radius)),
                      flare_height_m=max(3.0, min(10.0, 2.0 * vehicle.sink_rate_mps)),
                      wind_forecast_height_m=scenario.wind_forecast.height_m,
                      wind_forecast_from_deg=scenario.wind_forecast.from_deg,
                      wind_forecast_speed_mps=scenario.wind_forecast.speed_mps)
    nav = nav_params(scenario)
    wind = WindEstimatorParams(initial_airspeed_mps=vehicle.airspeed_mps)
    return GncConfig(mission, guidance, master, nav, wind, steering)


def nav_params(scenario: Scenario) -> NavParams:
    """The filter tuned to the sensors' data sheet: the barometer set against the drop
    zone before release (its bias and drift in metres at the ground), the receiver's
    height error correlated over its time constant (so the barometer, not the GNSS
    height, holds the height near the ground: 3 m of GNSS height error is 12 m along a
    glide of 4)."""
    sensors, ground = scenario.sensors, scenario.drop_zone.ground_altitude_m
    pa_per_m = isa_density_kgpm3(ground) * G0_MPS2
    baro = sensors.baro
    return NavParams(ground_altitude_msl_m=ground,
                     earth_field_ned_t=tuple(sensors.magnetometer.earth_field_ned_t),
                     baro_reference='drop_zone',
                     init_baro_bias_sigma_m=max(
                         MIN_BARO_BIAS_SIGMA_M,
                         math.hypot(baro.bias_pa, baro.bias_initial_sigma_pa) / pa_per_m),
                     baro_bias_walk_m_rts=baro.bias_drift_pa_per_rts / pa_per_m,
                     gnss_vertical_error_time_s=sensors.gnss.position_correlation_time_s,
                     gnss_rate_hz=sensors.gnss.rate_hz)


def with_target(config: GncConfig, target_ne_m) -> GncConfig:
    mission = dataclasses.replace(config.mission, target_ne_m=tuple(target_ne_m),
                                  loiter_ne_m=tuple(target_ne_m))
    return dataclasses.replace(config, mission=mission)
