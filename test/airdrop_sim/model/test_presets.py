"""Presets: every shipped one loads and validates; every malformed one is refused with a
ParameterError that names the offending field (``err.field_path`` and the message)."""
from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest
import yaml

from airdrop_sim.model.mass_properties import mass_properties, pack
from airdrop_sim.model.params import ModelParams
from airdrop_sim.model.presets import (
    DEFAULT_PRESET,
    load_params,
    params_from_mapping,
    preset_names,
    preset_path,
)
from airdrop_sim.params_io import ParameterError, from_mapping, to_mapping, validate

SHIPPED = ('cimsa_p1', 'gpdas', 'snowflake')


# --- shipped presets ---------------------------------------------------------------------------


def test_preset_names_lists_the_shipped_presets():
    names = preset_names()
    assert names == sorted(names)
    assert set(SHIPPED) <= set(names)
    assert DEFAULT_PRESET in names


@pytest.mark.parametrize('name', SHIPPED)
def test_shipped_preset_loads_and_validates(name):
    params = load_params(name)
    assert isinstance(params, ModelParams)
    assert params.name == name
    validate(params)                                   # raises on any violated bound
    # by name and by path give the same parameters
    assert load_params(preset_path(name)) == params
    assert load_params(str(preset_path(name))) == params
    # round trip through plain mappings
    assert from_mapping(ModelParams, to_mapping(params)) == params
    # and they pack into finite kernel constants with physical mass properties
    packed = pack(params)
    assert np.all(np.isfinite(packed))
    mp = mass_properties(params)
    assert mp.structure_mass_kg == pytest.approx(params.canopy.mass_kg)
    for inertia in (mp.structure_inertia_kgm2, mp.payload_inertia_kgm2):
        assert np.allclose(inertia, inertia.T)
        assert np.all(np.linalg.eigvalsh(inertia) > 0.0)
    assert params.canopy.line_length_m > params.canopy.span_m / 2.0
    assert params.payload.joint_to_cg_m >= params.payload.size_m[2] / 2.0


def test_shipped_preset_numbers_are_the_documented_ones():
    gpdas = load_params('gpdas')
    assert (gpdas.canopy.span_m, gpdas.canopy.chord_m) == (16.5, 5.5)
    assert gpdas.payload.mass_kg == 1000.0 and gpdas.payload.size_m == (1.0, 1.0, 1.0)
    assert gpdas.gravity_mps2 == 9.80665                 # not in the file: the default
    snowflake = load_params('snowflake')
    assert snowflake.total_mass_kg == pytest.approx(2.4)
    assert snowflake.canopy.rigging_angle_deg == 12.0


def test_validate_rejects_a_bad_value_made_after_loading():
    params = load_params('gpdas')
    bad = dataclasses.replace(params, payload=dataclasses.replace(params.payload,
                                                                  drag_area_m2=-1.0))
    with pytest.raises(ParameterError) as info:
        validate(bad)
    assert info.value.field_path == 'payload.drag_area_m2'


def test_unknown_preset_name_is_refused():
    with pytest.raises(ParameterError) as info:
        load_params('no_such_preset')
    assert info.value.field_path == 'preset'
    assert 'no_such_preset' in str(info.value)
    assert 'gpdas' in str(info.value)                  # lists what is installed


# --- malformed files ---------------------------------------------------------------------------


@pytest.fixture(scope='module')
def gpdas_mapping() -> dict:
    with open(preset_path('gpdas'), encoding='utf-8') as f:
        data = yaml.safe_load(f)
    assert isinstance(data, dict)
    return data


def _set(path, value):
    def mutate(d):
        *parents, leaf = path.split('.')
        for key in parents:
            d = d[key]
        d[leaf] = value
    return mutate


def _drop(path):
    def mutate(d):
        *parents, leaf = path.split('.')
        for key in parents:
            d = d[key]
        del d[leaf]
    return mutate


# (id, mutation, expected field_path, text the message must contain besides the path)
MALFORMED = [
    ('negative_mass', _set('payload.mass_kg', -5.0), 'payload.mass_kg', '> 0'),
    ('zero_canopy_mass', _set('canopy.mass_kg', 0.0), 'canopy.mass_kg', '> 0'),
    ('unknown_key', _set('canopy.spn_m', 16.5), 'canopy.spn_m', 'unknown key'),
    ('unknown_top_level_key', _set('gravity', 9.8), 'gravity', 'unknown key'),
    ('unknown_aero_key', _set('canopy.aero.c_lift_1', 0.1), 'canopy.aero.c_lift_1',
     'unknown key'),
    ('missing_field', _drop('canopy.chord_m'), 'canopy.chord_m', 'missing'),
    ('missing_aero_field', _drop('canopy.aero.c_yaw_r'), 'canopy.aero.c_yaw_r', 'missing'),
    ('missing_section', _drop('joint'), 'joint', 'missing'),
    ('nan', _set('canopy.span_m', float('nan')), 'canopy.span_m', 'finite'),
    ('inf', _set('payload.drag_area_m2', float('inf')), 'payload.drag_area_m2', 'finite'),
    ('minus_inf', _set('canopy.aero.c_lift_0', float('-inf')), 'canopy.aero.c_lift_0',
     'finite'),
    ('nan_in_list', _set('joint.damping_nms_per_rad', [0.0, float('nan'), 300.0]),
     'joint.damping_nms_per_rad[1]', 'finite'),
    ('string_for_number', _set('canopy.chord_m', '5.5'), 'canopy.chord_m', 'number'),
    ('bool_for_number', _set('payload.mass_kg', True), 'payload.mass_kg', 'number'),
    ('bool_for_integer', _set('canopy.line_count', True), 'canopy.line_count', 'integer'),
    ('float_for_integer', _set('canopy.line_count', 40.5), 'canopy.line_count', 'integer'),
    ('null_for_number', _set('canopy.thickness_m', None), 'canopy.thickness_m', 'number'),
    ('string_for_bool', _set('canopy.munk_moment', 'yes'), 'canopy.munk_moment', 'true or false'),
    ('number_for_string', _set('name', 7), 'name', 'string'),
    ('list_for_mapping', _set('canopy.aero', [1.0, 2.0]), 'canopy.aero', 'mapping'),
    ('scalar_for_list', _set('payload.size_m', 1.0), 'payload.size_m', 'list'),
    ('negative_size_entry', _set('payload.size_m', [1.0, -1.0, 1.0]), 'payload.size_m[1]',
     '> 0'),
    ('string_in_list', _set('joint.stiffness_nm_per_rad', [0.0, 'stiff', 1600.0]),
     'joint.stiffness_nm_per_rad[1]', 'number'),
    ('bad_apparent_mass_model', _set('canopy.apparent_mass_model', 'munk'),
     'canopy.apparent_mass_model', 'lissaman_brown'),
    ('rigging_out_of_range', _set('canopy.rigging_angle_deg', 45.0), 'canopy.rigging_angle_deg',
     '<= 30'),
    ('line_mass_fraction_one', _set('canopy.line_mass_fraction', 1.0),
     'canopy.line_mass_fraction', '< 1'),
    ('positive_pitch_damping', _set('canopy.aero.c_pitch_q', 1.49), 'canopy.aero.c_pitch_q',
     '<= 0'),
    ('step_too_long', _set('integration.step_s', 0.5), 'integration.step_s', '<= 0.1'),
    ('zero_gravity', _set('gravity_mps2', 0.0), 'gravity_mps2', '> 0'),
    ('thickness_equals_chord', _set('canopy.thickness_m', 5.5), 'canopy.thickness_m',
     'chord_m'),
    ('thickness_exceeds_chord', _set('canopy.thickness_m', 6.0), 'canopy.thickness_m',
     'chord_m'),
    ('lines_reach_only_half_span', _set('canopy.line_length_m', 8.25), 'canopy.line_length_m',
     'span_m / 2'),
    ('lines_shorter_than_half_span', _set('canopy.line_length_m', 5.0),
     'canopy.line_length_m', 'span_m / 2'),
    ('joint_inside_payload', _set('payload.joint_to_cg_m', 0.49), 'payload.joint_to_cg_m',
     'half the payload height'),
]


def _write(tmp_path, data, name='bad.yaml'):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding='utf-8')
    return path


def _refused(path):
    with pytest.raises(ParameterError) as info:
        load_params(path)
    return info.value


@pytest.mark.parametrize('mutate, field_path, words', [m[1:] for m in MALFORMED],
                         ids=[m[0] for m in MALFORMED])
def test_malformed_preset_is_refused_naming_the_field(tmp_path, gpdas_mapping, mutate,
                                                      field_path, words):
    data = copy.deepcopy(gpdas_mapping)
    mutate(data)
    path = _write(tmp_path, data)
    err = _refused(path)
    assert err.field_path == field_path
    message = str(err)
    assert message.startswith(f'{field_path}:')
    assert words in message
    assert str(path) in message                         # and names the file


def test_untouched_copy_is_accepted(tmp_path, gpdas_mapping):
    """The harness itself: the dumped, unmodified mapping loads to the shipped preset."""
    path = _write(tmp_path, copy.deepcopy(gpdas_mapping))
    assert load_params(path) == load_params('gpdas')


def test_gravity_may_be_omitted(tmp_path, gpdas_mapping):
    data = copy.deepcopy(gpdas_mapping)
    data.pop('gravity_mps2', None)
    assert load_params(_write(tmp_path, data)).gravity_mps2 == 9.80665


def test_integer_for_a_float_field_is_accepted(tmp_path, gpdas_mapping):
    data = copy.deepcopy(gpdas_mapping)
    data['payload']['mass_kg'] = 1000
    params = load_params(_write(tmp_path, data))
    assert params.payload.mass_kg == 1000.0 and isinstance(params.payload.mass_kg, float)


@pytest.mark.parametrize('literal, field_path', [('.nan', 'canopy.span_m'),
                                                 ('.inf', 'canopy.span_m'),
                                                 ('-.inf', 'canopy.span_m'),
                                                 ('.NaN', 'canopy.span_m')])
def test_yaml_nan_and_inf_literals_are_refused(tmp_path, literal, field_path):
    """Written by hand in the YAML, as an editor would, not through safe_dump."""
    text = preset_path('gpdas').read_text(encoding='utf-8')
    assert text.count('span_m: 16.5') == 1
    path = tmp_path / 'literal.yaml'
    path.write_text(text.replace('span_m: 16.5', f'span_m: {literal}'), encoding='utf-8')
    err = _refused(path)
    assert err.field_path == field_path
    assert 'finite' in str(err) and field_path in str(err)


WRONG_LENGTHS = [
    ('size_m_two_entries', 'payload.size_m', [1.0, 1.0]),
    ('size_m_four_entries', 'payload.size_m', [1.0, 1.0, 1.0, 1.0]),
    ('stiffness_two_entries', 'joint.stiffness_nm_per_rad', [0.0, 1600.0]),
    ('damping_empty', 'joint.damping_nms_per_rad', []),
]


@pytest.mark.parametrize('field, value', [w[1:] for w in WRONG_LENGTHS],
                         ids=[w[0] for w in WRONG_LENGTHS])
def test_wrong_length_vector_is_refused(tmp_path, gpdas_mapping, field, value):
    data = copy.deepcopy(gpdas_mapping)
    _set(field, value)(data)
    path = _write(tmp_path, data)
    err = _refused(path)
    assert err.field_path == field
    assert 'expected 3 entries' in str(err)


@pytest.mark.parametrize('text', ['- 1\n- 2\n', '42\n', 'just a string\n', ''],
                         ids=['list', 'number', 'string', 'empty'])
def test_non_mapping_file_is_refused(tmp_path, text):
    path = tmp_path / 'not_a_mapping.yaml'
    path.write_text(text, encoding='utf-8')
    err = _refused(path)
    assert err.field_path == ''
    assert str(err).startswith('<root>:')
    assert 'expected a mapping' in str(err) and str(path) in str(err)


def test_invalid_yaml_syntax_is_refused(tmp_path):
    path = tmp_path / 'broken.yaml'
    path.write_text('name: gpdas\ncanopy: {span_m: 16.5, chord_m: [5.5\n', encoding='utf-8')
    err = _refused(path)
    assert err.field_path == ''
    assert 'not valid YAML' in str(err) and str(path) in str(err)


def test_tab_indented_yaml_is_refused(tmp_path):
    path = tmp_path / 'tabs.yaml'
    path.write_text('name: gpdas\ncanopy:\n\tspan_m: 16.5\n', encoding='utf-8')
    err = _refused(path)
    assert err.field_path == '' and 'not valid YAML' in str(err)


def test_missing_file_is_refused(tmp_path):
    path = tmp_path / 'absent.yaml'
    err = _refused(path)
    assert err.field_path == ''
    assert 'cannot read file' in str(err) and str(path) in str(err)


def test_mapping_errors_name_the_field_without_a_file(gpdas_mapping):
    """The same checks apply to mappings from elsewhere (ROS parameters)."""
    data = copy.deepcopy(gpdas_mapping)
    data['payload']['mass_kg'] = -1.0
    with pytest.raises(ParameterError) as info:
        params_from_mapping(data)
    assert info.value.field_path == 'payload.mass_kg'
    assert str(info.value) == 'payload.mass_kg: must be > 0.0, got -1.0'
    with pytest.raises(ParameterError) as info:
        params_from_mapping(data, source='ros:/airdrop_sim')
    assert str(info.value).endswith('in ros:/airdrop_sim')


def test_first_problem_found_is_reported_with_its_own_path(tmp_path, gpdas_mapping):
    """Two faults in different sections: the error names one of them exactly, not a mix."""
    data = copy.deepcopy(gpdas_mapping)
    data['canopy']['span_m'] = -1.0
    data['payload']['mass_kg'] = 'heavy'
    err = _refused(_write(tmp_path, data))
    assert err.field_path in ('canopy.span_m', 'payload.mass_kg')
    assert str(err).startswith(err.field_path + ':')


def test_refused_value_is_reported(tmp_path, gpdas_mapping):
    data = copy.deepcopy(gpdas_mapping)
    data['canopy']['cell_volume_factor'] = 1.5
    err = _refused(_write(tmp_path, data))
    assert err.field_path == 'canopy.cell_volume_factor'
    assert '<= 1.0' in str(err) and '1.5' in str(err)
