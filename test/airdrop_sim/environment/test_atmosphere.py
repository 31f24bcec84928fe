"""ISA (US Standard Atmosphere 1976) against published table values."""
import math

import pytest

from airdrop_sim.environment import (
    AtmosphereRangeError, isa, isa_density_kgpm3, pressure_altitude_m)

R0_M = 6_356_766.0
# Geometric altitude of the tropopause (11 km geopotential): 11 019.07 m.
Z_TROPOPAUSE_M = R0_M * 11_000.0 / (R0_M - 11_000.0)

# US Standard Atmosphere 1976 table, GEOMETRIC altitude [m]:
# (altitude, temperature [K], pressure [Pa], density [kg/m^3]), printed to
# five significant figures. Note 0.36480 kg/m^3 is the 11 000 m *geometric*
# value; at 11 km geopotential the density is 0.36392 (checked below).
TABLE_GEOMETRIC = [
    (-500.0, 291.400, 107_478.0, 1.2849),
    (0.0, 288.150, 101_325.0, 1.2250),
    (1000.0, 281.651, 89_876.0, 1.1117),
    (5000.0, 255.676, 54_048.0, 0.73643),
    (10_000.0, 223.252, 26_500.0, 0.41351),
    (11_000.0, 216.774, 22_700.0, 0.36480),
    (15_000.0, 216.650, 12_111.0, 0.19476),
    (20_000.0, 216.650, 5_529.3, 0.088910),
]
# Five printed figures, and the table's slightly different gas constant
# (R* / M0 = 287.0531 vs 287.05287): relative tolerance 1e-4 (largest seen
# 6.7e-5, the 15 km pressure).
REL_TOL = 1e-4


@pytest.mark.parametrize('z_m, t_k, p_pa, rho', TABLE_GEOMETRIC)
def test_isa_matches_1976_table(z_m, t_k, p_pa, rho):
    a = isa(z_m)
    assert a.temperature_k == pytest.approx(t_k, abs=1e-3)
    assert a.pressure_pa == pytest.approx(p_pa, rel=REL_TOL)
    assert a.density_kgpm3 == pytest.approx(rho, rel=REL_TOL)


def test_sea_level_exact_and_speed_of_sound():
    a = isa(0.0)
    assert a.pressure_pa == 101_325.0
    assert a.temperature_k == 288.15
    assert a.density_kgpm3 == pytest.approx(1.2250, abs=5e-8)
    assert a.speed_of_sound_mps == pytest.approx(340.294, abs=1e-3)
    assert isa(11_000.0).speed_of_sound_mps == pytest.approx(295.154, abs=2e-3)


def test_tropopause_at_11_km_geopotential():
    a = isa(Z_TROPOPAUSE_M)
    assert Z_TROPOPAUSE_M == pytest.approx(11_019.07, abs=0.01)
    assert a.temperature_k == pytest.approx(216.65, abs=1e-9)
    assert a.pressure_pa == pytest.approx(22_632.06, abs=0.05)
    assert a.density_kgpm3 == pytest.approx(0.36392, rel=REL_TOL)


def test_continuous_across_tropopause():
    below, above = isa(Z_TROPOPAUSE_M - 1e-6), isa(Z_TROPOPAUSE_M + 1e-6)
    for name in ('density_kgpm3', 'pressure_pa', 'temperature_k', 'speed_of_sound_mps'):
        lo, hi = getattr(below, name), getattr(above, name)
        assert abs(hi - lo) <= 1e-9 * abs(lo), name
    # The lapse rate switches from -6.5 K/km to 0 across the tropopause.
    assert isa(Z_TROPOPAUSE_M - 100.0).temperature_k == pytest.approx(216.65 + 0.65, abs=0.01)
    assert isa(Z_TROPOPAUSE_M + 100.0).temperature_k == pytest.approx(216.65, abs=1e-9)


@pytest.mark.parametrize('z_m', [-500.0, -123.4, 0.0, 250.0, 3000.0, 11_000.0,
                                 Z_TROPOPAUSE_M, 12_345.6, 19_999.0, 20_000.0])
def test_fast_density_agrees_with_isa(z_m):
    assert isa_density_kgpm3(z_m) == isa(z_m).density_kgpm3


@pytest.mark.parametrize('z_m', [-500.0, -10.0, 0.0, 1.0, 800.0, 5000.0, 11_000.0,
                                 Z_TROPOPAUSE_M, 11_500.0, 17_000.0, 20_000.0])
def test_pressure_altitude_round_trip(z_m):
    assert pressure_altitude_m(isa(z_m).pressure_pa) == pytest.approx(z_m, abs=1e-6)


def test_pressure_altitude_of_sea_level_pressure_is_zero():
    assert pressure_altitude_m(101_325.0) == 0.0


@pytest.mark.parametrize('bad', [-500.001, 20_000.001, 1e6, math.nan, math.inf, -math.inf])
@pytest.mark.parametrize('func', [isa, isa_density_kgpm3])
def test_altitude_out_of_range_raises(func, bad):
    with pytest.raises(AtmosphereRangeError) as info:
        func(bad)
    msg = str(info.value)
    assert repr(bad) in msg and '[-500, 20000] m' in msg
    assert isinstance(info.value, ValueError)


@pytest.mark.parametrize('bad', [0.0, 5000.0, 110_000.0, -1.0, math.nan, math.inf])
def test_pressure_out_of_range_raises(bad):
    with pytest.raises(AtmosphereRangeError, match=r'pressure_pa=.*\[-500, 20000\] m'):
        pressure_altitude_m(bad)
