"""Named changes to a drop's GNC configuration, for trying a variant without editing code.

An assignment is ``PATH=VALUE``: ``PATH`` the dotted name of a field of ``GncConfig``
(``guidance.drift_down_final_bias_m``, ``master.turn.kp``, ``nav.gnss_vertical_error_time_s``),
``VALUE`` a YAML scalar or list (``10``, ``3.14159``, ``true``, ``[0, 250]``).  The section
an assignment touches is rebuilt through ``params_io.from_mapping``, so a wrong name, type
or range is refused with the field's dotted path before any drop is flown.  Fields are set
as given: nothing ``gnc_config`` derives from the vehicle figures is recomputed.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Mapping

import yaml

from airdrop_sim.drop.gnc_setup import GncConfig
from airdrop_sim.params_io import ParameterError, from_mapping, to_mapping

__all__ = ['apply_overrides', 'parse_assignment', 'parse_assignments']


def parse_assignment(text: str) -> tuple[str, Any]:
    """``'guidance.heading_gain_per_s=0.8'`` -> ``('guidance.heading_gain_per_s', 0.8)``."""
    path, sep, raw = text.partition('=')
    path = path.strip()
    if not sep or not path or not raw.strip():
        raise ParameterError(path, f'expected PATH=VALUE (e.g. guidance.heading_gain_per_s=0.8), '
                                   f'got {text!r}')
    try:
        value = yaml.safe_load(raw)
    except yaml.YAMLError as err:
        raise ParameterError(path, f'value {raw!r} is not valid YAML ({err})') from None
    return path, value


def parse_assignments(texts) -> dict[str, Any]:
    """Several assignments; a field named twice is refused (which one would win?)."""
    out: dict[str, Any] = {}
    for text in texts or ():
        path, value = parse_assignment(text)
        if path in out:
            raise ParameterError(path, 'set more than once')
        out[path] = value
    return out


def _set(tree: dict, parts: list[str], value: Any, path: str) -> None:
    """Set ``parts`` (the path below its section) in the section's mapping ``tree``."""
    section = path.split('.', 1)[0]
    node = tree
    for i, key in enumerate(parts[:-1]):
        child = node.get(key)
        if not isinstance(child, dict):
            where = '.'.join([section, *parts[:i + 1]])
            raise ParameterError(path, f'{where} is not a group of fields' if key in node
                                 else f'unknown key {where!r} (valid keys: '
                                      f'{", ".join(sorted(node))})')
        node = child
    leaf = parts[-1]
    if leaf not in node:
        raise ParameterError(path, f'unknown key (valid keys: {", ".join(sorted(node))})')
    if isinstance(node[leaf], dict):
        raise ParameterError(path, 'is a group of fields: set one of its fields')
    node[leaf] = value


def apply_overrides(config: GncConfig, assignments: Mapping[str, Any]) -> GncConfig:
    """``config`` with each ``path -> value`` of ``assignments`` set; every touched section
    is rebuilt and validated (``ParameterError`` naming the field on a bad one)."""
    sections: dict[str, dict] = {}
    for path, value in assignments.items():
        parts = path.split('.')
        if len(parts) < 2 or not all(parts):
            raise ParameterError(path, 'expected SECTION.FIELD, sections: '
                                       + ', '.join(f.name for f in dataclasses.fields(config)))
        section = parts[0]
        if not hasattr(config, section):
            raise ParameterError(path, 'unknown section (valid: ' + ', '.join(
                f.name for f in dataclasses.fields(config)) + ')')
        tree = sections.setdefault(section, to_mapping(getattr(config, section)))
        _set(tree, parts[1:], value, path)
    changed = {name: from_mapping(type(getattr(config, name)), tree, name)
               for name, tree in sections.items()}
    return dataclasses.replace(config, **changed)
