"""Value checks of the scene model: each returns the normalized value or raises
:class:`~glsl_fixedfunc.errors.SceneError` (key, what was expected, what was given).

Shared by the dataclasses of :mod:`~glsl_fixedfunc.model.scene` and
:mod:`~glsl_fixedfunc.model.camera`, and so by the scene file loader, which builds
them. OpenGL enforces its ranges with GL_INVALID_VALUE; these checks enforce the
same ranges with a message that names the field.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

from ..errors import SceneError
from .lazynp import np

Color = tuple[float, float, float, float]
Vec3 = tuple[float, float, float]
Vec4 = tuple[float, float, float, float]
Matrix4 = tuple[Vec4, Vec4, Vec4, Vec4]


def is_number(v: Any) -> bool:
    """A real number: Python's int and float, numpy's integer and floating scalars
    (not a bool, which the format keeps apart)."""
    t = type(v)
    if t is float or t is int:
        return True
    return isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_))


def as_list(v: Any) -> Any:
    """A 1-D or 2-D numpy array as nested Python lists (its values then checked one
    by one like a list's); anything else as it is."""
    if isinstance(v, np.ndarray) and v.ndim in (1, 2):
        return v.tolist()
    return v


FLOAT32_MAX = 3.4028234663852886e38  # float(np.finfo(np.float32).max), without importing numpy
"""The largest float32: every number is drawn in float32, a larger one would be
infinite there (a blank image), so it is refused."""
FLOAT32_OVERFLOW = 2.0**128 - 2.0**103
"""The smallest magnitude that rounds to infinity in float32: halfway between
FLOAT32_MAX and 2**128, where rounding to nearest even goes up. Anything below
it (3.4028235e38 included, FLOAT32_MAX as printed) rounds to a finite float32."""
FLOAT32_EXPECTED = f"of magnitude at most {FLOAT32_MAX:.8g} (float32)"


def fits_float32(a: Any) -> Any:
    """Whether each (finite) value rounds to a finite float32: a bool, or a bool
    array for an array."""
    return np.abs(a) < FLOAT32_OVERFLOW


def check_float(key: str, v: Any, *, finite: bool = True) -> float:
    if not is_number(v):
        raise SceneError(key, "a number", v)
    try:
        f = float(v)
    except OverflowError:  # an integer beyond float64
        f = math.inf if v > 0 else -math.inf
    if finite and not math.isfinite(f):
        raise SceneError(key, "a finite number", v)
    if math.isfinite(f) and not fits_float32(f):
        raise SceneError(key, f"a number {FLOAT32_EXPECTED}", v)
    return f


def check_range(
    key: str, v: Any, lo: float | None, hi: float | None, what: str | None = None
) -> float:
    f = check_float(key, v)
    if (lo is not None and f < lo) or (hi is not None and f > hi):
        if what is None:
            if lo is not None and hi is not None:
                what = f"a number in [{num_text(lo)}, {num_text(hi)}]"
            elif lo is not None:
                what = f"a number >= {num_text(lo)}"
            else:
                what = f"a number <= {num_text(hi)}"
        raise SceneError(key, what, v)
    return f


def check_int(key: str, v: Any, lo: int | None = None, hi: int | None = None) -> int:
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Integral):
        if is_number(v) and math.isfinite(float(v)) and float(v).is_integer():
            v = int(float(v))
        else:
            raise SceneError(key, _int_what(lo, hi), v)
    v = int(v)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        raise SceneError(key, _int_what(lo, hi), v)
    return v


def _int_what(lo: int | None, hi: int | None) -> str:
    if lo is not None and hi is not None:
        return f"an integer in [{lo}, {hi}]"
    if lo is not None:
        return f"an integer >= {lo}"
    return "an integer"


def check_bool(key: str, v: Any) -> bool:
    if isinstance(v, np.bool_):
        return bool(v)
    if not isinstance(v, bool):
        raise SceneError(key, "true or false", v)
    return v


def check_choice(key: str, v: Any, choices: tuple[str, ...]) -> str:
    if not isinstance(v, str) or v not in choices:
        raise SceneError(key, "one of " + ", ".join(f'"{c}"' for c in choices), v)
    return v


def check_vector(key: str, v: Any, n: int) -> tuple[float, ...]:
    given, v = v, as_list(v)
    if not isinstance(v, (list, tuple)) or len(v) != n:
        raise SceneError(key, f"a list of {n} numbers", given)
    return tuple(check_float(f"{key}[{i}]", x) for i, x in enumerate(v))


def check_color(key: str, v: Any) -> Color:
    """An RGBA color; a list of 3 means alpha 1. Components may be any finite value
    (OpenGL accepts colors outside [0, 1] for lights and materials)."""
    given, v = v, as_list(v)
    if not isinstance(v, (list, tuple)) or len(v) not in (3, 4):
        raise SceneError(key, "a color: a list of 3 or 4 numbers", given)
    c = tuple(check_float(f"{key}[{i}]", x) for i, x in enumerate(v))
    if len(c) == 3:
        c = c + (1.0,)
    return c  # type: ignore[return-value]


def check_matrix(key: str, v: Any) -> Matrix4:
    if isinstance(v, np.ndarray) and v.shape == (4, 4) and v.dtype.kind in "fiu":
        a = v.astype(np.float64)  # the common case from numpy, checked at once
        if np.isfinite(a).all() and fits_float32(a).all():
            return tuple(map(tuple, a.tolist()))  # type: ignore[return-value]
    given, v = v, as_list(v)
    if (
        not isinstance(v, (list, tuple))
        or len(v) != 4
        or not all(isinstance(r, (list, tuple, np.ndarray)) and len(r) == 4 for r in v)
    ):
        raise SceneError(key, "a row-major 4x4 matrix: a list of 4 lists of 4 numbers", given)
    return tuple(
        tuple(check_float(f"{key}[{i}][{j}]", x) for j, x in enumerate(as_list(r)))
        for i, r in enumerate(v)
    )  # type: ignore[return-value]


class Text:
    """A value that error messages show as its text."""

    __slots__ = ("text",)

    def __init__(self, text: str) -> None:
        self.text = text

    def __repr__(self) -> str:
        return self.text


def check_instance(key: str, v: Any, cls: type, what: str) -> Any:
    """``v`` itself where it is a ``cls`` (a part of the scene model), else SceneError."""
    if not isinstance(v, cls):
        raise SceneError(key, what, Text("None") if v is None else v)
    return v


def num_text(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else str(x)


def set_checked(obj: Any, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)
