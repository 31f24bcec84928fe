"""The shared input checks with dataclass-style messages: ``SteadyWind.speed_mps must ...``."""
from __future__ import annotations

from airdrop_sim import checks


def finite(owner: str, field: str, value: object) -> float:
    return checks.finite(owner, field, value, sep='.')


def non_negative(owner: str, field: str, value: object) -> float:
    return checks.non_negative(owner, field, value, sep='.')


def positive(owner: str, field: str, value: object) -> float:
    return checks.positive(owner, field, value, sep='.')
