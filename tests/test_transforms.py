"""The matrix builders against OpenGL's and GLU's definitions, written out."""

from __future__ import annotations

import math

import numpy as np
import pytest

from glsl_fixedfunc.model import transforms as t


def test_look_at_maps_eye_to_origin_and_target_to_minus_z():
    m = t.look_at([1.0, 2.0, 3.0], [0.0, 0.5, 0.0], [0.0, 1.0, 0.0])
    assert np.allclose(m @ [1, 2, 3, 1], [0, 0, 0, 1])
    d = math.dist([1, 2, 3], [0, 0.5, 0])
    assert np.allclose(m @ [0, 0.5, 0, 1], [0, 0, -d, 1])
    assert np.allclose(m[:3, :3] @ m[:3, :3].T, np.eye(3))  # a rotation


def test_perspective_is_glu_perspective():
    f = 1 / math.tan(math.radians(45) / 2)
    n, fa = 0.1, 100.0
    want = np.array(
        [
            [f / 1.5, 0, 0, 0],
            [0, f, 0, 0],
            [0, 0, (fa + n) / (n - fa), 2 * fa * n / (n - fa)],
            [0, 0, -1, 0],
        ]
    )
    assert np.allclose(t.perspective(45, 1.5, n, fa), want)


def test_ortho_is_gl_ortho():
    m = t.ortho(-1, 2, -3, 4, 0.5, 10)
    assert np.allclose(m @ [-1, -3, -0.5, 1], [-1, -1, -1, 1])
    assert np.allclose(m @ [2, 4, -10, 1], [1, 1, 1, 1])


def test_rotate_is_counter_clockwise_about_the_axis():
    assert np.allclose(t.rotate(90, 0, 0, 1) @ [1, 0, 0, 1], [0, 1, 0, 1])
    assert np.allclose(t.rotate(90, 0, 0, 2) @ [0, 1, 0, 1], [-1, 0, 0, 1])  # axis unnormalized
    r = t.rotate(30, 1, 2, 3)
    assert np.allclose(r[:3, :3] @ np.array([1, 2, 3]), [1, 2, 3])  # the axis stays
    with pytest.raises(ValueError, match="rotation axis must not be zero"):
        t.rotate(10, 0, 0, 0)


def test_mul_f32_sums_left_to_right_in_float32():
    a = np.random.default_rng(1).normal(size=(4, 4))
    b = np.random.default_rng(2).normal(size=(4, 4))
    got = t.mul_f32(a, b)
    a32, b32 = a.astype(np.float32), b.astype(np.float32)
    acc = ((a32[0, 0] * b32[0, 0] + a32[0, 1] * b32[1, 0]) + a32[0, 2] * b32[2, 0]) + a32[
        0, 3
    ] * b32[3, 0]
    assert got.dtype == np.float32 and got[0, 0] == np.float32(acc)
    assert np.allclose(got, a @ b, atol=1e-5)


def test_rescale_factor_of_a_uniform_scale():
    # scale s: normals come out of the inverse transpose 1/s too long; f = s fixes them
    assert math.isclose(t.rescale_factor(t.scale(0.5, 0.5, 0.5)), 0.5)
    m = t.scale(2, 2, 2) @ t.rotate(30, 1, 1, 0)
    f = t.rescale_factor(m)
    assert math.isclose(f, 2.0)
    n = t.normal_matrix(m) @ np.array([0.0, 0.6, 0.8])
    assert math.isclose(float(np.linalg.norm(n * f)), 1.0)


def test_unit_scales_vectors_and_rows_and_leaves_zero_alone():
    from glsl_fixedfunc.model.transforms import unit

    assert np.allclose(unit([3.0, 0.0, 4.0]), [0.6, 0.0, 0.8])
    assert np.array_equal(unit([0.0, 0.0, 0.0]), [0.0, 0.0, 0.0])
    rows = unit(np.array([[0.0, 2.0, 0.0], [0.0, 0.0, 0.0], [1.0, 1.0, 0.0]]))
    assert np.allclose(rows, [[0, 1, 0], [0, 0, 0], [2**-0.5, 2**-0.5, 0]])


def test_matrix_tuple_gives_rows_of_plain_floats():
    from glsl_fixedfunc.model.transforms import matrix_tuple

    m = matrix_tuple(np.arange(16, dtype=np.float32).reshape(4, 4))
    assert m[1] == (4.0, 5.0, 6.0, 7.0)
    assert all(type(x) is float for row in m for x in row)
