"""Load simulator: steering-line tension from dynamic pressure and deflection."""
import math

import numpy as np
import pytest

from airdrop_sim.hardware.line_load import LineLoadParams, line_tension_n
from airdrop_sim.params_io import ParameterError, from_mapping

P = LineLoadParams()


def test_defaults_give_150_to_400_newton_for_90_m2_at_150_pa():
    # q S = 13.5 kN; 0.011 and 0.011 + 0.018 of it.
    assert line_tension_n(150.0, 90.0, 0.0, P) == pytest.approx(148.5, rel=1e-12)
    assert line_tension_n(150.0, 90.0, 0.5, P) == pytest.approx(270.0, rel=1e-12)
    assert line_tension_n(150.0, 90.0, 1.0, P) == pytest.approx(391.5, rel=1e-12)
    for frac in np.linspace(0.0, 1.0, 11):
        assert 145.0 <= line_tension_n(150.0, 90.0, frac, P) <= 400.0


def test_linear_in_dynamic_pressure_area_and_deflection():
    base = line_tension_n(150.0, 90.0, 0.3, P)
    assert line_tension_n(300.0, 90.0, 0.3, P) == pytest.approx(2.0 * base, rel=1e-12)
    assert line_tension_n(150.0, 45.0, 0.3, P) == pytest.approx(0.5 * base, rel=1e-12)
    slope = line_tension_n(150.0, 90.0, 0.8, P) - line_tension_n(150.0, 90.0, 0.4, P)
    assert slope == pytest.approx(150.0 * 90.0 * 0.018 * 0.4, rel=1e-12)
    assert line_tension_n(0.0, 90.0, 1.0, P) == 0.0


def test_vectorised_over_deflection_and_pressure():
    frac = np.array([0.0, 0.25, 1.0])
    out = line_tension_n(np.array([100.0, 150.0, 200.0]), 90.0, frac, P)
    expected = [100 * 90 * 0.011, 150 * 90 * (0.011 + 0.018 * 0.25), 200 * 90 * 0.029]
    np.testing.assert_allclose(out, expected, rtol=1e-12)
    assert isinstance(line_tension_n(150.0, 90.0, 0.2, P), float)


@pytest.mark.parametrize('args, name', [
    ((math.nan, 90.0, 0.5), 'q_bar_pa'),
    ((-1.0, 90.0, 0.5), 'q_bar_pa'),
    ((150.0, 0.0, 0.5), 'canopy_area_m2'),
    ((150.0, math.inf, 0.5), 'canopy_area_m2'),
    ((150.0, 90.0, 1.2), 'deflection_fraction'),
    ((150.0, 90.0, -0.1), 'deflection_fraction'),
    ((150.0, 90.0, math.nan), 'deflection_fraction'),
])
def test_bad_inputs_are_refused_by_name(args, name):
    with pytest.raises(ValueError, match=name):
        line_tension_n(*args, P)


def test_parameter_validation_names_the_field():
    assert from_mapping(LineLoadParams, {'c_tension_0': 0.02}).c_tension_0 == 0.02
    with pytest.raises(ParameterError) as err:
        from_mapping(LineLoadParams, {'c_tension_per_deflection': -0.01})
    assert err.value.field_path == 'c_tension_per_deflection'
    with pytest.raises(ParameterError) as err:
        from_mapping(LineLoadParams, {'c_tension_0': float('nan')})
    assert err.value.field_path == 'c_tension_0'
    with pytest.raises(ParameterError, match='c_tension_0'):
        LineLoadParams(c_tension_0=-1.0)
