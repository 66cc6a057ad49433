"""Quick variants of the long runs: many renders, many Renderer lifetimes,
spawned workers, the thread rule."""

from __future__ import annotations

import functools
import gc
import random
import threading
import weakref

import numpy as np
import pytest

from glsl_fixedfunc.errors import RenderError
from glsl_fixedfunc.geometry import triangles
from glsl_fixedfunc.render import renderer as renderer_module
from glsl_fixedfunc.render.renderer import Renderer
from glsl_fixedfunc.tools.soak import (
    create_close_cycles,
    mixed_scenes,
    random_scene,
    render_loop,
    worker_renders,
)


def test_many_renders_do_not_grow_memory():
    rep = render_loop(600, warmup=100)
    assert rep.renders == 600
    assert rep.growth < 0.05, f"RSS grew {rep.growth:.2%}"


@pytest.fixture
def small_caches(monkeypatch):
    """Cache sizes small enough that a short run fills and cycles every cache."""
    for name, size in [
        ("MAX_TARGETS", 3),
        ("MAX_PLANS", 4),
        ("MAX_MESHES", 6),
        ("MAX_PROGRAMS", 2),
    ]:
        monkeypatch.setattr(renderer_module, name, size)
    small = functools.lru_cache(maxsize=16)(triangles.primitive_triangles.__wrapped__)
    monkeypatch.setattr(triangles, "primitive_triangles", small)


def test_renders_at_random_sizes_with_new_meshes_do_not_grow_memory(small_caches):
    rep = render_loop(300, warmup=200, seed=2)
    assert rep.growth < 0.05, f"RSS grew {rep.growth:.2%}"


def test_every_cache_is_bounded_and_evictions_keep_images_right(small_caches, renderer):
    rng = random.Random(5)
    scenes = mixed_scenes()
    kept = []  # scenes kept alive: plans are bounded by the LRU, not by collection
    with Renderer() as r:
        for _ in range(40):
            scene = random_scene(rng, scenes)
            kept.append(scene)
            assert np.array_equal(r.render(scene).color, renderer.render(scene).color)
        assert r.cache_sizes == {
            "targets": 3,
            "plans": 4,
            "meshes": 6,
            "programs": 2,
            "textures": 0,  # the mixed scenes have no textures
        }
        assert len(r.programs) == 2 and r.compile_count > 2
        for scene in scenes:  # evicted programs, meshes and targets come back right
            assert np.array_equal(r.render(scene).color, renderer.render(scene).color)


def test_closed_renderers_are_collected():
    refs = []
    for scene in mixed_scenes()[:3]:
        r = Renderer()
        r.render(scene)
        r.close()
        refs.append(weakref.ref(r))
        del r
    gc.collect()
    assert [ref() for ref in refs] == [None, None, None]


def test_an_unclosed_renderer_is_collected_and_its_context_destroyed():
    r = Renderer()
    r.render(mixed_scenes()[0])
    gl, ref = r._gl, weakref.ref(r)
    del r
    gc.collect()
    assert ref() is None
    assert gl.binding is None  # released


def test_renderer_create_close_cycles():
    first, last = create_close_cycles(20)
    assert (last - first) / first < 0.05


def test_renders_in_spawned_workers_match_the_parent():
    results = worker_renders(workers=2, jobs=2, renders=2)
    assert [i for i, _, _ in results] == [0, 1]
    assert len({pid for _, pid, _ in results}) >= 1
    scenes = mixed_scenes()
    with Renderer() as r:
        want = [
            sum(int(r.render(scenes[(j + i) % len(scenes)]).color.sum()) for i in range(2))
            for j in range(2)
        ]
    assert [total for _, _, total in results] == want


def test_one_renderer_per_thread():
    scene = mixed_scenes()[0]
    results: dict[int, np.ndarray] = {}
    errors: list[BaseException] = []

    def work(k: int) -> None:
        try:
            with Renderer() as r:
                for _ in range(3):
                    results[k] = r.render(scene).color
        except BaseException as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert np.array_equal(results[0], results[1])


def test_a_renderer_used_from_another_thread_says_so(renderer):
    scene = mixed_scenes()[0]
    caught: list[BaseException] = []
    t = threading.Thread(target=lambda: _try(renderer, scene, caught))
    t.start()
    t.join()
    assert isinstance(caught[0], RenderError)
    assert "create one Renderer per thread" in str(caught[0])


def _try(renderer, scene, caught):
    try:
        renderer.render(scene)
    except BaseException as e:
        caught.append(e)


def test_closed_renderer_raises():
    r = Renderer()
    r.close()
    with pytest.raises(RenderError, match="this Renderer is closed"):
        r.render(mixed_scenes()[0])
    r.close()  # closing twice is harmless


def test_closing_a_renderer_leaves_another_intact(renderer):
    """GL deletes names in the current context: a Renderer closed while another
    one's context is current must not delete that one's buffers."""
    from glsl_fixedfunc.model.scene import Light, Object, Output, Primitive, Scene
    from glsl_fixedfunc.render.renderer import Renderer

    s = Scene(
        objects=(Object(primitive=Primitive.make("icosphere", subdivisions=2)),),
        lights=(Light(),),
        output=Output(size=(48, 48)),
    )
    before = renderer.render(s).color
    other = Renderer(uber=True)
    other.render(s)
    renderer.render(s)  # the session renderer's context is current now
    other.close()
    assert (renderer.render(s).color == before).all()
