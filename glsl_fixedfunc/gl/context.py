"""Headless OpenGL contexts: EGL by default, OSMesa as the fallback.

EGL is moderngl's own standalone backend: Mesa's llvmpipe on a machine
without a GPU, the GPU's driver where there is one. OSMesa renders in memory
through libOSMesa, loaded with ctypes; moderngl attaches to the current
OSMesa context through a function loader. Either way the result is a
:class:`GLContext` holding a moderngl context of at least OpenGL 3.3.

When no context can be made the error names the EGL error (``EGL_NOT_INITIALIZED``,
not ``0x3001``) and the Debian packages that provide what is missing.

Each context comes with a :class:`~glsl_fixedfunc.gl.current.Binding`: every
operation makes its context current first and makes current again what was
current before (:meth:`GLContext.activate`, :meth:`GLContext.restore`): an
application's context, another of this package's, or nothing. Making a
context does too: :func:`create_context` returns with what was current before
current again, and :meth:`GLContext.release` puts it back after the context
is destroyed.

fork: llvmpipe's rasterizer threads and the driver's locks do not survive
``fork()``, so a process forked from one that made a context would hang in
its first read-back. Such a child is detected (``os.register_at_fork``) and
gets a :class:`~glsl_fixedfunc.errors.RenderError` naming the ``spawn`` and
``forkserver`` start methods instead.
"""

from __future__ import annotations

import ctypes
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import moderngl

from ..errors import ContextError, RenderError
from . import egl
from .current import Binding, EGLBinding, Saved, egl_current, egl_library, saved

BACKENDS = ("egl", "osmesa")

EGL_ERRORS = egl.EGL_ERRORS
"""The EGL error names (the one table, :data:`glsl_fixedfunc.gl.egl.EGL_ERRORS`)."""

# What GLContext.reset_state puts back (OpenGL 3.3 core profile, tables 6.x).
_RESET_DISABLED = (
    0x8F9D,  # GL_PRIMITIVE_RESTART
    0x0B41,  # GL_POLYGON_SMOOTH
    0x0BF2,  # GL_COLOR_LOGIC_OP
    0x0B90,  # GL_STENCIL_TEST
    0x0C11,  # GL_SCISSOR_TEST
    0x809E,  # GL_SAMPLE_ALPHA_TO_COVERAGE
    0x809F,  # GL_SAMPLE_ALPHA_TO_ONE
    0x80A0,  # GL_SAMPLE_COVERAGE
    0x8E51,  # GL_SAMPLE_MASK
    0x8DB9,  # GL_FRAMEBUFFER_SRGB
    *range(0x3000, 0x3008),  # GL_CLIP_DISTANCE0 .. 7
)
_RESET_PIXEL_STORE = (
    0x0D00, 0x0D01, 0x0D02, 0x0D03, 0x0D04, 0x806B, 0x806C,  # GL_PACK_SWAP_BYTES ..
    0x0CF0, 0x0CF1, 0x0CF2, 0x0CF3, 0x0CF4, 0x806D, 0x806E,  # GL_UNPACK_SWAP_BYTES ..
)  # fmt: skip
_RESET_SAMPLER_UNITS = 8
_GL_CLAMP_READ_COLOR = 0x891C
_GL_FIXED_ONLY = 0x891D

EGL_PACKAGES = "libegl1 libegl-mesa0 libgl1-mesa-dri"
OSMESA_PACKAGES = "libosmesa6"


FORK_MESSAGE = (
    "this process was forked from one that had created an OpenGL context, and "
    "Mesa's threads and locks do not survive fork(): {what}. Start worker processes "
    "with the spawn or forkserver start method "
    "(multiprocessing.get_context('spawn'), or concurrent.futures.ProcessPoolExecutor("
    "mp_context=multiprocessing.get_context('spawn')))"
)

_context_pid: int | None = None
"""The process in which this package last made an OpenGL context."""
_forked_after_context = False
"""True in a process forked (at any depth) from one that had made a context."""


def _after_fork_in_child() -> None:
    global _forked_after_context
    if _context_pid is not None:
        _forked_after_context = True


os.register_at_fork(after_in_child=_after_fork_in_child)


def note_context_made() -> None:
    """Record that this process made an OpenGL context (any library, any backend)."""
    global _context_pid
    _context_pid = os.getpid()


def check_not_forked(what: str = "cannot create an OpenGL context here") -> None:
    """Raise RenderError in a process forked after a context existed."""
    if _forked_after_context:
        raise RenderError(FORK_MESSAGE.format(what=what))


def egl_error_name(code: int) -> str:
    """The name of the EGL error ``code`` (:func:`glsl_fixedfunc.gl.egl.error_name`)."""
    return egl.error_name(code)


@dataclass
class GLContext:
    """A headless OpenGL context and what it is. It is made current by
    :meth:`activate`; moderngl's ``info`` and ``extensions`` of it are read when
    it is made, so the properties below query no context."""

    ctx: moderngl.Context
    backend: str
    binding: Binding | None = field(default=None, repr=False)
    _keep: list = field(default_factory=list, repr=False)
    _release: object = field(default=None, repr=False)
    _loader: object = field(default=None, repr=False)
    _reset_gl: dict[str, Any] | None = field(default=None, repr=False)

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

    def activate(self) -> Saved | None:
        """Make this context current; a token for :meth:`restore`."""
        if self.binding is None:
            raise RenderError("this OpenGL context has been released")
        try:
            return self.binding.activate()
        except OSError as e:
            raise RenderError(f"cannot make the {self.backend} context current: {e}") from None

    def restore(self, token: Saved | None) -> None:
        """Make current again what was current before the :meth:`activate` that gave
        ``token`` (:meth:`glsl_fixedfunc.gl.current.Binding.restore`)."""
        if self.binding is not None:
            self.binding.restore(token)

    @property
    def max_texture_size(self) -> int:
        """GL_MAX_TEXTURE_SIZE: the largest width or height of a texture image."""
        return int(self.ctx.info["GL_MAX_TEXTURE_SIZE"])

    def proc_address(self, name: str) -> int:
        """The address of the OpenGL function ``name`` in this context (0 if none),
        for the few calls moderngl does not wrap."""
        if self._loader is None:
            self._loader = _EGLLoader(egl.library())
        return int(self._loader.load_opengl_function(name))  # type: ignore[attr-defined]

    def reset_state(self) -> None:
        """Put back, in this context (current), GL's initial values of the state
        the package's drawing relies on and does not set for each frame: after GL
        calls of an application's own in it (``Renderer.current()``). moderngl's
        setters where it has them, so that what it keeps of them stays true:
        polygon mode GL_FILL, no polygon offset, the last vertex provoking
        (OpenGL 3.3 section 2.18), GL_MULTISAMPLE on, no depth clamp and the depth
        range [0, 1] (2.13.1); the rest through GL: primitive restart, polygon
        smoothing, logic op, stencil, scissor, sample coverage, sample mask, sRGB
        writes and the clip distances off, no sampler objects on the texture
        units the package uses, glClampColor(GL_CLAMP_READ_COLOR, GL_FIXED_ONLY)
        and every pack and unpack parameter but the alignments (table 3.1:
        moderngl sets those for each transfer) at their initial values."""
        ctx = self.ctx
        ctx.wireframe = False
        ctx.polygon_offset = (0.0, 0.0)
        ctx.provoking_vertex = moderngl.LAST_VERTEX_CONVENTION
        ctx.multisample = True
        ctx.depth_clamp_range = None
        gl = self._reset_functions()
        for cap in _RESET_DISABLED:
            gl["glDisable"](cap)
        for unit in range(_RESET_SAMPLER_UNITS):
            gl["glBindSampler"](unit, 0)
        gl["glClampColor"](_GL_CLAMP_READ_COLOR, _GL_FIXED_ONLY)
        for pname in _RESET_PIXEL_STORE:
            gl["glPixelStorei"](pname, 0)

    def _reset_functions(self) -> dict[str, object]:
        if self._reset_gl is None:
            signatures = {
                "glDisable": (ctypes.c_uint,),
                "glBindSampler": (ctypes.c_uint, ctypes.c_uint),
                "glClampColor": (ctypes.c_uint, ctypes.c_uint),
                "glPixelStorei": (ctypes.c_uint, ctypes.c_int),
            }
            gl = {}
            for name, argtypes in signatures.items():
                addr = self.proc_address(name)
                if not addr:
                    raise RenderError(f"{name} is not available in this context")
                gl[name] = ctypes.CFUNCTYPE(None, *argtypes)(addr)
            self._reset_gl = gl
        return self._reset_gl

    def make_current(self) -> None:
        """Make this context current and leave it so, for code that keeps track of
        the current context itself (every operation of the package puts back what
        was current before: :meth:`activate`, :meth:`restore`)."""
        self.activate()

    def release(self, token: Saved | None = None) -> None:
        """Destroy the context, with it current while its objects go; then put back
        what was current before: before the :meth:`activate` that gave ``token``
        where the caller made this context current already (a Renderer's close)."""
        binding, self.binding = self.binding, None
        if binding is None:
            return
        own = binding.activate() if binding.alive else None
        if token is None:
            token = own
        try:
            self.ctx.release()
        finally:
            if callable(self._release):
                self._release()
            self._release = None
            self._keep.clear()
            lib = egl_library() if binding.backend == "egl" else None
            if lib is not None and egl_current()[3] == binding.handle:
                lib.eglMakeCurrent(egl_current()[0], None, None, None)
            binding.retire()
            binding.restore(token)


def create_context(backend: str = "egl", device: int | None = None) -> GLContext:
    """A new headless context on ``backend`` ("egl" or "osmesa"); ``device``
    picks EGL device number ``device`` of those EGL_EXT_device_enumeration lists
    (``glsl-fixedfunc info --devices``), ``None`` the first (with the
    surfaceless platform as fallback).

    Making a context makes it current (moderngl's EGL backend, eglMakeCurrent,
    OSMesaMakeCurrent); what was current before (an application's EGL context,
    another of this package's, or nothing) is made current again before this
    returns (EGL 1.4 section 3.7.3), so that the application's next GL calls
    reach its own context. :meth:`GLContext.activate` makes the new one current.

    Raises RenderError in a process forked from one that had a context."""
    if backend not in BACKENDS:
        raise ContextError(f"unknown backend {backend!r}: expected one of {', '.join(BACKENDS)}")
    if device is not None and backend != "egl":
        raise ContextError(f"a device number applies to the egl backend only, not {backend}")
    check_not_forked()
    before = saved()
    gl = _create_egl(device) if backend == "egl" else _create_osmesa()
    note_context_made()
    try:
        # read while the new context is current; moderngl keeps both
        gl.ctx.info  # noqa: B018
        gl.ctx.extensions  # noqa: B018
    finally:
        gl.restore(before)
    return gl


def _create_egl(device: int | None = None) -> GLContext:
    if device is not None:
        ctx = _create_egl_on_device(device)
    else:
        ctx = _create_egl_default()
        if isinstance(ctx, GLContext):  # the surfaceless fallback
            return ctx
    note_context_made()
    dpy, draw, read, handle = egl_current() if egl_library() else (None,) * 4
    if not handle:
        ctx.release()
        raise ContextError("cannot create an EGL context: it is not current after creation")
    return GLContext(ctx, "egl", EGLBinding(dpy, draw, read, handle))


def _libraries() -> dict[str, str]:
    """libGL and libEGL for moderngl's EGL backend, named so that glcontext does not
    look them up with ``find_library`` (a subprocess each); the environment's
    GLCONTEXT_LINUX_LIBGL / GLCONTEXT_LINUX_LIBEGL still take precedence."""
    return {"libgl": egl.soname("GL"), "libegl": egl.soname("EGL")}


def _create_egl_on_device(device: int) -> moderngl.Context:
    """EGL device ``device`` itself: no fallback to another device or platform."""
    if isinstance(device, bool) or not isinstance(device, int) or device < 0:
        raise ContextError(f"EGL device: expected a device number >= 0, got {device!r}")
    try:
        return moderngl.create_standalone_context(
            backend="egl", require=330, device_index=device, **_libraries()
        )
    except Exception as e:
        text = egl.name_codes(str(e)) or type(e).__name__
        raise ContextError(
            f"cannot create an EGL context on device {device}: {text} "
            "(glsl-fixedfunc info --devices lists the devices)"
        ) from None


def _create_egl_default() -> moderngl.Context | GLContext:
    try:
        return moderngl.create_standalone_context(backend="egl", require=330, **_libraries())
    except Exception as e:  # glcontext raises plain Exceptions with EGL codes in them
        text = egl.name_codes(str(e)) or type(e).__name__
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


class _EGLLoader:
    """moderngl's function loader interface over eglGetProcAddress."""

    def __init__(self, lib: ctypes.CDLL) -> None:
        self._proc = lib.eglGetProcAddress

    def load_opengl_function(self, name: str) -> int:
        return self._proc(name.encode()) or 0

    def release(self) -> None:
        pass


@dataclass
class SurfacelessEGL:
    """A current context on EGL's surfaceless platform, without moderngl:
    ``binding.bind()`` makes it current again, ``destroy`` ends it, ``proc``
    finds a GL entry point."""

    api: str
    lib: ctypes.CDLL
    binding: EGLBinding
    destroy: Callable[[], None]

    def proc(self, name: str) -> int:
        return self.lib.eglGetProcAddress(name.encode()) or 0


def surfaceless_egl(api: str = "opengl") -> SurfacelessEGL:
    """A context on EGL's surfaceless platform (Mesa's
    EGL_MESA_platform_surfaceless), through ctypes: no device, no surface.
    ``api`` "opengl": OpenGL 3.3 core profile; "gles": OpenGL ES 3.0
    (``eglBindAPI(EGL_OPENGL_ES_API)``). It is current until its ``destroy``,
    which makes current again what was current before this call."""
    check_not_forked()
    before = saved()
    made = _surfaceless(api)
    destroy_context = made.destroy

    def destroy() -> None:
        destroy_context()  # released first where it is current
        made.binding.retire()
        made.binding.restore(before)

    made.destroy = destroy
    return made


def _surfaceless(api: str) -> SurfacelessEGL:
    try:
        c = egl.create_context("gles" if api == "gles" else "core")
    except AttributeError as e:  # a libEGL without the EGL 1.4 entry points
        raise ContextError(f"libEGL lacks a function: {e}") from None
    note_context_made()
    binding = EGLBinding(c.display, None, None, c.handle)
    try:
        binding.bind()
    except Exception:
        c.destroy()
        raise
    return SurfacelessEGL(api, c.lib, binding, c.destroy)


def create_surfaceless_context() -> GLContext:
    """An OpenGL 3.3 core context on EGL's surfaceless platform with moderngl
    attached (the context of :func:`surfaceless_egl`), current (the fallback of
    :func:`create_context`, which puts back what was current before)."""
    check_not_forked()
    egl_ = _surfaceless("opengl")
    loader = _EGLLoader(egl_.lib)
    try:
        ctx = _attach(loader)
    except Exception as e:
        egl_.destroy()
        raise ContextError(f"cannot attach moderngl to the surfaceless context: {e}") from None
    return GLContext(ctx, "egl", egl_.binding, _release=egl_.destroy, _loader=loader)


def egl_diagnose() -> str | None:
    """Which EGL call fails, and with which error, on the default display: a short
    text such as ``eglInitialize failed: EGL_NOT_INITIALIZED``; ``None`` where the
    default display initializes (the failure is elsewhere)."""
    try:
        lib = egl.library()
    except ContextError as e:
        return str(e)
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
    from ctypes.util import find_library  # here: it imports tempfile and subprocess

    candidates = [find_library("OSMesa"), "libOSMesa.so.8", "libOSMesa.so"]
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
    try:
        return _create_osmesa_with(lib)
    except AttributeError as e:  # a libOSMesa without the functions of OSMesa 11.2+
        raise ContextError(
            f"cannot create an OSMesa context: {lib._name} lacks a function ({e}); "
            f"install Mesa's libOSMesa (Debian: apt-get install {OSMESA_PACKAGES})"
        ) from None


def _create_osmesa_with(lib: ctypes.CDLL) -> GLContext:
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
    lib.OSMesaGetCurrentContext.restype = ctypes.c_void_p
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

    def bind() -> None:
        if not lib.OSMesaMakeCurrent(handle, ctypes.addressof(pixel), _GL_UNSIGNED_BYTE, 1, 1):
            raise OSError("OSMesaMakeCurrent failed")

    def is_current() -> bool:
        return lib.OSMesaGetCurrentContext() == handle

    def unbind() -> None:
        lib.OSMesaMakeCurrent(None, None, 0, 0, 0)  # no context current (OSMesa's release)

    binding = Binding("osmesa", handle, bind, is_current, unbind)
    try:
        binding.bind()
    except OSError:
        binding.retire()
        lib.OSMesaDestroyContext(handle)
        raise ContextError("cannot create an OSMesa context: OSMesaMakeCurrent failed") from None
    loader = _OSMesaLoader(lib)
    try:
        ctx = _attach(loader)
    except Exception as e:
        binding.retire()
        lib.OSMesaDestroyContext(handle)
        raise ContextError(f"cannot attach moderngl to the OSMesa context: {e}") from None

    def destroy() -> None:
        lib.OSMesaDestroyContext(handle)

    return GLContext(ctx, "osmesa", binding, _keep=[pixel], _release=destroy, _loader=loader)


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
