"""Typed parameter loading: nested frozen dataclasses from plain mappings (YAML, ROS).

Every field declares its constraints in ``metadata`` (``gt``, ``ge``, ``lt``, ``le``,
``choices``, ``length``).  ``from_mapping`` rejects unknown keys, missing keys, wrong
types, NaN/inf and out-of-range values with a ``ParameterError`` that names the field
by its dotted path, so a bad preset never reaches numpy.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from pathlib import Path
from typing import Any, Mapping

import yaml


class ParameterError(ValueError):
    """A parameter file or mapping is malformed; the message names the field."""

    def __init__(self, field_path: str, problem: str, source: str = ''):
        self.field_path = field_path
        self.problem = problem
        where = f' in {source}' if source else ''
        super().__init__(f'{field_path or "<root>"}: {problem}{where}')


def spec(*, gt=None, ge=None, lt=None, le=None, choices=None, length=None, doc=''):
    """Field metadata: bounds and choices checked by ``from_mapping`` and ``validate``."""
    return {'gt': gt, 'ge': ge, 'lt': lt, 'le': le, 'choices': choices,
            'length': length, 'doc': doc}


def _check_number(path: str, value: Any, meta: Mapping) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(path, f'expected a number, got {type(value).__name__} {value!r}')
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(path, f'must be finite, got {value}')
    for key, ok, word in (('gt', lambda v, b: v > b, '>'), ('ge', lambda v, b: v >= b, '>='),
                          ('lt', lambda v, b: v < b, '<'), ('le', lambda v, b: v <= b, '<=')):
        bound = meta.get(key)
        if bound is not None and not ok(value, bound):
            raise ParameterError(path, f'must be {word} {bound}, got {value}')
    return value


def _convert(path: str, value: Any, hint: Any, meta: Mapping) -> Any:
    origin = typing.get_origin(hint)
    if dataclasses.is_dataclass(hint):
        return from_mapping(hint, value, path)
    if hint is float:
        return _check_number(path, value, meta)
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParameterError(path, f'expected an integer, got {value!r}')
        _check_number(path, value, meta)
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise ParameterError(path, f'expected true or false, got {value!r}')
        return value
    if hint is str:
        if not isinstance(value, str):
            raise ParameterError(path, f'expected a string, got {value!r}')
        choices = meta.get('choices')
        if choices is not None and value not in choices:
            raise ParameterError(path, f'must be one of {list(choices)}, got {value!r}')
        return value
    if origin is tuple:
        args = typing.get_args(hint)
        if not isinstance(value, (list, tuple)):
            raise ParameterError(path, f'expected a list, got {value!r}')
        if len(args) == 2 and args[1] is Ellipsis:
            item_hints = [args[0]] * len(value)
        else:
            item_hints = list(args)
        fixed = None if args[-1] is Ellipsis else len(item_hints)
        length = meta.get('length') or fixed
        if length is not None and len(value) != length:
            raise ParameterError(path, f'expected {length} entries, got {len(value)}')
        item_meta = {k: v for k, v in meta.items() if k != 'length'}
        return tuple(_convert(f'{path}[{i}]', v, h, item_meta)
                     for i, (v, h) in enumerate(zip(value, item_hints)))
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(hint) if a is not type(None)]
        if value is None:
            return None
        return _convert(path, value, args[0], meta)
    raise ParameterError(path, f'unsupported field type {hint!r}')


def from_mapping(cls, data: Any, path: str = ''):
    """Build dataclass ``cls`` from a mapping, checking every key and value."""
    if not isinstance(data, Mapping):
        raise ParameterError(path, f'expected a mapping of fields, got {type(data).__name__}')
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise ParameterError(f'{path}.{unknown[0]}' if path else unknown[0],
                             f'unknown key (valid keys: {", ".join(sorted(fields))})')
    kwargs = {}
    for name, f in fields.items():
        sub = f'{path}.{name}' if path else name
        if name not in data:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ParameterError(sub, 'missing required field')
            continue
        kwargs[name] = _convert(sub, data[name], hints[name], f.metadata)
    try:
        return cls(**kwargs)
    except ParameterError as err:
        if path and not err.field_path.startswith(path):
            raise ParameterError(f'{path}.{err.field_path}', err.problem) from None
        raise


def validate(obj, path: str = '') -> None:
    """Check an already-built dataclass against its field metadata (recursively)."""
    hints = typing.get_type_hints(type(obj))
    for f in dataclasses.fields(obj):
        sub = f'{path}.{f.name}' if path else f.name
        value = getattr(obj, f.name)
        if dataclasses.is_dataclass(value):
            validate(value, sub)
        else:
            _convert(sub, list(value) if isinstance(value, tuple) else value,
                     hints[f.name], f.metadata)


def check_profile(heights_name: str, heights, **columns) -> None:
    """Parallel arrays of a profile: each column (by its field name) one entry per
    height, the heights increasing; ParameterError naming the array at fault."""
    for name, values in columns.items():
        if len(values) != len(heights):
            raise ParameterError(name, f'must have one entry per {heights_name}: got '
                                       f'{len(values)} for {len(heights)} heights')
    for i in range(1, len(heights)):
        if not heights[i] > heights[i - 1]:
            raise ParameterError(heights_name, f'must increase: entry {i} is {heights[i]} '
                                               f'after {heights[i - 1]}')


def to_mapping(obj) -> dict:
    """The inverse of ``from_mapping``: plain dicts and lists, ready for YAML."""
    out = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if dataclasses.is_dataclass(value):
            out[f.name] = to_mapping(value)
        elif isinstance(value, tuple):
            out[f.name] = [to_mapping(v) if dataclasses.is_dataclass(v) else v for v in value]
        else:
            out[f.name] = value
    return out


def load_yaml(path: Path | str) -> Any:
    """Read a YAML file, turning syntax errors into a ``ParameterError`` naming the file."""
    path = Path(path)
    try:
        text = path.read_text(encoding='utf-8')
    except OSError as err:
        raise ParameterError('', f'cannot read file: {err.strerror}', str(path)) from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise ParameterError('', f'not valid YAML ({err})', str(path)) from None
