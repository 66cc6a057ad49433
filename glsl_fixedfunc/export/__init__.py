"""Shader export for porting legacy OpenGL: a scene's specialized programs as
standalone GLSL (``glsl330``, ``es300``) or a self-contained WebGL 2 page
(``webgl2``), with the uniform values that reproduce the fixed-function result.

Everything comes from the renderer's own plan and assembly, so the export is
what the renderer draws: :func:`~glsl_fixedfunc.render.plan.plan_scene` gives the keys,
meshes and std140 bytes, :func:`~glsl_fixedfunc.shading.shaders.assemble` the source,
which :mod:`.preprocess` resolves into one readable file per stage.

``glsl-fixedfunc export SCENE --target glsl330|es300|webgl2 --out DIR`` writes:

- glsl330, es300: ``<variant>.vert`` and ``<variant>.frag`` per distinct
  variant, ``uniforms.json`` (per object: the variant, every uniform block's
  name, binding, std140 bytes in hex and member values; the attributes; the
  matrices; the draw state; each texture unit's images and sampler state),
  ``object<i>.vertices.f32`` and ``object<i>.indices.u32`` (the vertex data the
  renderer draws), one RGBA8 PNG per image of each texture unit (top row first
  as PNG stores it: ``object<i>.texture.png`` for unit 0's level 0,
  ``object<i>.texture<u>.png`` for unit u's, ``.level<k>.png`` for explicit mip
  levels, ``.px.png`` .. ``.nz.png`` for cube faces; :mod:`.textures`),
  ``README.md``;
- webgl2: ``index.html`` (everything inline) and ``README.md``.

``glsl-fixedfunc export --legacy-calls SCENE`` prints the equivalent
fixed-function calls instead (:mod:`.legacy_calls`).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from ..errors import SceneError
from ..model.scene import Scene
from ..output.collisions import Output, check_separate, scene_inputs
from ..output.files import make_folder, write_all
from ..render.plan import ScenePlan, plan_scene
from .legacy_calls import legacy_calls
from .page import page
from .readme import readme
from .sources import TARGETS, Variant, variants
from .textures import border_emulated
from .textures import images as texture_images
from .textures import png as texture_png
from .values import document, dumps, mesh_arrays

__all__ = ["TARGETS", "export_files", "export_scene", "legacy_calls", "scene_variants"]


def scene_variants(plan: ScenePlan, target: str) -> dict:
    """The scene's distinct variants, by key, in the order objects use them (the
    programs of every pass of an object drawn in several), each with the texture
    borders its fragment stage emulates for an OpenGL ES target (a SceneError for
    texture state the target cannot draw: :func:`.textures.border_emulated`)."""
    keys: list = []
    borders: dict = {}
    for op in plan.objects:
        emulated = frozenset(border_emulated(op, target))
        for k in (op.key, *(key for _, key in op.draws)):
            keys.append(k)
            borders[k] = borders.get(k, frozenset()) | emulated
    return variants(keys, target, borders)


def export_files(scene: Scene, target: str) -> dict[str, bytes]:
    """The files of an export, by name, in memory. A SceneError, with the scene's
    file, where ``target`` cannot draw the scene (render/raster.py's passes in OpenGL
    ES and WebGL 2: export/values.check_raster)."""
    try:
        return _export_files(scene, target)
    except SceneError as e:
        raise e.located(scene.source) from None


def _export_files(scene: Scene, target: str) -> dict[str, bytes]:
    if target not in TARGETS:
        raise ValueError(f"unknown target {target!r}: expected one of {', '.join(TARGETS)}")
    plan = plan_scene(scene)
    found = scene_variants(plan, target)
    title = Path(scene.source).stem if scene.source else "scene"
    files: dict[str, bytes] = {}
    if target == "webgl2":
        files["index.html"] = page(plan, found, title).encode("utf-8")
    else:
        v: Variant
        for v in found.values():
            files[f"{v.name}.vert"] = v.vertex.encode("utf-8")
            files[f"{v.name}.frag"] = v.fragment.encode("utf-8")
        meshes = []
        for op in plan.objects:
            for image in texture_images(op):
                files[image["file"]] = texture_png(image)
            vertices, indices = mesh_arrays(op)
            stem = f"object{op.index}"
            files[f"{stem}.vertices.f32"] = vertices
            files[f"{stem}.indices.u32"] = indices
            meshes.append(
                {
                    "vertices": f"{stem}.vertices.f32",
                    "indices": f"{stem}.indices.u32",
                    "vertex_count": int(op.mesh.positions.shape[0]),
                    "index_count": int(op.mesh.indices.size),
                    "index_type": "uint32",
                }
            )
        doc = document(plan, target, found, meshes)
        files["uniforms.json"] = (dumps(doc) + "\n").encode("utf-8")
    files["README.md"] = readme(plan, found, target, title).encode("utf-8")
    return files


def export_scene(scene: Scene, target: str, out: str | os.PathLike) -> list[Path]:
    """Write the export of ``scene`` for ``target`` into the folder ``out``
    (made where missing); returns the paths written. Every file is prepared in
    memory first, then all are written as one (:func:`~glsl_fixedfunc.output.files.write_all`):
    on a failure none is replaced. No file written may be one of the scene's files
    (:func:`~glsl_fixedfunc.output.collisions.check_separate`)."""
    files = export_files(scene, target)
    written = [Output(os.path.join(os.fspath(out), name), "--out") for name in files]
    check_separate(written, scene_inputs(scene))
    folder = make_folder(out)
    paths = [folder / name for name in files]
    write_all([(p, lambda f, data=data: f.write(data)) for p, data in zip(paths, files.values())])
    return paths


def add_cli(sub: argparse._SubParsersAction, name: str, help: str) -> None:
    """Add the ``export`` command (``name``, one line of ``help``) to the command line."""
    e = sub.add_parser(
        name,
        help=help,
        description="Export the specialized shaders and the uniform values that reproduce "
        "a scene's fixed-function lighting, or print the equivalent legacy OpenGL calls.",
    )
    e.add_argument("scene", help="scene file (.toml or .json)")
    e.add_argument("--target", choices=TARGETS, help="GLSL dialect (with --out)")
    e.add_argument("--out", metavar="DIR", help="folder to write into (made where missing)")
    e.add_argument(
        "--legacy-calls",
        action="store_true",
        help="print the equivalent glLight/glMaterial/... calls instead",
    )
    e.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS
    )
    e.set_defaults(handler=cmd_export, parser=e)


def cmd_export(args: argparse.Namespace) -> int:
    from ..model.loader import load_scene

    if not args.legacy_calls and (args.target is None or args.out is None):
        args.parser.error("export needs --target and --out (or --legacy-calls)")
    scene = load_scene(args.scene)
    if args.legacy_calls:
        print(legacy_calls(plan_scene(scene)), end="")
        if args.target is None or args.out is None:
            return 0
    written = export_scene(scene, args.target, args.out)
    print(f"wrote {len(written)} files to {args.out}")
    return 0
