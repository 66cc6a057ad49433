"""``glsl-fixedfunc port TRACE --out DIR``: a frame of an apitrace trace as a
scene of this project, its exports, and the proof against Mesa's replay.

DIR receives scene.toml with meshes/ and textures/, export/<target>/ per
target, mesa.png (apitrace's replay of the frame on Mesa), render.png (the
project's render of scene.toml), diff.png, report.json and a self-contained
report.html. Exit 0 when the frame was imported, 3 when it uses state the
scene format cannot say (each named on stderr; nothing is written) unless
``--allow-unsupported``, 2 on bad input.
"""

from __future__ import annotations

import json
import math
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .scene_writer import PortedScene, files, port_scene
from .state import Unsupported, run_frame
from .trace import (
    PortInputError,
    check_trace_file,
    frame_call,
    frame_ends,
    read_calls,
    surface_size,
)

TARGETS = ("glsl330", "es300", "webgl2")
EXIT_OK = 0
EXIT_INPUT = 2
EXIT_UNSUPPORTED = 3
AGAINST = "apitrace's replay on Mesa"

WITHIN_1_LSB = 0.999
"""The share of covered pixels a port must have within 1 LSB of Mesa's replay."""
MAX_LSB = 8
"""The largest difference any pixel of a port may have."""


@dataclass
class PortResult:
    ported: PortedScene
    report: dict[str, Any] | None
    written: list[Path]
    export_refused: dict[str, str] | None = None  # target -> why its export refused the scene

    @property
    def unsupported(self) -> list[Unsupported]:
        return self.ported.unsupported


def import_frame(trace: str | os.PathLike[str], frame: int | None = None) -> PortedScene:
    """The scene of frame ``frame`` (0-based; None: the last) of ``trace``."""
    path = check_trace_file(trace)
    ends = frame_ends(path)
    swap = frame_call(path, frame, ends)
    index = ends.index(swap)
    first = ends[index - 1] + 1 if index > 0 else 0
    calls = read_calls(path, until=swap)
    try:
        size = surface_size(calls, path=path)
    finally:
        calls.close()
    result = run_frame(read_calls(path, until=swap), first, swap, size)
    return port_scene(result)


def coverage_image(rgb: np.ndarray, background: tuple[float, ...]) -> Any:
    """An Image of ``rgb`` (H, W, 3) whose depth marks the covered pixels (those
    whose color is not the clear color: apitrace's replay has no depth buffer),
    alpha 255 (the replay has none either)."""
    from ..output.image import Image

    bg = np.array([round(min(1.0, max(0.0, v)) * 255.0) for v in background[:3]], np.uint8)
    color = np.empty(rgb.shape[:2] + (4,), np.uint8)
    color[..., :3] = rgb[..., :3]
    color[..., 3] = 255
    covered = (rgb[..., :3] != bg).any(axis=2)
    depth = np.where(covered, 0.5, 1.0).astype(np.float32)
    return Image(color, depth)


def proof(
    scene: Any,
    ours_rgb: np.ndarray,
    mesa_rgb: np.ndarray,
    background: tuple[float, ...],
    notes: tuple[str, ...] = (),
) -> Any:
    """The comparison of our render with Mesa's replay (verify.compare's figures)."""
    from ..verify.compare import Comparison, figures, per_pixel_lsb

    ours = coverage_image(ours_rgb, background)
    mesa = coverage_image(mesa_rgb, background)
    return Comparison(
        scene,
        AGAINST,
        figures(ours, mesa),
        ours,
        mesa,
        notes,
        1,
        1.0 - WITHIN_1_LSB,
        per_pixel_lsb(ours, mesa),
        (),
    )


def verdict(cmp: Any) -> bool:
    """Within 1 LSB on 99.9 % of the covered pixels, none over 8 LSB, same coverage."""
    f = cmp.figures
    share = f.share_over_1 if not math.isnan(f.share_over_1) else 1.0
    return share <= 1.0 - WITHIN_1_LSB and f.max_lsb <= MAX_LSB and f.coverage_diff == 0


def port(
    trace: str | os.PathLike[str],
    out: str | os.PathLike[str],
    *,
    frame: int | None = None,
    targets: tuple[str, ...] = TARGETS,
    allow_unsupported: bool = False,
    replay: bool = True,
) -> PortResult:
    """Port frame ``frame`` of ``trace`` into the folder ``out`` (see the module).
    With unsupported state and not ``allow_unsupported``, nothing is written."""
    from ..output.collisions import Input, Output, check_separate
    from ..output.files import make_folder, save_text, write_all

    path = check_trace_file(trace)
    ported = import_frame(path, frame)
    if ported.unsupported and not allow_unsupported:
        return PortResult(ported, None, [])
    if not ported.objects:
        raise PortInputError(f"{path}: the chosen frame draws nothing: there is no scene to port")
    mesa = None
    if replay:  # before anything is written: a replay that fails leaves no folder
        from .mesa_replay import replay_frame

        mesa = replay_frame(path, ported.frame.swap_call)
    content = files(ported)
    out_dir = Path(out)
    names = list(content) + ["mesa.png", "render.png", "diff.png", "report.json", "report.html"]
    outputs = [Output(os.fspath(out_dir / n), "--out") for n in names]
    check_separate(outputs, [Input(os.fspath(path), "TRACE")])
    folder = make_folder(out_dir)
    (folder / "meshes").mkdir(exist_ok=True)
    (folder / "textures").mkdir(exist_ok=True)
    paths = [folder / n for n in content]
    write_all([(p, lambda f, data=data: f.write(data)) for p, data in zip(paths, content.values())])
    written = list(paths)

    from ..model.loader import load_scene
    from ..render.renderer import Renderer

    scene = load_scene(folder / "scene.toml")
    with Renderer() as r:
        image = r.render(scene)
    from ..errors import SceneError
    from ..export import export_scene

    export_refused: dict[str, str] = {}
    for target in targets:
        try:
            written += export_scene(scene, target, folder / "export" / target)
        except SceneError as e:  # what a target cannot say (GL_CLAMP's border on ES)
            export_refused[target] = str(e)
    report = None
    if mesa is not None:
        report, extra = _report(ported, scene, image, mesa, path, frame)
        report["export_refused"] = export_refused
        write_all(extra(folder))
        save_text(folder / "report.json", json.dumps(report, indent=2) + "\n")
        written += [
            folder / n for n in ("mesa.png", "render.png", "diff.png", "report.json", "report.html")
        ]
    result = PortResult(ported, report, written)
    result.export_refused = export_refused
    return result


def _report(
    ported: PortedScene, scene: Any, image: Any, mesa: np.ndarray, path: Path, frame: int | None
) -> tuple[dict[str, Any], Any]:
    from ..output.files import png_writer
    from ..verify.report import heatmap, page, png_bytes

    bg = ported.frame.background
    notes = tuple(f"not reproduced: {u.message()}" for u in ported.unsupported)
    notes += (
        "covered: a pixel whose color is not the clear color, in either image "
        "(apitrace's replay keeps no depth)",
    )
    cmp = proof(scene, image.color[..., :3], mesa, bg, notes)
    f = cmp.figures
    report = {
        "trace": os.fspath(path),
        "frame": frame,
        "calls": [ported.frame.first_call, ported.frame.swap_call],
        "objects": len(ported.objects),
        "draws": len(ported.frame.draws),
        "size": list(ported.frame.size),
        "max_lsb": f.max_lsb,
        "share_over_1": None if math.isnan(f.share_over_1) else f.share_over_1,
        "share_over_2": None if math.isnan(f.share_over_2) else f.share_over_2,
        "coverage_diff": f.coverage_diff,
        "covered": f.covered,
        "pixels": f.pixels,
        "mean_lsb": f.mean_lsb,
        "proven": verdict(cmp),
        "criteria": "within 1 LSB on 99.9 % of covered pixels, no pixel over 8 LSB, same coverage",
        "unsupported": [u.as_dict() | {"message": u.message()} for u in ported.unsupported],
    }
    images = {
        "ours.png": png_bytes(cmp.ours.color[..., :3]),
        "reference.png": png_bytes(cmp.reference.color[..., :3]),
        "diff.png": png_bytes(heatmap(cmp)),
    }
    html = page(cmp, images).replace(
        "ours.png, reference.png and diff.png were written\nbeside this page too.",
        "render.png, mesa.png and diff.png were written\nbeside this page too.",
    )

    def writers(folder: Path) -> list[tuple[Path, Any]]:
        return [
            (folder / "render.png", png_writer(image.color)),
            (folder / "mesa.png", lambda fh: fh.write(images["reference.png"])),
            (folder / "diff.png", lambda fh: fh.write(images["diff.png"])),
            (folder / "report.html", lambda fh: fh.write(html.encode("utf-8"))),
        ]

    return report, writers


# ---------------------------------------------------------------- CLI


def _targets(text: str) -> tuple[str, ...]:
    import argparse

    names = tuple(t.strip() for t in text.split(",") if t.strip())
    bad = [t for t in names if t not in TARGETS]
    if bad or not names:
        raise argparse.ArgumentTypeError(
            f"expected targets among {','.join(TARGETS)} separated by commas, got {text!r}"
        )
    return names


def _frame(text: str) -> int:
    import argparse

    try:
        n = int(text)
    except ValueError:
        n = -1
    if n < 0:
        raise argparse.ArgumentTypeError(f"expected a frame number >= 0, got {text!r}")
    return n


def add_cli(sub, name: str, help: str) -> None:  # noqa: ANN001 - argparse's subparsers
    """Add the ``port`` command to the command line."""
    import argparse

    p = sub.add_parser(name, help=help, description=__doc__.split("\n\n")[0])
    p.add_argument("trace", help="an apitrace trace of a legacy OpenGL program (EGL or GLX)")
    p.add_argument("--out", metavar="DIR", required=True, help="the folder to write the port into")
    p.add_argument(
        "--frame",
        type=_frame,
        metavar="N",
        help="the frame to port, 0-based (a frame ends at each swap); default the last",
    )
    p.add_argument(
        "--targets",
        type=_targets,
        default=TARGETS,
        metavar="T[,T...]",
        help="the export targets written under export/ (default glsl330,es300,webgl2)",
    )
    p.add_argument(
        "--allow-unsupported",
        action="store_true",
        help="port what the scene format can say and list the rest in the report, "
        "instead of exit 3",
    )
    p.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS
    )
    p.set_defaults(handler=_cmd_port)


def _cmd_port(args) -> int:  # noqa: ANN001
    result = port(
        args.trace,
        args.out,
        frame=args.frame,
        targets=args.targets,
        allow_unsupported=args.allow_unsupported,
    )
    if result.report is None and result.unsupported:
        for u in result.unsupported:
            print(f"glsl-fixedfunc port: {u.message()}", file=sys.stderr)
        print(
            f"glsl-fixedfunc port: {args.trace}: {len(result.unsupported)} state(s) the scene "
            "format cannot say; nothing written (--allow-unsupported ports the rest)",
            file=sys.stderr,
        )
        return EXIT_UNSUPPORTED
    for u in result.unsupported:
        print(f"glsl-fixedfunc port: not reproduced: {u.message()}", file=sys.stderr)
    for target, why in (result.export_refused or {}).items():
        print(f"glsl-fixedfunc port: no export for {target}: {why}", file=sys.stderr)
    r = result.report or {}
    share = r.get("share_over_1")
    print(
        f"{args.out}: {r.get('objects')} objects from {r.get('draws')} draws; against Mesa: "
        f"max {r.get('max_lsb')} LSB, "
        f"{'n/a' if share is None else f'{share:.4%}'} of covered pixels over 1 LSB, "
        f"coverage differs on {r.get('coverage_diff')} pixels "
        f"({'proven' if r.get('proven') else 'NOT proven'})"
    )
    return EXIT_OK
