"""Many scenes in one run: :func:`render_many` and :func:`run_batch`.

A batch is a sequence of scenes (file paths or :class:`~glsl_fixedfunc.model.scene.Scene`
objects, a generator too). Each becomes a :class:`~glsl_fixedfunc.batch.jobs.Job`
run through :func:`~glsl_fixedfunc.batch.jobs.run_job` on a long-lived
:class:`~glsl_fixedfunc.render.renderer.Renderer`, so programs, meshes and
targets are reused from scene to scene: in this process (``jobs=1``), in
worker processes (``jobs=N``, :mod:`glsl_fixedfunc.batch.pool`) or on a Dask
cluster (``client=``, :mod:`glsl_fixedfunc.batch.cluster`, imported only then,
Dask being optional). Results come back in the order the scenes were given,
whichever worker finished first.

The dependencies go one way: :mod:`~glsl_fixedfunc.batch.jobs` (one scene) is
imported by the pool and by the Dask module, and this module chooses between
them; the ``--out-dir`` command (:mod:`~glsl_fixedfunc.batch.command`) sits on top.
"""

from __future__ import annotations

import os
import warnings
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Mapping, Sized
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import FixedFuncError
from ..model.scene import Scene
from .jobs import (
    BatchItemError,
    BatchOptions,
    Job,
    Outcome,
    OutputNames,
    Written,
    make_jobs,
    run_job,
)
from .pool import plan_workers, run_pool

if TYPE_CHECKING:
    from ..output.image import Image


def run_batch(
    scenes: Iterable[str | os.PathLike[str] | Scene],
    options: BatchOptions,
    *,
    jobs: int = 1,
    client: Any = None,
    device: int | None = None,
    devices: tuple[int, ...] | None = None,
    progress: Any = None,
    scheduler_timeout: float | None = None,
    notice: Callable[[str], None] | None = None,
    stop: Callable[[], bool] | None = None,
    previous: Mapping[str, Mapping[str, object]] | None = None,
    keep_workers: bool = False,
) -> Iterator[tuple[Job, Outcome]]:
    """Every scene's :class:`Job` and :class:`Outcome`, in the scenes' order.

    ``jobs`` worker processes (1: this process), or the Dask ``client``'s
    workers; ``device``/``devices``: the EGL devices, spread over the workers.
    ``progress``: an object with ``update(outcome)``, or None.
    ``scheduler_timeout``: with a ``client``, how long to wait for a first worker
    and how long the cluster may be without workers while a scene waits, in
    seconds (None: :data:`~glsl_fixedfunc.batch.cluster.DEFAULT_TIMEOUT_S`).
    ``notice``: where fewer workers start than ``jobs`` asks for
    (:func:`~glsl_fixedfunc.batch.pool.plan_workers`), called once with what
    starts and why (``2 worker processes, one per scene``).
    ``stop``: asked before each new scene is taken; once it returns True no new
    scene starts, and the batch ends when those in progress are done and yielded
    (the batch command's first Ctrl-C, SIGTERM or SIGHUP).
    ``previous``: with ``options.skip_existing``, the previous manifest's lines by
    scene (:func:`~glsl_fixedfunc.batch.resume.read_previous`): a scene file whose
    line shows nothing changed (:func:`~glsl_fixedfunc.batch.resume.still_current`)
    is skipped here, without being parsed or sent to a worker.
    ``keep_workers``: with ``jobs`` > 1, the worker processes stay for the next
    batch of this process (:func:`~glsl_fixedfunc.batch.pool.close_workers`).
    """
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs: expected a number >= 1, got {jobs!r}")
    if options.out_dir is not None:
        from ..output.files import make_folder

        make_folder(options.out_dir)
    if devices is None and device is not None:
        devices = (device,)
    sent: dict[int, Job] = {}
    ready: deque[Outcome] = deque()  # skipped from the previous manifest, not sent
    resume = previous is not None and options.skip_existing and options.out_dir is not None
    if resume:
        from .resume import still_current

    def numbered() -> Iterator[Job]:
        names = OutputNames()
        for job in make_jobs(scenes):
            if stop is not None and stop():
                return
            if options.out_dir is not None:
                job = names.check(job)
            sent[job.index] = job
            if resume and isinstance(job.scene, str):
                skipped = still_current(job, options, previous)  # type: ignore[arg-type]
                if skipped is not None:
                    ready.append(skipped)  # in the jobs' order, as they are numbered
                    continue
            yield job

    def merged(stream: Iterator[Outcome]) -> Iterator[Outcome]:
        """The stream's outcomes with the ones skipped here, in the jobs' order."""
        for outcome in stream:
            while ready and ready[0].index < outcome.index:
                yield ready.popleft()
            yield outcome
        while ready:
            yield ready.popleft()

    if client is not None:
        from .cluster import DEFAULT_TIMEOUT_S, run_on_dask  # Dask is optional

        timeout = DEFAULT_TIMEOUT_S if scheduler_timeout is None else scheduler_timeout
        stream = run_on_dask(client, numbered(), options, devices=devices, timeout=timeout)
    elif jobs == 1:
        stream = _run_here(numbered(), options, devices)
    else:
        total = len(scenes) if isinstance(scenes, Sized) else None
        workers, why = plan_workers(jobs, total)
        if why is not None and notice is not None:
            plural = "process" if workers == 1 else "processes"
            notice(f"{workers} worker {plural}, {why}")
        stream = run_pool(numbered(), options, workers, devices=devices, keep=keep_workers)
    for outcome in merged(stream) if resume else stream:
        job = sent.pop(outcome.index)
        if progress is not None:
            progress.update(outcome)
        yield job, outcome


def _run_here(
    jobs: Iterator[Job], options: BatchOptions, devices: tuple[int, ...] | None
) -> Iterator[Outcome]:
    """The jobs run one after the other on a Renderer of this process."""
    from ..render.renderer import Renderer

    device = devices[0] if devices else None
    with Renderer(options.backend, device=device) as renderer:
        for job in jobs:
            yield run_job(renderer, job, options)


def render_many(
    scenes: Iterable[str | os.PathLike[str] | Scene],
    out_dir: str | os.PathLike[str] | None = None,
    jobs: int = 1,
    client: Any = None,
    progress: bool = False,
    scheduler_timeout: float | None = None,
    keep_workers: bool = True,
    **options: Any,
) -> Iterator[tuple[str | os.PathLike[str] | Scene, Image | Written | FixedFuncError]]:
    """Render many scenes, yielding ``(scene, result)`` in the order given.

    ``scenes``: scene file paths or :class:`Scene` objects, any iterable (a
    generator is consumed as the batch goes). ``result`` is the
    :class:`~glsl_fixedfunc.output.image.Image`, or with ``out_dir`` a :class:`Written`
    naming the files written there, or the error (a
    :class:`~glsl_fixedfunc.errors.FixedFuncError`) for a scene that failed.
    ``jobs``: worker processes (spawned, each with its own Renderer); ``client``:
    a ``distributed.Client`` whose workers render instead (``pip install
    'glsl-fixedfunc[dask]'``; :func:`glsl_fixedfunc.batch.cluster.connect` makes
    one in bounded time); ``scheduler_timeout``: how long to wait for the client's
    first worker, and for workers while a scene waits, before a
    :class:`~glsl_fixedfunc.batch.cluster.SchedulerError` (seconds, 10 by default).
    ``keep_workers``: with ``jobs`` > 1, keep the worker processes for the next
    ``render_many`` of this process with as many workers (no start to pay:
    they are stopped by :func:`glsl_fixedfunc.batch.pool.close_workers`, at exit
    and after :data:`~glsl_fixedfunc.batch.pool.IDLE_TIMEOUT_S` idle); False:
    stop them when this batch ends.
    ``progress``: a progress bar on stderr where it is
    a terminal. Fewer workers than ``jobs`` start where there are fewer scenes,
    cores or memory (a ``RuntimeWarning`` says so). Further keywords: those of
    :class:`BatchOptions` (``size``, ``shading``, ``error_budget``, ``depth``
    (True or "npy": ``<stem>.depth.npy``; "png": ``<stem>.depth.png``),
    ``depth_kind``, ``depth_scale``, ``float_color``, ``instance``
    (``<stem>.instance.png``; without ``out_dir`` the image's ``instance``),
    ``normals`` (True or "npy": ``<stem>.normal.npy``; "png":
    ``<stem>.normal.png``; without ``out_dir`` the image's ``normal``),
    ``skip_existing``, ``show_lights``, ``backend``) and ``device``/``devices``
    (EGL device numbers).
    """
    device = options.pop("device", None)
    devices = options.pop("devices", None)
    opts = BatchOptions(out_dir=os.fspath(out_dir) if out_dir is not None else None, **options)
    bar = None
    if progress:
        from .progress import Progress

        total = len(scenes) if hasattr(scenes, "__len__") else None  # type: ignore[arg-type]
        bar = Progress(total)
    try:
        for job, outcome in run_batch(
            scenes,
            opts,
            jobs=jobs,
            client=client,
            device=device,
            devices=devices,
            progress=bar,
            scheduler_timeout=scheduler_timeout,
            keep_workers=keep_workers,
            notice=lambda text: warnings.warn(f"jobs={jobs}: {text}", RuntimeWarning, stacklevel=4),
        ):
            yield job.scene, _result(outcome)
    finally:
        if bar is not None:
            bar.close()


def _result(outcome: Outcome) -> Image | Written | FixedFuncError:
    """What :func:`render_many` yields for an outcome."""
    if outcome.failed:
        exc = outcome.exception
        return exc if isinstance(exc, FixedFuncError) else BatchItemError(outcome.error or "")
    if outcome.image is not None:
        return outcome.image
    return Written(tuple(Path(p) for p in outcome.outputs), outcome.status == "skipped")
