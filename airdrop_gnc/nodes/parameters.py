"""ROS parameters declared from the library's parameter dataclasses, and read back.

Nested dataclasses become dotted names (``canopy.span_m``); tuples of numbers become
double or integer arrays.  Reading goes through ``params_io.from_mapping``, so a bad
value from ``--ros-args -p`` or a params file fails with the field named, exactly as a
bad preset does.
"""

from __future__ import annotations

import dataclasses
import typing

from rcl_interfaces.msg import ParameterDescriptor

from airdrop_sim.params_io import ParameterError, from_mapping, to_mapping


def _leaves(cls, prefix: str = ''):
    """(dotted name, type hint, default or MISSING) for every leaf field of ``cls``."""
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        name = f'{prefix}{f.name}'
        hint = hints[f.name]
        if dataclasses.is_dataclass(hint):
            yield from _leaves(hint, name + '.')
            continue
        if typing.get_origin(hint) is tuple:
            args = typing.get_args(hint)
            if any(dataclasses.is_dataclass(a) for a in args):
                raise TypeError(f'{name}: tuples of records cannot be ROS parameters')
        yield name, hint, f


def _default_of(defaults: dict, name: str):
    node = defaults
    for part in name.split('.'):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return list(node) if isinstance(node, tuple) else node


def declare_dataclass_parameters(node, cls, defaults=None, prefix: str = '') -> list[str]:
    """Declare one ROS parameter per leaf field of ``cls``; returns the names.

    ``defaults`` is an instance of ``cls`` (or None: the dataclass's own defaults).
    """
    base = to_mapping(defaults if defaults is not None else cls())
    names = []
    for name, _hint, _f in _leaves(cls):
        full = prefix + name
        # dynamic typing: '150' for a float field is fine, from_mapping checks the type
        node.declare_parameter(full, _default_of(base, name),
                               ParameterDescriptor(dynamic_typing=True))
        names.append(full)
    return names


def read_dataclass_parameters(node, cls, prefix: str = ''):
    """Build ``cls`` from the node's parameters (validated; ParameterError names the field)."""
    data: dict = {}
    for name, _hint, _f in _leaves(cls):
        value = node.get_parameter(prefix + name).value
        if value is None:
            continue
        if isinstance(value, (list, tuple)) or type(value).__name__ == 'array':
            value = list(value)
        target = data
        parts = name.split('.')
        for part in parts[:-1]:
            target = target.setdefault(part, {})
        target[parts[-1]] = value
    try:
        return from_mapping(cls, data)
    except ParameterError as err:
        raise ParameterError(prefix + err.field_path, err.problem) from None
