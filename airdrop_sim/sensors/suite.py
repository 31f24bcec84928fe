"""The four payload sensors stepped together, reproducible from one seed.

``SeedSequence(seed).spawn(4)`` gives one independent child stream per sensor, in the
order imu, gnss, baro, magnetometer; each child seeds a PCG64 generator that first draws
the sensor's initial state and then its samples. So the suite's streams are exactly
those of the four sensors stepped on their own with those generators, and changing one
sensor's settings never changes another's noise.

The suite keeps no hidden state: `SensorSuiteState` holds the four sensor states and a
snapshot of each generator's bit-generator state. `step_suite` rebuilds a generator
only for a sensor that is due, steps it and stores the new snapshot, so stepping the
same state twice gives the same readings (a state can be kept, branched or replayed).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

import numpy as np
from numpy.random.bit_generator import ISeedSequence

from airdrop_sim.environment import Atmosphere, isa
from airdrop_sim.model.kinematics import PayloadTruth
from airdrop_sim.params_io import ParameterError, spec

from . import baro, gnss, imu, magnetometer
from ._common import is_due

__all__ = [
    'SENSOR_KINDS',
    'SensorReadings',
    'SensorSuite',
    'SensorSuiteParams',
    'SensorSuiteState',
    'initial_suite_state',
    'sensor_generators',
    'step_suite',
]

SENSOR_KINDS = ('imu', 'gnss', 'baro', 'magnetometer')


@dataclass(frozen=True)
class SensorSuiteParams:
    """Parameters of the four sensors; an empty mapping gives all the defaults."""

    imu: imu.ImuParams = field(default_factory=imu.ImuParams, metadata=spec())
    gnss: gnss.GnssParams = field(default_factory=gnss.GnssParams, metadata=spec())
    baro: baro.BaroParams = field(default_factory=baro.BaroParams, metadata=spec())
    magnetometer: magnetometer.MagnetometerParams = field(
        default_factory=magnetometer.MagnetometerParams, metadata=spec())

    def __post_init__(self) -> None:
        for name, kind in (('imu', imu.ImuParams), ('gnss', gnss.GnssParams),
                           ('baro', baro.BaroParams),
                           ('magnetometer', magnetometer.MagnetometerParams)):
            if not isinstance(getattr(self, name), kind):
                raise ParameterError(name, f'expected {kind.__name__}, '
                                     f'got {type(getattr(self, name)).__name__}')

    @classmethod
    def ideal(cls) -> SensorSuiteParams:
        """Every sensor ideal (truth at the default rates, no latency)."""
        return cls(imu=imu.ImuParams.ideal(), gnss=gnss.GnssParams.ideal(),
                   baro=baro.BaroParams.ideal(),
                   magnetometer=magnetometer.MagnetometerParams.ideal())


@dataclass(frozen=True, eq=False)
class SensorSuiteState:
    """Sensor states and the generator snapshots (PCG64 ``bit_generator.state`` dicts).

    Treat the snapshots as read-only; `step_suite` never modifies them.
    """

    imu: imu.ImuState
    gnss: gnss.GnssState
    baro: baro.BaroState
    magnetometer: magnetometer.MagnetometerState
    rng_states: tuple[Mapping[str, Any], Mapping[str, Any], Mapping[str, Any], Mapping[str, Any]]


@dataclass(frozen=True, eq=False)
class SensorReadings:
    """Samples delivered at one loop step, by kind, in delivery order."""

    imu: tuple[imu.ImuSample, ...] = ()
    gnss: tuple[gnss.GnssSample, ...] = ()
    baro: tuple[baro.BaroSample, ...] = ()
    magnetometer: tuple[magnetometer.MagSample, ...] = ()

    def __len__(self) -> int:
        return len(self.imu) + len(self.gnss) + len(self.baro) + len(self.magnetometer)


def _check_seed(seed: int) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f'seed must be a non-negative integer, got {seed!r}')
    return int(seed)


def sensor_generators(seed: int) -> tuple[np.random.Generator, ...]:
    """The four per-sensor generators (imu, gnss, baro, magnetometer) of a seed."""
    children = np.random.SeedSequence(_check_seed(seed)).spawn(len(SENSOR_KINDS))
    return tuple(np.random.Generator(np.random.PCG64(child)) for child in children)


class _BlankSeed(ISeedSequence):
    """A stateless all-zero seed: builds a PCG64 without hashing entropy (the state is
    overwritten at once), about 4 us against 15 us for ``PCG64(0)``."""

    def generate_state(self, n_words, dtype=np.uint32):
        return np.zeros(n_words, dtype=dtype)


_BLANK_SEED = _BlankSeed()


def _generator(snapshot: Mapping[str, Any]) -> np.random.Generator:
    """A fresh generator in the state of ``snapshot`` (the snapshot is only read)."""
    bit_generator = np.random.PCG64(_BLANK_SEED)
    bit_generator.state = snapshot
    return np.random.Generator(bit_generator)


def initial_suite_state(params: SensorSuiteParams, seed: int,
                        t0_s: float = 0.0) -> SensorSuiteState:
    """Initial state of all four sensors from one seed; every sensor starts at ``t0_s``."""
    g_imu, g_gnss, g_baro, g_mag = sensor_generators(seed)
    return SensorSuiteState(
        imu=imu.initial_state(params.imu, g_imu, t0_s),
        gnss=gnss.initial_state(params.gnss, g_gnss, t0_s),
        baro=baro.initial_state(params.baro, g_baro, t0_s),
        magnetometer=magnetometer.initial_state(params.magnetometer, g_mag, t0_s),
        rng_states=tuple(g.bit_generator.state for g in (g_imu, g_gnss, g_baro, g_mag)))


def step_suite(state: SensorSuiteState, truth: PayloadTruth, params: SensorSuiteParams, *,
               ground_altitude_m: float,
               atmosphere: Callable[[float], Atmosphere] = isa
               ) -> tuple[SensorSuiteState, SensorReadings]:
    """Step the four sensors to the loop step of ``truth``.

    Args:
        ground_altitude_m: MSL elevation of the drop-zone NED origin [m] (for the baro).
        atmosphere: geometric MSL altitude [m] -> `Atmosphere` (ISA by default).

    Returns:
        The new suite state and the samples delivered at this step.
    """
    t_s = float(truth.t_s)
    snapshots = list(state.rng_states)
    sensor_states = [state.imu, state.gnss, state.baro, state.magnetometer]
    sensor_params = [params.imu, params.gnss, params.baro, params.magnetometer]
    steppers = [imu.step, gnss.step,
                lambda s, tr, p, g: baro.step(s, tr, p, g, ground_altitude_m=ground_altitude_m,
                                              atmosphere=atmosphere),
                magnetometer.step]
    outputs = []
    for i, (stepper, s, p) in enumerate(zip(steppers, sensor_states, sensor_params)):
        if is_due(s.schedule, t_s, p.rate_hz):
            rng = _generator(snapshots[i])
            s, out = stepper(s, truth, p, rng)
            snapshots[i] = rng.bit_generator.state
        else:
            # Not due: the sensor only releases queued samples and draws nothing.
            s, out = stepper(s, truth, p, None)
        sensor_states[i] = s
        outputs.append(tuple(out))
    new_state = SensorSuiteState(*sensor_states, rng_states=tuple(snapshots))
    return new_state, SensorReadings(*outputs)


@dataclass(frozen=True)
class SensorSuite:
    """The suite bound to its parameters and drop-zone elevation.

    Attributes:
        ground_altitude_m: MSL elevation of the drop-zone NED origin [m] (required: the
            scenario's own figure, never a silent default).
        params: the four sensors' parameters.
        atmosphere: geometric MSL altitude [m] -> `Atmosphere` (ISA by default).
    """

    ground_altitude_m: float
    params: SensorSuiteParams = field(default_factory=SensorSuiteParams)
    atmosphere: Callable[[float], Atmosphere] = isa

    def initial_state(self, seed: int, t0_s: float = 0.0) -> SensorSuiteState:
        return initial_suite_state(self.params, seed, t0_s)

    def step(self, state: SensorSuiteState,
             truth: PayloadTruth) -> tuple[SensorSuiteState, SensorReadings]:
        return step_suite(state, truth, self.params, ground_altitude_m=self.ground_altitude_m,
                          atmosphere=self.atmosphere)
