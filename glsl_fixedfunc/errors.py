"""One error hierarchy for everything the package raises on purpose.

Every message is meant to be read by a person: it names the file (where there
is one), the key path (``lights[2].spot_cutoff``), what was expected and what
was found.
"""

from __future__ import annotations

import functools
from dataclasses import fields
from typing import Any


class FixedFuncError(Exception):
    """Base class of every error glsl_fixedfunc raises deliberately."""


class SceneError(FixedFuncError, ValueError):
    """A scene (from a file or built in Python) breaks the format or OpenGL's ranges.

    ``file`` is the scene file (``None`` for scenes built in Python), ``key`` the
    key path inside it, ``expected`` what the format allows and ``got`` what was
    found.
    """

    def __init__(
        self,
        key: str,
        expected: str,
        got: object = None,
        *,
        file: str | None = None,
        detail: str | None = None,
    ) -> None:
        self.key = key
        self.expected = expected
        self.got = got
        self.file = file
        self.detail = detail
        super().__init__(self._message())

    def _message(self) -> str:
        where = f"{self.file}: " if self.file else ""
        key = f"{shorten(self.key, SHOWN_KEY)}: " if self.key else ""
        text = f"{where}{key}expected {self.expected}"
        if self.got is not None:
            text += f", got {_show(self.got)}"
        if self.detail:
            text += f" ({shorten(self.detail, SHOWN_DETAIL)})"
        return text

    def located(self, file: str | None, prefix: str = "") -> SceneError:
        """The same error with the file and a key-path prefix filled in."""
        key = self.key
        if prefix:
            if not key:
                key = prefix
            elif key.startswith("["):
                key = prefix + key
            else:
                key = f"{prefix}.{key}"
        err = type(self)(key, self.expected, self.got, file=file or self.file, detail=self.detail)
        return err

    def __reduce__(self):  # noqa: ANN204 - pickle's protocol
        # travels between processes (worker pools, Dask) with every field intact
        return (_rebuild_scene_error, (type(self), self.key, self.expected, self.got,
                                       self.file, self.detail))  # fmt: skip


class SceneFileError(SceneError):
    """The scene file itself cannot be read or parsed (missing, unreadable, bad syntax)."""

    def _message(self) -> str:
        where = f"{self.file}: " if self.file else ""
        text = f"{where}{self.expected}"
        if self.detail:
            text += f": {shorten(self.detail, SHOWN_DETAIL)}"
        return text


class UnknownKeyError(SceneError, TypeError):
    """A key (a table key in a scene file, a keyword argument of a scene-model class)
    that is not one of the allowed ones. ``detail`` holds the closest allowed key
    where one is close, and the message then suggests it::

        scene.toml: lights[0].difuse: unknown key; did you mean 'diffuse'?

    It is a TypeError too, as Python's own error for an unexpected keyword is.
    """

    def _message(self) -> str:
        if not self.detail:
            return super()._message()
        where = f"{self.file}: " if self.file else ""
        return f"{where}{shorten(self.key, SHOWN_KEY)}: unknown key; did you mean {self.detail!r}?"


class MeshError(SceneError):
    """A mesh file or primitive cannot be turned into triangles."""


class ContextError(FixedFuncError, RuntimeError):
    """No OpenGL context could be created (driver or library missing)."""


class RenderError(FixedFuncError, RuntimeError):
    """The GPU side failed: a shader did not compile, a size is beyond the limits."""


class UsageError(FixedFuncError, ValueError):
    """Command-line options that do not go together (exit status 2)."""


class OutputError(FixedFuncError, OSError):
    """An output file cannot be written; any existing file is left as it was."""


def unknown_key(
    key: str, name: Any, allowed: tuple[str, ...], where: str, noun: str = "a key"
) -> UnknownKeyError:
    """The error for a key ``name`` (at key path ``key``) that is not one of
    ``allowed``, suggesting the closest allowed key where one is close (difflib)."""
    import difflib  # only for a message: its import is kept off the package's

    close = (
        difflib.get_close_matches(name, allowed, n=1)
        if isinstance(name, str) and len(name) <= SHOWN_CHARS
        else []
    )
    return UnknownKeyError(
        key, f"{noun} of {where}: {', '.join(allowed)}", name, detail=close[0] if close else None
    )


def keyword_errors(cls: type) -> type:
    """Make an unknown keyword argument of ``cls(...)`` (or ``dataclasses.replace``)
    an :class:`UnknownKeyError` with a suggestion, rather than a bare TypeError."""
    init = cls.__init__
    # the fields, then the init-only arguments (dataclasses.InitVar) after them
    names = tuple(f.name for f in fields(cls))
    # (read from the code object: inspect's import costs more than the whole module)
    inner = init
    while hasattr(inner, "__wrapped__"):  # as inspect.signature follows functools.wraps
        inner = inner.__wrapped__
    code = inner.__code__
    params = code.co_varnames[: code.co_argcount + code.co_kwonlyargcount]
    names += tuple(p for p in params if p not in names + ("self",))

    @functools.wraps(init)
    def __init__(self: Any, *args: Any, **kwargs: Any) -> None:
        try:
            init(self, *args, **kwargs)
        except TypeError:
            for name in kwargs:
                if name not in names:
                    raise unknown_key(name, name, names, cls.__name__) from None
            raise

    cls.__init__ = __init__  # type: ignore[misc]
    return cls


SHOWN_CHARS = 80
"""Values in messages are cut to about this many characters (a 100 MB string in a
scene file gives a one-line message, not a 100 MB one)."""
SHOWN_KEY = 160
SHOWN_DETAIL = 400
SHOWN_ITEMS = 8


def shorten(text: str, limit: int = SHOWN_CHARS) -> str:
    """``text``, or its start and its length where it is longer than ``limit``."""
    if len(text) <= limit:
        return text
    return f"{text[: max(limit - 24, 8)]}... ({len(text):,} characters)"


def _rebuild_scene_error(cls: type[SceneError], *parts: object) -> SceneError:
    key, expected, got, file, detail = parts
    return cls(key, expected, got, file=file, detail=detail)  # type: ignore[arg-type]


def _show(value: object) -> str:
    return shorten(_show_value(value), SHOWN_DETAIL)


def _show_value(value: object, depth: int = 0) -> str:
    shape = getattr(value, "shape", None)
    if shape is not None and hasattr(value, "dtype"):  # a numpy array or scalar
        if shape == ():
            return _show_value(value.item())  # type: ignore[attr-defined]
        return f"an array of shape {tuple(shape)} ({value.dtype})"  # type: ignore[attr-defined]
    if isinstance(value, str):
        if len(value) > SHOWN_CHARS:
            return f"{value[: SHOWN_CHARS - 24]!r}... ({len(value):,} characters)"
        return repr(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int) and value.bit_length() > 128:
        digits = int(value.bit_length() * 0.30103) + 1
        return f"an integer of about {digits:,} digits"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        if depth >= 4:
            return "[...]"
        shown = [_show_value(v, depth + 1) for v in value[:SHOWN_ITEMS]]
        if len(value) > SHOWN_ITEMS:
            shown.append(f"... ({len(value):,} items)")
        return "[" + ", ".join(shown) + "]"
    if isinstance(value, dict):
        return "a table"
    return shorten(repr(value), SHOWN_DETAIL)
