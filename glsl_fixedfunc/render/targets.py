"""Render-target bookkeeping shared by the renderer and the legacy oracle.

Both draw offscreen into framebuffer objects of the scene's output size: a
scene is first checked against the context's limits (GL_MAX_RENDERBUFFER_SIZE,
GL_MAX_VIEWPORT_DIMS, GL_MAX_SAMPLES), then drawn into a framebuffer kept by
its size and sample count, made on first use, in a cache of the
:data:`MAX_TARGETS` most recently used ones.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import TypeVar

from ..errors import SceneError
from ..lru import LRU
from ..model.scene import Scene

T = TypeVar("T")

MAX_TARGETS = 8
"""Framebuffers kept per context, one per (size, samples, ...): the most recently used."""


def check_output(scene: Scene, max_size: int, max_samples: int) -> None:
    """A :class:`SceneError` naming ``output.size`` or ``output.samples`` where the
    scene's output exceeds what the context can draw."""
    width, height = scene.output.size
    if width > max_size or height > max_size:
        raise SceneError(
            "output.size",
            f"a width and height of at most {max_size} (this context's maximum)",
            [width, height],
            file=scene.source,
        )
    samples = scene.output.samples
    if samples > max_samples:
        raise SceneError(
            "output.samples",
            f"at most {max_samples} samples (this context's maximum)",
            samples,
            file=scene.source,
        )


def target_cache(
    release: Callable[[T], None], size: int = MAX_TARGETS
) -> LRU[tuple[Hashable, ...], T]:
    """The framebuffers of one context by key, at most ``size``;
    ``release(target)`` frees one that leaves (its context is current then)."""
    return LRU(size, lambda _key, t: release(t))
