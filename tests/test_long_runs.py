"""Quick variants of the long runs: many renders, many Renderer lifetimes,
spawned workers, the thread rule."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from glsl_fixedfunc.errors import RenderError
from glsl_fixedfunc.renderer import Renderer
from glsl_fixedfunc.tools.soak import create_close_cycles, mixed_scenes, render_loop, worker_renders


def test_many_renders_do_not_grow_memory():
    rep = render_loop(600, warmup=100)
    assert rep.renders == 600
    assert rep.growth < 0.05, f"RSS grew {rep.growth:.2%}"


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
