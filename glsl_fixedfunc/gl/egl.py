"""Mesa's surfaceless EGL platform (EGL_MESA_platform_surfaceless), through ctypes.

The one setup of a context without a device or a surface, for both users: the
renderer's fallback when moderngl's EGL backend finds no device (an OpenGL 3.3
core-profile context, :mod:`glsl_fixedfunc.gl.context`) and the legacy oracle's
compatibility-profile context (:mod:`glsl_fixedfunc.verify.legacy`). The
display is initialized once per process and never terminated: eglTerminate
would end every context on it (EGL 1.4 section 3.2).
"""

from __future__ import annotations

import ctypes
import ctypes.util
from dataclasses import dataclass

from ..errors import ContextError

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


class EGLFailure(ContextError):
    """An EGL call failed: ``what`` is the call, ``code`` the EGL error (None where
    none was reported)."""

    def __init__(self, what: str, code: int | None, message: str | None = None) -> None:
        from .context import egl_error_name

        name = egl_error_name(code) if code is not None else "no EGL error reported"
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
_display: list[int] = []


def library() -> ctypes.CDLL:
    """libEGL with the entry points used here set up."""
    global _lib
    if _lib is None:
        name = ctypes.util.find_library("EGL") or "libEGL.so.1"
        try:
            lib = ctypes.CDLL(name)
        except OSError:
            raise ContextError("libEGL.so.1 cannot be loaded") from None
        try:
            lib.eglGetProcAddress.restype = ctypes.c_void_p
            lib.eglGetProcAddress.argtypes = [ctypes.c_char_p]
            lib.eglGetError.restype = ctypes.c_int
            lib.eglGetDisplay.restype = ctypes.c_void_p
            lib.eglGetDisplay.argtypes = [ctypes.c_void_p]
            lib.eglInitialize.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
            lib.eglBindAPI.argtypes = [ctypes.c_uint]
            lib.eglChooseConfig.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p,
                                            ctypes.c_int, ctypes.c_void_p]  # fmt: skip
            lib.eglCreateContext.restype = ctypes.c_void_p
            lib.eglCreateContext.argtypes = [ctypes.c_void_p] * 4
            lib.eglDestroyContext.argtypes = [ctypes.c_void_p] * 2
            lib.eglMakeCurrent.argtypes = [ctypes.c_void_p] * 4
            lib.eglGetCurrentContext.restype = ctypes.c_void_p
        except AttributeError as e:  # a libEGL without the EGL 1.4 entry points
            raise ContextError(f"libEGL lacks a function: {e}") from None
        _lib = lib
    return _lib


def _failure(lib: ctypes.CDLL, what: str) -> EGLFailure:
    return EGLFailure(what, int(lib.eglGetError()))


def surfaceless_display(*, default_fallback: bool = False) -> int:
    """The surfaceless display, initialized (once per process). Without
    EGL_EXT_platform_base, the default display where ``default_fallback``."""
    if _display:
        return _display[0]
    lib = library()
    addr = lib.eglGetProcAddress(b"eglGetPlatformDisplayEXT")
    dpy = None
    if addr:
        get_display = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_uint, ctypes.c_void_p,
                                       ctypes.c_void_p)(addr)  # fmt: skip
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
