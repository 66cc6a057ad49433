"""No output of a run replaces one of its inputs or another of its outputs.

Every command that writes files lists what it writes (:class:`Output`: the
path and which option or kind of file it is) and what it reads
(:class:`Input`: scene files, mesh files and the files trimesh resolved for
them, texture images; :func:`scene_inputs` lists a scene's), and calls
:func:`check_separate` before anything is written. A batch checks all its
scenes first (:func:`check_scene_files`) and each scene again right before it
writes (:func:`check_scene_outputs`), when the files trimesh resolved loading
its meshes are known. Two paths are the same file
when their real paths (symbolic links resolved, in the folders too) are equal,
or, for files that exist, when they are the same inode (``st_dev`` and
``st_ino``: hard links, bind mounts, case-insensitive names).

A new kind of output is one more :class:`Output` in the caller's list.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..errors import FixedFuncError, OutputError

if TYPE_CHECKING:
    from ..model.scene import Scene


@dataclass(frozen=True)
class Output:
    """A file a run writes: ``path`` as given, ``role`` the option or kind that
    names it (``-o``, ``--depth``, ``--manifest``, ``image``, ...) and ``of``
    what it belongs to (a batch's scene), if anything."""

    path: str
    role: str
    of: str | None = None

    def subject(self) -> str:
        return f"the output {self.role}{_of(self.of)}"

    def described(self) -> str:
        return f"the output {self.role} {self.path}{_of(self.of)}"


@dataclass(frozen=True)
class Input:
    """A file a run reads: ``path``, ``role`` (``scene file``, ``mesh file``,
    ``texture image``, ``file``) and ``of`` what refers to it (the scene file,
    the mesh), if anything."""

    path: str
    role: str
    of: str | None = None

    def described(self) -> str:
        return f"the input {self.role} {self.path}{_of(self.of)}"


def _of(owner: str | None) -> str:
    return f" of {owner}" if owner else ""


def file_identity(path: str | os.PathLike[str]) -> tuple[object, ...]:
    """What a path names: the inode of an existing file (``st_dev``, ``st_ino``),
    else its real path (symbolic links resolved, case folded where the system
    folds it)."""
    try:
        st = os.stat(path)  # follows symbolic links as realpath would: the same inode
    except (OSError, ValueError):
        pass
    else:
        return ("file", st.st_dev, st.st_ino)
    try:
        real = os.path.realpath(path)
    except (OSError, ValueError):
        return ("name", os.fspath(path))
    try:
        st = os.stat(real)
    except (OSError, ValueError):
        return ("path", os.path.normcase(real))
    return ("file", st.st_dev, st.st_ino)


def check_separate(outputs: Iterable[Output], inputs: Iterable[Input] = ()) -> None:
    """Raise :class:`~glsl_fixedfunc.errors.OutputError` naming both where an
    output is the same file as an input or as an earlier output; nothing is
    written or made here."""
    read: dict[tuple[object, ...], Input] = {}
    for inp in inputs:
        read.setdefault(file_identity(inp.path), inp)
    written: dict[tuple[object, ...], Output] = {}
    for out in outputs:
        key = file_identity(out.path)
        source = read.get(key)
        if source is not None:
            raise OutputError(
                f"{out.path}: {out.subject()} is {source.described()}: give the output another path"
            )
        earlier = written.get(key)
        if earlier is not None:
            raise OutputError(
                f"{out.path}: {out.subject()} is the same file as {earlier.described()}: "
                "give each output its own path"
            )
        written[key] = out


def scene_inputs(scene: Scene) -> list[Input]:
    """The files ``scene`` is made of: its scene file, its mesh files with the files
    trimesh resolved loading them (an OBJ's MTL and images, a glTF's buffers) as
    far as this process has loaded them (by rendering, say), and its texture
    images."""
    source = getattr(scene, "source", None)
    found = [Input(os.fspath(source), "scene file")] if source else []
    for obj in getattr(scene, "objects", ()):
        mesh = getattr(obj, "mesh", None)
        if isinstance(mesh, (str, os.PathLike)):
            path = os.fspath(mesh)
            found.append(Input(path, "mesh file", source))
            found.extend(Input(p, "file", f"the mesh {path}") for p in _resolved(path))
        for texture in getattr(obj, "textures", ()) or ():
            if texture is not None:  # the image, its mip levels, a cube map's faces
                found.extend(Input(f, "texture image", source) for f in texture.images())
    return found


def _resolved(mesh: str) -> list[str]:
    """The existing files trimesh read when this process last loaded ``mesh``."""
    from ..geometry.triangles import mesh_inputs

    return [p for p, mtime, _ in mesh_inputs(mesh)[1:] if mtime >= 0]


# --------------------------------------------------------------------------
# Many scenes, each with its outputs by kind (the batch command)
# --------------------------------------------------------------------------

KIND_ROLES = {"color": "image", "depth": "depth", "float": "float color"}
"""What messages call each output of a scene by its kind (the kind itself where
missing): a new kind needs no entry."""


def kind_outputs(paths: Mapping[str, str], scene: str) -> list[Output]:
    """One scene's outputs (``paths`` by kind), named as belonging to ``scene``."""
    return [Output(path, KIND_ROLES.get(kind, kind), scene) for kind, path in paths.items()]


def check_scene_outputs(paths: Mapping[str, str], name: str, scene: Scene) -> None:
    """That none of one scene's outputs (``paths`` by kind) is one of its files or
    another of its outputs, right before they are written; ``name`` is how
    messages name the scene."""
    check_separate(kind_outputs(paths, name), scene_inputs(scene))


def check_scene_files(
    scenes: Iterable[tuple[str, Mapping[str, str]]],
    extra: Iterable[Output] = (),
    known: Callable[[str], Sequence[str] | None] | None = None,
) -> None:
    """Before many scenes write anything: ``scenes`` gives each scene file with its
    outputs by kind, ``extra`` the run's other outputs (a manifest). No output may
    be a file of any of the scenes (its scene file, mesh files, texture images; a
    scene file that does not load counts alone, and fails when its turn comes),
    and no extra output may be a scene's output. Two scenes with the same output
    paths are no collision here: the batch refuses the second on its own.
    ``known``: the files a scene file is made of where they are known without
    loading it (a resumed batch's manifest: its scene file unchanged since), else
    None."""
    inputs: list[Input] = []
    outputs: list[Output] = []
    claimed: set[str] = set()
    for path, paths in scenes:
        inputs.append(Input(path, "scene file"))
        files = known(path) if known is not None else None
        if files is None:
            inputs.extend(_files_of(path))
        else:
            inputs.extend(Input(p, "file", path) for p in files)
        for out in kind_outputs(paths, path):
            key = os.path.abspath(out.path)
            if key not in claimed:
                claimed.add(key)
                outputs.append(out)
    check_separate([*outputs, *extra], inputs)


def _files_of(path: str) -> list[Input]:
    """The mesh files and texture images of the scene file ``path``, where it loads."""
    from ..model.loader import load_scene

    try:
        scene = load_scene(path)
    except (FixedFuncError, OSError):
        return []
    return [inp for inp in scene_inputs(scene) if inp.role != "scene file"]
