"""Load ``ModelParams`` from the YAML presets shipped with the package, or from a file."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from airdrop_sim.model.params import ModelParams
from airdrop_sim.params_io import ParameterError, from_mapping, load_yaml

DEFAULT_PRESET = 'gpdas'


def preset_names() -> list[str]:
    """Names of the presets installed with the package."""
    folder = resources.files('airdrop_sim') / 'presets'
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith('.yaml'))


def preset_path(name: str) -> Path:
    folder = resources.files('airdrop_sim') / 'presets'
    path = Path(str(folder / f'{name}.yaml'))
    if not path.is_file():
        raise ParameterError('preset', f'no preset named {name!r} '
                             f'(installed: {", ".join(preset_names())})')
    return path


def params_from_mapping(data, source: str = '') -> ModelParams:
    try:
        return from_mapping(ModelParams, data)
    except ParameterError as err:
        if source and not err.args[0].endswith(source):
            raise ParameterError(err.field_path, err.problem, source) from None
        raise


def load_params(name_or_path: str | Path) -> ModelParams:
    """A preset by name (``gpdas``) or a YAML file by path; validated, or ParameterError."""
    text = str(name_or_path)
    path = Path(text) if (text.endswith(('.yaml', '.yml')) or '/' in text) else preset_path(text)
    return params_from_mapping(load_yaml(path), str(path))
