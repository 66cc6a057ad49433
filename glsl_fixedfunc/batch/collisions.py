"""No output of a batch replaces an input of the batch, nor the manifest an output.

The batch command checks the whole batch before anything is written
(:func:`check_batch`): the manifest against every scene's files and every
output, each scene's outputs against every scene's files. Each job checks its
own outputs once more right before writing them (:func:`check_scene`), when
the files trimesh resolved loading its meshes are known too. Two scenes with
the same output names are not a collision here: the batch refuses the second
scene on its own.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping

from ..errors import FixedFuncError
from ..model.scene import Scene
from ..output.collisions import Input, Output, check_separate, scene_inputs

OUTPUT_ROLES = {"color": "image", "depth": "depth", "float": "float color"}
"""What messages call each output kind of a scene (the kind itself where missing)."""


def scene_outputs(paths: Mapping[str, str], scene: str) -> list[Output]:
    """One scene's outputs (``paths`` by output kind), named as belonging to ``scene``."""
    return [Output(path, OUTPUT_ROLES.get(kind, kind), scene) for kind, path in paths.items()]


def check_scene(paths: Mapping[str, str], name: str, scene: Scene) -> None:
    """That none of one scene's outputs (``paths`` by kind) is one of its files or
    another of its outputs; ``name`` is how messages name the scene."""
    check_separate(scene_outputs(paths, name), scene_inputs(scene))


def check_batch(
    scenes: Iterable[tuple[str, Mapping[str, str]]], manifest: str | os.PathLike[str] | None
) -> None:
    """Before a batch writes anything: ``scenes`` gives each scene file with its
    outputs by kind. No output may be a file of any scene (its scene file, mesh
    files, texture images; a scene that cannot be loaded contributes its scene
    file alone and fails when its turn comes), and the manifest may be neither
    such a file nor an output."""
    inputs: list[Input] = []
    outputs: list[Output] = []
    claimed: set[str] = set()
    for path, paths in scenes:
        inputs.append(Input(path, "scene file"))
        inputs.extend(_files_of(path))
        for out in scene_outputs(paths, path):
            key = os.path.abspath(out.path)
            if key not in claimed:  # a second scene of the same stem is refused, not here
                claimed.add(key)
                outputs.append(out)
    if manifest is not None:
        outputs.append(Output(os.fspath(manifest), "--manifest"))
    check_separate(outputs, inputs)


def _files_of(path: str) -> list[Input]:
    """The mesh files and texture images of the scene file ``path``, where it loads."""
    from ..model.loader import load_scene

    try:
        scene = load_scene(path)
    except (FixedFuncError, OSError):
        return []
    return [inp for inp in scene_inputs(scene) if inp.role != "scene file"]
