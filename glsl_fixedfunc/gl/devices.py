"""The EGL devices of this machine (EGL_EXT_device_enumeration), for ``--device N``.

EGL_EXT_device_enumeration lists the devices a driver offers without a window
system: each GPU and, with Mesa, its software device (llvmpipe, marked by
EGL_MESA_device_software). The numbers are the order ``eglQueryDevicesEXT``
returns, the order ``Renderer(device=N)`` counts in (moderngl's EGL backend
takes the same list).
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable
from dataclasses import dataclass

from ..errors import ContextError
from . import egl

_EGL_EXTENSIONS = 0x3055
_EGL_DRM_DEVICE_FILE_EXT = 0x3233
_EGL_DRM_RENDER_NODE_FILE_EXT = 0x3377
MAX_DEVICES = 64
"""The most devices asked of eglQueryDevicesEXT."""


@dataclass(frozen=True)
class EGLDevice:
    """One EGL device: its number, its EGL device extensions, its DRM node (where
    EGL_EXT_device_drm gives one) and the GL_RENDERER of a context made on it
    (``None`` where none could be made; ``error`` says why)."""

    index: int
    extensions: tuple[str, ...]
    drm_node: str | None
    renderer: str | None = None
    error: str | None = None

    @property
    def software(self) -> bool:
        return "EGL_MESA_device_software" in self.extensions

    def describe(self) -> str:
        """One line: ``0: llvmpipe (LLVM 15.0.6, 256 bits) [software]``."""
        what = self.renderer or f"no context: {self.error}"
        kind = "software" if self.software else (self.drm_node or "device")
        return f"{self.index}: {what} [{kind}]"


def _proc(name: str, restype: object, *argtypes: object) -> Callable[..., object]:
    fn = egl.extension(name, restype, *argtypes)
    if fn is None:
        raise ContextError(f"{name} is not available: EGL_EXT_device_enumeration is missing")
    return fn


def list_devices(*, probe: bool = True) -> list[EGLDevice]:
    """The EGL devices in eglQueryDevicesEXT's order; with ``probe`` a context is
    made on each to read its GL_RENDERER."""
    egl.library()  # ContextError where libEGL cannot be loaded
    query = _proc(
        "eglQueryDevicesEXT",
        ctypes.c_uint,
        ctypes.c_int,
        ctypes.POINTER(ctypes.c_void_p),
        ctypes.POINTER(ctypes.c_int),
    )
    query_string = _proc("eglQueryDeviceStringEXT", ctypes.c_char_p, ctypes.c_void_p, ctypes.c_int)
    handles = (ctypes.c_void_p * MAX_DEVICES)()
    count = ctypes.c_int()
    if not query(MAX_DEVICES, handles, ctypes.byref(count)):
        raise ContextError("eglQueryDevicesEXT failed")
    devices = []
    for i in range(count.value):
        raw = query_string(handles[i], _EGL_EXTENSIONS) or b""
        extensions = tuple(raw.decode("ascii", "replace").split())
        node = None
        if "EGL_EXT_device_drm_render_node" in extensions:
            node = query_string(handles[i], _EGL_DRM_RENDER_NODE_FILE_EXT)
        if not node and "EGL_EXT_device_drm" in extensions:
            node = query_string(handles[i], _EGL_DRM_DEVICE_FILE_EXT)
        device = EGLDevice(i, extensions, node.decode() if node else None)
        if probe:
            device = _probed(device)
        devices.append(device)
    return devices


def _probed(device: EGLDevice) -> EGLDevice:
    from dataclasses import replace

    from .context import create_context

    try:
        gl = create_context("egl", device.index)
    except ContextError as e:
        return replace(device, error=str(e))
    try:
        return replace(device, renderer=gl.renderer)
    finally:
        gl.release()
