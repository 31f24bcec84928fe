"""Apparent (added) mass of an arched ram-air canopy, per unit air density.

Two published estimates, both for a canopy of constant chord and thickness
whose span is bent into a circular arc:

* Lissaman & Brown 1993, AIAA-93-1236 (``lissaman_brown``): six diagonal
  terms, all lumped at one point.
* Barrows 2002, "Apparent mass of parafoils with spanwise camber", J. Aircraft
  39(3) (``barrows``): the same six terms for a flat wing, corrected for the
  arc, with the lateral/roll pair acting about a *roll centre* that differs
  from the *pitch centre* where the translational terms act.

Conventions used throughout:

* span ``b`` is the PROJECTED span (tip to tip, straight line); chord ``c``;
  thickness ``t`` is absolute [m] (not a ratio); arc height ``a`` (``h`` in
  Barrows) is measured from the arc top (mid-span) to the tips [m].
* a* = a/b, t* = t/c, AR = b/c, S = b c.
* Canopy frame FRD: x forward along the chord, y right along the span, z down.
  The arc top is the mid-span point of the arc; the arc's centre (the line
  confluence point for a canopy on lines of equal length) lies on the z axis
  one arc radius below it. Centres are given as distances below the arc top.

Every result is per unit density: multiply by rho [kg/m^3] to get kg and
kg m^2. Pure functions of plain floats; nothing here holds state.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    'ApparentMassPerDensity',
    'ArcGeometry',
    'arc_geometry',
    'barrows',
    'lissaman_brown',
]

# Barrows' "correction factors for three-dimensional effects" (his Eqs. 34-35).
BARROWS_K_A = 0.85
BARROWS_K_B = 1.0

# Below this half-angle [rad], 1 - sin(x)/x is evaluated by its Taylor series
# to avoid cancellation (truncation error ~x^6/5040, negligible here).
_SERIES_HALF_ANGLE_RAD = 1e-3


@dataclass(frozen=True, slots=True)
class ApparentMassPerDensity:
    """Apparent (added) mass of an arched canopy per unit air density; multiply by rho [kg/m^3].

    Canopy frame FRD (x forward along the chord, y right along the span, z down).

    Attributes:
        translational_m3: (A, B, C) along (x, y, z) [m^3]; kg after * rho.
        rotational_m5: (I_A, I_B, I_C) about (roll x, pitch y, yaw z) [m^5];
            kg m^2 after * rho.
        pitch_center_below_arc_top_m: distance [m] along +z (down) from the
            arc top to the point where the translational terms act and about
            which I_B is taken. Positive means below the arc top, towards the
            arc centre (confluence point).
        roll_center_below_arc_top_m: the same for the point about which I_A is
            taken [m]. Barrows: at or below the pitch centre. Lissaman-Brown
            lump everything at one point, so it equals the pitch centre.
            (I_C is about the z axis, on which both centres lie.)
        model: 'lissaman_brown' or 'barrows'.
    """

    translational_m3: tuple[float, float, float]
    rotational_m5: tuple[float, float, float]
    pitch_center_below_arc_top_m: float
    roll_center_below_arc_top_m: float
    model: str


@dataclass(frozen=True, slots=True)
class ArcGeometry:
    """Circular arc of radius R centred at the confluence point, projected span b = 2 R sin(Theta).

    Attributes:
        span_m: projected span b, tip to tip [m].
        line_radius_m: arc radius R (line length from the confluence point) [m].
        half_angle_rad: arc half-angle Theta, centre line to tip, seen from the centre [rad].
        arc_height_m: height of the arc top above the tips, R (1 - cos Theta) [m].
        anhedral_rad: angle of the straight line from the arc top to a tip below
            the horizontal, Theta / 2 [rad].
        arc_length_m: length along the arc, tip to tip, 2 R Theta [m].
        centroid_from_center_m: distance of the arc's centroid above the arc
            centre, R sin(Theta) / Theta [m].
    """

    span_m: float
    line_radius_m: float
    half_angle_rad: float
    arc_height_m: float
    anhedral_rad: float
    arc_length_m: float
    centroid_from_center_m: float


def _finite(name: str, value: float) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f'{name}={value!r} is not a number') from None
    if not math.isfinite(x):
        raise ValueError(f'{name}={value!r} must be finite')
    return x


def _positive(name: str, value: float) -> float:
    x = _finite(name, value)
    if not x > 0.0:
        raise ValueError(f'{name}={value!r} must be > 0')
    return x


def _check_canopy(span_m, chord_m, thickness_m, arc_height_m):
    """Validate the four canopy dimensions; return them as floats."""
    b = _positive('span_m', span_m)
    c = _positive('chord_m', chord_m)
    t = _positive('thickness_m', thickness_m)
    a = _finite('arc_height_m', arc_height_m)
    if not t < c:
        raise ValueError(f'thickness_m={thickness_m!r} must be less than chord_m={chord_m!r}')
    if not 0.0 <= a < 0.5 * b:
        raise ValueError(
            f'arc_height_m={arc_height_m!r} must be >= 0 (0 is a flat wing) and less than '
            f'span_m/2 = {0.5 * b!r} (a semicircle)')
    return b, c, t, a


def _one_minus_sinc(x_rad: float) -> float:
    """1 - sin(x)/x, accurate for small x [-]."""
    if abs(x_rad) < _SERIES_HALF_ANGLE_RAD:
        x2 = x_rad * x_rad
        return x2 / 6.0 - x2 * x2 / 120.0
    return 1.0 - math.sin(x_rad) / x_rad


def _arc_from_height(span_m: float, arc_height_m: float) -> tuple[float, float, float]:
    """Arc through tips and top: (curvature [1/m], half-angle [rad], centroid below top [m]).

    The chord from the arc top to a tip makes half the arc half-angle with the
    horizontal, so Theta = 2 atan(2 a / b); curvature 1/R = 2 a / (b^2/4 + a^2).
    A flat wing (a = 0) has zero curvature and its centroid on the arc.
    """
    if arc_height_m == 0.0:
        return 0.0, 0.0, 0.0
    half_span = 0.5 * span_m
    half_angle = 2.0 * math.atan(arc_height_m / half_span)
    curvature = 2.0 * arc_height_m / (half_span * half_span + arc_height_m * arc_height_m)
    centroid_below_top = _one_minus_sinc(half_angle) / curvature   # R (1 - sin(Theta)/Theta)
    return curvature, half_angle, centroid_below_top


def arc_geometry(span_m: float, line_radius_m: float) -> ArcGeometry:
    """Arc of radius line_radius_m [m] about the confluence point with projected span span_m [m].

    Raises ValueError naming the argument when an input is not finite or <= 0,
    or when line_radius_m < span_m / 2 (no arc of that radius reaches both tips).
    """
    b = _positive('span_m', span_m)
    r = _positive('line_radius_m', line_radius_m)
    if r < 0.5 * b:
        raise ValueError(
            f'line_radius_m={line_radius_m!r} is less than span_m/2 = {0.5 * b!r}: '
            'no circular arc of that radius spans the tips')
    half_angle = math.asin(min(1.0, 0.5 * b / r))
    return ArcGeometry(
        span_m=b,
        line_radius_m=r,
        half_angle_rad=half_angle,
        arc_height_m=2.0 * r * math.sin(0.5 * half_angle) ** 2,   # = R (1 - cos Theta)
        anhedral_rad=0.5 * half_angle,
        arc_length_m=2.0 * r * half_angle,
        centroid_from_center_m=r * (1.0 - _one_minus_sinc(half_angle)),
    )


def lissaman_brown(
    span_m: float,
    chord_m: float,
    thickness_m: float,
    arc_height_m: float,
    *,
    aspect_ratio: float | None = None,
) -> ApparentMassPerDensity:
    """Lissaman & Brown (1993) apparent mass per unit density [m^3, m^5], canopy frame FRD.

    Args:
        span_m: projected span b [m]. chord_m: chord c [m].
        thickness_m: canopy thickness t [m], < chord. arc_height_m: arc height a [m], 0 <= a < b/2.
        aspect_ratio: overrides AR = b/c in the AR terms only; for reproducing
            published tables that used another AR (Slegers & Costello 2003 use 3
            for a 6 ft x 2.5 ft canopy). Default b/c.

    All terms are placed at one point, the centroid of the circular arc through
    the tips and the arc top (this placement is our choice; the formulas carry
    no location).
    """
    b, c, t, a = _check_canopy(span_m, chord_m, thickness_m, arc_height_m)
    ar = b / c if aspect_ratio is None else _positive('aspect_ratio', aspect_ratio)
    ar_factor = ar / (1.0 + ar)
    a_star = a / b
    t_star = t / c
    # Lissaman & Brown 1993 as transcribed in public code (yuliangzhong/
    # 6dof_parafoil_simulation ImIiCompute.m; eugeneman418/9-DoF-Parafoil-Simulation
    # nine-dof.ipynb, which agree). Their B is written 0.267 (1 + 2 a*^2/t*^2 AR^2
    # (1 - t*^2)) t^2 c; multiplying out, a*^2/t*^2 AR^2 t^2 = a^2, the form used here.
    translational = (
        0.666 * (1.0 + 8.0 / 3.0 * a_star ** 2) * t ** 2 * b,
        0.267 * (t ** 2 + 2.0 * a ** 2 * (1.0 - t_star ** 2)) * c,
        0.785 * math.sqrt(1.0 + 2.0 * a_star ** 2 * (1.0 - t_star ** 2)) * ar_factor * c ** 2 * b,
    )
    rotational = (
        0.055 * ar_factor * c ** 2 * b ** 3,
        0.0308 * ar_factor * (1.0 + math.pi / 6.0 * (1.0 + ar) * ar * a_star ** 2 * t_star ** 2)
        * c ** 4 * b,
        0.0555 * (1.0 + 8.0 * a_star ** 2) * t ** 2 * b ** 3,
    )
    _, _, centroid_below_top = _arc_from_height(b, a)
    return ApparentMassPerDensity(
        translational_m3=translational,
        rotational_m5=rotational,
        pitch_center_below_arc_top_m=centroid_below_top,
        roll_center_below_arc_top_m=centroid_below_top,
        model='lissaman_brown',
    )


def barrows(
    span_m: float, chord_m: float, thickness_m: float, arc_height_m: float,
) -> ApparentMassPerDensity:
    """Barrows (2002) apparent mass per unit density [m^3, m^5], canopy frame FRD.

    Args as ``lissaman_brown`` (projected span, absolute thickness, arc height
    0 <= a < b/2). A, B, C and I_B act at the pitch centre (the arc centroid);
    I_A is about the roll centre, which lies between the pitch centre and the
    arc centre; both are returned as depths below the arc top.
    """
    b, c, t, h = _check_canopy(span_m, chord_m, thickness_m, arc_height_m)
    ar = b / c
    ar_factor = ar / (1.0 + ar)
    area = b * c
    h_star = h / b

    # Sources, read and restated (not copied): pfheatwole/thesis
    # source/derivations.rst, section "Barrows Formulation" (Barrows Eqs. 34-55),
    # and the implementation in pfheatwole/glidersim
    # src/pfh/glidersim/paraglider_wing.py, ParagliderWing._compute_apparent_mass_properties.
    # Flat wing of the same volume (Barrows Eqs. 34-39):
    mf11 = BARROWS_K_A * math.pi * t ** 2 * b / 4.0
    mf22 = BARROWS_K_B * math.pi * t ** 2 * c / 4.0
    mf33 = ar_factor * math.pi * c ** 2 * b / 4.0
    if11 = 0.055 * ar_factor * b * area ** 2
    if22 = 0.0308 * ar_factor * c ** 3 * area
    # (I_f33 = 0.055 b^3 t^2 is the h = 0 case of I33 below.)

    # Arc through the tips and top: radius r = 1/kappa, half-angle Theta.
    kappa, half_angle, pc_below_top = _arc_from_height(b, h)
    sinc = 1.0 - _one_minus_sinc(half_angle)          # sin(Theta)/Theta, 1 when flat

    # Pitch centre at the arc centroid, r sin(Theta)/Theta above the arc centre
    # (Barrows Eq. 44). Roll centre on the same line, a fraction
    #   alpha = z_RC / z_PC = m_f22 / (m_f22 + I_f11 / r^2)
    # of the way from the arc centre up to the pitch centre (Eq. 50). The thesis
    # text prints Eq. 50 with a leading minus sign; glidersim's code has none, and
    # we follow the code: with the minus the roll centre would sit about r BELOW
    # the confluence point and would run off to infinity instead of onto the
    # canopy as the arc flattens. (The sign does not enter m22 or I11, which use
    # squares.) Everything is written with kappa = 1/r so that h = 0 is exact.
    m22_sinc2 = mf22 + if11 * kappa ** 2              # m22 sinc^2 = m_f22 + I_f11/r^2
    alpha = mf22 / m22_sinc2
    r_one_minus_alpha = if11 * kappa / m22_sinc2      # (1 - alpha) r [m]; 0 when flat
    # Arched wing (Barrows Eqs. 51-55). The notes' I11 is garbled; the correct form is
    #   I11 = (z_PC/RC / z_PC/C)^2 r^2 m_f22 + (z_RC/C / z_PC/C)^2 I_f11
    #       = (1 - alpha)^2 r^2 m_f22 + alpha^2 I_f11,
    # with z_PC/RC = z_PC/C - z_RC/C the pitch centre measured from the roll centre.
    m11 = BARROWS_K_A * (1.0 + 8.0 / 3.0 * h_star ** 2) * math.pi * t ** 2 * b / 4.0
    m22 = m22_sinc2 / sinc ** 2                       # (r^2 m_f22 + I_f11) / z_PC/C^2
    m33 = mf33
    i11 = mf22 * r_one_minus_alpha ** 2 + alpha ** 2 * if11
    i22 = if22
    i33 = 0.055 * (1.0 + 8.0 * h_star ** 2) * b ** 3 * t ** 2

    # Depths below the arc top: the arc centre is r below it, the roll centre
    # alpha r sinc above the arc centre, so depth = r (1 - alpha) + alpha * pc_depth.
    rc_below_top = r_one_minus_alpha + alpha * pc_below_top
    return ApparentMassPerDensity(
        translational_m3=(m11, m22, m33),
        rotational_m5=(i11, i22, i33),
        pitch_center_below_arc_top_m=pc_below_top,
        roll_center_below_arc_top_m=rc_below_top,
        model='barrows',
    )
