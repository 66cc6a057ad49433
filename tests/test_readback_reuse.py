"""Readback arrays are reused only where nothing refers to them any more: an
Image that is alive (or a view of its arrays) is never written again."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from glsl_fixedfunc.tools.bench.frames import frame_scene, next_scene


def test_a_kept_image_is_never_overwritten(renderer):
    scene = frame_scene(1, 32)
    kept = renderer.render(scene)
    color, depth = kept.color.copy(), kept.depth.copy()
    view = renderer.render(next_scene(scene, "camera", 40)).color[5:9]  # a view outlives it
    view_copy = view.copy()
    other = replace(scene, output=replace(scene.output, background=(1.0, 0.0, 0.0, 1.0)))
    for i in range(5):  # images dropped each time: their arrays are read into again
        image = renderer.render(next_scene(other, "camera", 90 + i))
    assert not np.array_equal(image.color, color)
    np.testing.assert_array_equal(kept.color, color)
    np.testing.assert_array_equal(kept.depth, depth)
    np.testing.assert_array_equal(view, view_copy)


def test_dropped_images_lend_their_arrays(renderer):
    scene = frame_scene(1, 32)
    bases = set()
    image = None
    for i in range(6):
        image = renderer.render(next_scene(scene, "camera", i))  # the previous one held
        bases.add(id(image.color.base))
    assert len(bases) <= 3
    again = renderer.render(scene)
    first = renderer.render(scene)
    np.testing.assert_array_equal(again.color, first.color)
