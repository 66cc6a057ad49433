"""Headless OpenGL contexts: EGL by default, OSMesa as the fallback.

EGL is moderngl's own standalone backend: Mesa's llvmpipe on a machine
without a GPU, the GPU's driver where there is one. OSMesa renders in memory
through libOSMesa, loaded with ctypes; moderngl attaches to the current
OSMesa context through a function loader. Either way the result is a
:class:`GLContext` holding a moderngl context of at least OpenGL 3.3.

When no context can be made the error names the EGL error (``EGL_NOT_INITIALIZED``,
not ``0x3001``) and the Debian packages that provide what is missing.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import re
from dataclasses import dataclass, field

import moderngl

from .errors import ContextError

BACKENDS = ("egl", "osmesa")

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

EGL_PACKAGES = "libegl1 libegl-mesa0 libgl1-mesa-dri"
OSMESA_PACKAGES = "libosmesa6"


def egl_error_name(code: int) -> str:
    return EGL_ERRORS.get(code, f"unknown EGL error 0x{code:04X}")


def _name_egl_codes(text: str) -> str:
    """Replace EGL error numbers in a message by their names."""

    def repl(m: re.Match[str]) -> str:
        code = int(m.group(0), 16)
        return egl_error_name(code) if code in EGL_ERRORS else m.group(0)

    return re.sub(r"0x30[0-9A-Fa-f]{2}", repl, text)


@dataclass
class GLContext:
    """A current, headless OpenGL context and what it is."""

    ctx: moderngl.Context
    backend: str
    _keep: list = field(default_factory=list, repr=False)
    _release: object = field(default=None, repr=False)
    _activate: object = field(default=None, repr=False)

    @property
    def renderer(self) -> str:
        return str(self.ctx.info["GL_RENDERER"])

    @property
    def version(self) -> str:
        return str(self.ctx.info["GL_VERSION"])

    @property
    def max_size(self) -> int:
        """The largest width or height a framebuffer may have here."""
        return int(
            min(self.ctx.info["GL_MAX_RENDERBUFFER_SIZE"], self.ctx.info["GL_MAX_VIEWPORT_DIMS"][0])
        )

    @property
    def max_samples(self) -> int:
        return int(self.ctx.info.get("GL_MAX_SAMPLES", 0) or 0)

    def make_current(self) -> None:
        if callable(self._activate):
            self._activate()
        elif self.backend == "egl":
            self.ctx.__enter__()
        # OSMesa: made current at creation, in the thread that owns it

    def release(self) -> None:
        try:
            self.ctx.release()
        finally:
            if callable(self._release):
                self._release()
            self._release = None
            self._keep.clear()


def create_context(backend: str = "egl") -> GLContext:
    """A new headless context on ``backend`` ("egl" or "osmesa")."""
    if backend == "egl":
        return _create_egl()
    if backend == "osmesa":
        return _create_osmesa()
    raise ContextError(f"unknown backend {backend!r}: expected one of {', '.join(BACKENDS)}")


def _create_egl() -> GLContext:
    try:
        ctx = moderngl.create_standalone_context(backend="egl", require=330)
    except Exception as e:  # glcontext raises plain Exceptions with EGL codes in them
        text = _name_egl_codes(str(e)) or type(e).__name__
        try:
            # moderngl's EGL backend picks an EGL device; Mesa's surfaceless
            # platform needs none and may still work
            return create_surfaceless_context()
        except ContextError as second:
            text += f"; surfaceless platform: {second.args[0]}"
        diagnosis = egl_diagnose()
        if diagnosis and diagnosis not in text:
            text += f" ({diagnosis})"
        raise ContextError(
            f"cannot create an EGL context: {text}. Install Mesa's EGL libraries "
            f"(Debian: apt-get install {EGL_PACKAGES}) or try --backend osmesa "
            f"(apt-get install {OSMESA_PACKAGES})"
        ) from None
    return GLContext(ctx, "egl")


_EGL_PLATFORM_SURFACELESS_MESA = 0x31DD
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


class _EGLLoader:
    """moderngl's function loader interface over eglGetProcAddress."""

    def __init__(self, lib: ctypes.CDLL) -> None:
        self._proc = lib.eglGetProcAddress

    def load_opengl_function(self, name: str) -> int:
        return self._proc(name.encode()) or 0

    def release(self) -> None:
        pass


def create_surfaceless_context() -> GLContext:
    """An OpenGL 3.3 core context on EGL's surfaceless platform (Mesa's
    EGL_MESA_platform_surfaceless), through ctypes: no device, no surface."""
    name = ctypes.util.find_library("EGL") or "libEGL.so.1"
    try:
        lib = ctypes.CDLL(name)
    except OSError:
        raise ContextError("libEGL.so.1 cannot be loaded") from None
    lib.eglGetProcAddress.restype = ctypes.c_void_p
    lib.eglGetProcAddress.argtypes = [ctypes.c_char_p]
    lib.eglGetError.restype = ctypes.c_int
    lib.eglInitialize.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    lib.eglBindAPI.argtypes = [ctypes.c_uint]
    lib.eglChooseConfig.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p,
                                    ctypes.c_int, ctypes.c_void_p]  # fmt: skip
    lib.eglCreateContext.restype = ctypes.c_void_p
    lib.eglCreateContext.argtypes = [ctypes.c_void_p] * 4
    lib.eglMakeCurrent.argtypes = [ctypes.c_void_p] * 4
    lib.eglDestroyContext.argtypes = [ctypes.c_void_p] * 2
    lib.eglTerminate.argtypes = [ctypes.c_void_p]

    def fail(what: str) -> ContextError:
        return ContextError(f"{what} failed: {egl_error_name(lib.eglGetError())}")

    addr = lib.eglGetProcAddress(b"eglGetPlatformDisplayEXT")
    if not addr:
        raise ContextError("eglGetPlatformDisplayEXT is not available")
    get_display = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_uint, ctypes.c_void_p,
                                   ctypes.c_void_p)(addr)  # fmt: skip
    dpy = get_display(_EGL_PLATFORM_SURFACELESS_MESA, None, None)
    if not dpy:
        raise fail("eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA)")
    major, minor = ctypes.c_int(), ctypes.c_int()
    if not lib.eglInitialize(dpy, ctypes.byref(major), ctypes.byref(minor)):
        raise fail("eglInitialize")
    if not lib.eglBindAPI(_EGL_OPENGL_API):
        raise fail("eglBindAPI(EGL_OPENGL_API)")
    attrs = (ctypes.c_int * 5)(
        _EGL_SURFACE_TYPE, _EGL_PBUFFER_BIT, _EGL_RENDERABLE_TYPE, _EGL_OPENGL_BIT, _EGL_NONE
    )
    config, count = ctypes.c_void_p(), ctypes.c_int()
    if not lib.eglChooseConfig(dpy, attrs, ctypes.byref(config), 1, ctypes.byref(count)):
        raise fail("eglChooseConfig")
    if count.value < 1:
        raise ContextError("eglChooseConfig found no OpenGL config")
    ctx_attrs = (ctypes.c_int * 7)(
        _EGL_CONTEXT_MAJOR_VERSION, 3,
        _EGL_CONTEXT_MINOR_VERSION, 3,
        _EGL_CONTEXT_OPENGL_PROFILE_MASK, _EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
        _EGL_NONE,
    )  # fmt: skip
    handle = lib.eglCreateContext(dpy, config, None, ctx_attrs)
    if not handle:
        raise fail("eglCreateContext")

    def activate() -> None:
        if not lib.eglMakeCurrent(dpy, None, None, handle):
            raise fail("eglMakeCurrent")

    def destroy() -> None:
        lib.eglMakeCurrent(dpy, None, None, None)
        lib.eglDestroyContext(dpy, handle)

    try:
        activate()
        ctx = _attach(_EGLLoader(lib))
    except Exception as e:
        destroy()
        raise ContextError(f"cannot attach moderngl to the surfaceless context: {e}") from None
    return GLContext(ctx, "egl", _release=destroy, _activate=activate)


def egl_diagnose() -> str | None:
    """Which EGL call fails, and with which error, on the default display: a short
    text such as ``eglInitialize failed: EGL_NOT_INITIALIZED``; ``None`` where the
    default display initializes (the failure is elsewhere)."""
    name = ctypes.util.find_library("EGL") or "libEGL.so.1"
    try:
        lib = ctypes.CDLL(name)
    except OSError:
        return "libEGL.so.1 cannot be loaded"
    lib.eglGetError.restype = ctypes.c_int
    lib.eglGetDisplay.restype = ctypes.c_void_p
    lib.eglGetDisplay.argtypes = [ctypes.c_void_p]
    lib.eglInitialize.restype = ctypes.c_uint
    lib.eglInitialize.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    lib.eglTerminate.argtypes = [ctypes.c_void_p]
    dpy = lib.eglGetDisplay(None)
    if not dpy:
        return f"eglGetDisplay failed: {egl_error_name(lib.eglGetError())}"
    major, minor = ctypes.c_int(), ctypes.c_int()
    if not lib.eglInitialize(dpy, ctypes.byref(major), ctypes.byref(minor)):
        return f"eglInitialize failed: {egl_error_name(lib.eglGetError())}"
    lib.eglTerminate(dpy)
    return None


# OSMesa constants (GL/osmesa.h)
_OSMESA_RGBA = 0x1908
_OSMESA_FORMAT = 0x22
_OSMESA_DEPTH_BITS = 0x30
_OSMESA_STENCIL_BITS = 0x31
_OSMESA_ACCUM_BITS = 0x32
_OSMESA_PROFILE = 0x33
_OSMESA_CORE_PROFILE = 0x34
_OSMESA_CONTEXT_MAJOR_VERSION = 0x36
_OSMESA_CONTEXT_MINOR_VERSION = 0x37
_GL_UNSIGNED_BYTE = 0x1401


def _load_osmesa() -> ctypes.CDLL:
    candidates = [ctypes.util.find_library("OSMesa"), "libOSMesa.so.8", "libOSMesa.so"]
    for name in candidates:
        if not name:
            continue
        try:
            return ctypes.CDLL(name)
        except OSError:
            continue
    raise ContextError(
        "cannot create an OSMesa context: libOSMesa is not installed "
        f"(Debian: apt-get install {OSMESA_PACKAGES}); the default backend is egl"
    )


class _OSMesaLoader:
    """moderngl's function loader interface over OSMesaGetProcAddress."""

    def __init__(self, lib: ctypes.CDLL) -> None:
        self._proc = lib.OSMesaGetProcAddress
        self._proc.restype = ctypes.c_void_p
        self._proc.argtypes = [ctypes.c_char_p]

    def load_opengl_function(self, name: str) -> int:
        return self._proc(name.encode()) or 0

    def release(self) -> None:
        pass


def _create_osmesa() -> GLContext:
    lib = _load_osmesa()
    lib.OSMesaCreateContextAttribs.restype = ctypes.c_void_p
    lib.OSMesaCreateContextAttribs.argtypes = [ctypes.POINTER(ctypes.c_int), ctypes.c_void_p]
    lib.OSMesaMakeCurrent.restype = ctypes.c_ubyte
    lib.OSMesaMakeCurrent.argtypes = [
        ctypes.c_void_p,
        ctypes.c_void_p,
        ctypes.c_uint,
        ctypes.c_int,
        ctypes.c_int,
    ]
    lib.OSMesaDestroyContext.argtypes = [ctypes.c_void_p]
    attrs = (ctypes.c_int * 15)(
        _OSMESA_FORMAT, _OSMESA_RGBA,
        _OSMESA_DEPTH_BITS, 24,
        _OSMESA_STENCIL_BITS, 0,
        _OSMESA_ACCUM_BITS, 0,
        _OSMESA_PROFILE, _OSMESA_CORE_PROFILE,
        _OSMESA_CONTEXT_MAJOR_VERSION, 3,
        _OSMESA_CONTEXT_MINOR_VERSION, 3,
        0,
    )  # fmt: skip
    handle = lib.OSMesaCreateContextAttribs(attrs, None)
    if not handle:
        raise ContextError("cannot create an OSMesa context: OSMesaCreateContextAttribs failed")
    # OSMesa needs a color buffer to make the context current; drawing goes to
    # framebuffer objects, so one pixel is enough.
    pixel = (ctypes.c_ubyte * 4)()
    if not lib.OSMesaMakeCurrent(handle, ctypes.addressof(pixel), _GL_UNSIGNED_BYTE, 1, 1):
        lib.OSMesaDestroyContext(handle)
        raise ContextError("cannot create an OSMesa context: OSMesaMakeCurrent failed")
    try:
        ctx = _attach(_OSMesaLoader(lib))
    except Exception as e:
        lib.OSMesaDestroyContext(handle)
        raise ContextError(f"cannot attach moderngl to the OSMesa context: {e}") from None

    def destroy() -> None:
        lib.OSMesaDestroyContext(handle)

    return GLContext(ctx, "osmesa", _keep=[pixel], _release=destroy)


def _attach(loader: object) -> moderngl.Context:
    """A moderngl Context over the context current in this thread, through ``loader``."""
    from collections import deque

    ctx = moderngl.Context.__new__(moderngl.Context)
    ctx.mglo, ctx.version_code = moderngl.mgl.create_context(context=loader)
    ctx._info = None
    ctx._extensions = None
    ctx.extra = None
    ctx._gc_mode = None
    ctx._objects = deque()
    ctx._screen = ctx.detect_framebuffer(0)
    ctx.fbo = ctx.detect_framebuffer()
    ctx.mglo.fbo = ctx.fbo.mglo
    if ctx.version_code < 330:
        raise ContextError(f"OpenGL 3.3 is needed, the context has {ctx.version_code}")
    return ctx
