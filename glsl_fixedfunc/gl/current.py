"""Which OpenGL context is current in this thread, and switching between them.

A context is current per thread (EGL 1.4 section 3.7.3, ``eglMakeCurrent``;
OSMesa's ``OSMesaMakeCurrent``), and every GL call goes to the current one.
Each :class:`Binding` makes one context current for an operation and,
afterwards, makes current again exactly what was current before
(:meth:`Binding.activate`, :meth:`Binding.restore`):

- an EGL context made elsewhere (a moderngl context of the application, say)
  is made current again with the surfaces EGL reported for it;
- a context of this package (another Renderer's, the legacy oracle's) is
  made current again through its own Binding;
- where nothing was current, nothing is current afterwards: a context of this
  package is never left current for an application's stray GL calls to reach.

Where the context is current already the operation costs no switch. Where it
is not, it costs two: about 9 us to make a context current and 16 us to
release it after a 64 x 64 frame on llvmpipe (2-core Intel Xeon), against
about 0.4 ms for the frame.

Mesa's EGL and OSMesa share one GL dispatch, so an EGL context that EGL still
reports as current may have been displaced by an OSMesa context; the binding
last made current in this thread is remembered for that reason.
"""

from __future__ import annotations

import ctypes
import threading
import weakref
from collections.abc import Callable
from dataclasses import dataclass

from . import egl

_tls = threading.local()


def egl_library() -> ctypes.CDLL | None:
    """libEGL (:func:`glsl_fixedfunc.gl.egl.library`), None where it cannot be
    loaded."""
    return egl.library_or_none()


def egl_current() -> tuple[int | None, int | None, int | None, int | None]:
    """(display, draw surface, read surface, context) current in this thread
    (EGL 1.4 section 3.7.4, eglGetCurrentContext and the like)."""
    lib = egl.library_or_none()
    if lib is None:
        return (None, None, None, None)
    return (
        lib.eglGetCurrentDisplay(),
        lib.eglGetCurrentSurface(egl.EGL_DRAW),
        lib.eglGetCurrentSurface(egl.EGL_READ),
        lib.eglGetCurrentContext(),
    )


@dataclass(frozen=True)
class Saved:
    """What was current in this thread: the EGL state EGL reports and, where one
    of this package's contexts holds the GL dispatch, its Binding."""

    egl: tuple[int | None, int | None, int | None, int | None]
    binding: Binding | None


def _last() -> Binding | None:
    ref = getattr(_tls, "last", None)
    return ref() if ref is not None else None


def saved() -> Saved:
    """What is current in this thread now, for :meth:`Binding.restore`."""
    last = _last()
    if last is not None and not (last.alive and last.is_current()):
        last = None
    return Saved(egl_current(), last)


class Binding:
    """One context and how to make it current.

    ``handle`` identifies the context (EGLContext or OSMesaContext); ``bind``
    makes it current unconditionally; ``unbind`` makes no context current;
    ``is_current`` asks the library whether it is current. :meth:`activate` and
    :meth:`restore` bracket every operation.
    """

    def __init__(
        self,
        backend: str,
        handle: int,
        bind: Callable[[], None],
        is_current: Callable[[], bool],
        unbind: Callable[[], None],
    ) -> None:
        self.backend = backend
        self.handle = handle
        self._bind = bind
        self._is_current = is_current
        self._unbind = unbind
        self.alive = True

    def bind(self) -> None:
        self._bind()
        _tls.last = weakref.ref(self)

    def is_current(self) -> bool:
        return self._is_current()

    def activate(self) -> Saved | None:
        """Make this context current; a token for :meth:`restore` (None where it
        already was, so there is nothing to put back)."""
        if _last() is self and self._is_current():
            return None
        token = saved()
        self.bind()
        return token

    def restore(self, token: Saved | None) -> None:
        """Make current again what was current before the :meth:`activate` (or the
        :func:`saved`) that gave ``token``: a context of this package through its
        Binding, an EGL context made elsewhere as EGL reported it, or nothing.

        A context that was destroyed while current cannot be made current again
        (EGL_BAD_CONTEXT); the thread is then left with no current context."""
        if token is None:
            return
        other = token.binding
        if other is not None and other is not self and other.alive:
            try:
                other.bind()
                return
            except OSError:
                pass  # gone: leave nothing current
        dpy, draw, read, ctx = token.egl
        lib = egl.library_or_none()
        if ctx and lib is not None and other is None:
            if ctx == self.handle:
                return  # this context was current before, and is
            if self.backend != "egl":
                # OSMesa took the GL dispatch while EGL still reports ``ctx``:
                # rebinding the current context would change nothing
                lib.eglMakeCurrent(dpy, None, None, None)
            if lib.eglMakeCurrent(dpy, draw, read, ctx):
                _tls.last = None
                return
        self.release_current()

    def release_current(self) -> None:
        """Make no context current in this thread (this context's library's
        release: eglMakeCurrent or OSMesaMakeCurrent with no context)."""
        self._unbind()
        _tls.last = None

    def retire(self) -> None:
        """The context is destroyed: never bind it again."""
        self.alive = False
        if _last() is self:
            _tls.last = None


class EGLBinding(Binding):
    """An EGL context, made current with the surfaces it was made current with first."""

    def __init__(self, display: int, draw: int | None, read: int | None, handle: int) -> None:
        lib = egl.library()

        def bind() -> None:
            if lib.eglGetCurrentContext() == handle:
                # EGL reports this context, yet it is being bound: OSMesa (or a
                # destroyed context of this package) took the GL dispatch since,
                # and eglMakeCurrent of the current context changes nothing
                lib.eglMakeCurrent(display, None, None, None)
            if not lib.eglMakeCurrent(display, draw, read, handle):
                raise OSError(f"eglMakeCurrent failed: {egl.error_name(lib.eglGetError())}")

        def is_current() -> bool:
            return lib.eglGetCurrentContext() == handle

        def unbind() -> None:
            current = lib.eglGetCurrentDisplay() or display
            lib.eglMakeCurrent(current, None, None, None)

        super().__init__("egl", handle, bind, is_current, unbind)
