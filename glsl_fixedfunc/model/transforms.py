"""Matrices as OpenGL's matrix calls build them (OpenGL 2.1 section 2.11.2, GLU 1.3).

All matrices are numpy float64 arrays in row-major mathematical layout
(``M @ v`` transforms the column vector ``v``); :func:`gl_float32` gives the
column-major float32 bytes OpenGL's uniform and ``glLoadMatrixf`` take. The
GL and GLU builders are pyrr's, whose matrices (for row vectors) are the
transposes of OpenGL's: glRotate calls it (imported then); gluLookAt,
gluPerspective and glOrtho are written out here with pyrr's operations in
pyrr's order (the same values, tested against pyrr): a moving camera builds
gluLookAt every frame, where pyrr's costs ten times as much, and importing
pyrr costs a twentieth of a second of every command's start.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def unit(v: Sequence[float] | np.ndarray) -> np.ndarray:
    """``v`` scaled to unit length, row by row for a 2-D array; a zero vector (or
    row) stays zero."""
    a = np.asarray(v)
    if a.dtype.kind != "f":
        a = a.astype(np.float64)
    if a.ndim == 1:
        n = float(np.linalg.norm(a))
        return a / n if n > 0.0 else a
    n = np.linalg.norm(a, axis=-1, keepdims=True)
    return np.divide(a, n, out=np.zeros_like(a), where=n > 0)


def matrix_tuple(m: Sequence[Sequence[float]] | np.ndarray) -> tuple[tuple[float, ...], ...]:
    """A matrix as the scene model stores it: a tuple of rows of plain floats."""
    return tuple(tuple(float(x) for x in row) for row in np.asarray(m))


def identity() -> np.ndarray:
    return np.eye(4)


def translate(x: float, y: float, z: float) -> np.ndarray:
    """glTranslate."""
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def scale(x: float, y: float, z: float) -> np.ndarray:
    """glScale."""
    return np.diag([x, y, z, 1.0])


def rotate(angle_deg: float, x: float, y: float, z: float) -> np.ndarray:
    """glRotate: ``angle_deg`` degrees counter-clockwise about the axis (x, y, z)."""
    axis = np.array([x, y, z], dtype=np.float64)
    n = float(np.linalg.norm(axis))
    if n == 0.0:
        raise ValueError("rotation axis must not be zero")
    import pyrr

    # pyrr builds matrices for row vectors: its matrix is the transpose of GL's
    return pyrr.matrix44.create_from_axis_rotation(axis / n, math.radians(angle_deg)).T


def look_at(eye: Sequence[float], target: Sequence[float], up: Sequence[float]) -> np.ndarray:
    """gluLookAt: the viewing transform with the eye at the origin looking down -z.

    GLU 1.3 section 4.1: f = normalize(target - eye), s = normalize(f x up),
    u = s x f (normalized, as pyrr does), rows s, u, -f and the eye moved to the
    origin. Written in plain floats: it runs once per frame for a moving camera,
    where a numpy call per vector operation costs more than the arithmetic."""
    ex, ey, ez = (float(c) for c in eye)
    fx, fy, fz = (float(target[0]) - ex, float(target[1]) - ey, float(target[2]) - ez)
    ux, uy, uz = (float(c) for c in up)
    fx, fy, fz = _normalized(fx, fy, fz)
    sx, sy, sz = _normalized(fy * uz - fz * uy, fz * ux - fx * uz, fx * uy - fy * ux)
    ux, uy, uz = _normalized(sy * fz - sz * fy, sz * fx - sx * fz, sx * fy - sy * fx)
    return np.array(
        [
            [sx, sy, sz, -(sx * ex + sy * ey + sz * ez)],
            [ux, uy, uz, -(ux * ex + uy * ey + uz * ez)],
            [-fx, -fy, -fz, fx * ex + fy * ey + fz * ez],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def _normalized(x: float, y: float, z: float) -> tuple[float, float, float]:
    n = math.sqrt(x * x + y * y + z * z)
    return (x / n, y / n, z / n) if n > 0.0 else (x, y, z)


def perspective(fovy_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    """gluPerspective (pyrr's ``create_perspective_projection``, transposed)."""
    ymax = near * np.tan(fovy_deg * np.pi / 360.0)
    xmax = ymax * aspect
    left, right, bottom, top = -xmax, xmax, -ymax, ymax
    a = (right + left) / (right - left)
    b = (top + bottom) / (top - bottom)
    c = -(far + near) / (far - near)
    d = -2.0 * far * near / (far - near)
    e = 2.0 * near / (right - left)
    f = 2.0 * near / (top - bottom)
    return np.array(
        ((e, 0.0, a, 0.0), (0.0, f, b, 0.0), (0.0, 0.0, c, d), (0.0, 0.0, -1.0, 0.0)),
        dtype=np.float64,
    )


def ortho(
    left: float, right: float, bottom: float, top: float, near: float, far: float
) -> np.ndarray:
    """glOrtho (pyrr's ``create_orthogonal_projection``, transposed)."""
    rml, tmb, fmn = right - left, top - bottom, far - near
    return np.array(
        (
            (2.0 / rml, 0.0, 0.0, -(right + left) / rml),
            (0.0, 2.0 / tmb, 0.0, -(top + bottom) / tmb),
            (0.0, 0.0, -2.0 / fmn, -(far + near) / fmn),
            (0.0, 0.0, 0.0, 1.0),
        ),
        dtype=np.float64,
    )


def gl_float32(m: np.ndarray) -> np.ndarray:
    """The column-major float32 array OpenGL takes for a 4x4 (or 3x3) matrix."""
    return np.ascontiguousarray(np.asarray(m, dtype=np.float32).T)


def mul_f32(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b`` in float32 with each element summed left to right, without fused
    multiply-adds: the product OpenGL implementations form on the CPU for the
    combined modelview-projection matrix. Using the same product keeps clip
    coordinates, and so coverage, bit-identical to the fixed-function path."""
    a = np.asarray(a, dtype=np.float32)
    b = np.asarray(b, dtype=np.float32)
    # one float32 multiply and one float32 add per step, as separate numpy
    # operations (so never fused), over all 16 elements at once
    acc = a[:, 0:1] * b[0:1, :]
    for k in range(1, 4):
        acc = acc + a[:, k : k + 1] * b[k : k + 1, :]
    return acc


def normal_matrix(modelview: np.ndarray) -> np.ndarray:
    """The inverse transpose of the modelview's upper-left 3x3 (section 2.11.3)."""
    return np.linalg.inv(np.asarray(modelview, dtype=np.float64)[:3, :3]).T


def rescale_factor(modelview: np.ndarray) -> float:
    """GL_RESCALE_NORMAL's f = 1 / sqrt(m31^2 + m32^2 + m33^2), m the inverse modelview
    (OpenGL 2.1 section 2.11.3, equation 2.1)."""
    inv = np.linalg.inv(np.asarray(modelview, dtype=np.float64))
    s = float(inv[2, 0] ** 2 + inv[2, 1] ** 2 + inv[2, 2] ** 2)
    return 1.0 / math.sqrt(s) if s > 0.0 else 1.0


def view_matrix(camera) -> np.ndarray:  # noqa: ANN001 - scene.Camera
    """The camera's viewing transform: its view matrix, or gluLookAt."""
    if camera.view is not None:
        return np.array(camera.view, dtype=np.float64)
    return look_at(camera.eye, camera.target, camera.up)


def projection_matrix(camera, width: int, height: int) -> np.ndarray:  # noqa: ANN001
    """The camera's projection matrix, or gluPerspective with aspect width/height,
    or glOrtho with the camera's box."""
    if camera.projection_matrix is not None:
        return np.array(camera.projection_matrix, dtype=np.float64)
    if camera.projection == "perspective":
        return perspective(camera.fovy, width / height, camera.near, camera.far)
    left, right, bottom, top = camera.ortho
    return ortho(left, right, bottom, top, camera.near, camera.far)


def model_matrix(obj) -> np.ndarray:  # noqa: ANN001 - scene.Object
    """The object's row-major model matrix as float64."""
    return np.asarray(obj.matrix, dtype=np.float64)
