"""The planner's pieces against hand calculations: wind triangle, glide, flare, energy."""
from __future__ import annotations

import math

import numpy as np
import pytest

from airdrop_gnc.guidance import Mission
from airdrop_gnc.guidance import planner as pl
from airdrop_gnc.guidance.params import GuidanceParams
from airdrop_sim.params_io import ParameterError, from_mapping, to_mapping

GPDAS = GuidanceParams(airspeed_mps=15.7, sink_rate_mps=3.74, max_turn_rate_radps=0.12,
                       turn_rate_limit_radps=0.12)


def test_params_round_trip_and_validation():
    assert from_mapping(GuidanceParams, to_mapping(GPDAS)) == GPDAS
    with pytest.raises(ParameterError, match='final_brake_sym_nominal'):
        GuidanceParams(brake_sym_max=0.1, final_brake_sym_nominal=0.2)
    with pytest.raises(ParameterError, match='sink_rate_mps'):
        from_mapping(GuidanceParams, {'sink_rate_mps': -1.0})
    with pytest.raises(ParameterError, match='unknown key'):
        from_mapping(GuidanceParams, {'sink_rate': 3.0})
    assert GPDAS.glide_ratio == pytest.approx(15.7 / 3.74)
    assert GPDAS.turn_radius_m == pytest.approx(15.7 / (0.8 * 0.12))


def test_brake_model():
    p = GPDAS
    assert p.airspeed_at(1.0) == pytest.approx(15.7 * 0.7)        # -30 % at full brake
    assert p.sink_at(1.0) == pytest.approx(3.74 * 1.1)
    assert p.airspeed_at(0.0) == p.airspeed_mps


@pytest.mark.parametrize('course_deg', [0, 37, 90, 200, 315])
@pytest.mark.parametrize('wind', [(0.0, 0.0), (5.0, 0.0), (-3.0, 4.0)])
def test_wind_triangle_puts_the_track_on_course(course_deg, wind):
    course = math.radians(course_deg)
    psi = pl.heading_for_course(course, 15.7, wind)
    ground = np.array([15.7 * math.cos(psi) + wind[0], 15.7 * math.sin(psi) + wind[1]])
    assert math.atan2(ground[1], ground[0]) == pytest.approx(math.remainder(course, 2 * math.pi))
    assert np.hypot(*ground) == pytest.approx(pl.ground_speed_along(15.7, wind, course))


def test_into_wind_and_headwind_ground_speed():
    wind = (0.0, -5.0)                                  # air moving west: wind from the east
    assert pl.into_wind_heading(wind) == pytest.approx(math.pi / 2)
    assert pl.ground_speed_along(15.7, wind, math.pi / 2) == pytest.approx(10.7)
    assert pl.ground_speed_along(15.7, wind, -math.pi / 2) == pytest.approx(20.7)


def test_loiter_radius_is_widened_for_the_turn_rate():
    m = Mission(loiter_radius_m=150.0)
    calm = pl.loiter_radius_m(m, GPDAS, 0.0)
    assert calm == pytest.approx(15.7 / (0.7 * 0.12))   # 187 m > 150 m asked
    assert pl.loiter_radius_m(m, GPDAS, 5.0) == pytest.approx(20.7 ** 2 / (15.7 * 0.7 * 0.12))
    assert pl.loiter_radius_m(Mission(loiter_radius_m=900.0), GPDAS, 5.0) == 900.0


def test_flare_distance_still_air():
    # full brake at once, no lag: 8 m at 4.114 m/s sink, 10.99 m/s forward
    p = GuidanceParams(flare_ramp_s=0.0, brake_lag_s=0.0)
    d = pl.flare_distance_m(8.0, 1.0, p, (0.0, 0.0), 0.0)
    assert d == pytest.approx(8.0 / (3.74 * 1.1) * 15.7 * 0.7, rel=1e-6)
    # into a 5 m/s wind the flare covers less ground
    assert pl.flare_distance_m(8.0, 0.2, GPDAS, (-5.0, 0.0), 0.0) < \
        pl.flare_distance_m(8.0, 0.2, GPDAS, (0.0, 0.0), 0.0)


def test_height_needed_straight_in_still_air():
    """Vehicle 2 km out on the extended final line, heading along it: the shortest path is
    straight, so the need is distance / glide on each part."""
    m = Mission(target_ne_m=(0.0, 0.0), final_approach_length_m=300.0, flare_height_m=8.0)
    ap = pl.make_approach(m, GPDAS, heading_rad=0.0, wind_ne_mps=(0.0, 0.0))
    start_n = -(2000.0 + ap.flare_distance_m)
    h, t = pl.height_needed_m((start_n, 0.0, 0.0), ap, 300.0, (0.0, 0.0), GPDAS)
    pre = (2000.0 - 300.0) / GPDAS.glide_ratio
    final = 300.0 * GPDAS.sink_at(0.2) / GPDAS.airspeed_at(0.2)
    assert t == pytest.approx(1700.0 / 15.7, rel=1e-3)
    assert h == pytest.approx(8.0 + pre + final + GPDAS.arrival_height_margin_m, rel=1e-3)


def test_height_needed_accounts_for_the_wind_along_the_path():
    """Upwind of the target the run to a downwind entry is fast (tailwind), then slow."""
    m = Mission(final_approach_length_m=300.0)
    wind = (-5.0, 0.0)                                  # blowing south: final heads north
    ap = pl.make_approach(m, GPDAS, pl.into_wind_heading(wind), wind)
    assert ap.heading_rad == pytest.approx(0.0)
    assert ap.ground_speed_final_mps == pytest.approx(GPDAS.airspeed_at(0.2) - 5.0)
    h_calm, _ = pl.height_needed_m((2000.0, 0.0, math.pi), ap, 300.0, (0.0, 0.0), GPDAS)
    h_wind, _ = pl.height_needed_m((2000.0, 0.0, math.pi), ap, 300.0, wind, GPDAS)
    assert h_wind < h_calm          # 2.3 km of tailwind outweigh a headwind final of 300 m


def test_earliest_entry_time_is_a_fixed_point():
    m = Mission(final_approach_length_m=300.0)
    wind = (5.0, 0.0)
    ap = pl.make_approach(m, GPDAS, pl.into_wind_heading(wind), wind)
    for pose in [(900.0, 50.0, math.pi), (600.0, 0.0, math.pi), (-400.0, 300.0, 1.0)]:
        t = pl.earliest_entry_time_s(pose, ap, 300.0, wind, GPDAS)
        d = pl.entry_paths(pose, ap, 300.0, t, wind, GPDAS)[0].length_m
        assert GPDAS.airspeed_mps * t >= d - 1e-6
        t_before = max(0.0, t - 1.0)
        d_before = pl.entry_paths(pose, ap, 300.0, t_before, wind, GPDAS)[0].length_m
        assert GPDAS.airspeed_mps * t_before < d_before or t == 0.0


def test_final_glide_brake_inverts_the_glide():
    wind = (-5.0, 0.0)
    _, g_max = pl.final_glide_brake(1.0, 0.0, wind, GPDAS)
    g0 = (15.7 - 5.0) / 3.74
    for want in np.linspace(g_max, g0, 5):
        b, _ = pl.final_glide_brake(want, 0.0, wind, GPDAS)
        assert 0.0 <= b <= GPDAS.brake_sym_max
        got = (GPDAS.airspeed_at(b) - 5.0) / GPDAS.sink_at(b)
        assert got == pytest.approx(want, rel=1e-6)
    assert pl.final_glide_brake(10.0, 0.0, wind, GPDAS)[0] == 0.0          # low: brakes off
    assert pl.final_glide_brake(0.1, 0.0, wind, GPDAS)[0] == GPDAS.brake_sym_max


def test_entry_cleared_from_the_loiter_circle():
    m = Mission(loiter_radius_m=200.0, final_approach_length_m=300.0)
    ap = pl.make_approach(m, GPDAS, 0.0, (0.0, 0.0), loiter_radius=200.0)
    entry = ap.entry_ne_m(ap.nominal_length_m)
    assert abs(math.hypot(*entry) - 200.0) >= 2.0 * GPDAS.turn_radius_m - 1.0
    assert ap.mission_length_m == 300.0 and ap.nominal_length_m >= 300.0
