"""Tests for airdrop_sim.analysis.modes: naming of the linearised channels' eigenvalues.

The naming logic is exercised on hand-made A matrices whose eigenstructure is known by
construction, so these tests do not depend on any preset.  Each channel's matrix is

    A_channel = T  blockdiag(B_1, B_2, ...)  T^-1

where every B_k is a 2x2 block [[s, w], [-w, s]] (eigenvalues s +/- i w) or a diagonal
pair of real roots, and the columns of T say which physical coordinates each block
moves (for instance "canopy and payload pitch together" or "payload pitch against the
canopy").  The eigenvectors of A are then T times those of the blocks, which is what
``modes.py`` reads to tell the relative-motion modes from the rigid ones.

One check at the end runs on the GPDAS preset at sea level: stability of every mode
but the heading root, and that the JSON periods agree with the eigenvalues of A.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from airdrop_sim.analysis.linearise import LATERAL, LONGITUDINAL, Linearisation
from airdrop_sim.analysis.modes import Mode, flight_modes, mode_by_name

# Local coordinate order inside each channel (see linearise.LONGITUDINAL / LATERAL).
U, W, QC, THC, QB, THB = range(6)
V, PC, RC, PHC, PSC, PB, RB, PHB, PSB = range(9)

TRIM_VELOCITY_FRD_MPS = (15.5, 0.0, 2.6)     # only its norm (sideslip scaling) is used


def _pair(sigma: float, omega: float) -> np.ndarray:
    """2x2 real block with eigenvalues sigma +/- i omega."""
    return np.array([[sigma, omega], [-omega, sigma]])


def _reals(lam1: float, lam2: float) -> np.ndarray:
    return np.diag([lam1, lam2])


def _block_diag(*blocks: np.ndarray) -> np.ndarray:
    n = sum(b.shape[0] for b in blocks)
    out = np.zeros((n, n))
    k = 0
    for b in blocks:
        m = b.shape[0]
        out[k:k + m, k:k + m] = b
        k += m
    return out


def _columns(n: int, *cols: dict) -> np.ndarray:
    """Matrix whose k-th column has the entries given in cols[k] ({index: value})."""
    t = np.zeros((n, len(cols)))
    for k, col in enumerate(cols):
        for i, value in col.items():
            t[i, k] = value
    return t


# Longitudinal modal basis: short period = both bodies pitching together, phugoid =
# speed exchange (u, w), payload pitch = payload pitching against the canopy.
T_LONG = _columns(6,
                  {QC: 1.0, QB: 1.0}, {THC: 1.0, THB: 1.0},        # block 1
                  {U: 1.0}, {W: 1.0},                              # block 2
                  {QC: -1.0, QB: 1.0}, {THC: -1.0, THB: 1.0})      # block 3 (relative)

# Lateral modal basis: heading (both bodies yawed together, 1 root), payload yaw and
# roll against the canopy, a sideslip/yaw-rate "dutch roll" block (no bank) and a
# roll-rate/bank "roll-spiral" block (no sideslip).
T_LAT = _columns(9,
                 {PSC: 1.0, PSB: 1.0},                             # heading
                 {RC: -1.0, RB: 1.0}, {PSC: -1.0, PSB: 1.0},       # relative yaw
                 {PC: -1.0, PB: 1.0}, {PHC: -1.0, PHB: 1.0},       # relative roll
                 {V: 1.0}, {RC: 1.0, RB: 1.0},                     # sideslip + yaw rate
                 {PC: 1.0, PB: 1.0}, {PHC: 1.0, PHB: 1.0})         # roll rate + bank


def _channel(t: np.ndarray, *blocks: np.ndarray) -> np.ndarray:
    return t @ _block_diag(*blocks) @ np.linalg.inv(t)


def make_linearisation(a_long: np.ndarray, a_lat: np.ndarray) -> Linearisation:
    """A block-diagonal 15x15 Linearisation with the given channel matrices."""
    a = np.zeros((15, 15))
    a[np.ix_(LONGITUDINAL, LONGITUDINAL)] = a_long
    a[np.ix_(LATERAL, LATERAL)] = a_lat
    z0 = np.zeros(15)
    z0[0:3] = TRIM_VELOCITY_FRD_MPS
    return Linearisation(a=a, b=np.zeros((15, 2)), z0=z0, coupling=0.0)


# A reference case: aircraft-like longitudinal channel, two oscillatory lateral pairs.
SHORT_PERIOD = (-1.5, 3.2)
PHUGOID = (-0.12, 0.57)
PAYLOAD_PITCH = (-1.2, 10.7)
PAYLOAD_YAW = (-0.9, 2.9)
PAYLOAD_ROLL = (-1.7, 7.6)
DUTCH_ROLL = (-0.4, 3.5)
ROLL_SPIRAL = (-0.25, 0.5)


def _long_reference() -> np.ndarray:
    return _channel(T_LONG, _pair(*SHORT_PERIOD), _pair(*PHUGOID), _pair(*PAYLOAD_PITCH))


def _lat(heading: float, dutch_block: np.ndarray, roll_block: np.ndarray) -> np.ndarray:
    return _channel(T_LAT, np.array([[heading]]), _pair(*PAYLOAD_YAW), _pair(*PAYLOAD_ROLL),
                    dutch_block, roll_block)


def _by_name(lin: Linearisation) -> dict[str, Mode]:
    modes = flight_modes(lin)
    names = [m.name for m in modes]
    assert len(names) == len(set(names)), f'duplicate mode names: {names}'
    return {m.name: m for m in modes}


def _assert_pair(mode: Mode, sigma: float, omega: float) -> None:
    lam = complex(sigma, omega)
    assert mode.oscillatory
    assert mode.eigenvalue.real == pytest.approx(sigma, abs=1e-9)
    assert mode.eigenvalue.imag == pytest.approx(omega, abs=1e-9)    # upper half-plane member
    assert mode.period_s == pytest.approx(2 * math.pi / omega, rel=1e-9)
    assert mode.damping == pytest.approx(-sigma / abs(lam), rel=1e-9)


def _assert_real(mode: Mode, lam: float) -> None:
    assert not mode.oscillatory
    assert mode.eigenvalue.real == pytest.approx(lam, abs=1e-9)
    assert mode.eigenvalue.imag == 0.0
    assert mode.period_s is None
    assert mode.damping == (1.0 if lam < 0 else -1.0)
    assert mode.time_constant_s == pytest.approx(-1.0 / lam, rel=1e-9)


# --- longitudinal channel -------------------------------------------------------------------


def test_longitudinal_names_periods_and_damping():
    lin = make_linearisation(_long_reference(), _lat(0.0, _pair(*DUTCH_ROLL), _pair(*ROLL_SPIRAL)))
    modes = _by_name(lin)
    _assert_pair(modes['payload_pitch'], *PAYLOAD_PITCH)
    _assert_pair(modes['short_period'], *SHORT_PERIOD)
    _assert_pair(modes['phugoid'], *PHUGOID)


def test_payload_pitch_is_found_by_eigenvector_not_by_speed():
    """Make the relative-pitch pair the slowest one: it must still be payload_pitch, and
    short period / phugoid are ordered by |lambda| among the rest."""
    slow_relative = (-0.05, 0.3)
    a_long = _channel(T_LONG, _pair(*SHORT_PERIOD), _pair(*PHUGOID), _pair(*slow_relative))
    modes = _by_name(make_linearisation(a_long, _lat(0.0, _pair(*DUTCH_ROLL),
                                                     _pair(*ROLL_SPIRAL))))
    _assert_pair(modes['payload_pitch'], *slow_relative)
    _assert_pair(modes['short_period'], *SHORT_PERIOD)
    _assert_pair(modes['phugoid'], *PHUGOID)


def test_overdamped_phugoid_gives_real_roots_with_unit_damping():
    """Two real roots in place of the phugoid pair: the faster is named phugoid, the
    slower longitudinal_1; real roots have damping +1 (stable) / -1 (unstable), no period."""
    a_long = _channel(T_LONG, _pair(*SHORT_PERIOD), _reals(-0.3, 0.02), _pair(*PAYLOAD_PITCH))
    modes = _by_name(make_linearisation(a_long, _lat(0.0, _pair(*DUTCH_ROLL),
                                                     _pair(*ROLL_SPIRAL))))
    _assert_pair(modes['short_period'], *SHORT_PERIOD)
    _assert_real(modes['phugoid'], -0.3)
    _assert_real(modes['longitudinal_1'], 0.02)
    assert modes['longitudinal_1'].damping == -1.0


# --- lateral-directional channel ------------------------------------------------------------


def test_lateral_two_pairs_dutch_roll_and_roll_spiral():
    """Of two pairs, the one with sideslip and no bank is the dutch roll, even though
    here it is also the faster; the heading root is the zero one."""
    lin = make_linearisation(_long_reference(), _lat(0.0, _pair(*DUTCH_ROLL), _pair(*ROLL_SPIRAL)))
    modes = _by_name(lin)
    assert abs(modes['heading'].eigenvalue) < 1e-12
    assert modes['heading'].period_s is None
    _assert_pair(modes['payload_yaw'], *PAYLOAD_YAW)
    _assert_pair(modes['payload_roll'], *PAYLOAD_ROLL)
    _assert_pair(modes['dutch_roll'], *DUTCH_ROLL)
    _assert_pair(modes['roll_spiral'], *ROLL_SPIRAL)
    assert set(modes) == {'payload_pitch', 'short_period', 'phugoid', 'heading', 'payload_yaw',
                          'payload_roll', 'dutch_roll', 'roll_spiral'}


def test_dutch_roll_is_chosen_by_sideslip_per_bank_not_by_speed():
    """Swap the frequencies: the sideslip pair is now the slow one and still dutch_roll."""
    slow_dutch, fast_roll = (-0.1, 0.4), (-0.8, 4.0)
    modes = _by_name(make_linearisation(_long_reference(),
                                        _lat(0.0, _pair(*slow_dutch), _pair(*fast_roll))))
    _assert_pair(modes['dutch_roll'], *slow_dutch)
    _assert_pair(modes['roll_spiral'], *fast_roll)


def test_single_slow_pair_is_roll_spiral_with_overdamped_dutch_roll():
    """The GPDAS pattern: one pair slower than both real roots is the coupled roll-spiral;
    the real roots are the halves of an overdamped dutch roll (faster first)."""
    lin = make_linearisation(_long_reference(),
                             _lat(0.0, _reals(-4.8, -12.4), _pair(*ROLL_SPIRAL)))
    modes = _by_name(lin)
    _assert_pair(modes['roll_spiral'], *ROLL_SPIRAL)
    _assert_real(modes['dutch_roll_fast'], -12.4)
    _assert_real(modes['dutch_roll_slow'], -4.8)
    assert not {'dutch_roll', 'roll', 'spiral'} & set(modes)


def test_single_fast_pair_is_dutch_roll_with_real_roll_and_spiral():
    """One pair not slower than both real roots is the dutch roll; the real roots are roll
    (the faster) and spiral, here slightly unstable (damping -1)."""
    lin = make_linearisation(_long_reference(),
                             _lat(0.0, _pair(*DUTCH_ROLL), _reals(0.01, -4.0)))
    modes = _by_name(lin)
    _assert_pair(modes['dutch_roll'], *DUTCH_ROLL)
    _assert_real(modes['roll'], -4.0)
    _assert_real(modes['spiral'], 0.01)
    assert modes['spiral'].damping == -1.0
    assert 'roll_spiral' not in modes


def test_all_real_lateral_roots_are_roll_and_spiral_plus_extras():
    """No oscillatory pair left after the payload modes: the two fastest real roots are
    roll and spiral and the rest numbered lateral_k."""
    lin = make_linearisation(_long_reference(),
                             _lat(0.0, _reals(-0.5, -12.0), _reals(-3.0, -0.1)))
    modes = _by_name(lin)
    _assert_real(modes['roll'], -12.0)
    _assert_real(modes['spiral'], -3.0)
    _assert_real(modes['lateral_1'], -0.5)
    _assert_real(modes['lateral_2'], -0.1)


def test_imaginary_part_below_threshold_counts_as_real():
    """|Im| <= 1e-6 is a real root: damping +/-1 and no period."""
    mode = Mode('x', complex(-0.3, 5e-7))
    assert not mode.oscillatory
    assert mode.period_s is None
    assert mode.damping == 1.0
    assert Mode('y', complex(0.3, 0.0)).damping == -1.0


# --- JSON form and lookup -------------------------------------------------------------------


def test_json_form():
    lin = make_linearisation(_long_reference(),
                             _lat(0.0, _reals(-4.8, -12.4), _pair(*ROLL_SPIRAL)))
    modes = flight_modes(lin)
    for mode in modes:
        data = mode.to_json()
        assert {'name', 'period_s', 'damping', 'eigenvalue'} <= set(data)
        assert data['name'] == mode.name
        re, im = data['eigenvalue']
        assert isinstance(re, float) and isinstance(im, float)
        assert (re, im) == (mode.eigenvalue.real, mode.eigenvalue.imag)
        if mode.oscillatory:
            assert im > 0
            assert data['period_s'] == pytest.approx(2 * math.pi / abs(im), rel=1e-12)
            assert data['damping'] == pytest.approx(-re / math.hypot(re, im), rel=1e-12)
        else:
            assert data['period_s'] is None
            expected = 0.0 if abs(re) < 1e-9 else (1.0 if re < 0 else -1.0)
            assert data['damping'] == expected
    sp = mode_by_name(modes, 'short_period').to_json()
    assert sp['eigenvalue'] == pytest.approx(list(SHORT_PERIOD), abs=1e-9)
    assert sp['period_s'] == pytest.approx(2 * math.pi / SHORT_PERIOD[1], rel=1e-9)


def test_mode_by_name_unknown_raises_key_error():
    modes = flight_modes(make_linearisation(_long_reference(),
                                            _lat(0.0, _pair(*DUTCH_ROLL), _pair(*ROLL_SPIRAL))))
    assert mode_by_name(modes, 'phugoid').name == 'phugoid'
    with pytest.raises(KeyError, match='spiral_divergence'):
        mode_by_name(modes, 'spiral_divergence')


# --- GPDAS at sea level ---------------------------------------------------------------------


@pytest.fixture(scope='module')
def gpdas_sea_level():
    from airdrop_sim.analysis.linearise import linearise
    from airdrop_sim.analysis.trim import trim_glide
    from airdrop_sim.model.presets import load_params
    from airdrop_sim.model.simulate import Plant

    plant = Plant.build(load_params('gpdas'))
    lin = linearise(plant, trim_glide(plant, 0.0, 0.0))
    return lin, flight_modes(lin)


def test_gpdas_sea_level_every_mode_stable_but_heading(gpdas_sea_level):
    lin, modes = gpdas_sea_level
    scale = float(np.max(np.abs(np.linalg.eigvals(lin.a))))
    heading = mode_by_name(modes, 'heading')
    assert abs(heading.eigenvalue) < 1e-9 * scale
    for mode in modes:
        if mode.name != 'heading':
            assert mode.eigenvalue.real < 0, f'{mode.name} unstable: {mode.eigenvalue}'
    # the named modes account for all 15 eigenvalues (pairs count twice) ...
    assert sum(2 if m.oscillatory else 1 for m in modes) == 15
    # ... and A has exactly one root that is not in the open left half-plane
    eig = np.linalg.eigvals(lin.a)
    assert np.sum(eig.real >= -1e-9 * scale) == 1


def test_gpdas_sea_level_json_periods_match_eigenvalues_of_a(gpdas_sea_level):
    lin, modes = gpdas_sea_level
    eig = np.linalg.eigvals(lin.a)
    for mode in modes:
        data = mode.to_json()
        lam = complex(*data['eigenvalue'])
        nearest = eig[np.argmin(np.abs(eig - lam))]
        assert abs(nearest - lam) < 1e-8 * max(1.0, abs(lam)), mode.name
        if mode.oscillatory:
            assert data['period_s'] == pytest.approx(2 * math.pi / abs(nearest.imag), rel=1e-8)
        else:
            assert data['period_s'] is None
