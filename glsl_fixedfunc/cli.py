"""The command line: ``glsl-fixedfunc render | info | compare | bench | stability``.

Exit status: 0 on success; 1 where a comparison exceeds its tolerance; 2 for
bad input (a scene file, an option, an output path); 3 where no OpenGL context
can be made or the GPU side fails. Errors are one line on stderr; ``--debug``
adds the traceback.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
import traceback
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import replace

from .errors import ContextError, FixedFuncError, OutputError, RenderError, UsageError
from .model.scene import SHADING_CHOICES
from .model.sizes import parse_size
from .output.image import DEPTH_KINDS
from .version import __version__

EXIT_OK = 0
EXIT_TOLERANCE = 1
EXIT_INPUT = 2
EXIT_CONTEXT = 3


def _frames(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected a number of frames >= 1, got {text!r}")
    return n


def _vector3(text: str) -> tuple[float, float, float]:
    try:
        x, y, z = (float(t) for t in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y,Z (e.g. 0,1,0), got {text!r}") from None
    if not any((x, y, z)):
        raise argparse.ArgumentTypeError(f"expected a non-zero axis, got {text!r}")
    return (x, y, z)


BACKENDS = ("egl", "osmesa")
BACKEND_HELP = "egl (default): a GPU or llvmpipe; osmesa: Mesa's software context"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # exit 2 with one line, as for other bad input
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        sys.exit(EXIT_INPUT)


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The command line's parser. ``command`` is the command about to run: of the
    optional commands (:data:`OPTIONAL_COMMANDS`) only its module is imported.
    None builds the whole parser, every command with its options."""
    p = _Parser(
        prog="glsl-fixedfunc",
        description="Render scenes with OpenGL's fixed-function lighting reproduced in GLSL.",
    )
    p.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    p.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = p.add_subparsers(
        dest="command", required=True, parser_class=_Parser, help="what to do (each has --help)"
    )

    r = sub.add_parser(
        "render",
        help="render scene files to images (one with -o, many with --out-dir, or a turntable)",
        description="Render one scene (-o OUT.png) or many (--out-dir DIR: DIR/<stem>.png each).",
    )
    r.add_argument(
        "scene", nargs="+", help="scene files (.toml or .json); a folder means its scene files"
    )
    r.add_argument(
        "-o",
        "--output",
        help="image file to write (one scene), in the format its suffix names (.png, .jpg, "
        "...); with --orbit an animated .gif, an .mp4 (where an ffmpeg is installed) or a "
        "numbered pattern such as frames/%%03d.png",
    )
    r.add_argument(
        "--out-dir",
        metavar="DIR",
        help="folder for the outputs of many scenes: DIR/<stem>.png for each scene file",
    )
    r.add_argument("--size", type=parse_size, help="override output.size, as WIDTHxHEIGHT")
    r.add_argument(
        "--shading",
        type=_shadings,
        metavar="MODE[,MODE...]",
        help="shading for every object: flat, gouraud, phong or auto (the cheapest within "
        "--error-budget); several separated by commas (flat,gouraud,phong): one labelled "
        "cell per mode side by side in -o",
    )
    r.add_argument(
        "--error-budget",
        type=float,
        metavar="LSB",
        help='the error "auto" shading may make against the exact surface (default 2)',
    )
    r.add_argument(
        "--depth",
        metavar="OUT.npy|OUT.png",
        nargs="?",
        const=True,
        help="also write the depth: float32 .npy, or a 16-bit PNG of millimetres; with "
        "--out-dir no file name (<stem>.depth.npy) or png (<stem>.depth.png)",
    )
    r.add_argument(
        "--depth-kind",
        choices=DEPTH_KINDS,
        help="what --depth holds: window depth in [0, 1] (the default for .npy), eye: the "
        "distance along the view axis (the default for .png), distance: along each "
        "pixel's ray; eye and distance in scene units (.npy) or millimetres (.png), 0 "
        "where nothing was drawn",
    )
    r.add_argument(
        "--depth-scale",
        type=_positive("millimetres per unit"),
        default=1.0,
        metavar="MM",
        help="millimetres per unit of a depth PNG (default 1; 0.1: tenths of a mm); "
        "deeper pixels than 65535 units are clipped, with a warning",
    )
    r.add_argument(
        "--instance",
        metavar="OUT.png",
        nargs="?",
        const=True,
        help="also write each pixel's object, its 1-based index in the scene's objects "
        "(0: none), as a 16-bit PNG (output.instance); with --out-dir no file name "
        "(<stem>.instance.png); with --orbit a numbered pattern (masks/%%03d.png)",
    )
    r.add_argument(
        "--normals",
        metavar="OUT.npy|OUT.png",
        nargs="?",
        const=True,
        help="also write the unit normal the lighting used at each pixel (output.normal, "
        "eye space unless output.normal_space): float32 (H, W, 3) .npy, or a normal map "
        "PNG ([-1, 1] as [0, 255], alpha 0 where nothing was drawn); with --out-dir no "
        "file name (<stem>.normal.npy) or png (<stem>.normal.png); with --orbit a "
        "numbered pattern",
    )
    r.add_argument(
        "--float",
        dest="float_out",
        metavar="OUT.npy",
        nargs="?",
        const=True,
        help="also write RGBA float32 color; with --out-dir no file name: <stem>.float.npy",
    )
    r.add_argument(
        "--show-lights",
        action="store_true",
        help="draw an unlit marker at each positional light and an arrow for each "
        "directional one (output.show_lights)",
    )
    r.add_argument(
        "--orbit",
        type=_frames,
        metavar="FRAMES",
        help="render FRAMES views with the camera turned about --orbit-axis through its "
        "target, a full turn in all",
    )
    r.add_argument(
        "--orbit-axis",
        type=_vector3,
        default=(0.0, 1.0, 0.0),
        metavar="X,Y,Z",
        help="the axis --orbit turns about (default 0,1,0)",
    )
    r.add_argument(
        "--fps",
        type=float,
        default=12.0,
        help="frames per second of an animated GIF or MP4 (default 12)",
    )
    r.add_argument("--backend", choices=BACKENDS, default="egl", help=BACKEND_HELP)
    r.add_argument(
        "--device", type=_count(0), metavar="N", help="EGL device number (info --devices)"
    )
    batch = r.add_argument_group("many scenes (with --out-dir)")
    batch.add_argument(
        "--jobs", type=_count(1), default=1, metavar="N", help="worker processes (default 1)"
    )
    batch.add_argument(
        "--devices",
        type=_device_list,
        metavar="0,1",
        help="EGL devices to spread the workers over (worker i on the i-th, in turn)",
    )
    batch.add_argument(
        "--scheduler", metavar="ADDRESS", help="render on this Dask scheduler's workers"
    )
    batch.add_argument(
        "--scheduler-timeout",
        type=_positive("a number of seconds"),
        metavar="SECONDS",
        help="give up connecting to the scheduler, or waiting for a worker, after this long "
        "(default 10)",
    )
    batch.add_argument(
        "--manifest", metavar="FILE.jsonl", help="one JSON line per scene: outputs, status, time"
    )
    batch.add_argument(
        "--skip-existing",
        action="store_true",
        help="skip scenes whose outputs are newer than the scene, mesh and texture files",
    )
    batch.add_argument("--quiet", action="store_true", help="no progress bar, no summary")
    r.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS
    )

    i = sub.add_parser("info", help="print the OpenGL backend, renderer and version")
    i.add_argument("--backend", choices=BACKENDS, default="egl", help=BACKEND_HELP)
    i.add_argument("--device", type=_count(0), metavar="N", help="EGL device number")
    i.add_argument(
        "--devices", action="store_true", help="list the EGL devices (EGL_EXT_device_enumeration)"
    )
    i.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS
    )

    _add_optional_commands(sub, command)
    return p


OPTIONAL_COMMANDS: dict[str, tuple[str, str]] = {
    "export": (
        "glsl_fixedfunc.export",
        "write a scene's shaders and uniform values for GLSL 3.30, GLSL ES 3.00 or WebGL 2",
    ),
    "compare": ("glsl_fixedfunc.verify.compare", "compare our render of a scene with a reference"),
    "agreement": (
        "glsl_fixedfunc.verify.agreement",
        "measure agreement with Mesa's fixed-function pipeline, per feature",
    ),
    "port": (
        "glsl_fixedfunc.port.command",
        "port a frame of an apitrace trace of a legacy program: scene, exports, proof against Mesa",
    ),
    "bench": (
        "glsl_fixedfunc.tools.bench",
        "frame time against error over shading, tessellation, size and lights",
    ),
    "stability": (
        "glsl_fixedfunc.tools.stability",
        "measure where shading methods fail and check the renderer's numerical edges",
    ),
}
"""The commands whose modules add their own options (``add_cli(sub, name, help)``):
the export, the verification and the tools packages. Only the module of the
command being run is imported; the others are listed by name and help."""


def _add_optional_commands(sub: argparse._SubParsersAction, command: str | None) -> None:
    import importlib

    for name, (module, help_text) in OPTIONAL_COMMANDS.items():
        if command is None or name == command:
            importlib.import_module(module).add_cli(sub, name, help_text)
        else:
            sub.add_parser(name, help=help_text, add_help=False)


def command_of(argv: Sequence[str]) -> str:
    """The command ``argv`` runs: its first word that is not an option ("" if none)."""
    return next((a for a in argv if not a.startswith("-")), "")


def _count(low: int):  # noqa: ANN202 - an argparse type
    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            n = low - 1
        if n < low:
            raise argparse.ArgumentTypeError(f"expected a whole number >= {low}, got {text!r}")
        return n

    return parse


SHADINGS = SHADING_CHOICES
"""What ``render --shading`` takes, alone or in a comma-separated list."""


def _shadings(text: str) -> str:
    modes = text.split(",")
    if not all(m in SHADINGS for m in modes) or len(set(modes)) != len(modes):
        raise argparse.ArgumentTypeError(
            "expected flat, gouraud, phong or auto, or several of them once each separated "
            f"by commas (flat,gouraud,phong), got {text!r}"
        )
    return text


def _positive(what: str):  # noqa: ANN202 - an argparse type
    """An argparse type: a finite number > 0, the error naming ``what`` it counts."""

    def parse(text: str) -> float:
        try:
            x = float(text)
        except ValueError:
            x = 0.0
        if not 0 < x < float("inf"):
            raise argparse.ArgumentTypeError(f"expected {what} > 0, got {text!r}")
        return x

    return parse


def depth_kind_for(path: object, kind: str | None, flag: str = "--depth") -> str:
    """The kind of depth a ``--depth`` file holds: ``kind``, or the file's default
    (eye for a PNG, window for .npy); window depth refused for a PNG."""
    from .output.image import default_depth_kind

    png = isinstance(path, str) and path.lower().endswith(".png")
    if kind is None:
        return default_depth_kind(path if png else None)
    if png and kind == "window":
        raise UsageError(
            f"--depth-kind window: a 16-bit depth PNG ({flag} {path}) holds eye or distance "
            "in millimetres; write window depth to .npy"
        )
    return kind


def _device_list(text: str) -> tuple[int, ...]:
    try:
        devices = tuple(int(t) for t in text.split(","))
    except ValueError:
        devices = ()
    if not devices or min(devices) < 0:
        raise argparse.ArgumentTypeError(
            f"expected EGL device numbers separated by commas (e.g. 0,1), got {text!r}"
        )
    return devices


def cmd_render(args: argparse.Namespace) -> int:
    if args.out_dir is not None or len(args.scene) > 1:
        from .batch.command import render_batch

        return render_batch(args)
    for name in ("jobs", "devices", "scheduler", "scheduler_timeout", "manifest", "skip_existing"):
        value = getattr(args, name)
        if value not in (None, False, 1):
            flag = "--" + name.replace("_", "-")
            raise UsageError(f"{flag} applies to --out-dir batches")
    if args.output is None:
        raise UsageError("give -o OUT.png for one scene, or --out-dir DIR")
    for flag, value in (("--depth", args.depth), ("--float", args.float_out)):
        if value is True:
            raise UsageError(f"{flag} needs a file name with -o (OUT.npy)")
    return _render_one(args)


def _render_one(args: argparse.Namespace) -> int:
    from .model.loader import load_scene
    from .output.collisions import Output, check_separate, scene_inputs
    from .output.files import (
        check_outputs,
        image_format,
        image_writer,
        npy_writer,
        png16_writer,
        png_writer,
        write_all,
    )
    from .render.renderer import Renderer

    (path,) = args.scene
    scene = load_scene(path)
    if args.size:
        scene = scene.with_size(*args.size)
    if args.shading and "," not in args.shading:
        scene = scene.with_shading(args.shading)
    if args.error_budget is not None:
        scene = replace(scene, error_budget=args.error_budget)
    if args.show_lights:
        scene = replace(scene, output=replace(scene.output, show_lights=True))
    for flag in ("instance", "normals"):
        if getattr(args, flag) is True:
            raise UsageError(
                f"--{flag}: give the file to write (a batch, with --out-dir, names it "
                f"DIR/<stem>.{'instance.png' if flag == 'instance' else 'normal.npy'})"
            )
    if args.instance:
        if not args.instance.lower().endswith(".png"):
            raise OutputError(f"--instance {args.instance}: expected a .png file (16-bit)")
        scene = replace(scene, output=replace(scene.output, instance=True))
    if args.normals:
        if not args.normals.lower().endswith((".png", ".npy")):
            raise OutputError(f"--normals {args.normals}: expected a .npy or .png file")
        scene = replace(scene, output=replace(scene.output, normal=True))
    if args.orbit is not None:
        return _render_orbit(args, scene)
    if args.shading and "," in args.shading:
        return _render_shading_grid(args, scene)
    image_format(args.output)
    if args.depth:
        args.depth_kind = depth_kind_for(args.depth, args.depth_kind)
    named = [
        ("-o", args.output),
        ("--depth", args.depth),
        ("--float", args.float_out),
        ("--instance", args.instance),
        ("--normals", args.normals),
    ]
    targets = [Output(path, flag) for flag, path in named if path]
    check_separate(targets, scene_inputs(scene))  # no output is an input or another output
    check_outputs([t.path for t in targets])  # before any work: writable, regular
    with Renderer(args.backend, device=args.device) as r:
        image = r.render(scene, float_color=bool(args.float_out))
    check_separate(targets, scene_inputs(scene))  # with the files trimesh resolved drawing
    outputs = [(args.output, image_writer(args.output, image.color))]
    if args.depth:
        outputs.append((args.depth, _depth_writer(image, args)))
    if args.float_out:
        outputs.append((args.float_out, npy_writer(image.float_color)))
    if args.instance:
        outputs.append((args.instance, png16_writer(image.instance)))
    if args.normals:
        if args.normals.lower().endswith(".png"):
            from .output.image import normal_map_values

            outputs.append((args.normals, png_writer(normal_map_values(image.normal))))
        else:
            outputs.append((args.normals, npy_writer(image.normal)))
    write_all(outputs)  # all written first, then all renamed
    return EXIT_OK


def _render_shading_grid(args: argparse.Namespace, scene: object) -> int:
    """``render --shading flat,gouraud,phong -o OUT``: the scene in each mode, one
    labelled cell per mode side by side (output/grid.py), written to ``-o``."""
    from .output.collisions import Output, check_separate, scene_inputs
    from .output.files import check_outputs, image_format, image_writer, write_all
    from .output.grid import grid
    from .render.renderer import Renderer

    if args.depth or args.float_out or args.instance or args.normals:
        raise UsageError(
            "--depth, --float, --instance and --normals write one image: they do not go "
            "with several --shading modes"
        )
    modes = args.shading.split(",")
    image_format(args.output)
    targets = [Output(args.output, "-o")]
    check_separate(targets, scene_inputs(scene))  # type: ignore[arg-type]
    check_outputs([args.output])
    with Renderer(args.backend, device=args.device) as r:
        images = [r.render(scene.with_shading(m)) for m in modes]  # type: ignore[attr-defined]
    check_separate(targets, scene_inputs(scene))  # type: ignore[arg-type]
    picture = grid(images, labels=modes)
    write_all([(args.output, image_writer(args.output, picture.color))])
    return EXIT_OK


def _depth_writer(image: object, args: argparse.Namespace, path: str | None = None):  # noqa: ANN202 - a Writer
    """The writer of ``--depth`` (``path``: the file, default ``args.depth``): a
    16-bit PNG (one warning on stderr where pixels were clipped) or float32 .npy."""
    from .output.files import npy_writer, png16_writer
    from .output.image import depth_clip_message

    path = path or args.depth
    if path.lower().endswith(".png"):
        values, clipped = image.depth_png(args.depth_kind, args.depth_scale)  # type: ignore[attr-defined]
        if clipped:
            message = depth_clip_message(path, clipped, args.depth_scale)
            print(f"glsl-fixedfunc: warning: {message}", file=sys.stderr)
        return png16_writer(values)
    return npy_writer(image.depth_of(args.depth_kind))  # type: ignore[attr-defined]


def _render_orbit(args: argparse.Namespace, scene: object) -> int:
    """``render --orbit N``: an animated GIF, or numbered files from a %-pattern; all
    frames are rendered before anything is written. ``--depth``, ``--float``,
    ``--instance`` and ``--normals`` take numbered patterns of their own, one file
    per frame (a dataset's views)."""
    from pathlib import Path

    from .geometry.framing import orbit
    from .output.animation import ANIMATION_SUFFIXES, check_animation, save_animation
    from .output.collisions import Output, check_separate, scene_inputs
    from .output.files import check_outputs, image_format, image_writer, make_folder, write_all
    from .render.renderer import Renderer

    out = args.output
    if args.shading and "," in args.shading:
        raise UsageError("--orbit renders one shading: give --shading one mode")
    if args.fps <= 0:
        raise OutputError(f"--fps: expected a number > 0, got {args.fps}")
    extras = {
        flag: _frame_names(flag, value, args.orbit)
        for flag, value in (
            ("--depth", args.depth),
            ("--float", args.float_out),
            ("--instance", args.instance),
            ("--normals", args.normals),
        )
        if value
    }
    names: list[str] = []
    if "%" in out:
        names = _frame_names("-o", out, args.orbit)
        image_format(names[0])
    elif out.lower().endswith(ANIMATION_SUFFIXES):
        check_animation(out)  # an MP4 needs an ffmpeg: said before rendering
    else:
        raise OutputError(
            f"{out}: with --orbit, expected an animated .gif or a numbered pattern such as "
            "frames/%03d.png, or an .mp4"
        )
    if args.depth:
        args.depth_kind = depth_kind_for(args.depth, args.depth_kind)
    targets = (
        [Output(n, f"-o (frame {k})") for k, n in enumerate(names)]
        if names
        else [Output(out, "-o")]
    )
    for flag, files in extras.items():
        targets += [Output(n, f"{flag} (frame {k})") for k, n in enumerate(files)]
    check_separate(targets, scene_inputs(scene))  # type: ignore[arg-type]
    for files in [names, *extras.values()]:
        if files:
            make_folder(Path(files[0]).parent if str(Path(files[0]).parent) else ".")
    check_outputs([t.path for t in targets])
    with Renderer(args.backend, device=args.device) as r:
        views = orbit(scene, args.orbit, args.orbit_axis)  # type: ignore[arg-type]
        images = [r.render(view, float_color=bool(args.float_out)) for view in views]
    check_separate(targets, scene_inputs(scene))  # type: ignore[arg-type]
    writers = []
    for k, image in enumerate(images):
        writers += [(files[k], w) for files, w in _frame_writers(args, extras, k, image)]
    if names:
        writers += [(n, image_writer(n, im.color)) for n, im in zip(names, images, strict=True)]
    write_all(writers)  # every file of every frame, then all renamed
    if not names:
        save_animation(out, [im.color for im in images], args.fps)
    return EXIT_OK


def _frame_names(flag: str, pattern: object, frames: int) -> list[str]:
    """The file of each frame from a numbered %-pattern given to ``flag``."""
    if not isinstance(pattern, str) or "%" not in pattern:
        shown = "" if pattern is True else f" {pattern}"
        raise OutputError(
            f"{flag}{shown}: with --orbit, expected a numbered pattern such as "
            "frames/%03d.png, one file per frame"
        )
    try:
        names = [pattern % k for k in range(frames)]
    except (TypeError, ValueError):
        raise OutputError(
            f"{pattern}: expected one number pattern such as frames/%03d.png"
        ) from None
    if len(set(names)) != len(names):
        raise OutputError(f"{pattern}: expected a pattern that numbers the frames (%03d)")
    return names


def _frame_writers(args: argparse.Namespace, extras: dict[str, list[str]], k: int, image: object):  # noqa: ANN202
    """(files, writer) of frame ``k``'s outputs other than the color."""
    from .output.files import npy_writer, png16_writer, png_writer

    out = []
    for flag, files in extras.items():
        name = files[k]
        if flag == "--depth":
            out.append((files, _depth_writer(image, args, name)))
        elif flag == "--float":
            out.append((files, npy_writer(image.float_color)))  # type: ignore[attr-defined]
        elif flag == "--instance":
            out.append((files, png16_writer(image.instance)))  # type: ignore[attr-defined]
        elif name.lower().endswith(".png"):
            from .output.image import normal_map_values

            out.append((files, png_writer(normal_map_values(image.normal))))  # type: ignore[attr-defined]
        else:
            out.append((files, npy_writer(image.normal)))  # type: ignore[attr-defined]
    return out


def cmd_info(args: argparse.Namespace) -> int:
    if args.devices:
        from .gl.devices import list_devices

        if args.backend != "egl":
            raise UsageError("--devices lists EGL devices: use it with --backend egl")
        for device in list_devices():
            print(device.describe())
        return EXIT_OK
    from .render.renderer import Renderer

    with Renderer(args.backend, device=args.device) as r:
        for k, v in r.info.items():
            print(f"{k}: {v}")
    return EXIT_OK


COMMANDS = {"render": cmd_render, "info": cmd_info}


class Terminated(BaseException):
    """SIGTERM or SIGHUP arrived: unwind like Ctrl-C, so temporary files go."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _terminate(signum: int, frame: object) -> None:
    raise Terminated(signum)


@contextmanager
def _signals_unwind() -> Iterator[None]:
    """SIGTERM and SIGHUP raise :class:`Terminated` for the duration (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {sig: signal.signal(sig, _terminate) for sig in (signal.SIGTERM, signal.SIGHUP)}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line on ``argv`` (``sys.argv[1:]`` if None); the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(command_of(argv))
    args = parser.parse_args(argv)
    handler = getattr(args, "handler", None) or COMMANDS[args.command]
    try:
        with _signals_unwind():
            return int(handler(args) or 0)
    except (ContextError, RenderError) as e:
        return _fail(args, e, EXIT_CONTEXT)
    except MemoryError:
        return _fail(args, RenderError("out of memory"), EXIT_CONTEXT)
    except FixedFuncError as e:
        return _fail(args, e, EXIT_INPUT)
    except KeyboardInterrupt:
        print("glsl-fixedfunc: interrupted", file=sys.stderr)
        return 130
    except Terminated as e:
        print(f"glsl-fixedfunc: {signal.Signals(e.signum).name}: stopped", file=sys.stderr)
        return 128 + e.signum


def _fail(args: argparse.Namespace, e: BaseException, code: int) -> int:
    if getattr(args, "debug", False):
        traceback.print_exc()
    print(f"glsl-fixedfunc: error: {e}", file=sys.stderr)
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
