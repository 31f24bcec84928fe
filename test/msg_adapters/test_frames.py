"""Frame conversions: sanity cases, matrix identities, round trips."""

import math

import numpy as np
import pytest

from msg_adapters import frames

RNG = np.random.default_rng(20261213)
QUATS = [q / np.linalg.norm(q) for q in RNG.normal(size=(25, 4))]


def euler_quat(roll, pitch, yaw):
    """FRD->NED quaternion of ZYX Euler angles (written out here, independent of frames)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])


def test_vector_sanity_cases():
    np.testing.assert_array_equal(frames.ned_to_enu([1, 2, 3]), [2, 1, -3])
    np.testing.assert_array_equal(frames.enu_to_ned([2, 1, -3]), [1, 2, 3])
    np.testing.assert_array_equal(frames.frd_to_flu([1, 2, 3]), [1, -2, -3])
    np.testing.assert_array_equal(frames.flu_to_frd([1, -2, -3]), [1, 2, 3])


def test_vector_stacks_and_exact_round_trip():
    v = RNG.normal(size=(50, 3)) * 1e4
    np.testing.assert_array_equal(frames.enu_to_ned(frames.ned_to_enu(v)), v)
    np.testing.assert_array_equal(frames.flu_to_frd(frames.frd_to_flu(v)), v)
    np.testing.assert_array_equal(frames.ned_to_enu(v), v @ frames.T_NED2ENU.T)
    np.testing.assert_array_equal(frames.frd_to_flu(v), v @ frames.T_FRD2FLU.T)


def test_nan_stays_in_its_component():
    out = frames.ned_to_enu([np.nan, 2.0, 3.0])
    assert math.isnan(out[1]) and out[0] == 2.0 and out[2] == -3.0


def test_fixed_quaternions_match_matrices():
    np.testing.assert_allclose(frames.quat_to_matrix(frames.Q_ENU_NED), frames.T_NED2ENU,
                               atol=1e-15)
    np.testing.assert_allclose(frames.quat_to_matrix(frames.Q_FRD_FLU), frames.T_FRD2FLU,
                               atol=1e-15)


def test_level_north_body_has_enu_yaw_plus_90_about_z():
    q = frames.quat_frd_ned_to_flu_enu([1.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(q, [math.sqrt(0.5), 0, 0, math.sqrt(0.5)], atol=1e-15)
    r = frames.quat_to_matrix(q)
    np.testing.assert_allclose(r, [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)


@pytest.mark.parametrize('heading_deg, yaw_deg', [(0, 90), (90, 0), (180, -90), (270, -180),
                                                  (45, 45), (135, -45)])
def test_level_body_heading_gives_enu_yaw(heading_deg, yaw_deg):
    q = frames.quat_frd_ned_to_flu_enu(euler_quat(0.0, 0.0, math.radians(heading_deg)))
    w, x, y, z = q
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    assert frames.wrap_pi(yaw - math.radians(yaw_deg)) == pytest.approx(0.0, abs=1e-12)
    assert frames.heading_ned_to_yaw_enu(math.radians(heading_deg)) == pytest.approx(
        float(frames.wrap_pi(math.radians(yaw_deg))), abs=1e-12)


def test_pitch_up_and_roll_right_in_flu():
    # Nose 30 deg up: the FLU forward axis has a positive ENU z component.
    r = frames.quat_to_matrix(frames.quat_frd_ned_to_flu_enu(euler_quat(0, math.radians(30), 0)))
    assert r[2, 0] == pytest.approx(0.5)
    # Right wing down (roll +30 deg FRD): the FLU left axis points up.
    r = frames.quat_to_matrix(frames.quat_frd_ned_to_flu_enu(euler_quat(math.radians(30), 0, 0)))
    assert r[2, 1] == pytest.approx(0.5)


@pytest.mark.parametrize('q', QUATS)
def test_attitude_matches_matrix_identity_and_round_trips(q):
    out = frames.quat_frd_ned_to_flu_enu(q)
    expected = frames.T_NED2ENU @ frames.quat_to_matrix(q) @ frames.T_FRD2FLU
    np.testing.assert_allclose(frames.quat_to_matrix(out), expected, atol=1e-14)
    np.testing.assert_allclose(frames.quat_flu_enu_to_frd_ned(out), q, atol=1e-15)
    # A body vector gives the same world vector either way.
    v_frd = np.array([1.0, -2.0, 0.5])
    np.testing.assert_allclose(frames.quat_to_matrix(out) @ frames.frd_to_flu(v_frd),
                               frames.ned_to_enu(frames.quat_to_matrix(q) @ v_frd), atol=1e-14)


def test_attitude_stack():
    qs = np.array(QUATS)
    out = frames.quat_frd_ned_to_flu_enu(qs)
    assert out.shape == (len(QUATS), 4)
    np.testing.assert_allclose(frames.quat_flu_enu_to_frd_ned(out), qs, atol=1e-15)


@pytest.mark.parametrize('q', QUATS[:10])
def test_matrix_quat_round_trip(q):
    qc = q if q[0] >= 0 else -q
    np.testing.assert_allclose(frames.matrix_to_quat(frames.quat_to_matrix(q)), qc, atol=1e-14)


def test_matrix_to_quat_180_degrees():
    np.testing.assert_allclose(frames.matrix_to_quat(frames.T_FRD2FLU), [0, 1, 0, 0], atol=1e-15)


def test_quaternion_refusals():
    with pytest.raises(ValueError, match='q_frd_ned_wxyz'):
        frames.quat_frd_ned_to_flu_enu([0, 0, 0, 0])
    with pytest.raises(ValueError, match='q_frd_ned_wxyz'):
        frames.quat_frd_ned_to_flu_enu([np.nan, 0, 0, 1])


@pytest.mark.parametrize('heading', np.linspace(-7, 7, 29))
def test_heading_yaw_round_trip(heading):
    yaw = frames.heading_ned_to_yaw_enu(heading)
    assert -math.pi <= yaw < math.pi
    back = frames.yaw_enu_to_heading_ned(yaw)
    assert 0 <= back < 2 * math.pi
    assert frames.wrap_pi(back - heading) == pytest.approx(0.0, abs=1e-12)


def test_heading_known_values():
    assert frames.heading_ned_to_yaw_enu(0.0) == pytest.approx(math.pi / 2)       # north
    assert frames.heading_ned_to_yaw_enu(math.pi / 2) == pytest.approx(0.0)       # east
    assert frames.yaw_enu_to_heading_ned(math.pi / 2) == pytest.approx(0.0)
    assert frames.yaw_enu_to_heading_ned(0.0) == pytest.approx(math.pi / 2)
    assert frames.yaw_enu_to_heading_ned(-math.pi / 2) == pytest.approx(math.pi)  # south
    np.testing.assert_allclose(frames.heading_ned_to_yaw_enu(np.array([0.0, math.pi])),
                               [math.pi / 2, -math.pi / 2])


def random_cov(n):
    a = RNG.normal(size=(n, n))
    return a @ a.T


@pytest.mark.parametrize('n', [3, 6])
def test_covariance_permutation_equals_rotation(n):
    c = random_cov(n)
    np.testing.assert_allclose(frames.covariance_ned_to_enu(c),
                               frames.rotate_covariance(c, frames.T_NED2ENU), atol=1e-14)
    np.testing.assert_allclose(frames.covariance_frd_to_flu(c),
                               frames.rotate_covariance(c, frames.T_FRD2FLU), atol=1e-14)
    np.testing.assert_array_equal(frames.covariance_enu_to_ned(frames.covariance_ned_to_enu(c)), c)
    np.testing.assert_array_equal(frames.covariance_flu_to_frd(frames.covariance_frd_to_flu(c)), c)


def test_covariance_known_values_and_flat_form():
    c = np.diag([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    c[0, 2] = c[2, 0] = 0.5        # north-down correlation
    out = frames.covariance_ned_to_enu(c)
    np.testing.assert_array_equal(np.diag(out), [2, 1, 3, 5, 4, 6])
    assert out[1, 2] == -0.5       # north-up: sign flips
    flat = frames.covariance_ned_to_enu(c.reshape(-1))
    assert flat.shape == (36,)
    np.testing.assert_array_equal(flat, out.reshape(-1))


def test_rotate_covariance_general():
    c = random_cov(3)
    r = frames.quat_to_matrix(QUATS[0])
    out = frames.rotate_covariance(c, r)
    np.testing.assert_allclose(out, r @ c @ r.T)
    np.testing.assert_allclose(np.linalg.eigvalsh(out), np.linalg.eigvalsh(c))


def test_covariance_bad_shape():
    with pytest.raises(ValueError, match='cov_ned'):
        frames.covariance_ned_to_enu(np.zeros((4, 4)))
