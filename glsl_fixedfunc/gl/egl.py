"""Mesa's surfaceless EGL platform (EGL_MESA_platform_surfaceless), through ctypes.

The one setup of a context without a device or a surface, for both users: the
renderer's fallback when moderngl's EGL backend finds no device (an OpenGL 3.3
core-profile context, :mod:`glsl_fixedfunc.gl.context`) and the legacy oracle's
compatibility-profile context (:mod:`glsl_fixedfunc.verify.legacy`). The
display is initialized once per process and never terminated: eglTerminate
would end every context on it (EGL 1.4 section 3.2).

This is the one module that loads libEGL (:func:`library`, once per process,
with every entry point the package calls set up) and the one table of EGL
error names (:data:`EGL_ERRORS`, EGL 1.4 section 3.1, table 3.1):
:mod:`~glsl_fixedfunc.gl.current`, :mod:`~glsl_fixedfunc.gl.context`,
:mod:`~glsl_fixedfunc.gl.devices`, the renderer's texture uploads in an
application's context and the legacy oracle all use them.
"""

from __future__ import annotations

import ctypes
import re
from collections.abc import Callable
from dataclasses import dataclass

from ..errors import ContextError

EGL_ERRORS = {
    0x3000: "EGL_SUCCESS",
    0x3001: "EGL_NOT_INITIALIZED",
    0x3002: "EGL_BAD_ACCESS",
    0x3003: "EGL_BAD_ALLOC",
    0x3004: "EGL_BAD_ATTRIBUTE",
    0x3005: "EGL_BAD_CONFIG",
    0x3006: "EGL_BAD_CONTEXT",
    0x3007: "EGL_BAD_CURRENT_SURFACE",
    0x3008: "EGL_BAD_DISPLAY",
    0x3009: "EGL_BAD_MATCH",
    0x300A: "EGL_BAD_NATIVE_PIXMAP",
    0x300B: "EGL_BAD_NATIVE_WINDOW",
    0x300C: "EGL_BAD_PARAMETER",
    0x300D: "EGL_BAD_SURFACE",
    0x300E: "EGL_CONTEXT_LOST",
}
"""The values eglGetError returns (EGL 1.4 section 3.1, table 3.1) by name."""

EGL_PLATFORM_SURFACELESS_MESA = 0x31DD
_EGL_DEFAULT_DISPLAY = None
_EGL_NONE = 0x3038
_EGL_RENDERABLE_TYPE = 0x3040
_EGL_SURFACE_TYPE = 0x3033
_EGL_PBUFFER_BIT = 0x0001
_EGL_OPENGL_BIT = 0x0008
_EGL_OPENGL_API = 0x30A2
_EGL_CONTEXT_MAJOR_VERSION = 0x3098
_EGL_CONTEXT_MINOR_VERSION = 0x30FB
_EGL_CONTEXT_OPENGL_PROFILE_MASK = 0x30FD
_EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT = 0x1

_EGL_OPENGL_ES_API = 0x30A0
EGL_DRAW = 0x3059
EGL_READ = 0x305A
_EGL_OPENGL_ES3_BIT = 0x0040

_CONTEXT_ATTRIBUTES: dict[str, tuple[int, ...]] = {
    "core": (
        _EGL_CONTEXT_MAJOR_VERSION, 3,
        _EGL_CONTEXT_MINOR_VERSION, 3,
        _EGL_CONTEXT_OPENGL_PROFILE_MASK, _EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
        _EGL_NONE,
    ),
    "compat": (),
    "gles": (_EGL_CONTEXT_MAJOR_VERSION, 3, _EGL_CONTEXT_MINOR_VERSION, 0, _EGL_NONE),
}  # fmt: skip


def _configs(renderable: int) -> tuple[tuple[int, ...], ...]:
    """The configs asked for, in turn: pbuffer-capable, then any of the API."""
    return (
        (_EGL_SURFACE_TYPE, _EGL_PBUFFER_BIT, _EGL_RENDERABLE_TYPE, renderable),
        (_EGL_RENDERABLE_TYPE, renderable),
    )


def error_name(code: int) -> str:
    """The name of the EGL error ``code`` (``EGL_BAD_DISPLAY`` for 0x3008)."""
    return EGL_ERRORS.get(code, f"unknown EGL error 0x{code:04X}")


def name_codes(text: str) -> str:
    """``text`` with the EGL error numbers in it replaced by their names."""

    def repl(m: re.Match[str]) -> str:
        code = int(m.group(0), 16)
        return error_name(code) if code in EGL_ERRORS else m.group(0)

    return re.sub(r"0x30[0-9A-Fa-f]{2}", repl, text)


class EGLFailure(ContextError):
    """An EGL call failed: ``what`` is the call, ``code`` the EGL error (None where
    none was reported)."""

    def __init__(self, what: str, code: int | None, message: str | None = None) -> None:
        name = error_name(code) if code is not None else "no EGL error reported"
        super().__init__(message or f"{what} failed: {name}")
        self.what = what
        self.code = code
        self.error_name = name


class NoOpenGLConfig(ContextError):
    """The display has no config for the API asked for."""


@dataclass(frozen=True)
class SurfacelessContext:
    """A context on the surfaceless display; ``lib`` is libEGL."""

    lib: ctypes.CDLL
    display: int
    handle: int

    def destroy(self) -> None:
        """Destroy the context, released first where it is current in this thread."""
        if self.lib.eglGetCurrentContext() == self.handle:
            self.lib.eglMakeCurrent(self.display, None, None, None)
        self.lib.eglDestroyContext(self.display, self.handle)


_lib: ctypes.CDLL | None = None
_missing = False  # libEGL was looked for and is not there (not looked for again)
_display: list[int] = []

_VOID_P = ctypes.c_void_p
_SIGNATURES: dict[str, tuple[object, list[object]]] = {
    # name: (restype, argtypes), EGL 1.4 chapter 3
    "eglGetProcAddress": (_VOID_P, [ctypes.c_char_p]),
    "eglGetError": (ctypes.c_int, []),
    "eglGetDisplay": (_VOID_P, [_VOID_P]),
    "eglInitialize": (ctypes.c_uint, [_VOID_P, _VOID_P, _VOID_P]),
    "eglTerminate": (ctypes.c_uint, [_VOID_P]),
    "eglBindAPI": (ctypes.c_uint, [ctypes.c_uint]),
    "eglChooseConfig": (ctypes.c_uint, [_VOID_P, _VOID_P, _VOID_P, ctypes.c_int, _VOID_P]),
    "eglCreateContext": (_VOID_P, [_VOID_P] * 4),
    "eglDestroyContext": (ctypes.c_uint, [_VOID_P] * 2),
    "eglMakeCurrent": (ctypes.c_uint, [_VOID_P] * 4),
    "eglGetCurrentContext": (_VOID_P, []),
    "eglGetCurrentDisplay": (_VOID_P, []),
    "eglGetCurrentSurface": (_VOID_P, [ctypes.c_int]),
}


_SONAMES: dict[str, str] = {}


def soname(name: str) -> str:
    """The library ``lib<name>``'s file name to load, ``lib<name>.so.1`` where that
    loads: ``ctypes.util.find_library`` runs ``ldconfig -p`` in a subprocess
    (about 10 ms a call, twice per context made through moderngl otherwise), so
    it is asked only where the usual name does not load."""
    hit = _SONAMES.get(name)
    if hit is not None:
        return hit
    usual = f"lib{name}.so.1"
    try:
        ctypes.CDLL(usual)
        found = usual
    except OSError:
        from ctypes.util import find_library  # here: it imports tempfile and subprocess

        found = find_library(name) or usual
    _SONAMES[name] = found
    return found


def library() -> ctypes.CDLL:
    """libEGL, loaded once per process, with the entry points the package calls
    set up (:data:`_SIGNATURES`). ContextError where it cannot be loaded or lacks
    an EGL 1.4 function."""
    global _lib, _missing
    if _lib is not None:
        return _lib
    if _missing:
        raise ContextError("libEGL.so.1 cannot be loaded")
    name = soname("EGL")
    try:
        lib = ctypes.CDLL(name)
    except OSError:
        _missing = True
        raise ContextError("libEGL.so.1 cannot be loaded") from None
    try:
        for fn, (restype, argtypes) in _SIGNATURES.items():
            f = getattr(lib, fn)
            f.restype = restype
            f.argtypes = argtypes
    except AttributeError as e:  # a libEGL without the EGL 1.4 entry points
        raise ContextError(f"libEGL lacks a function: {e}") from None
    _lib = lib
    return _lib


def library_or_none() -> ctypes.CDLL | None:
    """:func:`library`, or None where libEGL cannot be used."""
    try:
        return library()
    except ContextError:
        return None


def proc_address(name: str) -> int:
    """eglGetProcAddress (EGL 1.4 section 3.10): the address of the GL or EGL
    function ``name``, 0 where there is none (or no libEGL)."""
    lib = library_or_none()
    if lib is None:
        return 0
    return int(lib.eglGetProcAddress(name.encode()) or 0)


def extension(name: str, restype: object, *argtypes: object) -> Callable[..., object] | None:
    """The EGL extension function ``name`` with its C signature, through
    eglGetProcAddress; None where the implementation has none."""
    addr = proc_address(name)
    if not addr:
        return None
    return ctypes.CFUNCTYPE(restype, *argtypes)(addr)  # type: ignore[no-any-return]


def _failure(lib: ctypes.CDLL, what: str) -> EGLFailure:
    return EGLFailure(what, int(lib.eglGetError()))


def surfaceless_display(*, default_fallback: bool = False) -> int:
    """The surfaceless display, initialized (once per process). Without
    EGL_EXT_platform_base, the default display where ``default_fallback``."""
    if _display:
        return _display[0]
    lib = library()
    get_display = extension(
        "eglGetPlatformDisplayEXT", ctypes.c_void_p, ctypes.c_uint, ctypes.c_void_p, ctypes.c_void_p
    )
    dpy = None
    if get_display is not None:
        dpy = get_display(EGL_PLATFORM_SURFACELESS_MESA, _EGL_DEFAULT_DISPLAY, None)
        if not dpy and not default_fallback:
            raise _failure(lib, "eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA)")
    elif not default_fallback:
        raise ContextError("eglGetPlatformDisplayEXT is not available")
    if not dpy:
        dpy = lib.eglGetDisplay(_EGL_DEFAULT_DISPLAY)
        if not dpy:
            raise _failure(lib, "eglGetDisplay")
    major, minor = ctypes.c_int(), ctypes.c_int()
    if not lib.eglInitialize(dpy, ctypes.byref(major), ctypes.byref(minor)):
        raise _failure(lib, "eglInitialize")
    _display.append(dpy)
    return dpy


def create_context(profile: str, *, default_fallback: bool = False) -> SurfacelessContext:
    """A context on the surfaceless display, not made current. ``profile``:
    "core", desktop OpenGL 3.3 core profile; "compat", desktop OpenGL without
    profile attributes, which EGL 1.5 section 3.7.1 makes a compatibility-profile
    context where the driver has one; "gles", OpenGL ES 3.0."""
    lib = library()
    dpy = surfaceless_display(default_fallback=default_fallback)
    gles = profile == "gles"
    if not lib.eglBindAPI(_EGL_OPENGL_ES_API if gles else _EGL_OPENGL_API):
        raise _failure(
            lib, "eglBindAPI(EGL_OPENGL_ES_API)" if gles else "eglBindAPI(EGL_OPENGL_API)"
        )
    renderable = _EGL_OPENGL_ES3_BIT if gles else _EGL_OPENGL_BIT
    config, count = ctypes.c_void_p(), ctypes.c_int()
    for attrs in _configs(renderable):
        attr_list = (ctypes.c_int * (len(attrs) + 1))(*attrs, _EGL_NONE)
        ok = lib.eglChooseConfig(dpy, attr_list, ctypes.byref(config), 1, ctypes.byref(count))
        if ok and count.value > 0:
            break
    else:
        if not ok:
            raise _failure(lib, "eglChooseConfig")
        raise NoOpenGLConfig(
            f"eglChooseConfig found no {'OpenGL ES 3' if gles else 'OpenGL'} config"
        )
    ctx_attrs = _CONTEXT_ATTRIBUTES[profile]
    attr_array = (ctypes.c_int * len(ctx_attrs))(*ctx_attrs) if ctx_attrs else None
    handle = lib.eglCreateContext(dpy, config, None, attr_array)
    if not handle:
        raise _failure(lib, "eglCreateContext")
    return SurfacelessContext(lib, dpy, handle)
