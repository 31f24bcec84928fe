"""Tests for airdrop_sim.model.apparent_mass: published numbers, model cross-checks, validation."""
from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from airdrop_sim.model.apparent_mass import (
    ApparentMassPerDensity,
    arc_geometry,
    barrows,
    lissaman_brown,
)

SEED_TABLES = Path(__file__).resolve().parents[4] / 'shared' / 'reference' / 'seed_tables.yaml'

SLUG_PER_FT3_IN_KGPM3 = 14.593902937 / 0.3048 ** 3     # 1 slug/ft^3 = 515.38 kg/m^3
SEA_LEVEL_DENSITY_KGPM3 = 1.225

# Canopies used below: (span, chord, thickness) [m].
GPDAS = (16.5, 5.5, 0.15 * 5.5)                 # seed 000 Table 2; thickness assumed 0.15 c
SNOWFLAKE = (1.35, 0.75, 0.075)                 # notes-physics section 2(b)
SLEGERS_M = (6.0 * 0.3048, 2.5 * 0.3048, 0.33 * 0.3048)
CANOPIES = [GPDAS, SNOWFLAKE, SLEGERS_M]
MODELS = [lissaman_brown, barrows]


def isa_troposphere_density_kgpm3(altitude_m: float) -> float:
    """ISA troposphere density [kg/m^3]; geometric ~ geopotential altitude here (error < 1e-4)."""
    temperature_k = 288.15 - 0.0065 * altitude_m
    exponent = 9.80665 / (0.0065 * 287.05287) - 1.0
    return SEA_LEVEL_DENSITY_KGPM3 * (temperature_k / 288.15) ** exponent


@pytest.fixture(scope='module')
def seed_tables() -> dict:
    with SEED_TABLES.open() as f:
        return yaml.safe_load(f)


# --- (1) Lissaman-Brown against Slegers & Costello 2003, Table 2 -------------------------------


def test_isa_density_at_5000_ft():
    """The notes' 1.0555 kg/m^3 for ISA 5000 ft (1524 m)."""
    assert isa_troposphere_density_kgpm3(5000 * 0.3048) == pytest.approx(1.0555, abs=1e-4)


def test_lissaman_brown_reproduces_slegers_costello_table2():
    """Slegers & Costello 2003 Table 2 (slug, slug ft^2) from the L-B formulas.

    Inputs are theirs: t = 0.33 ft, c = 2.5 ft, b = 6.0 ft, a* = 0.17, at ISA 5000 ft.
    The table is reproduced only with AR/(1+AR) = 0.75, i.e. AR = 3, although their
    Table 1 lists AR = 2.4 and b/c = 2.4; with 2.4 the AR-dependent terms come out 6 %
    low (checked below). Their A = 0.0001 slug is a misprint: the formula gives
    0.00096, consistent with their own k_A = 0.913. Their B = 0.0002 has no arc term:
    it matches the flat-wing coefficient k_B = 0.339 (0.00015 slug), while the full
    L-B B with a* = 0.17 is 0.0029 slug; so B is not compared with the table.
    """
    rho_slugft3 = isa_troposphere_density_kgpm3(5000 * 0.3048) / SLUG_PER_FT3_IN_KGPM3
    t_ft, c_ft, b_ft = 0.33, 2.5, 6.0
    a_ft = 0.17 * b_ft
    am = lissaman_brown(b_ft, c_ft, t_ft, a_ft, aspect_ratio=3.0)   # ft in -> ft^3, ft^5 out
    big_a, _, big_c = (x * rho_slugft3 for x in am.translational_m3)
    i_a, i_b, i_c = (x * rho_slugft3 for x in am.rotational_m5)

    assert big_c == pytest.approx(0.0466, rel=5e-3)
    assert i_a == pytest.approx(0.1141, rel=5e-3)
    assert i_b == pytest.approx(0.0111, rel=5e-3)
    assert i_c == pytest.approx(0.0033, abs=0.5e-4)          # printed to 2 figures
    assert big_a == pytest.approx(0.0010, abs=0.5e-4)        # the table's 0.0001 is a misprint

    # Their nondimensional factors (density-free): A = k_A pi t^2 b/4, C = k_C pi c^2 b/4,
    # I_A = k*_A pi c^2 b^3/48, I_B = k*_B 4 c^4 b/(48 pi), I_C = k*_C pi t^2 b^3/48.
    a_m3, _, c_m3 = am.translational_m3
    ia_m5, ib_m5, ic_m5 = am.rotational_m5
    assert a_m3 / (math.pi * t_ft ** 2 * b_ft / 4) == pytest.approx(0.913, rel=3e-3)
    assert c_m3 / (math.pi * c_ft ** 2 * b_ft / 4) == pytest.approx(0.771, rel=3e-3)
    assert ia_m5 / (math.pi * c_ft ** 2 * b_ft ** 3 / 48) == pytest.approx(0.630, rel=3e-3)
    assert ib_m5 / (4 * c_ft ** 4 * b_ft / (48 * math.pi)) == pytest.approx(0.872, rel=3e-3)
    assert ic_m5 / (math.pi * t_ft ** 2 * b_ft ** 3 / 48) == pytest.approx(1.044, rel=3e-3)
    flat_b_m3 = lissaman_brown(b_ft, c_ft, t_ft, 0.0).translational_m3[1]
    assert flat_b_m3 / (math.pi * t_ft ** 2 * c_ft / 4) == pytest.approx(0.339, rel=3e-3)

    # With their stated AR = 2.4 (= b/c, the default) the AR terms miss the table by ~6 %.
    am_24 = lissaman_brown(b_ft, c_ft, t_ft, a_ft)
    assert am_24.translational_m3[2] * rho_slugft3 < 0.95 * 0.0466
    assert am_24.rotational_m5[0] * rho_slugft3 < 0.95 * 0.1141


# --- (2) Flat wing: the two models agree where they share a flat-wing basis ----------------------


@pytest.mark.parametrize('canopy', CANOPIES)
@pytest.mark.parametrize('arc_over_span', [0.0, 1e-6])
def test_flat_wing_models_agree_where_they_should(canopy, arc_over_span):
    """As the arc flattens, Barrows' arc corrections vanish and L-B's arc factors -> 1.

    Both then reduce to the same flat-wing estimates for
    C (flat plate normal to z: pi/4 c^2 b times AR/(1+AR)),
    I_A (flat plate rolling: 0.055 AR/(1+AR) c^2 b^3) and
    I_B (flat plate pitching: 0.0308 AR/(1+AR) c^4 b), which agree to rounding;
    A (k_A pi/4 t^2 b: 0.848 vs 0.85) and I_C (0.0555 vs 0.055 t^2 b^3) differ by < 1 %.
    B does NOT agree: L-B use k_B = 0.339 for the spanwise (edgewise) term, Barrows
    k_B = 1.0, so L-B's flat B is 0.267 / (pi/4) = 0.340 of Barrows'.
    """
    b, c, t = canopy
    lb = lissaman_brown(b, c, t, arc_over_span * b)
    ba = barrows(b, c, t, arc_over_span * b)
    (lb_a, lb_b, lb_c), (lb_ia, lb_ib, lb_ic) = lb.translational_m3, lb.rotational_m5
    (ba_a, ba_b, ba_c), (ba_ia, ba_ib, ba_ic) = ba.translational_m3, ba.rotational_m5
    assert lb_c == pytest.approx(ba_c, rel=1e-3)
    assert lb_ia == pytest.approx(ba_ia, rel=1e-5)
    assert lb_ib == pytest.approx(ba_ib, rel=1e-5)
    assert lb_a == pytest.approx(ba_a, rel=5e-3)
    assert lb_ic == pytest.approx(ba_ic, rel=1.1e-2)
    assert lb_b / ba_b == pytest.approx(0.267 / (math.pi / 4), rel=1e-4)


@pytest.mark.parametrize('canopy', CANOPIES)
def test_flat_wing_barrows_centres_collapse_to_the_arc(canopy):
    """Barrows' pitch and roll centres move onto the canopy (depth -> 0) as the arc flattens.

    For a shallow arc the pitch centre (arc centroid) sits a/3 below the top, like a
    parabola's; the roll centre depth r (1 - alpha) + alpha a/3 also falls like a.
    """
    b, c, t = canopy
    assert barrows(b, c, t, 0.0).pitch_center_below_arc_top_m == 0.0
    assert barrows(b, c, t, 0.0).roll_center_below_arc_top_m == 0.0
    previous_rc = math.inf
    for exponent in range(2, 9):
        a = b * 10.0 ** -exponent
        am = barrows(b, c, t, a)
        assert am.pitch_center_below_arc_top_m == pytest.approx(a / 3, rel=1e-3)
        assert am.pitch_center_below_arc_top_m <= am.roll_center_below_arc_top_m < previous_rc
        previous_rc = am.roll_center_below_arc_top_m
    assert previous_rc < 1e-4 * b


@pytest.mark.parametrize('canopy', CANOPIES)
@pytest.mark.parametrize('arc_over_span', [0.05, 0.1624, 0.3, 0.45])
def test_barrows_roll_inertia_referred_to_pitch_centre_is_flat_value(canopy, arc_over_span):
    """I11 (about the roll centre) + m22 * (roll-to-pitch-centre distance)^2 = I_f11, for any arc.

    That is an exact identity of Barrows' Eqs. 50-54, so it checks m22, I11 and the
    roll-centre location together; I_f11 is also L-B's I_A, which has no arc term.
    Also checks the roll centre lies between the pitch centre and the arc centre.
    """
    b, c, t = canopy
    a = arc_over_span * b
    ba = barrows(b, c, t, a)
    lever_m = ba.roll_center_below_arc_top_m - ba.pitch_center_below_arc_top_m
    referred = ba.rotational_m5[0] + ba.translational_m3[1] * lever_m ** 2
    assert referred == pytest.approx(lissaman_brown(b, c, t, a).rotational_m5[0], rel=1e-9)
    radius_m = ((b / 2) ** 2 + a ** 2) / (2 * a)
    assert 0.0 < ba.pitch_center_below_arc_top_m < ba.roll_center_below_arc_top_m < radius_m


def test_both_models_place_the_pitch_centre_at_the_arc_centroid():
    """The (span, arc height) arc of the models and the (span, line radius) arc agree."""
    b, c, t = GPDAS
    arc = arc_geometry(b, 0.85 * b)
    centroid_below_top = arc.line_radius_m - arc.centroid_from_center_m
    for model in MODELS:
        am = model(b, c, t, arc.arc_height_m)
        assert isinstance(am, ApparentMassPerDensity)
        assert am.model == model.__name__
        assert am.pitch_center_below_arc_top_m == pytest.approx(centroid_below_top, rel=1e-12)
    lb = lissaman_brown(b, c, t, arc.arc_height_m)
    assert lb.roll_center_below_arc_top_m == lb.pitch_center_below_arc_top_m


# --- (3) Snowflake identified values (notes section 2(b)) ----------------------------------------

SNOWFLAKE_TRANSLATIONAL_KG = (0.012, 0.032, 0.42)
SNOWFLAKE_ROTATIONAL_KGM2 = (0.054, 0.14, 0.0024)
# Snowflake's arc height is not published: sweep the band of typical canopies
# (GPDAS a/b = 0.16, Slegers & Costello 0.17).
SNOWFLAKE_ARC_OVER_SPAN = [0.10, 0.15, 0.20, 0.25]


def _snowflake_ratios(model, arc_over_span):
    """(formula / identified) for (A, B, C) and (I_A, I_B, I_C), sea level."""
    b, c, t = SNOWFLAKE
    am = model(b, c, t, arc_over_span * b)
    i_a = am.rotational_m5[0]
    if model is barrows:
        # Barrows' I11 is about the roll centre, the identified model's about one
        # point: refer it to the pitch centre (see the identity test above).
        lever_m = am.roll_center_below_arc_top_m - am.pitch_center_below_arc_top_m
        i_a += am.translational_m3[1] * lever_m ** 2
    rho = SEA_LEVEL_DENSITY_KGPM3
    translational = [rho * x / y for x, y in zip(am.translational_m3, SNOWFLAKE_TRANSLATIONAL_KG)]
    rotational = [rho * x / y for x, y in
                  zip((i_a,) + am.rotational_m5[1:], SNOWFLAKE_ROTATIONAL_KGM2)]
    return translational, rotational


@pytest.mark.parametrize('model', MODELS)
@pytest.mark.parametrize('arc_over_span', SNOWFLAKE_ARC_OVER_SPAN)
def test_snowflake_identified_apparent_mass(model, arc_over_span):
    """How close the formulas come to Snowflake's identified (not measured) values.

    b = 1.35, c = 0.75, t = 0.075 m, sea level. Identified terms absorb every other
    modelling error of the 6-DoF fit and the arc is unknown, so only coarse claims
    are honest. Found (this sweep): C 12-19 % high and I_A 11 % high (L-B, and
    Barrows referred to the pitch centre): asserted within 30 %. A is ~0.55x and
    I_C 0.4-0.6x: asserted within a factor 3. B swings 0.3x-3.7x with the assumed
    arc: asserted within a factor 10. I_B: see the next test.
    """
    (r_a, r_b, r_c), (r_ia, _, r_ic) = _snowflake_ratios(model, arc_over_span)
    assert abs(r_c - 1.0) < 0.30
    assert abs(r_ia - 1.0) < 0.30
    assert 1 / 3 < r_a < 3 and 1 / 3 < r_ic < 3
    assert 0.1 < r_b < 10


@pytest.mark.parametrize('model', MODELS)
@pytest.mark.parametrize('arc_over_span', SNOWFLAKE_ARC_OVER_SPAN)
def test_snowflake_pitch_inertia_is_an_order_of_magnitude_below_identified(model, arc_over_span):
    """Known discrepancy, pinned so a change is noticed: the formulas give I_B = 0.0104 kg m^2
    against an identified 0.14, 13-14x lower, for every arc (both models share the flat-plate
    0.0308 AR/(1+AR) c^4 b and L-B's arc term is < 0.1 % here). Not explained by the
    reference-point offset of the identified model (A * 1.11^2 = 0.015 kg m^2 at most).
    """
    _, (_, r_ib, _) = _snowflake_ratios(model, arc_over_span)
    assert 0.05 < r_ib < 0.1


# --- (4) Argument validation names the field -----------------------------------------------------

GOOD = dict(span_m=16.5, chord_m=5.5, thickness_m=0.825, arc_height_m=2.68)
BAD_VALUES = [0.0, -1.0, math.nan, math.inf, -math.inf, 'wide', None]


@pytest.mark.parametrize('model', MODELS)
@pytest.mark.parametrize('field', ['span_m', 'chord_m', 'thickness_m'])
@pytest.mark.parametrize('bad', BAD_VALUES)
def test_model_rejects_non_positive_or_non_finite(model, field, bad):
    with pytest.raises(ValueError, match=field):
        model(**{**GOOD, field: bad})


@pytest.mark.parametrize('model', MODELS)
@pytest.mark.parametrize('bad', [-0.1, math.nan, math.inf, 'high', None, 8.25, 9.0])
def test_model_rejects_bad_arc_height(model, bad):
    """Arc height must be finite, >= 0 (0 is the flat wing) and < span/2 (8.25 m here)."""
    with pytest.raises(ValueError, match='arc_height_m'):
        model(**{**GOOD, 'arc_height_m': bad})


@pytest.mark.parametrize('model', MODELS)
@pytest.mark.parametrize('thickness_m', [5.5, 6.0])
def test_model_rejects_thickness_not_below_chord(model, thickness_m):
    with pytest.raises(ValueError, match='thickness_m'):
        model(**{**GOOD, 'thickness_m': thickness_m})


@pytest.mark.parametrize('bad', [0.0, -3.0, math.nan, math.inf])
def test_lissaman_brown_rejects_bad_aspect_ratio(bad):
    with pytest.raises(ValueError, match='aspect_ratio'):
        lissaman_brown(**GOOD, aspect_ratio=bad)


@pytest.mark.parametrize('field', ['span_m', 'line_radius_m'])
@pytest.mark.parametrize('bad', BAD_VALUES)
def test_arc_geometry_rejects_non_positive_or_non_finite(field, bad):
    args = {'span_m': 16.5, 'line_radius_m': 14.0, field: bad}
    with pytest.raises(ValueError, match=field):
        arc_geometry(**args)


def test_arc_geometry_rejects_radius_below_half_span():
    with pytest.raises(ValueError, match='line_radius_m'):
        arc_geometry(16.5, 8.2)
    assert math.degrees(arc_geometry(16.5, 8.25).half_angle_rad) == pytest.approx(90.0)


# --- (5) arc_geometry against seed 000 Table 4 ---------------------------------------------------


def test_arc_geometry_matches_table4_anhedral(seed_tables):
    """Anhedral Theta/2 with b = 2 R sin(Theta), against gpdas.anhedral_vs_line_length.

    Tolerance 0.01 deg: the table looks truncated, not rounded (R/b = 2.5 gives
    5.7685 deg, printed 5.76). The R/b = 0.6 row (32.70 deg) does not fit this
    geometry, which gives 28.22 deg; 32.70 deg would need R/b = 0.55 (32.69 deg),
    so that row's ratio is probably misprinted or uses another definition. It is
    not asserted.
    """
    rows = seed_tables['gpdas']['anhedral_vs_line_length']
    checked = 0
    for row in rows:
        if row['line_radius_to_span'] == 0.6:
            continue
        arc = arc_geometry(1.0, row['line_radius_to_span'])
        assert math.degrees(arc.anhedral_rad) == pytest.approx(row['anhedral_deg'], abs=0.01)
        checked += 1
    assert checked == 4


@pytest.mark.parametrize('radius_over_span', [0.5, 0.85, 1.0, 2.5, 1e6])
def test_arc_geometry_is_self_consistent(radius_over_span):
    b = 16.5
    arc = arc_geometry(b, radius_over_span * b)
    r, theta = arc.line_radius_m, arc.half_angle_rad
    assert 2 * r * math.sin(theta) == pytest.approx(b, rel=1e-12)
    # h = R (1 - cos Theta) = (b/2) tan(Theta/2); the second form has no cancellation at large R.
    assert arc.arc_height_m == pytest.approx(b / 2 * math.tan(theta / 2), rel=1e-9)
    assert math.tan(arc.anhedral_rad) == pytest.approx(arc.arc_height_m / (b / 2), rel=1e-9)
    assert arc.arc_length_m >= b
    assert r - arc.arc_height_m <= arc.centroid_from_center_m <= r
