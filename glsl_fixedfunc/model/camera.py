"""The camera: gluLookAt followed by gluPerspective or glOrtho, or matrices given
outright, and a pinhole camera from calibration intrinsics (OpenGL 2.1 section
2.11.2 for the matrices; GLU 1.3 sections 4.1-4.2 for gluLookAt and gluPerspective).

Cameras that need the scene's geometry (framing bounds, orbits) are built in
:mod:`glsl_fixedfunc.geometry.framing`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..errors import SceneError, keyword_errors
from .checks import (
    Matrix4,
    Vec3,
    Vec4,
    check_choice,
    check_float,
    check_int,
    check_matrix,
    check_vector,
    num_text,
    set_checked,
)
from .lazynp import np

PROJECTIONS = ("perspective", "ortho")

CONVENTIONS = ("opencv", "opengl")

_CV_TO_GL = (1.0, -1.0, -1.0, 1.0)  # the diagonal of the matrix
"""OpenCV's camera axes (x right, y down, z forward) to OpenGL's (x right, y up, z back)."""


def intrinsics_projection(
    fx: float, fy: float, cx: float, cy: float, width: int, height: int, near: float, far: float
) -> np.ndarray:
    """The projection matrix (eye -> clip, row-major) of a pinhole camera.

    Pixel coordinates are OpenCV's: u to the right, v down, the center of the
    top-left pixel at (0, 0), so that a point at eye coordinates (x, y, z) (GL's,
    z < 0 in front) lands at u = fx * x / -z + cx, v = fy * -y / -z + cy. In
    window coordinates (origin at the bottom-left corner, pixel centers at
    half-integers) that is x_w = u + 1/2 and y_w = height - v - 1/2; the depth
    row is gluPerspective's, so near and far map to window depth 0 and 1.
    """
    w, h = float(width), float(height)
    p = np.zeros((4, 4))
    p[0, 0] = 2.0 * fx / w
    p[0, 2] = 1.0 - (2.0 * cx + 1.0) / w
    p[1, 1] = 2.0 * fy / h
    p[1, 2] = (2.0 * cy + 1.0) / h - 1.0
    p[2, 2] = -(far + near) / (far - near)
    p[2, 3] = -2.0 * far * near / (far - near)
    p[3, 2] = -1.0
    return p


@keyword_errors
@dataclass(frozen=True)
class Camera:
    """gluLookAt followed by gluPerspective or glOrtho, or matrices given outright.

    ``view`` (row-major 4x4, world -> eye, GL's convention: the camera looks down
    -z with y up) replaces eye/target/up, as glLoadMatrix would; any invertible
    matrix. ``projection_matrix`` (row-major 4x4, eye -> clip) replaces
    projection/fovy/ortho/near/far. Giving a matrix together with values other
    than the defaults for the fields it replaces is an error (a scene file's
    loader also refuses the keys given at all). :meth:`look_at` and :meth:`from_intrinsics`
    build cameras from other descriptions; :func:`glsl_fixedfunc.fit` frames objects
    (:mod:`glsl_fixedfunc.geometry.framing`).
    """

    eye: Vec3 = (0.0, 0.0, 3.0)
    target: Vec3 = (0.0, 0.0, 0.0)
    up: Vec3 = (0.0, 1.0, 0.0)
    projection: str = "perspective"
    fovy: float = 45.0
    ortho: Vec4 = (-1.0, 1.0, -1.0, 1.0)
    near: float = 0.1
    far: float = 100.0
    view: Matrix4 | None = None
    projection_matrix: Matrix4 | None = None

    def __post_init__(self) -> None:
        for name in ("eye", "target", "up"):
            set_checked(self, name, check_vector(name, getattr(self, name), 3))
        set_checked(self, "projection", check_choice("projection", self.projection, PROJECTIONS))
        fovy = check_float("fovy", self.fovy)
        if not 0.0 < fovy < 180.0:
            raise SceneError("fovy", "a number in (0, 180)", self.fovy)
        set_checked(self, "fovy", fovy)
        ortho = check_vector("ortho", self.ortho, 4)
        if ortho[0] == ortho[1] or ortho[2] == ortho[3]:
            raise SceneError("ortho", "left != right and bottom != top", list(self.ortho))
        set_checked(self, "ortho", ortho)
        near = check_float("near", self.near)
        far = check_float("far", self.far)
        if self.projection == "perspective":
            if near <= 0.0:
                raise SceneError("near", "a number > 0 for a perspective projection", self.near)
            if far <= near:
                raise SceneError("far", f"a number > near ({num_text(near)})", self.far)
        elif far == near:
            raise SceneError("far", f"a number != near ({num_text(near)})", self.far)
        set_checked(self, "near", near)
        set_checked(self, "far", far)
        if self.view is not None:
            set_checked(self, "view", _check_invertible("view", self.view))
            if (self.eye, self.target, self.up) != _LOOK_AT_DEFAULTS:
                raise SceneError(
                    "view", "a view matrix or eye/target/up, not both", detail="both given"
                )
        else:
            self._check_look_at()
        if self.projection_matrix is not None:
            set_checked(
                self,
                "projection_matrix",
                _check_invertible("projection_matrix", self.projection_matrix),
            )
            given = (self.projection, self.fovy, self.ortho, self.near, self.far)
            if given != _PROJECTION_DEFAULTS:
                raise SceneError(
                    "projection_matrix",
                    "a projection matrix or projection/fovy/ortho/near/far, not both",
                    detail="both given",
                )

    def __repr__(self) -> str:
        return camera_repr(self)

    def _check_look_at(self) -> None:
        if self.eye == self.target:
            raise SceneError("target", "a point other than eye", list(self.target))
        # up must not be parallel to the viewing direction
        d = [t - e for t, e in zip(self.target, self.eye, strict=False)]
        u = self.up
        cross = (d[1] * u[2] - d[2] * u[1], d[2] * u[0] - d[0] * u[2], d[0] * u[1] - d[1] * u[0])
        if math.sqrt(sum(c * c for c in cross)) <= 1e-12 * math.sqrt(sum(c * c for c in d)) * max(
            math.sqrt(sum(c * c for c in u)), 1e-300
        ):
            raise SceneError("up", "a vector not parallel to target - eye", list(self.up))

    @classmethod
    def look_at(
        cls, eye: Any, target: Any = (0.0, 0.0, 0.0), up: Any = (0.0, 1.0, 0.0), **kwargs: Any
    ) -> Camera:
        """gluLookAt(eye, target, up) with the other fields as given."""
        return cls(eye=eye, target=target, up=up, **kwargs)

    @classmethod
    def from_intrinsics(
        cls,
        fx: float,
        fy: float,
        cx: float,
        cy: float,
        width: int,
        height: int,
        near: float = 0.1,
        far: float = 100.0,
        pose: Any = None,
        convention: str = "opencv",
    ) -> Camera:
        """A camera for pinhole intrinsics (focal lengths and principal point in pixels,
        as a calibration gives them) rendering ``width`` x ``height`` images.

        ``pose`` is the camera-to-world 4x4 matrix (the camera's placement in the
        world; the inverse of the extrinsics [R|t]), identity if None. ``convention``
        names the camera axes the pose uses: "opencv" (x right, y down, z forward:
        OpenCV, COLMAP) or "opengl" (x right, y up, looking down -z: OpenGL,
        Blender, pyrender). Pixel coordinates are OpenCV's in both (see
        :func:`intrinsics_projection`). Render at ``output.size = (width, height)``.
        """
        values = {}
        for key, v in (("fx", fx), ("fy", fy), ("width", width), ("height", height)):
            x = check_int(key, v, 1) if key in ("width", "height") else check_float(key, v)
            if x <= 0:
                raise SceneError(key, "a number > 0", v)
            values[key] = x
        cx_, cy_ = check_float("cx", cx), check_float("cy", cy)
        near_, far_ = check_float("near", near), check_float("far", far)
        if near_ <= 0.0 or far_ <= near_:
            raise SceneError("far", "0 < near < far", [near_, far_])
        check_choice("convention", convention, CONVENTIONS)
        pose_m = np.eye(4) if pose is None else np.array(check_matrix("pose", pose), np.float64)
        try:
            world_to_camera = np.linalg.inv(pose_m)
        except np.linalg.LinAlgError:
            raise SceneError("pose", "an invertible 4x4 matrix", detail="it is singular") from None
        view = np.diag(_CV_TO_GL) @ world_to_camera if convention == "opencv" else world_to_camera
        projection = intrinsics_projection(
            values["fx"], values["fy"], cx_, cy_, values["width"], values["height"], near_, far_
        )
        return cls(view=view, projection_matrix=projection)


_LOOK_AT_DEFAULTS = ((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))
_PROJECTION_DEFAULTS = ("perspective", 45.0, (-1.0, 1.0, -1.0, 1.0), 0.1, 100.0)


def _check_invertible(key: str, v: Any) -> Matrix4:
    m = check_matrix(key, v)
    try:
        inverse = np.linalg.inv(np.array(m, dtype=np.float64))
    except np.linalg.LinAlgError:
        inverse = None
    if inverse is None or not np.isfinite(inverse).all():
        raise SceneError(key, "an invertible 4x4 matrix", detail="it is singular")
    return m


def _g(values: Any) -> str:
    """Numbers as short text: ``(0, 0.5, 3)``; one number alone: ``45``."""
    if isinstance(values, (int, float)):
        return f"{float(values):.4g}"
    return "(" + ", ".join(f"{float(v) + 0.0:.4g}" for v in values) + ")"


def camera_repr(camera: Camera) -> str:
    """What a camera is, in its own terms, short: gluLookAt's eye/target/up and
    gluPerspective's or glOrtho's values as given; for a view matrix the eye
    position, viewing direction and up it amounts to; for a projection matrix
    the perspective (vertical field of view, aspect, near, far, off-center
    shift) or orthographic box it amounts to, where it is one."""
    import numpy as np

    if camera.view is None:
        parts = [f"eye={_g(camera.eye)}", f"target={_g(camera.target)}", f"up={_g(camera.up)}"]
    else:
        inv = np.linalg.inv(np.array(camera.view, np.float64))
        eye = inv[:3, 3] / inv[3, 3] if inv[3, 3] else inv[:3, 3]
        look = inv[:3, :3] @ (0.0, 0.0, -1.0)
        up = inv[:3, :3] @ (0.0, 1.0, 0.0)
        look, up = look / np.linalg.norm(look), up / np.linalg.norm(up)
        parts = [f"view: eye={_g(eye)}", f"looking={_g(look)}", f"up={_g(up)}"]
    if camera.projection_matrix is None:
        if camera.projection == "perspective":
            parts.append(f"fovy={_g(camera.fovy)}")
        else:
            parts.append(f"ortho={_g(camera.ortho)}")
        parts += [f"near={_g(camera.near)}", f"far={_g(camera.far)}"]
        return "Camera(" + ", ".join(parts) + ")"
    p = np.array(camera.projection_matrix, np.float64)
    if np.allclose(p[3], (0.0, 0.0, -1.0, 0.0)) and p[0, 0] and p[1, 1]:
        near, far = p[2, 3] / (p[2, 2] - 1.0), p[2, 3] / (p[2, 2] + 1.0)
        fovy = math.degrees(2.0 * math.atan(1.0 / p[1, 1]))
        parts += [f"projection matrix: fovy={_g(fovy)}", f"aspect={_g(p[1, 1] / p[0, 0])}"]
        parts += [f"near={_g(near)}", f"far={_g(far)}"]
        if p[0, 2] or p[1, 2]:
            parts.append(f"shift={_g((p[0, 2], p[1, 2]))}")
    elif np.allclose(p[3], (0.0, 0.0, 0.0, 1.0)) and p[0, 0] and p[1, 1] and p[2, 2]:
        box = [(-1 - p[0, 3]) / p[0, 0], (1 - p[0, 3]) / p[0, 0]]
        box += [(-1 - p[1, 3]) / p[1, 1], (1 - p[1, 3]) / p[1, 1]]
        near, far = (1 + p[2, 3]) / p[2, 2], (p[2, 3] - 1) / p[2, 2]
        parts += [f"projection matrix: ortho={_g(box)}", f"near={_g(near)}", f"far={_g(far)}"]
    else:
        parts.append("projection matrix: given")
    return "Camera(" + ", ".join(parts) + ")"
