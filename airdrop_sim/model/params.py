"""Physical parameters of the canopy + payload system, as frozen dataclasses.

Field names carry units; the constraints in each field's metadata are checked once,
when a preset is loaded (``airdrop_sim.model.presets``).  Aerodynamic coefficients
follow the usual lumped parafoil model (Slegers & Costello 2003; Yakimenko 2015):
lift, drag and side force at the canopy reference point, moments about that point,
rates non-dimensionalised by b/2V (roll, yaw) and c/2V (pitch).  Brake inputs are
fractions of the full stroke: symmetric ``delta_s = (left + right) / 2`` and asymmetric
``delta_a = right - left`` (positive: right brake, right turn).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from airdrop_sim.hardware.steering import SteeringParams
from airdrop_sim.params_io import ParameterError, spec


def _f(**kw):
    return field(metadata=spec(**kw))


@dataclass(frozen=True)
class CanopyAero:
    """Canopy aerodynamic coefficients (reference area span x chord)."""

    c_lift_0: float = _f()
    c_lift_alpha_per_rad: float = _f(gt=0.0)
    c_lift_brake_sym: float = _f()
    c_drag_0: float = _f(gt=0.0)
    c_drag_alpha2_per_rad2: float = _f(ge=0.0)
    c_drag_brake_sym: float = _f(ge=0.0)
    c_side_beta_per_rad: float = _f(le=0.0)
    c_roll_beta_per_rad: float = _f()
    c_roll_p: float = _f(le=0.0)
    c_roll_r: float = _f()
    c_roll_brake_asym: float = _f()
    c_pitch_0: float = _f()
    c_pitch_alpha_per_rad: float = _f(le=0.0)
    c_pitch_q: float = _f(le=0.0)
    c_pitch_brake_sym: float = _f()
    c_yaw_beta_per_rad: float = _f()
    c_yaw_p: float = _f()
    c_yaw_r: float = _f(le=0.0)
    c_yaw_brake_asym: float = _f(gt=0.0)


@dataclass(frozen=True)
class Canopy:
    """Canopy geometry, mass and rigging.  The canopy body includes its suspension lines."""

    span_m: float = _f(gt=0.0)
    chord_m: float = _f(gt=0.0)
    thickness_m: float = _f(gt=0.0)
    line_length_m: float = _f(gt=0.0, doc='confluence point to canopy: the arc radius')
    rigging_angle_deg: float = _f(ge=-30.0, le=30.0,
                                  doc='canopy chord nose-down relative to the normal of the lines')
    mass_kg: float = _f(gt=0.0, doc='fabric + lines')
    line_mass_fraction: float = _f(ge=0.0, lt=1.0)
    line_count: int = _f(ge=1)
    line_diameter_m: float = _f(gt=0.0)
    line_drag_coefficient: float = _f(ge=0.0)
    cell_volume_factor: float = _f(ge=0.0, le=1.0,
                                   doc='enclosed volume / (span chord thickness)')
    apparent_mass_model: str = _f(choices=('lissaman_brown', 'barrows', 'none'))
    munk_moment: bool = _f()
    aero: CanopyAero = _f()

    def __post_init__(self):
        if self.thickness_m >= self.chord_m:
            raise ParameterError('canopy.thickness_m', f'must be < chord_m ({self.chord_m}), '
                                 f'got {self.thickness_m}')
        if self.line_length_m <= self.span_m / 2.0:
            raise ParameterError('canopy.line_length_m',
                                 f'must exceed span_m / 2 = {self.span_m / 2.0} for the lines '
                                 f'to reach an arched canopy, got {self.line_length_m}')

    @property
    def area_m2(self) -> float:
        return self.span_m * self.chord_m


@dataclass(frozen=True)
class Payload:
    """Payload as a uniform box hanging below the confluence point."""

    mass_kg: float = _f(gt=0.0)
    size_m: tuple[float, float, float] = _f(gt=0.0, doc='length (x), width (y), height (z)')
    joint_to_cg_m: float = _f(gt=0.0, doc='confluence point to payload mass centre, along z')
    drag_area_m2: float = _f(ge=0.0, doc='C_D * S of the payload')

    def __post_init__(self):
        if self.joint_to_cg_m < self.size_m[2] / 2.0:
            raise ParameterError('payload.joint_to_cg_m',
                                 f'must be >= half the payload height ({self.size_m[2] / 2.0}) '
                                 f'so the joint lies outside the box, got {self.joint_to_cg_m}')


@dataclass(frozen=True)
class Joint:
    """Rotational spring-damper between canopy and payload at the confluence point.

    Components act on the relative rotation vector (roll, pitch, yaw) of the payload
    with respect to the canopy.  A free swivel in roll and pitch with a twisted-riser
    yaw spring (Slegers & Costello 2003) is the usual choice.
    """

    stiffness_nm_per_rad: tuple[float, float, float] = _f(ge=0.0)
    damping_nms_per_rad: tuple[float, float, float] = _f(ge=0.0)


@dataclass(frozen=True)
class Integration:
    step_s: float = _f(gt=0.0, le=0.1)


@dataclass(frozen=True)
class ModelParams:
    """Everything the 9-DoF right-hand side needs, besides state, controls and environment."""

    name: str = _f()
    description: str = _f()
    canopy: Canopy = _f()
    payload: Payload = _f()
    joint: Joint = _f()
    integration: Integration = _f()
    gravity_mps2: float = field(default=9.80665, metadata=spec(gt=0.0))
    steering: SteeringParams = field(default_factory=SteeringParams, metadata=spec(
        doc='steering winches and drive boxes (default: the CIMSA P1 1.30 m stroke)'))

    @property
    def total_mass_kg(self) -> float:
        return self.canopy.mass_kg + self.payload.mass_kg
