"""What guidance knows about the vehicle, and its gains: one frozen dataclass.

The planner's vehicle model is deliberately small (it is what the lead tunes against the
9-DoF model):

* steady glide at ``airspeed_mps`` [m/s] and ``sink_rate_mps`` [m/s] with brakes off,
  so the still-air glide ratio is airspeed / sink;
* symmetric brake ``b`` (fraction of the stroke) changes both linearly:
  ``airspeed(b) = airspeed_mps * (1 + airspeed_change_full_brake * b)`` and
  ``sink(b) = sink_rate_mps * (1 + sink_change_full_brake * b)``;
* turns at a constant rate, ``plan_turn_fraction`` of the smaller of the vehicle's
  ``max_turn_rate_radps`` and the command limit ``turn_rate_limit_radps``, so a planned
  turn is a circle of radius ``airspeed / rate`` in the air mass;
* the turn rate follows the demand with a first-order lag ``turn_lag_s``: plans start
  from the pose predicted that far ahead at the present turn rate (lead compensation);
* the brake actuator is a first-order lag ``brake_lag_s`` (used only to predict the
  ground distance covered during the flare);
* with ``adapt_glide`` the brakes-off sink rate and airspeed are low-pass filtered from
  the measured vertical speed and the wind estimator's airspeed (corrected to brakes off
  with the brake model), so the plans follow the glide actually flown.

Lengths that scale with the vehicle (capture corridors, look-ahead, S-turn width) are
given in planned turn radii, so one set of gains serves a 1 t cargo canopy and a 2 kg one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from airdrop_sim.params_io import ParameterError, spec


def _f(default, **kw):
    return field(default=default, metadata=spec(**kw))


@dataclass(frozen=True)
class GuidanceParams:
    """Vehicle figures and gains of the guidance (defaults: a GPDAS-class cargo canopy)."""

    # --- vehicle figures the planner uses ---------------------------------------------
    airspeed_mps: float = _f(15.7, gt=0.0, doc='nominal airspeed, brakes off [m/s]')
    sink_rate_mps: float = _f(3.74, gt=0.0, doc='nominal sink rate, brakes off [m/s]')
    max_turn_rate_radps: float = _f(0.12, gt=0.0, doc='turn rate the vehicle can fly [rad/s]')
    turn_rate_limit_radps: float = _f(0.12, gt=0.0, doc='clamp on the turn-rate demand [rad/s]')
    airspeed_change_full_brake: float = _f(
        -0.30, gt=-0.9, le=0.5, doc='fractional airspeed change at full symmetric brake')
    sink_change_full_brake: float = _f(
        0.10, gt=-0.9, le=3.0, doc='fractional sink-rate change at full symmetric brake')
    brake_lag_s: float = _f(0.5, ge=0.0, doc='brake actuator time constant the flare '
                                             'prediction assumes [s]')
    turn_lag_s: float = _f(1.5, ge=0.0, doc='time constant of the turn-rate response to the '
                                            'demand (controller + canopy) [s]; plans start '
                                            'from the pose this far ahead')
    turn_rate_filter_s: float = _f(1.0, ge=0.0, doc='low-pass of the air-relative course rate '
                                                    'the lead pose turns at [s]')

    adapt_glide: bool = _f(True, doc='follow the sink rate and airspeed actually flown')
    glide_adapt_time_s: float = _f(20.0, gt=0.0, doc='time constant of that adaptation [s]')
    glide_adapt_limit: float = _f(0.3, ge=0.0, lt=1.0,
                                  doc='adapted figures stay within this fraction of nominal')

    # --- planning ----------------------------------------------------------------------
    plan_turn_fraction: float = _f(0.8, gt=0.0, le=1.0,
                                   doc='planned turns use this fraction of the turn-rate limit')
    loiter_turn_fraction: float = _f(0.7, gt=0.0, le=1.0,
                                     doc='the loiter circle is widened until tracking it on '
                                         'the ground needs at most this fraction of the limit')
    loiter_direction: str = _f('clockwise', choices=('clockwise', 'counterclockwise'))
    arrival_height_margin_m: float = _f(
        6.0, ge=0.0, doc='plan to reach the final leg this much higher than needed [m]')
    calm_wind_mps: float = _f(
        1.0, ge=0.0, doc='below this wind speed the final-leg heading is not re-aimed')
    final_leg_min_fraction: float = _f(
        0.25, gt=0.0, le=1.0, doc='shortest final leg when low, fraction of the mission length')
    final_leg_max_factor: float = _f(
        3.0, ge=1.0, doc='longest final leg when high, multiple of the planned length '
                         '(the mission length, or longer to clear the loiter circle)')
    entry_clearance_turn_radii: float = _f(
        2.0, ge=0.0, doc='the final-leg entry is kept this far from the loiter circle '
                         '(the leg is lengthened)')
    wind_id_turn: bool = _f(
        False, doc='in gusty air (crab_min_gust_sigma_mps) before the wind estimate has '
                   'converged, homing turns at the planned rate until it does (at most one '
                   'turn), where the height leaves that turn to spare: the racetrack is '
                   'planned in the wind, not in still air')
    wind_id_ground_speed_mps: float = _f(
        0.0, ge=0.0, doc='wind_id_turn in smooth air too, once the ground speed differs '
                         'from the airspeed by more than this [m/s] (a wind at least that '
                         'strong, which a plan in still air would ignore; 0: gusty air only)')
    pass_low_intercept: bool = _f(
        False, doc='the racetrack\'s pass over the target (pattern_upwind_pass), off the '
                   'final line with no height left to burn, hands over to the final '
                   'approach\'s intercept instead of flying on braked')
    low_direct: bool = _f(
        False, doc='an intercept with no final-leg entry within reach (low) flies straight '
                   'at the flare point instead of a Dubins path to the entry')
    homing_capture_turn_radii: float = _f(
        1.0, ge=0.0, doc='homing ends this many turn radii outside the loiter circle')

    # --- final approach ------------------------------------------------------------------
    brake_sym_max: float = _f(0.5, ge=0.0, le=1.0,
                              doc='symmetric-brake authority for glide-slope control')
    final_brake_sym_nominal: float = _f(
        0.2, ge=0.0, le=1.0, doc='brake the final leg is planned with (authority both ways)')
    capture_heading_rad: float = _f(0.35, gt=0.0, le=math.pi,
                                    doc='heading error within which the final line is captured')
    commit_final_turn: bool = _f(False, doc='once the straight before the turn onto the '
                                            'final line is used up, fly that turn through '
                                            '(rate shaped to end tangent to the line) '
                                            'instead of re-planning it every step; for a '
                                            'vehicle whose turn lags the plan')
    capture_cross_track_turn_radii: float = _f(0.3, gt=0.0)
    capture_cross_track_min_m: float = _f(5.0, ge=0.0)
    line_lookahead_turn_radii: float = _f(1.0, gt=0.0,
                                          doc='cross-track law: course offset atan(e / d)')
    line_course_feedback: bool = _f(True, doc='on the final line steer the measured ground '
                                              'course (else the heading from the wind '
                                              'estimate)')
    glide_trim_gain: float = _f(0.05, ge=0.0, doc='final line: brake per (glide error x s), '
                                                  'integral on the measured ground glide')
    s_turn_trigger_ratio: float = _f(
        1.1, ge=1.0, doc='S-turns when the glide at brake_sym_max still overshoots by this')
    s_turn_max_angle_rad: float = _f(1.4, gt=0.0, lt=math.pi / 2,
                                     doc='largest S-turn heading offset from the line')
    s_turn_half_width_turn_radii: float = _f(1.0, gt=0.0,
                                             doc='S-turns reverse at this cross-track offset')
    s_turn_min_distance_turn_radii: float = _f(
        1.0, ge=0.0, doc='no S-turn closer than this to the flare point')
    s_turn_room_turn_radii: float = _f(
        0.0, ge=0.0, doc='a new S-turn starts only this much farther out than '
                         's_turn_min_distance (room to reverse and come back to the line)')
    terminal_pattern: bool = _f(
        False, doc='energy management on a racetrack instead of the loiter: a downwind '
                   'leg two turn radii beside the final line, turned onto it (180 deg) '
                   'where the height left meets what the turn and the final leg from '
                   'its end need; too high over the target, the racetrack goes round '
                   'again')
    pattern_upwind_pass: bool = _f(
        False, doc='racetrack, in gusty air: off the downwind leg, downwind of the flare '
                   'point and heading up the final line (a racetrack turned with the wind, '
                   'a release downwind), fly the pass over the target instead of turning '
                   'back downwind to the leg')
    pattern_homing_need: bool = _f(
        False, doc='racetrack, in gusty air: homing leaves for the final approach below '
                   'the height the way to the racetrack entry and the shortest turn final '
                   'from it need, '
                   'not below the loiter approach\'s (a Dubins path to an entry the '
                   'widened loiter circle pushes out, far more in a strong wind)')
    pattern_sink_margin: float = _f(
        0.0, ge=0.0, le=1.0, doc='racetrack: the turn final and its final leg are planned '
                                 'with a sink rate this fraction higher (guidance raises it '
                                 'by crab_gust_margin_sigmas in gusty air)')
    final_crab: bool = _f(
        False, doc='in gusty air (crab_min_gust_sigma_mps), on the final line too high for '
                   'the brake alone: crab either side of the line at the heading offset '
                   'whose mean glide along it (reversals included) is the glide to the '
                   'start of the last crab_straight_s, re-solved every step on a fast '
                   'wind, instead of S-turns planned to a cut-off distance')
    crab_when_close: bool = _f(
        False, doc='final_crab, in calm air (wind below calm_wind_mps), smooth or gusty: on '
                   'the final line too high for the brake and too close for S-turns '
                   '(s_turn_min_distance + s_turn_room), crab to the end, the last '
                   'crab_calm_straight_s on the line')
    crab_calm_straight_s: float = _f(
        20.0, ge=0.0, doc='crab_when_close: its last stretch [s] on the line (no wind to '
                          'land into: what lines the vehicle up)')
    crab_min_gust_sigma_mps: float = _f(
        0.7, ge=0.0, doc='final_crab: flown while the measured sigma of the vertical speed '
                         'about the adapted sink rate is at least this [m/s] (smooth air: '
                         'about 0.1-0.3, moderate turbulence: 1.4-2.3)')
    crab_gust_margin_sigmas: float = _f(
        0.5, ge=0.0, le=5.0, doc='final_crab, in gusty air: the racetrack plans the turn '
                                 'final and its final leg with the sink rate raised by this '
                                 'many measured sigmas (a downdraft on the final leg is '
                                 'survived, the crab burns what it leaves)')
    gust_sigma_time_s: float = _f(
        60.0, gt=0.0, doc='time constant [s] of that vertical-speed variance')
    crab_wind_time_s: float = _f(
        5.0, gt=0.0, doc='final_crab: time constant [s] of the wind it solves with (ground '
                         'velocity minus the modelled air velocity along the heading)')
    crab_half_width_turn_radii: float = _f(
        0.5, gt=0.0, doc='final_crab: the crab reverses at this cross-track offset (and '
                         'within 0.3 x the distance to the flare point)')
    crab_width_time_fraction: float = _f(
        0.0, ge=0.0, le=1.0, doc='final_crab: the corridor widens (up to '
                                 'crab_max_half_width_turn_radii) to this fraction of the '
                                 'air path left before the last crab_straight_s (0: off)')
    crab_max_half_width_turn_radii: float = _f(
        2.0, gt=0.0, doc='final_crab: the widest corridor crab_width_time_fraction opens')
    crab_reserve_sigmas: float = _f(
        0.0, ge=0.0, le=5.0, doc='final_crab: it aims this many gust sigmas of height '
                                 '(a random walk over the time left, correlated over '
                                 'crab_reserve_time_s) above the start of the last '
                                 'crab_straight_s: kept against a downdraft (0: none)')
    crab_reserve_time_s: float = _f(
        20.0, gt=0.0, doc='final_crab: correlation time [s] of the vertical gusts that '
                          'reserve is sized for')
    crab_straight_s: float = _f(
        20.0, ge=0.0, doc='final_crab: the last seconds of the descent [s] are flown on the '
                          'line (the angle is limited to what the planned turn rate can '
                          'take back before them)')
    drift_down_wind_ratio: float = _f(
        0.0, ge=0.0, le=2.0, doc='in gusty air (drift_down_min_gust_sigma_mps), once the '
                                 'wind estimate is at least this fraction of the airspeed: '
                                 'the drift-down approach (station held upwind, then the '
                                 'last seconds into the wind, see drift_down) instead of '
                                 'the pattern (0: off)')
    drift_down_min_gust_sigma_mps: float = _f(
        0.45, ge=0.0, doc='drift-down: engaged while the measured sigma of the vertical '
                          'speed about the adapted sink rate is at least this [m/s]: above '
                          'smooth air (0.1-0.3), below light turbulence (sigma_w 0.77), '
                          'whose measured sigma the crab\'s 0.7 splits')
    drift_down_final_s: float = _f(
        15.0, ge=0.0, doc='drift-down: its last seconds [s] are flown within '
                          'drift_down_final_cone_rad of into the wind')
    drift_down_final_early_s: float = _f(
        0.0, ge=0.0, doc='drift-down: with up to this much time to go [s] (above '
                         'drift_down_final_s; 0: never) the final begins as soon as it '
                         'predicts a miss within drift_down_final_early_miss_m')
    drift_down_final_early_miss_m: float = _f(
        5.0, ge=0.0, doc='drift-down: the predicted miss [m] under which the final begins '
                         'early (drift_down_final_early_s)')
    drift_down_final_cone_rad: float = _f(
        0.8, gt=0.0, le=math.pi, doc='drift-down: the heading cone about into the wind of '
                                     'the last drift_down_final_s [rad]')
    drift_down_gust_time_s: float = _f(
        20.0, gt=0.0, doc='drift-down: a gust (fast wind and sink less their means) is '
                          'expected to decay over this time [s]; the wind and sink over '
                          'the time left weigh it accordingly')
    drift_down_sink_time_s: float = _f(
        60.0, gt=0.0, doc='drift-down: time constant [s] of the mean sink rate it '
                          'extrapolates (from the adapted sink at engagement)')
    drift_down_converge_s: float = _f(
        5.0, gt=0.0, doc='drift-down: it flies the ground velocity (station - position) / '
                          'this time [s] to its station')
    drift_down_upwind_margin_mps: float = _f(
        1.0, ge=0.0, doc='drift-down: its station is kept upwind by this speed [m/s] times '
                         'the time left before the final (gusts above the airspeed push '
                         'it back downwind; it can always go downwind)')
    drift_down_margin_ref_sigma_mps: float = _f(
        0.0, ge=0.0, doc='drift-down: its upwind margins (drift_down_upwind_margin_mps, '
                         'drift_down_final_bias_m) are sized for a measured sigma of the '
                         'vertical speed of this [m/s]; in lighter air they shrink in '
                         'proportion (0: always as set)')
    drift_down_max_offset_rad: float = _f(
        math.pi, gt=0.0, le=math.pi, doc='drift-down: the hold keeps its heading within '
                                         'this of into the wind [rad] while its station '
                                         'is nearer downwind than a half turn drifts it '
                                         '(pi/2: never faster downwind than the wind; pi: '
                                         'off)')
    drift_down_final_ground_speed_ratio: float = _f(
        0.0, ge=0.0, le=2.0, doc='drift-down: the final may turn further off the wind than '
                                 'drift_down_final_cone_rad while the ground speed stays at '
                                 'most this times the airspeed (1: a still-air '
                                 'landing\'s; 0: the cone only)')
    drift_down_final_bias_m: float = _f(
        0.0, ge=0.0, doc='drift-down: the hold\'s station and the start of the final are '
                         'this far [m] further upwind; the final\'s aim comes back onto '
                         'the target at touchdown (short is not made up)')
    forecast_until_converged: bool = _f(
        False, doc='until the wind estimate first converges, the mission\'s wind forecast '
                   'at the present height (when it has one) stands in for it, instead of '
                   'still air')
    drift_down_use_forecast: bool = _f(
        True, doc='drift-down: with a wind forecast in the mission, its mean wind is the '
                  'forecast over the heights still to come, and the gust the measured '
                  'wind less the forecast at the present height (false: the measured '
                  'wind\'s wind_mean_time_s low-pass, as without a forecast)')
    drift_down_half_width_turn_radii: float = _f(
        0.5, gt=0.0, doc='drift-down: its weave across the wind reverses this far beyond the '
                         'station [turn radii]')
    drift_down_turn_rate_limit_radps: float = _f(
        0.0, ge=0.0, doc='drift-down: clamp on its turn-rate demand [rad/s], where above '
                         'turn_rate_limit_radps (the rate the plans count on) a reserve of '
                         'turn for its heading loop against gusts; 0: turn_rate_limit_radps')
    wind_mean_time_s: float = _f(
        30.0, gt=0.0, doc='racetrack: its final heading is into the wind estimate '
                          'low-passed with this time constant [s] (turbulence swings '
                          'the estimate itself by tens of degrees)')
    pattern_leg_max_factor: float = _f(
        1.5, ge=1.0, doc='racetrack: from where the final leg from the turn would be this '
                         'multiple of the mission length, turn in for a pass over the '
                         'target if one more circuit still leaves what the turn final '
                         'from the leg\'s start needs')
    pattern_final_max_factor: float = _f(
        4.0, ge=1.0, doc='racetrack: too high for another circuit, the downwind leg goes on '
                         'until the final leg from the turn would be this multiple of the '
                         'mission length (then turn final, high)')
    pattern_headwind_margin: float = _f(
        0.25, ge=0.0, le=1.0, doc='racetrack: the turn final is planned for a final leg '
                                  'into a wind this fraction stronger than estimated '
                                  '(the estimate is off by that much on the straight '
                                  'legs): arriving high, S-turns and the brake burn it; '
                                  'low, nothing makes it up')
    weave_final: bool = _f(False, doc='on the final line, too high for the brake and too '
                                      'close for S-turns: turn out off the line and fly '
                                      'back (shortest path) onto its last stretch once the '
                                      'detour has burnt the excess (closed loop on the '
                                      'height measured).  Off by default: its way back '
                                      'takes the intercept\'s Dubins word, which flips on '
                                      'near-ties, so centimetre differences in the '
                                      'estimate change the landing by metres')
    weave_max_wind_mps: float = _f(
        100.0, gt=0.0, doc='the weave starts only in a wind estimate up to this [m/s] '
                           '(the default: in any wind); its way back is planned in the air '
                           'mass, and in a steady 5 m/s it came back short')
    weave_angle_rad: float = _f(0.8, gt=0.0, lt=math.pi / 2,
                                doc='course offset from the line of the outward leg [rad]')
    weave_final_turn_radii: float = _f(
        1.0, gt=0.0, doc='the return aims at the line this far (turn radii) from the flare '
                         'point; that last stretch is flown on the line')
    weave_room_turn_radii: float = _f(
        1.0, ge=0.0, doc='an outward leg starts only this much (turn radii) farther out '
                         'than the last stretch')
    weave_trigger_height_m: float = _f(
        2.0, gt=0.0, doc='excess height over the planned return that starts an outward '
                         'leg [m]')
    weave_height_margin_m: float = _f(
        1.0, ge=0.0, doc='the return is planned to reach the last stretch this much higher '
                         'than needed [m]')
    loop_min_distance_turn_radii: float = _f(
        2.0, ge=0.0, doc='no 360 turn on the final closer than this to the flare point')

    # --- flare and touchdown ----------------------------------------------------------------
    flare_brake_sym: float = _f(1.0, ge=0.0, le=1.0)
    flare_ramp_s: float = _f(0.5, ge=0.0, doc='time to ramp from the current brake to '
                                              'flare_brake_sym [s]; then held')
    landed_height_m: float = _f(0.5, ge=0.0)
    landed_vertical_speed_mps: float = _f(0.3, gt=0.0)
    landed_confirm_s: float = _f(1.0, ge=0.0, doc='vertical speed ~0 for this long, '
                                                  'below flare height')

    # --- gains -----------------------------------------------------------------------------
    heading_gain_per_s: float = _f(0.3, gt=0.0, doc='turn rate per heading error [1/s]')
    orbit_gain: float = _f(2.0, gt=0.0, doc='loiter vector field: course offset '
                                            'atan(k (d - R) / R)')

    def __post_init__(self):
        if self.final_brake_sym_nominal > self.brake_sym_max:
            raise ParameterError('final_brake_sym_nominal',
                                 f'must be <= brake_sym_max ({self.brake_sym_max}), '
                                 f'got {self.final_brake_sym_nominal}')

    # --- the planner's vehicle model -----------------------------------------------------
    def airspeed_at(self, brake_sym: float) -> float:
        """Airspeed [m/s] at symmetric brake ``brake_sym``."""
        return self.airspeed_mps * (1.0 + self.airspeed_change_full_brake * brake_sym)

    def sink_at(self, brake_sym: float) -> float:
        """Sink rate [m/s] at symmetric brake ``brake_sym``."""
        return self.sink_rate_mps * (1.0 + self.sink_change_full_brake * brake_sym)

    @property
    def glide_ratio(self) -> float:
        """Still-air glide ratio, brakes off."""
        return self.airspeed_mps / self.sink_rate_mps

    @property
    def turn_rate_cap_radps(self) -> float:
        """The smaller of what the vehicle can fly and what the command may ask [rad/s]."""
        return min(self.max_turn_rate_radps, self.turn_rate_limit_radps)

    @property
    def plan_turn_rate_radps(self) -> float:
        return self.plan_turn_fraction * self.turn_rate_cap_radps

    @property
    def turn_radius_m(self) -> float:
        """Radius of a planned turn in the air mass, brakes off [m]."""
        return self.airspeed_mps / self.plan_turn_rate_radps
