"""The work of one scene of a batch, wherever it runs: :class:`Job`, :func:`run_job`.

A batch (:mod:`glsl_fixedfunc.batch.run`) numbers its scenes into :class:`Job`
objects (:func:`make_jobs`); whichever worker takes a job, in this process,
in a worker process (:mod:`glsl_fixedfunc.batch.pool`) or on a Dask worker
(:mod:`glsl_fixedfunc.batch.cluster`), runs it through :func:`run_job` on its
long-lived :class:`~glsl_fixedfunc.render.renderer.Renderer` and hands back an
:class:`Outcome`. A scene that fails is one outcome among the others; it stops
nothing. This module imports neither the pool nor Dask: they import it.

With an output folder each scene writes ``DIR/<stem>.png`` (``<stem>.depth.npy``
and ``<stem>.float.npy`` beside it where asked), the stem being the scene
file's name without its suffix, or ``scene_<index>`` for a Scene without a file.
"""

from __future__ import annotations

import os
import time
import warnings
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import FixedFuncError, OutputError, SceneFileError
from ..model.scene import Scene
from ..output.collisions import check_scene_outputs
from .stamps import Stamp, stamps

if TYPE_CHECKING:
    from ..output.image import Image
    from ..render.renderer import Renderer

SCENE_SUFFIXES = (".toml", ".json")
"""What a folder given as a scene argument contributes: its files with these suffixes."""

OUTPUT_SUFFIXES = {
    "color": ".png",
    "depth": ".depth.npy",
    "float": ".float.npy",
    "instance": ".instance.png",
    "normal": ".normal.npy",
}
"""Each output's name is the scene's stem followed by its suffix."""


@dataclass(frozen=True)
class BatchOptions:
    """What applies to every scene of a batch (the CLI's options).

    ``size``, ``shading`` and ``error_budget`` override the scene's own values;
    ``depth`` (True or "npy": float32 ``<stem>.depth.npy``; "png": a 16-bit
    ``<stem>.depth.png`` in units of ``depth_scale`` millimetres) of
    ``depth_kind`` ("window", "eye" or "distance"; None: window for .npy, eye
    for PNG) and ``float_color`` add those outputs, as do ``instance`` (each
    pixel's 1-based object index, a 16-bit ``<stem>.instance.png``) and
    ``normals`` (True or "npy": float32 ``<stem>.normal.npy``; "png": a normal map
    ``<stem>.normal.png``); ``show_lights`` draws the
    lights' markers (``output.show_lights``); ``out_dir`` writes files
    instead of returning images; ``skip_existing`` leaves a scene alone whose
    outputs are all newer than its scene file and the mesh and texture files
    it names (a Scene whose ``source`` names no file: whose outputs all exist
    and are newer than its mesh and texture files; a Scene without a source is
    always rendered).
    """

    out_dir: str | None = None
    size: tuple[int, int] | None = None
    shading: str | None = None
    error_budget: float | None = None
    depth: bool | str = False
    depth_kind: str | None = None
    depth_scale: float = 1.0
    float_color: bool = False
    instance: bool = False
    normals: bool | str = False
    skip_existing: bool = False
    backend: str = "egl"
    show_lights: bool = False

    def __post_init__(self) -> None:
        from ..output.image import DEPTH_KINDS, depth_png_values

        if self.depth not in (False, True, "npy", "png"):
            raise OutputError(f'depth: expected True, "npy" or "png", got {self.depth!r}')
        if self.normals not in (False, True, "npy", "png"):
            raise OutputError(f'normals: expected True, "npy" or "png", got {self.normals!r}')
        if self.depth_kind is not None and self.depth_kind not in DEPTH_KINDS:
            kinds = ", ".join(DEPTH_KINDS)
            raise OutputError(f"depth_kind: expected one of {kinds}, got {self.depth_kind!r}")
        if self.depth == "png" and self.depth_kind == "window":
            raise OutputError(
                'depth_kind: a 16-bit depth PNG holds "eye" or "distance", got "window"'
            )
        try:
            depth_png_values(np.zeros(0), self.depth_scale)
        except ValueError as e:
            raise OutputError(f"depth_scale: {str(e).split(': ', 1)[1]}") from None

    @property
    def depth_format(self) -> str | None:
        """Where depth is written its format, "png" or "npy"; None where it is not."""
        return None if not self.depth else ("png" if self.depth == "png" else "npy")

    @property
    def resolved_depth_kind(self) -> str:
        """The depth kind written: ``depth_kind``, or eye for PNG and window for .npy."""
        if self.depth_kind is not None:
            return self.depth_kind
        return "eye" if self.depth_format == "png" else "window"


@dataclass(frozen=True)
class Job:
    """One scene of a batch: its position, the scene (a path or a Scene) and the
    stem its outputs are named by."""

    index: int
    scene: str | Scene
    stem: str
    refusal: str | None = None  # why it must not run (set before it is sent)


@dataclass(frozen=True, eq=False)
class Outcome:
    """What became of one job. ``status`` is "rendered", "skipped" or "failed";
    ``image`` is set where no output folder was given; ``error`` is the one-line
    message of a failure and ``exception`` the exception itself where it could
    be carried; ``ms`` the wall time spent on it and ``worker`` who did it."""

    index: int
    status: str
    outputs: tuple[str, ...] = ()
    image: Image | None = None
    error: str | None = None
    exception: BaseException | None = None
    ms: float = 0.0
    worker: str = ""
    stamps: tuple[tuple[Stamp, ...], tuple[Stamp, ...]] | None = None
    """For a scene file rendered or found up to date in an output folder: the
    stamps of its inputs (:func:`scene_inputs`, taken before drawing) and of its
    outputs (after writing), for the manifest."""
    objects: tuple[dict[str, Any], ...] | None = None
    """For a rendered scene with ``output.instance``: per object its index,
    visible pixel count and bounding box (:func:`~glsl_fixedfunc.output.image.instance_stats`),
    for the manifest."""

    @property
    def failed(self) -> bool:
        return self.status == "failed"


@dataclass(frozen=True)
class Written:
    """The result of a scene rendered into an output folder: the files it has
    there; ``skipped`` where they were up to date and nothing was drawn."""

    outputs: tuple[Path, ...]
    skipped: bool = False


class BatchItemError(FixedFuncError):
    """A scene of a batch failed in a way that has no error class of its own
    (a worker process that died, an unexpected exception)."""


# --------------------------------------------------------------------------
# Inputs
# --------------------------------------------------------------------------


def expand_scene_args(args: Iterable[str | os.PathLike[str]]) -> list[str]:
    """Scene paths from command-line arguments: a folder stands for its ``*.toml``
    and ``*.json`` files (sorted, not recursive); anything else is kept as it is,
    so a missing file is reported as that scene's failure."""
    out: list[str] = []
    for arg in args:
        text = os.fspath(arg)
        if os.path.isdir(text):
            base = str(Path(text))  # the folder as pathlib writes it: "./x/" is "x"
            with os.scandir(text) as entries:  # file types from the folder, no stat each
                found = sorted(
                    e.name if base == "." else os.path.join(base, e.name)
                    for e in entries
                    if _suffix(e.name).lower() in SCENE_SUFFIXES and e.is_file()
                )
            if not found:
                what = "no *.toml or *.json scene files in this folder"
                raise SceneFileError("", what, file=text)
            out.extend(found)
        else:
            out.append(text)
    return out


def _suffix(name: str) -> str:
    """``PurePath(name).suffix`` of a plain file name, without making a path."""
    i = name.rfind(".")
    return name[i:] if 0 < i < len(name) - 1 else ""


def _stem(text: str) -> str:
    """``Path(text).stem``, without making a path where ``text`` is a plain one."""
    name = os.path.basename(text)
    if not name or name in (".", "..") or os.altsep:
        return Path(text).stem
    i = name.rfind(".")
    return name[:i] if 0 < i < len(name) - 1 else name


def make_jobs(scenes: Iterable[str | os.PathLike[str] | Scene]) -> Iterator[Job]:
    """Number the scenes and name their outputs (lazily: a generator stays one)."""
    for i, item in enumerate(scenes):
        if isinstance(item, Scene):
            stem = Path(item.source).stem if item.source else f"scene_{i:04d}"
            yield Job(i, item, stem)
        elif isinstance(item, (str, os.PathLike)):
            text = os.fspath(item)
            yield Job(i, text, _stem(text))
        else:
            raise TypeError(
                f"scene {i}: expected a scene file path or a Scene, got {type(item).__name__}"
            )


def output_paths(job: Job, options: BatchOptions) -> dict[str, str]:
    """The files ``job`` writes in ``options.out_dir``, by output kind."""
    assert options.out_dir is not None
    base = os.path.join(options.out_dir, job.stem)  # + a suffix: no separator in any
    paths = {"color": base + OUTPUT_SUFFIXES["color"]}
    if options.depth:
        png = options.depth_format == "png"
        paths["depth"] = base + (".depth.png" if png else OUTPUT_SUFFIXES["depth"])
    if options.float_color:
        paths["float"] = base + OUTPUT_SUFFIXES["float"]
    if options.instance:
        paths["instance"] = base + OUTPUT_SUFFIXES["instance"]
    if options.normals:
        png = options.normals == "png"
        paths["normal"] = base + (".normal.png" if png else OUTPUT_SUFFIXES["normal"])
    return paths


def scene_inputs(scene: Scene) -> list[str]:
    """The files a scene is made of: its scene file, its mesh files, the image
    files of its textures and, for ``image = "mesh"``, the files trimesh resolved
    loading the mesh (its MTL and material images) (what ``--skip-existing``
    compares against)."""
    files = [scene.source] if scene.source else []
    for obj in scene.objects:
        mesh = getattr(obj, "mesh", None)
        if isinstance(mesh, (str, os.PathLike)):
            files.append(os.fspath(mesh))
        for texture in getattr(obj, "textures", ()) or ():
            if texture is None:
                continue
            files.extend(texture.images())  # the image, its levels, a cube's faces
            if texture.from_mesh and isinstance(mesh, (str, os.PathLike)):
                files.extend(_resolved_files(os.fspath(mesh)))
    return files


def _resolved_files(mesh: str) -> list[str]:
    """The existing files trimesh read loading ``mesh`` (loaded here if need be)."""
    from ..geometry.triangles import load_mesh_file, mesh_inputs

    try:
        load_mesh_file(mesh)
    except FixedFuncError:
        return []  # rendering reports it
    return [p for p, mtime, _ in mesh_inputs(mesh)[1:] if mtime >= 0]


def up_to_date(outputs: Iterable[str], inputs: Iterable[str]) -> bool:
    """Whether every output exists and is newer than every input (as make decides)."""
    try:
        oldest = min(os.stat(p).st_mtime_ns for p in outputs)
    except (OSError, ValueError):
        return False
    try:
        newest = max(os.stat(p).st_mtime_ns for p in inputs)
    except ValueError:
        return False  # nothing to compare with: no scene file
    except OSError:
        return False  # an input is gone: rendering reports it
    return oldest > newest


def _done_before(job: Job, scene: Scene, outputs: Iterable[str]) -> bool:
    """Whether ``--skip-existing`` leaves the job alone. A scene file: its outputs
    exist and are newer than it and its meshes and textures. A Scene given with a
    ``source`` that is no file (a name for its outputs, ``Scene(source="view_0042")``):
    its outputs exist and are newer than the mesh and texture files it names, if
    any. A Scene without a source is always rendered."""
    inputs = scene_inputs(scene)
    if isinstance(job.scene, Scene) and scene.source and not os.path.isfile(scene.source):
        inputs = inputs[1:]  # the name of the outputs, not a file to compare with
        if not inputs:
            return all(os.path.isfile(p) for p in outputs)
    return up_to_date(outputs, inputs)


# --------------------------------------------------------------------------
# One job, on whichever worker
# --------------------------------------------------------------------------


def prepare(scene: str | Scene) -> Scene:
    """The scene itself: loaded where it is a path."""
    if not isinstance(scene, Scene):
        from ..model.loader import load_scene

        scene = load_scene(scene)
    return scene


def _overridden(scene: Scene, options: BatchOptions) -> Scene:
    if options.size:
        scene = scene.with_size(*options.size)
    if options.shading:
        scene = scene.with_shading(options.shading)
    if options.error_budget is not None:
        scene = replace(scene, error_budget=options.error_budget)
    if options.show_lights:
        scene = replace(scene, output=replace(scene.output, show_lights=True))
    if options.instance and not scene.output.instance:
        scene = replace(scene, output=replace(scene.output, instance=True))
    if options.normals and not scene.output.normal:
        scene = replace(scene, output=replace(scene.output, normal=True))
    return scene


def run_job(renderer: Renderer, job: Job, options: BatchOptions, worker: str = "main") -> Outcome:
    """Load, render and (with an output folder) write one scene; never raises for
    the scene's own faults: they become a failed :class:`Outcome`."""
    start = time.perf_counter()
    inputs: list[tuple[Stamp, ...]] = []  # the scene file's inputs, stamped once it loaded

    def done(status: str, **kw: Any) -> Outcome:
        if inputs and kw.get("outputs"):
            kw["stamps"] = (inputs[0], stamps(kw["outputs"]))
        ms = (time.perf_counter() - start) * 1000.0
        return Outcome(job.index, status, ms=ms, worker=worker, **kw)

    try:
        if job.refusal:
            raise OutputError(job.refusal)
        outputs = output_paths(job, options) if options.out_dir is not None else {}
        scene = prepare(job.scene)
        if outputs and isinstance(job.scene, str):
            inputs.append(stamps(scene_inputs(scene)))
        if options.skip_existing and outputs and _done_before(job, scene, outputs.values()):
            return done("skipped", outputs=tuple(outputs.values()))
        image = renderer.render(_overridden(scene, options), float_color=options.float_color)
        objects = None
        if image.instance is not None:
            from ..output.image import instance_stats

            objects = tuple(instance_stats(image.instance, len(scene.objects)))
        if not outputs:
            return done("rendered", image=image, objects=objects)
        check_scene_outputs(outputs, scene.source or job.stem, scene)  # no output is an input
        write_outputs(image, outputs, options.resolved_depth_kind, options.depth_scale)
        return done("rendered", outputs=tuple(outputs.values()), objects=objects)
    except FixedFuncError as e:
        return done("failed", error=str(e), exception=e)
    except Exception as e:  # a scene must not stop the batch, whatever it raises
        text = f"{scene_name(job)}: {type(e).__name__}: {e}"
        return done("failed", error=text, exception=BatchItemError(text))


def write_outputs(
    image: Image, outputs: dict[str, str], depth_kind: str = "window", depth_scale: float = 1.0
) -> None:
    """Write a scene's outputs as one (output.write_all): all to temporary files
    first, then all renamed, so a failure leaves every existing file as it was.
    A depth output named ``.png`` is a 16-bit PNG (a UserWarning where pixels
    were clipped)."""
    from ..output.files import npy_writer, png16_writer, png_writer, write_all
    from ..output.image import depth_clip_message

    writers = []
    for kind, path in outputs.items():
        if kind == "color":
            writers.append((path, png_writer(image.color)))
        elif kind == "depth" and path.lower().endswith(".png"):
            values, clipped = image.depth_png(depth_kind, depth_scale)
            if clipped:
                warnings.warn(depth_clip_message(path, clipped, depth_scale), UserWarning, 2)
            writers.append((path, png16_writer(values)))
        elif kind == "depth":
            writers.append((path, npy_writer(image.depth_of(depth_kind))))
        elif kind == "instance":
            writers.append((path, png16_writer(image.instance)))
        elif kind == "normal" and path.lower().endswith(".png"):
            from ..output.image import normal_map_values

            writers.append((path, png_writer(normal_map_values(image.normal))))
        elif kind == "normal":
            writers.append((path, npy_writer(image.normal)))
        else:
            writers.append((path, npy_writer(image.float_color)))
    write_all(writers)


def scene_name(job: Job) -> str:
    """How messages name a job's scene: its file, or the output stem of a Scene
    without one."""
    if isinstance(job.scene, Scene):
        return job.scene.source or job.stem
    return job.scene


def failed_outcome(job: Job, error: BaseException, worker: str = "", ms: float = 0.0) -> Outcome:
    """A failure that happened outside :func:`run_job` (a worker died, a scene
    file could not be read before sending)."""
    text = str(error) if isinstance(error, FixedFuncError) else f"{scene_name(job)}: {error}"
    return Outcome(job.index, "failed", error=text, exception=error, ms=ms, worker=worker)


class OutputNames:
    """Refuses a second scene that would write over a first one's outputs."""

    def __init__(self) -> None:
        self._seen: dict[str, str] = {}

    def check(self, job: Job) -> Job:
        first = self._seen.setdefault(job.stem, scene_name(job))
        if first == scene_name(job):
            return job
        text = f"{scene_name(job)}: its outputs ({job.stem}.*) would replace those of {first}"
        return replace(job, refusal=text)
