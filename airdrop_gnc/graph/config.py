"""The parameters of every node for one drop: what ``airdrop-graph`` writes as params files.

The GNC figures are measured on the model (``airdrop_sim.drop.run.drop_setup``), exactly
as ``airdrop-sim`` does, so the graph and the one-process run fly the same GNC.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import yaml

from airdrop_sim.drop.gnc_setup import GncConfig
from airdrop_sim.drop.run import default_tick_s
from airdrop_sim.model.params import ModelParams
from airdrop_sim.params_io import to_mapping
from airdrop_sim.scenario import Scenario

__all__ = ['NODES', 'node_parameters', 'write_params_files', 'flat_parameters']

NODES = ('dynamics', 'navigation', 'guidance', 'master_controller', 'actuator', 'winch',
         'ground_station')


def _ros_values(mapping: dict) -> dict:
    """Drop None (no ROS parameter type) and turn tuples into lists, recursively."""
    out = {}
    for k, v in mapping.items():
        if isinstance(v, np.generic):
            v = v.item()
        elif isinstance(v, np.ndarray):
            v = v.tolist()
        if v is None:
            continue
        if isinstance(v, dict):
            out[k] = _ros_values(v)
        elif isinstance(v, (list, tuple)):
            if not v:
                continue
            out[k] = [x.item() if isinstance(x, np.generic) else x for x in v]
        elif isinstance(v, float) and not math.isfinite(v):
            continue
        else:
            out[k] = v
    return out


def node_parameters(*, preset: str, scenario_ref: str, params: ModelParams,
                    scenario: Scenario, config: GncConfig, seed: int, lockstep: bool,
                    tick_s: float | None = None, participants=None, schedule=(),
                    latency_s: float = 0.3, loss_probability: float = 0.0) -> dict:
    """{node name: {parameter: value}} (nested mappings are dotted ROS parameters)."""
    tick = default_tick_s(params.integration.step_s) if tick_s is None else tick_s
    common = {'lockstep': lockstep, 'use_sim_time': True}
    cfg = config
    nodes = {
        'dynamics': {'preset': preset, 'scenario': scenario_ref, 'seed': seed, 'tick_s': tick,
                     'participants': list(participants or NODES[1:]), 'stale_after_s': 3.0},
        'navigation': {'nav': to_mapping(cfg.nav), 'wind': to_mapping(cfg.wind),
                       'drop_zone': to_mapping(scenario.drop_zone)},
        'guidance': {'mission': to_mapping(cfg.mission), 'guidance': to_mapping(cfg.guidance),
                     'control_rate_hz': cfg.master.control_rate_hz},
        'master_controller': {'mission': to_mapping(cfg.mission),
                              'master': to_mapping(cfg.master), 'tick_s': tick},
        'actuator': {'drive': to_mapping(cfg.steering.drive), 'tick_s': tick},
        'winch': {'steering': to_mapping(cfg.steering), 'canopy_area_m2': params.canopy.area_m2,
                  'seed': seed, 'tick_s': tick},
        'ground_station': {'latency_s': latency_s, 'loss_probability': loss_probability,
                           'seed': seed,
                           'schedule': [json.dumps(s) for s in schedule] or [''],
                           'stale_after_s': 3.0},
    }
    # the dynamics publishes /clock: on sim time it would also listen to its own clock
    nodes['dynamics']['use_sim_time'] = False
    return {name: _ros_values(dict(common, **values)) for name, values in nodes.items()}


def write_params_files(parameters: dict, out_dir: Path) -> dict:
    """One ``<node>.yaml`` per node in ``out_dir`` (``--ros-args --params-file``)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {}
    for name, values in parameters.items():
        path = out_dir / f'{name}.yaml'
        path.write_text(yaml.safe_dump({name: {'ros__parameters': values}}, sort_keys=False))
        paths[name] = path
    return paths


def flat_parameters(values: dict, prefix: str = '') -> dict:
    """Nested parameter mappings as dotted ROS names: {'nav.gyro_noise': 1e-3, ...}."""
    out = {}
    for k, v in values.items():
        if isinstance(v, dict):
            out.update(flat_parameters(v, f'{prefix}{k}.'))
        else:
            out[f'{prefix}{k}'] = v
    return out


DEFAULT_DROP = ('gpdas', 'steady_wind', 0)


def default_parameters() -> dict:
    """The parameters of the installed config files: the default drop, lockstep."""
    from airdrop_sim.drop.run import drop_setup
    from airdrop_sim.model.presets import load_params
    from airdrop_sim.scenario import load_scenario
    preset, scenario_ref, seed = DEFAULT_DROP
    params, scenario = load_params(preset), load_scenario(scenario_ref)
    return node_parameters(preset=preset, scenario_ref=scenario_ref, params=params,
                           scenario=scenario, config=drop_setup(params, scenario), seed=seed,
                           lockstep=True)
