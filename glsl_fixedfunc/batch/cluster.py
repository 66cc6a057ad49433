"""Batches on a Dask ``distributed`` cluster (``--scheduler ADDRESS``, ``client=``).

Needs the ``dask`` extra (``pip install 'glsl-fixedfunc[dask]'``: dask and
distributed); imported only when a client is given.

Each worker keeps one Renderer for its lifetime through a worker plugin,
:class:`RendererPlugin`: the plugin owns a thread that makes the Renderer
when the worker starts, runs every scene that worker is given (an OpenGL
context is current in one thread, so tasks hand their scene to it whatever
thread Dask runs them in) and closes it when the worker stops. A worker that
Dask restarts gets the plugin again.

Scenes travel as :class:`~glsl_fixedfunc.model.scene.Scene` objects, pickled:
scene files are read here, in the client, so a file that does not load fails
here and is reported as that scene's failure. A scene's mesh and texture
files are read by the worker, at the absolute path the client resolved: they
must be visible there at the same path (a shared file system, or the same
machine). With an output folder, the workers write the outputs there (it too
must be shared); without one, the images come back as arrays.

Dask retries a task whose worker died (up to ``distributed.scheduler.allowed-failures``
times): a scene is lost only when it keeps killing workers, and it is then
reported as failed. Results are yielded in the order of the scenes, with at
most ``WINDOW_PER_WORKER`` scenes per worker submitted ahead of the oldest one
not yet yielded.
"""

from __future__ import annotations

import os
import queue
import threading
from collections import deque
from collections.abc import Callable, Iterator
from concurrent.futures import Future
from typing import TYPE_CHECKING, Any

from distributed import Client, WorkerPlugin, get_worker

from ..errors import FixedFuncError
from .jobs import BatchOptions, Job, Outcome, failed_outcome, prepare, run_job

if TYPE_CHECKING:
    from ..render.renderer import Renderer

PLUGIN_NAME = "glsl-fixedfunc-renderer"
WINDOW_PER_WORKER = 4


class _RenderThread:
    """A thread that owns one Renderer and runs calls on it, one at a time."""

    def __init__(self, backend: str, device: int | None, threads: int | None) -> None:
        self._calls: queue.Queue[tuple[Callable[..., Any], tuple, Future] | None] = queue.Queue()
        self._ready: Future = Future()
        self.renderer: Renderer | None = None
        self._thread = threading.Thread(
            target=self._main, args=(backend, device, threads), name="glsl-fixedfunc", daemon=True
        )
        self._thread.start()

    def _main(self, backend: str, device: int | None, threads: int | None) -> None:
        if threads is not None:
            os.environ["LP_NUM_THREADS"] = str(threads)
        from ..render.renderer import Renderer

        try:
            renderer = Renderer(backend, device=device)
        except FixedFuncError as e:
            self._ready.set_exception(e)
            return
        self.renderer = renderer
        self._ready.set_result(renderer.info["GL_RENDERER"])
        with renderer:
            while (call := self._calls.get()) is not None:
                fn, args, result = call
                try:
                    result.set_result(fn(renderer, *args))
                except BaseException as e:  # handed to the caller
                    result.set_exception(e)

    def call(self, fn: Callable[..., Any], *args: Any) -> Any:
        """``fn(renderer, *args)`` in the Renderer's thread."""
        self._ready.result()  # raises the Renderer's creation error
        result: Future = Future()
        self._calls.put((fn, args, result))
        return result.result()

    def close(self) -> None:
        self._calls.put(None)
        self._thread.join(timeout=30.0)


class RendererPlugin(WorkerPlugin):
    """One Renderer per Dask worker, made at worker start (or when the plugin is
    registered) and closed at its stop.

    ``threads``: ``LP_NUM_THREADS`` for llvmpipe in the worker (None: as the
    worker's environment has it)."""

    def __init__(
        self, backend: str = "egl", device: int | None = None, threads: int | None = None
    ) -> None:
        self.backend = backend
        self.device = device
        self.threads = threads
        self._thread: _RenderThread | None = None

    def setup(self, worker: Any) -> None:
        self._thread = _RenderThread(self.backend, self.device, self.threads)

    def teardown(self, worker: Any) -> None:
        if self._thread is not None:
            self._thread.close()
            self._thread = None

    def run(self, job: Job, options: BatchOptions, worker: str) -> Outcome:
        assert self._thread is not None, "the plugin was not set up"
        try:
            return self._thread.call(run_job, job, options, worker)
        except FixedFuncError as e:  # no Renderer on this worker
            return failed_outcome(job, e, worker=worker)

    def __getstate__(self) -> dict[str, Any]:
        return {"backend": self.backend, "device": self.device, "threads": self.threads}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(**state)


def plugin_name(backend: str, device: int | None, threads: int | None) -> str:
    """The plugin's name for these settings: registered once per cluster, so a
    worker keeps its Renderer from batch to batch."""
    return f"{PLUGIN_NAME}-{backend}-{device}-{threads}"


def _has_plugin(dask_scheduler: Any, name: str) -> bool:
    return name in dask_scheduler.worker_plugins


def render_task(job: Job, options: BatchOptions, name: str) -> Outcome:
    """The Dask task of one scene: run on the worker's Renderer."""
    worker = get_worker()
    plugin = worker.plugins.get(name)
    if plugin is None:  # pragma: no cover - registered before any task is submitted
        raise RuntimeError(f"the {name} worker plugin is not registered")
    return plugin.run(job, options, worker.address)


def run_on_dask(
    client: Client,
    jobs: Iterator[Job],
    options: BatchOptions,
    *,
    devices: tuple[int, ...] | None = None,
    threads: int | None = None,
) -> Iterator[Outcome]:
    """The jobs' outcomes in order, rendered by ``client``'s workers."""
    if devices and len(devices) > 1:
        raise FixedFuncError(
            "--devices spreads local workers; on Dask give each worker its device "
            "(one device number for all, or GLCONTEXT_DEVICE_INDEX in each worker's environment)"
        )
    device = devices[0] if devices else None
    name = plugin_name(options.backend, device, threads)
    if not client.run_on_scheduler(_has_plugin, name=name):
        client.register_plugin(RendererPlugin(options.backend, device, threads), name=name)
    workers = max(1, len(client.scheduler_info().get("workers", {})))
    window = WINDOW_PER_WORKER * workers
    in_flight: deque[tuple[Job, Any]] = deque()
    exhausted = False
    while True:
        while not exhausted and len(in_flight) < window:
            job = next(jobs, None)
            if job is None:
                exhausted = True
                break
            in_flight.append((job, _submit(client, job, options, name)))
        if not in_flight:
            return
        job, future = in_flight.popleft()
        if isinstance(future, Outcome):
            yield future
            continue
        try:
            yield future.result()
        except Exception as e:  # KilledWorker after repeated deaths, a lost scheduler
            yield failed_outcome(job, e, worker="dask")
        finally:
            future.release()


def _submit(client: Client, job: Job, options: BatchOptions, name: str) -> Any:
    """A future for ``job``; a scene file is loaded first, here (a failure to
    load is the job's Outcome at once)."""
    if not isinstance(job.scene, str) or job.refusal:
        shipped = job
    else:
        try:
            shipped = Job(job.index, prepare(job.scene), job.stem)
        except FixedFuncError as e:
            return failed_outcome(job, e, worker="client")
    return client.submit(render_task, shipped, options, name, pure=False)
