"""Which OpenGL context is current in this thread, and switching between them.

A context is current per thread (EGL 1.4 section 3.7.3, ``eglMakeCurrent``;
OSMesa's ``OSMesaMakeCurrent``), and every GL call goes to the current one.
Each :class:`Binding` makes one context current and, afterwards, puts back
what was current before where that is cheap:

- an EGL context that this process did not make through this package (a
  moderngl context of the application, say) is restored as EGL reports it;
- a context of this package is not switched back to: each makes itself
  current when it is used, and switching back would double the switches
  (about 0.15 ms each on llvmpipe) when Renderers alternate;
- where nothing was current, the context just used stays current.

Mesa's EGL and OSMesa share one GL dispatch, so an EGL context that EGL still
reports as current may have been displaced by an OSMesa context; the binding
last made current in this thread is remembered for that reason.
"""

from __future__ import annotations

import ctypes
import threading
import weakref
from collections.abc import Callable

from . import egl

_tls = threading.local()
_known: weakref.WeakValueDictionary[int, Binding] = weakref.WeakValueDictionary()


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


class Binding:
    """One context and how to make it current.

    ``handle`` identifies the context (EGLContext or OSMesaContext); ``bind``
    makes it current unconditionally; ``is_current`` asks the library whether it
    is current. :meth:`activate` and :meth:`restore` bracket every operation.
    """

    def __init__(
        self,
        backend: str,
        handle: int,
        bind: Callable[[], None],
        is_current: Callable[[], bool],
    ) -> None:
        self.backend = backend
        self.handle = handle
        self._bind = bind
        self._is_current = is_current
        self.alive = True
        _known[handle] = self

    def bind(self) -> None:
        self._bind()
        _tls.last = weakref.ref(self)

    def activate(self) -> object:
        """Make this context current; a token for :meth:`restore` (None where it
        already was)."""
        ref = getattr(_tls, "last", None)
        if ref is not None and ref() is self and self._is_current():
            return None
        egl = egl_current()
        self.bind()
        return egl

    def restore(self, token: object) -> None:
        """Put back what was current before the :meth:`activate` that gave ``token``:
        an EGL context made elsewhere in the process. A context of this package is
        not switched back to (that would cost a second switch per operation; every
        Binding makes its own context current when it is used)."""
        if token is None:
            return
        dpy, draw, read, ctx = token  # type: ignore[misc]
        lib = egl.library_or_none()
        if ctx and ctx != self.handle and ctx not in _known and lib is not None:
            if self.backend != "egl":
                # OSMesa took the GL dispatch while EGL still reports ``ctx``:
                # rebinding the current context would change nothing
                lib.eglMakeCurrent(dpy, None, None, None)
            lib.eglMakeCurrent(dpy, draw, read, ctx)
            _tls.last = None

    def retire(self) -> None:
        """The context is destroyed: never bind it again."""
        self.alive = False
        _known.pop(self.handle, None)
        if getattr(_tls, "last", None) is not None and _tls.last() is self:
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

        super().__init__("egl", handle, bind, is_current)
