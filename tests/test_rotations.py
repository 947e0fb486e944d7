"""Rotation helpers against each other and against what a rotation must do."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from sketchmo.core.model.rotations import (euler_to_matrix, matrix_to_euler, matrix_to_quat,
                                           quat_multiply, quat_slerp, quat_to_matrix)


@pytest.mark.parametrize("order", ["ZYX", "XYZ", "YXZ", "ZXY", "XZY", "YZX"])
def test_euler_round_trip_every_order(order):
    angles = np.random.default_rng(3).uniform(-3.0, 3.0, (200, 3))
    m = euler_to_matrix(angles, order)
    np.testing.assert_allclose(euler_to_matrix(matrix_to_euler(m, order), order), m, atol=1e-12)


def test_gimbal_lock_is_exact_and_silent():
    m = euler_to_matrix(np.array([[0.3, np.pi / 2, 0.2]]), "ZYX")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a warning here would reach the user as a file note
        back = matrix_to_euler(m, "ZYX")
    np.testing.assert_allclose(euler_to_matrix(back, "ZYX"), m, atol=1e-9)
    assert back[0, 2] == 0.0


def test_slerp_walks_the_short_arc_at_constant_speed():
    rng = np.random.default_rng(5)
    a = matrix_to_quat(euler_to_matrix(rng.uniform(-3, 3, (50, 3)), "ZYX"))
    b = matrix_to_quat(euler_to_matrix(rng.uniform(-3, 3, (50, 3)), "XYZ"))
    b[::2] *= -1  # the same rotations written with the other sign
    np.testing.assert_allclose(np.abs(np.sum(quat_slerp(a, b, 0.0) * a, -1)), 1, atol=1e-12)
    np.testing.assert_allclose(np.abs(np.sum(quat_slerp(a, b, 1.0) * b, -1)), 1, atol=1e-12)

    def angle(p, q):
        return 2 * np.arccos(np.clip(np.abs(np.sum(p * q, -1)), 0, 1))

    mid = quat_slerp(a, b, 0.25)
    np.testing.assert_allclose(angle(a, mid), angle(a, b) / 4, atol=1e-9)
    assert np.all(angle(a, b) <= np.pi + 1e-12)  # never the long way round
    # one end may broadcast against many
    assert quat_slerp(a[:1], b, np.full(50, 0.5)).shape == (50, 4)


def test_quaternion_matrix_and_product_agree():
    rng = np.random.default_rng(8)
    q1 = matrix_to_quat(euler_to_matrix(rng.uniform(-3, 3, (4, 6, 3)), "ZXY"))
    q2 = matrix_to_quat(euler_to_matrix(rng.uniform(-3, 3, (4, 6, 3)), "YZX"))
    assert np.all(q1[..., 0] >= 0)
    np.testing.assert_allclose(quat_to_matrix(quat_multiply(q1, q2)),
                               quat_to_matrix(q1) @ quat_to_matrix(q2), atol=1e-12)
