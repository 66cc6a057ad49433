"""Read a scene file into a :class:`~glsl_fixedfunc.model.scene.Scene`.

The format is the contract in ``docs/SCENE_FORMAT.md``: TOML, or JSON with the
same structure when the file name ends in ``.json``. The loader checks the
file's shape (which keys exist, which values are tables or lists), resolves
material names, mesh paths and transforms, and leaves the type and range of
every value to the scene model's dataclasses. Every error, the model's
included, is a :class:`~glsl_fixedfunc.errors.SceneError` naming the file, the
full key path (``lights[2].spot_cutoff``), what was expected and what was got.

An unknown key is reported in one wording everywhere, with the closest known
key where one is close (difflib)::

    scene.toml: lights[0].difuse: unknown key; did you mean 'diffuse'?
    scene.toml: lights[0].colour: expected a key of lights[0]: enabled, space, ..., got 'colour'
"""

from __future__ import annotations

import errno
import json
import os
import re
import stat
import tomllib
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np

from ..errors import MeshError, SceneError, SceneFileError, shorten
from .inputs import input_file_problem
from .scene import (
    BLEND_SHORTHANDS,
    MAX_CLIP_PLANES,
    MAX_LIGHTS,
    MAX_OBJECTS,
    MESH_IMAGE,
    PRIMITIVE_DEFAULTS,
    Camera,
    ClipPlane,
    Fog,
    Light,
    LightModel,
    Material,
    Matrix4,
    Object,
    Output,
    Primitive,
    Scene,
    Texture,
    check_vector,
    field_names,
    unknown_key,
)
from .texturing import TEXGEN_SHORTHAND
from .transforms import matrix_tuple, rotate, scale, translate

__all__ = ["FORMAT_VERSION", "load_scene", "parse_scene"]

FORMAT_VERSION = 1
"""The only value ``format`` may have."""

MAX_SCENE_BYTES = 16 * 2**20
"""The largest scene file read (16 MiB); mesh files have no such limit."""
MAX_NESTING = 32
"""The deepest nesting of tables and lists a scene may have (the format needs 5)."""

TOP_KEYS = (
    "format",
    "output",
    "camera",
    "light_model",
    "fog",
    "lights",
    "clip_planes",
    "materials",
    "objects",
    "shading",
    "error_budget",
)
SECTIONS: dict[str, type] = {
    "output": Output,
    "camera": Camera,
    "light_model": LightModel,
    "fog": Fog,
}
"""Top-level tables that map one to one onto a dataclass (absent: its default; fog: off)."""

OBJECT_KEYS = (
    *(k for k in field_names(Object) if k != "matrix"),
    "texture",  # texture unit 0 (the argument Object(texture=...))
    *BLEND_SHORTHANDS,  # glBlendFunc / glBlendEquation: both halves at once
    "transform",
    "matrix",
)
TRANSFORM_STEPS: dict[str, tuple[int, Callable[..., np.ndarray]]] = {
    "translate": (3, translate),
    "rotate": (4, rotate),
    "scale": (3, scale),
}
"""Each transform step's name, its number of arguments and the GL call it stands for."""

_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


class _Shown:
    """A stand-in value that error messages show as its text (JSON's null, a missing key)."""

    __slots__ = ("text",)

    def __init__(self, text: str) -> None:
        self.text = text

    def __repr__(self) -> str:
        return self.text


NULL = _Shown("null")
MISSING = _Shown("nothing")


# --------------------------------------------------------------------------
# Public functions
# --------------------------------------------------------------------------


def load_scene(path: str | os.PathLike[str]) -> Scene:
    """Read the scene file at ``path``: JSON if its name ends in ``.json``, else TOML.

    Mesh paths in the file are relative to the file's directory. ``Scene.source``
    is ``path`` as given, and so is the file every error message names.

    Raises:
        SceneFileError: the file cannot be read, is not valid TOML/JSON, or its
            top level is not a table.
        SceneError: the content breaks the format (MeshError for a mesh file
            that does not exist or cannot be read).
    """
    source = os.fsdecode(path)
    is_json = source.lower().endswith(".json")
    raw = _read_scene_file(source)
    kind = "JSON" if is_json else "TOML"
    try:
        text = raw.decode("utf-8-sig")  # a byte order mark is accepted, as by most editors
        data = json.loads(text, object_pairs_hook=_json_object) if is_json else tomllib.loads(text)
    except ValueError as e:  # UnicodeDecodeError, TOMLDecodeError, JSONDecodeError, duplicates
        raise SceneFileError("", f"invalid {kind}", file=source, detail=_syntax_detail(e)) from None
    except RecursionError:
        raise SceneFileError(
            "", f"invalid {kind}", file=source, detail=f"nested more than {MAX_NESTING} levels deep"
        ) from None
    base_dir = os.path.dirname(os.path.abspath(source))
    return parse_scene(data, source=source, base_dir=base_dir)


def _read_scene_file(source: str) -> bytes:
    """The bytes of a regular file of at most MAX_SCENE_BYTES (a FIFO or a device
    such as /dev/zero is refused before any read, so nothing blocks or runs away)."""

    def fail(detail: str) -> SceneFileError:
        return SceneFileError("", "cannot read the scene file", file=source, detail=detail)

    try:
        fd = os.open(source, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except (OSError, ValueError) as e:
        raise fail(getattr(e, "strerror", None) or str(e)) from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            what = os.strerror(errno.EISDIR) if stat.S_ISDIR(st.st_mode) else "not a regular file"
            raise fail(what)
        if st.st_size > MAX_SCENE_BYTES:
            raise fail(f"{st.st_size:,} bytes; scene files may have at most {MAX_SCENE_BYTES:,}")
        with os.fdopen(fd, "rb", closefd=False) as f:
            raw = f.read(MAX_SCENE_BYTES + 1)
    except OSError as e:
        raise fail(e.strerror or str(e)) from None
    finally:
        os.close(fd)
    if len(raw) > MAX_SCENE_BYTES:
        raise fail(f"more than {MAX_SCENE_BYTES:,} bytes, the most a scene file may have")
    return raw


def parse_scene(
    data: dict[str, Any], *, source: str | None = None, base_dir: str | None = None
) -> Scene:
    """Build a scene from an already parsed scene file.

    ``source`` is the file named in error messages and stored in ``Scene.source``;
    mesh paths are resolved against ``base_dir`` (the current directory if None).
    JSON's ``null`` (Python's ``None``) is not a value of the format and is
    reported as ``got null`` wherever it appears.
    """
    if not isinstance(data, dict):
        raise SceneFileError(
            "",
            "not a scene",
            file=source,
            detail=f"the top level must be an object (a table), got {_json_kind(data)}",
        )
    try:
        _check_counts(data)
        try:
            clean = _nulls(data)
        except _TooDeep as e:
            raise e.error() from None
        return _scene(clean, source, base_dir or os.getcwd())
    except SceneError as e:
        raise e.located(source) from None


# --------------------------------------------------------------------------
# One function per kind of table
# --------------------------------------------------------------------------


def _scene(data: dict[str, Any], source: str | None, base_dir: str) -> Scene:
    _check_keys(data, TOP_KEYS, "")
    if "format" in data:
        fmt = data["format"]
        if isinstance(fmt, bool) or not isinstance(fmt, (int, float)) or fmt != FORMAT_VERSION:
            raise SceneError("format", f"{FORMAT_VERSION} (the only format version)", fmt)
    if "camera" in data:
        _camera_matrices(_table(data["camera"], "camera"))
    kwargs: dict[str, Any] = {
        name: _build(cls, data[name], name) for name, cls in SECTIONS.items() if name in data
    }
    if "lights" in data:
        tables = _list(data["lights"], "lights", "a list of tables ([[lights]])")
        kwargs["lights"] = tuple(_build(Light, t, f"lights[{i}]") for i, t in enumerate(tables))
    if "clip_planes" in data:
        tables = _list(data["clip_planes"], "clip_planes", "a list of tables ([[clip_planes]])")
        kwargs["clip_planes"] = tuple(
            _build(ClipPlane, t, f"clip_planes[{i}]") for i, t in enumerate(tables)
        )
    materials = {
        name: _build(Material, t, _join("materials", name))
        for name, t in _table(data.get("materials", {}), "materials").items()
    }
    if "objects" in data:
        tables = _list(data["objects"], "objects", "a list of tables ([[objects]])")
        kwargs["objects"] = tuple(
            _object(t, f"objects[{i}]", materials, base_dir) for i, t in enumerate(tables)
        )
    for key in ("shading", "error_budget"):
        if key in data:
            kwargs[key] = data[key]
    return Scene(**kwargs, source=source)


def _object(value: Any, path: str, materials: dict[str, Material], base_dir: str) -> Object:
    table = dict(_table(value, path))
    _check_keys(table, OBJECT_KEYS, path)
    if ("mesh" in table) == ("primitive" in table):
        given = "both given" if "mesh" in table else "neither given"
        raise SceneError(path, "exactly one of `mesh` and `primitive`", detail=given)
    if "transform" in table and "matrix" in table:
        raise SceneError(path, "at most one of `transform` and `matrix`", detail="both given")
    if "mesh" in table:
        table["mesh"] = _mesh_path(table["mesh"], f"{path}.mesh", base_dir)
    else:
        table["primitive"] = _primitive(table["primitive"], f"{path}.primitive")
    for key in ("material", "back_material"):
        if key in table:
            table[key] = _material_ref(table[key], f"{path}.{key}", materials)
    if "transform" in table:
        table["matrix"] = _transform(table.pop("transform"), f"{path}.transform")
    if "texture" in table and "textures" in table:
        raise SceneError(
            f"{path}.texture",
            "either `texture` (unit 0) or `textures` (every unit)",
            detail="both given",
        )
    if "texture" in table:
        table["texture"] = _texture(table["texture"], f"{path}.texture", base_dir)
    if "textures" in table:
        units = _list(table["textures"], f"{path}.textures", "a list of texture tables")
        table["textures"] = [
            None if unit == NO_TEXTURE else _texture(unit, f"{path}.textures[{i}]", base_dir)
            for i, unit in enumerate(units)
        ]
    return _make(path, Object, **table)


NO_TEXTURE = "none"
"""An entry of ``textures`` for a unit without a texture."""


CAMERA_MATRICES = {
    "view": ("eye", "target", "up"),
    "projection_matrix": ("projection", "fovy", "ortho", "near", "far"),
}
"""Each camera matrix and the keys it replaces (the format allows one or the other)."""


def _camera_matrices(table: dict[str, Any]) -> None:
    for matrix, replaced in CAMERA_MATRICES.items():
        if matrix in table and any(k in table for k in replaced):
            raise SceneError(
                f"camera.{matrix}",
                f"{'a view matrix' if matrix == 'view' else 'a projection matrix'} or "
                f"{'/'.join(replaced)}, not both",
                detail="both given",
            )


def _texture(value: Any, path: str, base_dir: str) -> Texture:
    """A texture table; its image path (unless "mesh") relative to the scene file."""
    table = dict(_table(value, path))
    _check_keys(table, (*field_names(Texture), *TEXGEN_SHORTHAND), path)
    if "image" not in table and "cube" not in table:
        raise SceneError(
            f"{path}.image",
            f'an image file (a path) or "{MESH_IMAGE}" (or `cube`, six image files)',
            detail="missing",
        )
    image = table.get("image")
    mesh_map = image == MESH_IMAGE or str(image).startswith(MESH_IMAGE + ":")
    if isinstance(image, str) and image and not mesh_map:  # "meshes/a.png" is a file
        table["image"] = _existing_file(image, f"{path}.image", base_dir, "image")
    for key in ("levels", "cube"):
        if key in table:
            files = _list(table[key], f"{path}.{key}", "a list of image files")
            table[key] = [
                _existing_file(f, f"{path}.{key}[{i}]", base_dir, "image")
                if isinstance(f, str) and f
                else f
                for i, f in enumerate(files)
            ]
    return _make(path, Texture, **table)


def _primitive(value: Any, path: str) -> Primitive:
    table = _table(value, path)
    kind = table.get("kind", MISSING)
    if isinstance(kind, str) and kind in PRIMITIVE_DEFAULTS:
        _check_keys(table, ("kind", *PRIMITIVE_DEFAULTS[kind]), path)
    params = tuple((k, v) for k, v in table.items() if k != "kind")
    return _make(path, Primitive, kind, params)


def _material_ref(value: Any, path: str, materials: dict[str, Material]) -> Material:
    if isinstance(value, dict):
        return _build(Material, value, path)
    if isinstance(value, str) and value in materials:
        return materials[value]
    names = ", ".join(f'"{n}"' for n in materials) or "none defined"
    raise SceneError(path, f"a name from [materials] ({names}) or an inline table", value)


def _mesh_path(value: Any, path: str, base_dir: str) -> str:
    if not isinstance(value, str):
        raise SceneError(path, "a path (string)", value)
    return _existing_file(value, path, base_dir, "mesh")


def _existing_file(value: str, path: str, base_dir: str, what: str) -> str:
    full = os.path.abspath(os.path.join(base_dir, value))
    problem = input_file_problem(full)
    if problem is None:
        return full
    raise MeshError(path, f"a readable {what} file", value, detail=f"{full}: {problem}")


def _transform(value: Any, path: str) -> Matrix4:
    steps = _list(value, path, "a list of single-key tables such as { translate = [x, y, z] }")
    m = np.eye(4)
    for k, step in enumerate(steps):
        spath = f"{path}[{k}]"
        table = _table(step, spath)
        _check_keys(table, tuple(TRANSFORM_STEPS), spath)
        if len(table) != 1:
            expected = "exactly one of " + ", ".join(TRANSFORM_STEPS)
            raise SceneError(spath, expected, detail=f"{len(table)} given")
        ((name, args),) = table.items()
        count, gl_call = TRANSFORM_STEPS[name]
        numbers = check_vector(f"{spath}.{name}", args, count)
        try:
            m = m @ gl_call(*numbers)
        except ValueError:  # glRotate with a zero axis
            raise SceneError(
                f"{spath}.{name}", "[angle, x, y, z] with a non-zero axis", args
            ) from None
    return matrix_tuple(m)  # type: ignore[return-value]


# --------------------------------------------------------------------------
# Generic helpers
# --------------------------------------------------------------------------


def _build(cls: type, value: Any, path: str) -> Any:
    """A dataclass from a table whose keys are exactly (a subset of) its fields."""
    table = _table(value, path)
    _check_keys(table, field_names(cls), path)
    return _make(path, cls, **table)


def _make(path: str, cls: type, *args: Any, **kwargs: Any) -> Any:
    """``cls(*args, **kwargs)`` with the model's errors relocated under ``path``."""
    try:
        return cls(*args, **kwargs)
    except SceneError as e:
        raise e.located(None, path) from None


def _check_keys(table: dict[str, Any], allowed: Iterable[str], path: str) -> None:
    """Raise for the first key of ``table`` that is not in ``allowed``."""
    allowed = tuple(allowed)
    for key in table:
        if key not in allowed:
            raise unknown_key(_join(path, key), key, allowed, path or "the top level")


def _table(value: Any, path: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise SceneError(path, "a table", value)
    return value


def _list(value: Any, path: str, expected: str) -> list[Any]:
    if not isinstance(value, (list, tuple)):
        raise SceneError(path, expected, value)
    return list(value)


def _join(path: str, key: Any) -> str:
    """``path.key``, the key quoted as TOML would need it."""
    name = key if isinstance(key, str) and _BARE_KEY.fullmatch(key) else json.dumps(str(key))
    return f"{path}.{name}" if path else name


def _check_counts(data: dict[str, Any]) -> None:
    """The number of lights, clip planes and objects, checked before any of them is
    built."""
    for key, limit, what in (
        ("lights", MAX_LIGHTS, f"at most {MAX_LIGHTS} lights (GL_MAX_LIGHTS)"),
        (
            "clip_planes",
            MAX_CLIP_PLANES,
            f"at most {MAX_CLIP_PLANES} clip planes (GL_MAX_CLIP_PLANES)",
        ),
        ("objects", MAX_OBJECTS, f"at most {MAX_OBJECTS:,} objects"),
    ):
        items = data.get(key)
        if isinstance(items, (list, tuple)) and len(items) > limit:
            raise SceneError(key, what, len(items))


class _TooDeep(Exception):
    """Nesting beyond MAX_NESTING; ``parts`` collects the key path on the way out."""

    def __init__(self) -> None:
        self.parts: list[Any] = []

    def error(self) -> SceneError:
        path = ""
        for part in reversed(self.parts):
            path = f"{path}[{part}]" if isinstance(part, int) else _join(path, part)
        return SceneError(path, f"at most {MAX_NESTING} levels of nested tables and lists")


def _nulls(value: Any, depth: int = 0) -> Any:
    """A copy of ``value`` with every None replaced by NULL, which messages show as
    null; nesting deeper than MAX_NESTING is refused."""
    if value is None:
        return NULL
    if isinstance(value, dict):
        if depth >= MAX_NESTING:
            raise _TooDeep()
        out = {}
        for k, v in value.items():
            try:
                out[k] = _nulls(v, depth + 1)
            except _TooDeep as e:
                e.parts.append(k)
                raise
        return out
    if isinstance(value, (list, tuple)):
        if depth >= MAX_NESTING:
            raise _TooDeep()
        items = []
        for i, v in enumerate(value):
            try:
                items.append(_nulls(v, depth + 1))
            except _TooDeep as e:
                e.parts.append(i)
                raise
        return items
    return value


def _json_object(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """A JSON object, rejecting duplicate keys as TOML does."""
    obj: dict[str, Any] = {}
    for key, value in pairs:
        if key in obj:
            raise ValueError(f"duplicate key {shorten(json.dumps(key))}")
        obj[key] = value
    return obj


def _json_kind(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, (list, tuple)):
        return "an array"
    return type(value).__name__


def _syntax_detail(e: ValueError) -> str:
    if isinstance(e, json.JSONDecodeError):
        return f"{e.msg} (at line {e.lineno}, column {e.colno})"
    if isinstance(e, UnicodeDecodeError):
        return f"not UTF-8 text ({e.reason} at byte {e.start})"
    return str(e)
