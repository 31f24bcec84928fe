"""Validation of trim, linearisation and flight modes against the seed documents.

Reference figures come from ``<repo>/../shared/reference/seed_tables.yaml``:

* GPDAS (seed 000): Table 3 trim velocities along the glide path, and the mode trends
  with altitude and with suspension-line length stated in its text;
* CIMSA P1 (seed 001): the sea-level flight-test glide and the trend under symmetric
  deflection of the steering lines (15-80 % of the stroke).

Where the model and a seed disagree the test is an ``xfail(strict=True)`` that states
both, so the disagreement stays visible and a model change that removes it fails the
run until the test is promoted.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from airdrop_sim.analysis.linearise import linearise
from airdrop_sim.analysis.modes import flight_modes, mode_by_name
from airdrop_sim.analysis.trim import trim_glide
from airdrop_sim.model.presets import load_params
from airdrop_sim.model.simulate import Plant

REPO = Path(__file__).resolve().parents[3]
SEED_TABLES = REPO.parent / 'shared' / 'reference' / 'seed_tables.yaml'

TABLE3_RATIO_TOL = 0.005            # u(h)/u(0), w(h)/w(0) against Table 3's
TABLE3_SEA_LEVEL_TOL = 0.01         # u(0), w(0): the preset is calibrated to these
GLIDE_RATIO_SPREAD_TOL = 0.01       # (max - min) / mean over 0-9000 m
PITCH_SPREAD_TOL_DEG = 0.1          # canopy pitch along the glide
CIMSA_SPEED_TOL = 0.05
CIMSA_SLOPE_TOL_DEG = 1.0
CIMSA_BRAKED_SLOPE_TOL_DEG = 2.0    # braked glide slope against the unbraked one
ABOUT_TOL_PCT = 5.0                 # "about N %" in seed 000: N +/- 5 percentage points
COUPLING_TOL = 1e-9                 # relative to max |A|

ALTITUDES_DESCENDING_M = (9000.0, 7500.0, 5000.0, 2500.0, 0.0)   # Table 3's, top first
LINE_TO_SPAN = (0.6, 1.0, 1.5, 2.0, 2.5)                         # Table 4's ratios

# Seed 000 (abstract, section on Fig. 3; the `trends` in seed_tables.yaml), from the
# maximum altitude down to sea level, relative to the value at maximum altitude.
SEED_SHORT_PERIOD_PERIOD_RISE_PCT = 18.0     # "about 18 %"
SEED_SHORT_PERIOD_DAMPING_RISE_PCT = 30.0    # "about 30 %"
SEED_PHUGOID_PERIOD_FALL_PCT = 20.0          # "more than 20 %"
PHUGOID_DAMPING_SAME_PCT = 10.0              # "stays about the same": within 10 %


# --- fixtures -------------------------------------------------------------------------------


@pytest.fixture(scope='module')
def seed_tables() -> dict:
    if not SEED_TABLES.is_file():
        pytest.fail(f'seed reference file not found: {SEED_TABLES} (expected '
                    f'<repo>/../shared/reference/seed_tables.yaml; put a copy of shared/ '
                    f'beside the clone)', pytrace=False)
    with SEED_TABLES.open() as f:
        return yaml.safe_load(f)


@pytest.fixture(scope='module')
def gpdas_plant() -> Plant:
    return Plant.build(load_params('gpdas'))


@pytest.fixture(scope='module')
def gpdas_table3(seed_tables, gpdas_plant):
    """[(Table 3 row, model trim at that altitude)], sea level first."""
    rows = sorted(seed_tables['gpdas']['trim_along_glide_path'], key=lambda r: r['altitude_m'])
    return [(row, trim_glide(gpdas_plant, float(row['altitude_m']), 0.0)) for row in rows]


@pytest.fixture(scope='module')
def gpdas_glide(gpdas_plant):
    """Model trims every 500 m from sea level to 9000 m."""
    return [trim_glide(gpdas_plant, h, 0.0) for h in np.arange(0.0, 9000.0 + 1.0, 500.0)]


@pytest.fixture(scope='module')
def gpdas_modes_descending(gpdas_plant):
    """{altitude: modes by name} at Table 3's altitudes."""
    out = {}
    for h in ALTITUDES_DESCENDING_M:
        modes = flight_modes(linearise(gpdas_plant, trim_glide(gpdas_plant, h, 0.0)))
        out[h] = {m.name: m for m in modes}
    return out


def _with_line_ratio(params, ratio: float):
    canopy = dataclasses.replace(params.canopy, line_length_m=ratio * params.canopy.span_m)
    return dataclasses.replace(params, canopy=canopy)


@pytest.fixture(scope='module')
def gpdas_modes_by_line_ratio():
    """{line/span: modes by name} at sea level."""
    base = load_params('gpdas')
    out = {}
    for ratio in LINE_TO_SPAN:
        plant = Plant.build(_with_line_ratio(base, ratio))
        modes = flight_modes(linearise(plant, trim_glide(plant, 0.0, 0.0)))
        out[ratio] = {m.name: m for m in modes}
    return out


@pytest.fixture(scope='module')
def cimsa_plant() -> Plant:
    return Plant.build(load_params('cimsa_p1'))


def _glide_slope_deg(trim) -> float:
    return math.degrees(math.atan2(trim.descent_speed_mps, trim.horizontal_speed_mps))


def _change_pct(top: float, bottom: float) -> float:
    """Change from the maximum altitude (top) to sea level (bottom) [%] of the top value."""
    return 100.0 * (bottom - top) / top


# --- GPDAS along the glide path (seed 000 Table 3) ------------------------------------------


def test_gpdas_sea_level_trim_matches_table3(gpdas_table3):
    """Sea-level canopy-frame u, w within 1 % of Table 3 (15.49, 2.61 m/s).

    Not an independent check: c_lift_0, c_drag_0 and c_pitch_0 of the gpdas preset are
    calibrated to exactly this trim (tools/calibrate_glide.py).  It guards the
    calibration against drift in the model or the preset.
    """
    row, trim = gpdas_table3[0]
    assert row['altitude_m'] == 0
    assert trim.u_mps == pytest.approx(row['u_mps'], rel=TABLE3_SEA_LEVEL_TOL)
    assert trim.w_mps == pytest.approx(row['w_mps'], rel=TABLE3_SEA_LEVEL_TOL)


def test_gpdas_velocity_ratios_along_glide_match_table3(gpdas_table3):
    """u(h)/u(0) and w(h)/w(0) within 0.5 % of Table 3's at 2500, 5000, 7500, 9000 m.

    These follow from the atmosphere and the model, not from the calibration (which
    fixes only the sea-level point).
    """
    (row0, trim0), rest = gpdas_table3[0], gpdas_table3[1:]
    assert [r['altitude_m'] for r, _ in rest] == [2500, 5000, 7500, 9000]
    for row, trim in rest:
        for key in ('u_mps', 'w_mps'):
            seed = row[key] / row0[key]
            model = getattr(trim, key) / getattr(trim0, key)
            assert model == pytest.approx(seed, rel=TABLE3_RATIO_TOL), (row['altitude_m'], key)


def test_gpdas_glide_ratio_constant_along_glide(gpdas_glide):
    ratios = np.array([t.glide_ratio for t in gpdas_glide])
    assert (ratios.max() - ratios.min()) / ratios.mean() < GLIDE_RATIO_SPREAD_TOL


def test_gpdas_canopy_pitch_constant_along_glide(gpdas_glide):
    """Table 3 text: "the pitch angle remains constant for a fix rigging scheme"."""
    theta = np.array([t.theta_deg for t in gpdas_glide])
    assert theta.max() - theta.min() < PITCH_SPREAD_TOL_DEG


# --- CIMSA P1 (seed 001) --------------------------------------------------------------------


def test_cimsa_sea_level_glide_matches_flight_test(seed_tables, cimsa_plant):
    """Flight test corrected to sea level: 14.5 m/s horizontal, 5.6 m/s descent, 21.1 deg.

    Like gpdas, the preset's c_lift_0 / c_drag_0 are calibrated to these speeds.
    """
    ref = seed_tables['cimsa_p1']['flight_test_sea_level']
    trim = trim_glide(cimsa_plant, 0.0, 0.0)
    assert trim.horizontal_speed_mps == pytest.approx(ref['horizontal_speed_mps'],
                                                      rel=CIMSA_SPEED_TOL)
    assert trim.descent_speed_mps == pytest.approx(ref['descent_speed_mps'], rel=CIMSA_SPEED_TOL)
    assert _glide_slope_deg(trim) == pytest.approx(ref['glide_slope_deg'], abs=CIMSA_SLOPE_TOL_DEG)


def test_cimsa_symmetric_brake_lowers_speeds_keeps_glide_slope(seed_tables, cimsa_plant):
    """Seed 001 Fig. 6: symmetric deflection of 15, 30, 60 and 80 % of the stroke lowers
    horizontal and descent speed (monotonically here) while the glide slope changes
    only slightly: every braked slope within 2 deg of the unbraked one."""
    fractions = seed_tables['cimsa_p1']['symmetric_deflection_tested_fraction_of_stroke']
    assert fractions == [0.15, 0.30, 0.60, 0.80]
    trims = [trim_glide(cimsa_plant, 0.0, b) for b in [0.0] + fractions]
    horizontal = [t.horizontal_speed_mps for t in trims]
    descent = [t.descent_speed_mps for t in trims]
    assert all(b < a for a, b in zip(horizontal, horizontal[1:])), horizontal
    assert all(b < a for a, b in zip(descent, descent[1:])), descent
    slope0 = _glide_slope_deg(trims[0])
    for brake, trim in zip(fractions, trims[1:]):
        assert abs(_glide_slope_deg(trim) - slope0) < CIMSA_BRAKED_SLOPE_TOL_DEG, brake


# --- GPDAS modes along the glide (seed 000, Fig. 3) -----------------------------------------


def _series(modes_by_key, name, attr):
    return [getattr(modes_by_key[k][name], attr) for k in modes_by_key]


def _strictly_increasing(values) -> bool:
    return all(b > a for a, b in zip(values, values[1:]))


def _strictly_decreasing(values) -> bool:
    return all(b < a for a, b in zip(values, values[1:]))


def test_gpdas_mode_trends_descending(gpdas_modes_descending, record_property):
    """Descending 9000 -> 7500 -> 5000 -> 2500 -> 0 m: short-period period and damping
    rise and the phugoid period falls, at every step."""
    sp_period = _series(gpdas_modes_descending, 'short_period', 'period_s')
    sp_damping = _series(gpdas_modes_descending, 'short_period', 'damping')
    ph_period = _series(gpdas_modes_descending, 'phugoid', 'period_s')
    ph_damping = _series(gpdas_modes_descending, 'phugoid', 'damping')
    changes = {
        'short_period_period_change_pct': _change_pct(sp_period[0], sp_period[-1]),
        'short_period_damping_change_pct': _change_pct(sp_damping[0], sp_damping[-1]),
        'phugoid_period_change_pct': _change_pct(ph_period[0], ph_period[-1]),
        'phugoid_damping_change_pct': _change_pct(ph_damping[0], ph_damping[-1]),
    }
    for key, value in changes.items():
        record_property(key, round(value, 2))
        print(f'GPDAS 9000 m -> sea level: {key} = {value:+.1f}')
    assert _strictly_increasing(sp_period), sp_period
    assert _strictly_increasing(sp_damping), sp_damping
    assert _strictly_decreasing(ph_period), ph_period


def test_gpdas_mode_trend_magnitudes_that_hold(gpdas_modes_descending, seed_tables):
    """The seed's magnitudes the model reproduces: short-period damping up "about 30 %"
    (+/- 5 points), phugoid period down "more than 20 %", phugoid damping "about the same"
    (within 10 %).  The short-period period's "about 18 %" does not hold (see the xfail)."""
    trends = ' '.join(seed_tables['gpdas']['trends'])
    assert 'about 30%' in trends and 'more than 20%' in trends      # the claims tested here
    m_top = gpdas_modes_descending[ALTITUDES_DESCENDING_M[0]]
    m_sea = gpdas_modes_descending[0.0]
    sp_damping = _change_pct(m_top['short_period'].damping, m_sea['short_period'].damping)
    ph_period = _change_pct(m_top['phugoid'].period_s, m_sea['phugoid'].period_s)
    ph_damping = _change_pct(m_top['phugoid'].damping, m_sea['phugoid'].damping)
    assert abs(sp_damping - SEED_SHORT_PERIOD_DAMPING_RISE_PCT) < ABOUT_TOL_PCT, sp_damping
    assert -ph_period > SEED_PHUGOID_PERIOD_FALL_PCT, ph_period
    assert abs(ph_damping) < PHUGOID_DAMPING_SAME_PCT, ph_damping


@pytest.mark.xfail(strict=True, reason=(
    'seed 000: the short-period period rises about 18 % from 9000 m to sea level; the '
    'model gives about +26 % (1.58 s -> 1.98 s), outside 18 +/- 5 points'))
def test_gpdas_short_period_period_rise_about_18_percent(gpdas_modes_descending):
    top = gpdas_modes_descending[ALTITUDES_DESCENDING_M[0]]['short_period'].period_s
    sea = gpdas_modes_descending[0.0]['short_period'].period_s
    rise = _change_pct(top, sea)
    assert abs(rise - SEED_SHORT_PERIOD_PERIOD_RISE_PCT) < ABOUT_TOL_PCT, rise


# --- GPDAS modes against line length (seed 000, Table 4 / Figs. 5-6) ------------------------


def test_gpdas_longer_lines_lengthen_short_period_and_phugoid(gpdas_modes_by_line_ratio):
    """Seed 000: "the higher the line length is, the higher the period of all modes"."""
    sp = _series(gpdas_modes_by_line_ratio, 'short_period', 'period_s')
    ph = _series(gpdas_modes_by_line_ratio, 'phugoid', 'period_s')
    assert _strictly_increasing(sp), sp
    assert _strictly_increasing(ph), ph


MODEL_MODE_NAMES = {'payload_pitch', 'short_period', 'phugoid', 'heading', 'payload_yaw',
                    'payload_roll', 'roll_spiral', 'dutch_roll_fast', 'dutch_roll_slow'}


def test_gpdas_roll_spiral_vs_line_length_model_behaviour(gpdas_modes_by_line_ratio):
    """What the model does now (documentation, not the seed): at every line/span from 0.6
    to 2.5 the lateral channel has one slow oscillatory roll_spiral pair (the dutch roll
    is overdamped into two real roots) and its damping falls as the lines lengthen.  The
    lateral aerodynamic derivatives do not depend on anhedral, so roll and spiral never
    split; the seed's split is the xfail below."""
    for ratio, modes in gpdas_modes_by_line_ratio.items():
        assert set(modes) == MODEL_MODE_NAMES, (ratio, sorted(modes))
        assert modes['roll_spiral'].oscillatory, ratio
    damping = _series(gpdas_modes_by_line_ratio, 'roll_spiral', 'damping')
    assert _strictly_decreasing(damping), damping


@pytest.mark.xfail(strict=True, reason=(
    'seed 000: roll and spiral are one oscillatory pair at large anhedral and split into '
    'two real roots by line/span 2; the model keeps one roll_spiral pair at every line '
    'length because its lateral derivatives are not anhedral-dependent'))
def test_gpdas_roll_spiral_splits_by_line_span_2(gpdas_modes_by_line_ratio):
    assert 'roll_spiral' in gpdas_modes_by_line_ratio[0.6]
    for ratio in (2.0, 2.5):
        modes = gpdas_modes_by_line_ratio[ratio]
        assert 'roll_spiral' not in modes, ratio
        assert not modes['roll'].oscillatory and not modes['spiral'].oscillatory


# --- channel decoupling ---------------------------------------------------------------------


@pytest.mark.parametrize('preset, altitude_m, brake', [
    ('gpdas', 0.0, 0.0), ('gpdas', 9000.0, 0.0), ('gpdas', 0.0, 0.5),
    ('cimsa_p1', 0.0, 0.0), ('cimsa_p1', 0.0, 0.8)])
def test_channels_decouple_at_symmetric_trim(preset, altitude_m, brake):
    plant = Plant.build(load_params(preset))
    lin = linearise(plant, trim_glide(plant, altitude_m, brake))
    assert lin.coupling < COUPLING_TOL * np.max(np.abs(lin.a))
