"""Drop scenarios: release, target, drop zone, wind and sensor figures, from YAML.

Validated like presets: a malformed file is refused with the field named.  Points are
(north, east) in the drop-zone NED frame [m]; the release point is given relative to
the target.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from airdrop_sim.params_io import ParameterError, check_profile, from_mapping, load_yaml, spec
from airdrop_sim.sensors.suite import SensorSuiteParams


def _f(default=None, **kw):
    if default is None:
        return field(metadata=spec(**kw))
    return field(default=default, metadata=spec(**kw))


@dataclass(frozen=True)
class Release:
    offset_from_target_ne_m: tuple[float, float] = _f()
    height_m: float = _f(gt=5.0, le=15000.0, doc='above the drop zone')
    heading_deg: float = _f(ge=-360.0, le=360.0, doc='clockwise from north')


@dataclass(frozen=True)
class DropZone:
    latitude_deg: float = _f(47.0, ge=-90.0, le=90.0)
    longitude_deg: float = _f(8.0, ge=-180.0, le=180.0)
    ground_altitude_m: float = _f(0.0, ge=-400.0, le=5000.0, doc='MSL elevation of the origin')


@dataclass(frozen=True)
class Gust:
    start_s: float = _f(ge=0.0)
    duration_s: float = _f(gt=0.0)
    amplitude_ned_mps: tuple[float, float, float] = _f()


@dataclass(frozen=True)
class WindSpec:
    speed_mps: float = _f(0.0, ge=0.0, le=30.0, doc='at the reference height when sheared')
    from_deg: float = _f(0.0, ge=-360.0, le=360.0)
    shear: bool = _f(False)
    reference_height_m: float = _f(300.0, gt=0.1, le=1000.0,
                                   doc='where speed_mps holds; the log profile below it')
    turbulence: str = _f('none', choices=('none', 'light', 'moderate', 'severe'))
    gusts: tuple[Gust, ...] = field(default=(), metadata=spec())


@dataclass(frozen=True)
class WindForecastSpec:
    """The wind profile the mission is told to expect (a forecast or a dropsonde's), not
    the wind the drop meets: meteorological, at heights above the drop zone."""

    height_m: tuple[float, ...] = _f((), ge=0.0, le=15000.0, doc='increasing')
    from_deg: tuple[float, ...] = _f((), ge=-360.0, le=360.0, doc='blowing from')
    speed_mps: tuple[float, ...] = _f((), ge=0.0, le=40.0)

    def __post_init__(self):
        check_profile('height_m', self.height_m, from_deg=self.from_deg,
                      speed_mps=self.speed_mps)


@dataclass(frozen=True)
class Scenario:
    name: str = _f()
    description: str = _f()
    release: Release = _f()
    target_ne_m: tuple[float, float] = _f((0.0, 0.0))
    drop_zone: DropZone = field(default_factory=DropZone, metadata=spec())
    wind: WindSpec = field(default_factory=WindSpec, metadata=spec())
    wind_forecast: WindForecastSpec = field(default_factory=WindForecastSpec, metadata=spec())
    sensors: SensorSuiteParams = field(default_factory=SensorSuiteParams, metadata=spec())
    max_duration_s: float = _f(3600.0, gt=0.0, le=20000.0)


def scenario_names() -> list[str]:
    folder = resources.files('airdrop_sim') / 'scenarios'
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith('.yaml'))


def load_scenario(name_or_path: str | Path) -> Scenario:
    """A shipped scenario by name (``calm``) or a YAML file; validated, or ParameterError."""
    text = str(name_or_path)
    if text.endswith(('.yaml', '.yml')) or '/' in text:
        path = Path(text)
    else:
        path = Path(str(resources.files('airdrop_sim') / 'scenarios' / f'{text}.yaml'))
        if not path.is_file():
            raise ParameterError('scenario', f'no scenario named {text!r} '
                                 f'(installed: {", ".join(scenario_names())})')
    try:
        return from_mapping(Scenario, load_yaml(path))
    except ParameterError as err:
        if str(path) in str(err):
            raise
        raise ParameterError(err.field_path, err.problem, str(path)) from None
