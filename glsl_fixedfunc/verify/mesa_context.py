"""Mesa's compatibility-profile context, for the legacy oracle and the replay.

What :mod:`.legacy` (the oracle's own drawing) and :mod:`.replay` (the calls of
``export --legacy-calls`` issued one by one) share, in one module below both:

- PyOpenGL on EGL's platform (``PYOPENGL_PLATFORM=egl``, read once, when
  ``OpenGL`` is first imported), and why it is missing where it is;
- :class:`MesaContext`: a compatibility-profile context on Mesa's surfaceless
  display (:func:`glsl_fixedfunc.gl.egl.create_context`, the one setup the
  renderer's fallback uses too), made current for each operation and what was
  current before made current again (:mod:`glsl_fixedfunc.gl.current`);
  PyOpenGL is told of each change (``OpenGL.dispatch.make_current`` and
  ``forget_context``, PyOpenGL 4), since it checks errors in the context it
  was told of: without that, a second oracle made after a first was closed
  raised no GL error at all;
- :func:`gl_failure`: a GL error named by the GL function and the error
  (OpenGL 2.1 section 2.5, table 2.3), not PyOpenGL's function object;
- :func:`flush_material`: the flush that orders Mesa's pending glMaterial
  values before color tracking, which both drawings need.
"""

from __future__ import annotations

import os
from typing import Any

from ..errors import ContextError
from ..gl import egl
from ..gl.context import check_not_forked, note_context_made
from ..gl.current import EGLBinding, Saved

# PyOpenGL picks its platform once, when OpenGL is first imported.
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")


class _NoGLError(Exception):
    """Stands for PyOpenGL's GLError where PyOpenGL is missing (never raised)."""


GL: Any
contextdata: Any
GLError: type[Exception]
IMPORT_ERROR: Exception | None
try:
    from OpenGL import GL, contextdata
    from OpenGL.error import GLError

    IMPORT_ERROR = None
except Exception as e:  # PyOpenGL missing, or libEGL / libOpenGL missing
    GL = contextdata = None
    GLError = _NoGLError
    IMPORT_ERROR = e

try:
    from OpenGL import dispatch as _dispatch
except Exception:  # PyOpenGL before 4.0: no per-context records to keep
    _dispatch = None

EGL_PACKAGES = "libegl1 libegl-mesa0 libgl1-mesa-dri"

GL_ERRORS = {
    0x0500: "GL_INVALID_ENUM",
    0x0501: "GL_INVALID_VALUE",
    0x0502: "GL_INVALID_OPERATION",
    0x0503: "GL_STACK_OVERFLOW",
    0x0504: "GL_STACK_UNDERFLOW",
    0x0505: "GL_OUT_OF_MEMORY",
    0x0506: "GL_INVALID_FRAMEBUFFER_OPERATION",
}
"""glGetError's values by name (OpenGL 2.1 section 2.5, table 2.3; OpenGL 3.0
adds GL_INVALID_FRAMEBUFFER_OPERATION)."""


def gl_error_name(code: int) -> str:
    """``GL_INVALID_ENUM`` for 0x0500; unknown codes in hexadecimal."""
    return GL_ERRORS.get(code, f"GL error 0x{code:04X}")


def gl_failure(e: Exception) -> str:
    """What a PyOpenGL GLError says, as ``glShadeModel failed: GL_INVALID_ENUM``:
    the GL function by its name (PyOpenGL's ``baseOperation`` is a ctypes
    function object whose repr is only an address) and the error by its name."""
    op = getattr(e, "baseOperation", None)
    name = getattr(op, "__name__", None) if op is not None else None
    if not isinstance(name, str) or not name:
        name = "a GL call"
    code = getattr(e, "err", None)
    try:
        what = gl_error_name(int(code)) if code is not None else str(e)
    except (TypeError, ValueError):
        what = str(e)
    return f"{name} failed: {what}"


def _egl_failure(what: str, code: int | None) -> ContextError:
    name = egl.error_name(code) if code is not None else "no EGL error reported"
    return ContextError(
        f"cannot create the legacy OpenGL (compatibility profile) context: {what} failed "
        f"({name}). Install Mesa's EGL libraries (Debian: apt-get install {EGL_PACKAGES})"
    )


def _create_compat_context() -> egl.SurfacelessContext:
    """A compatibility-profile context on Mesa's surfaceless display, not current."""
    check_not_forked("cannot create the legacy oracle's context here")
    note_context_made()
    try:
        return egl.create_context("compat", default_fallback=True)
    except egl.EGLFailure as e:
        raise _egl_failure(e.what, e.code) from None
    except egl.NoOpenGLConfig:
        raise ContextError(
            "cannot create the legacy OpenGL (compatibility profile) context: EGL has no "
            "config with EGL_OPENGL_BIT (no desktop OpenGL driver)"
        ) from None
    except ContextError as e:
        raise ContextError(
            f"cannot create the legacy OpenGL (compatibility profile) context: {e}"
        ) from None


class MesaContext:
    """A compatibility-profile context on Mesa's surfaceless display, through
    PyOpenGL. :meth:`activate` makes it current, :meth:`restore` makes current
    again what was current before; :meth:`destroy` ends it. It belongs to the
    thread that made it."""

    def __init__(self) -> None:
        if IMPORT_ERROR is not None:
            raise ContextError(
                "cannot create the legacy OpenGL context: PyOpenGL with EGL is not "
                f"available ({type(IMPORT_ERROR).__name__}: {IMPORT_ERROR}). "
                "Install PyOpenGL (pip install 'glsl-fixedfunc[legacy]') and Mesa's EGL "
                f"libraries (Debian: apt-get install {EGL_PACKAGES})"
            )
        self._egl = _create_compat_context()
        self.display = self._egl.display
        self.handle = self._egl.handle
        self._binding = EGLBinding(self.display, None, None, self.handle)

    def activate(self) -> Saved | None:
        """Make this context current (and PyOpenGL's record of it); the token for
        :meth:`restore`. ContextError where EGL refuses."""
        if not self._binding.alive:
            raise ContextError("the legacy OpenGL context has been destroyed")
        try:
            token = self._binding.activate()
        except OSError as e:
            raise ContextError(f"cannot make the legacy OpenGL context current: {e}") from None
        if _dispatch is not None:
            _dispatch.make_current(self.handle, "GL")
        return token

    def restore(self, token: Saved | None) -> None:
        """Make current again what was current before the :meth:`activate` that
        gave ``token``."""
        self._binding.restore(token)

    def destroy(self, token: Saved | None, *, current: bool) -> None:
        """Destroy the context, then make current again what was current before
        the :meth:`activate` that gave ``token``. ``current``: it is current now
        (made so for this), so PyOpenGL's records of it are dropped first."""
        if not self._binding.alive:
            return
        try:
            if current:
                contextdata.cleanupContext()  # the client arrays PyOpenGL kept for it
                if _dispatch is not None:
                    _dispatch.forget_context(self.handle)
        finally:
            self._egl.destroy()  # released first where it is current
            self._binding.retire()
            self._binding.restore(token)


def flush_material() -> None:
    """Make pending glMaterial values take effect now.

    OpenGL 2.1 section 2.14.3 says parameters under glColorMaterial always track
    the current color. Mesa 22.3 applies glMaterial values set outside Begin/End
    lazily: they become attributes of its immediate-mode vertex, copied into the
    material at each flush of current state where they differ from it. Its
    color tracking, though, is applied again at such a flush only when the
    current color changed. So after glEnable(GL_COLOR_MATERIAL) and a glColor
    equal to the current color (an object drawn after another of the same color),
    the draw's flush puts the stale glMaterial value over the tracked one and the
    object is drawn with its material instead of its color. A glGet before the
    tracking is enabled flushes fully (the pending values are applied and leave the
    immediate-mode vertex); measured with the replay of two such objects
    (tests/test_legacy_replay.py), a flush after glEnable(GL_COLOR_MATERIAL), after
    glColor or before the draw does not help. One here, between the glMaterial
    calls and glColorMaterial, orders the updates as the specification does."""
    GL.glGetMaterialfv(GL.GL_FRONT, GL.GL_SHININESS)
