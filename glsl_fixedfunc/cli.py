"""The command line: ``glsl-fixedfunc render | info | compare | bench | stability``.

Exit status: 0 on success; 1 where a comparison exceeds its tolerance; 2 for
bad input (a scene file, an option, an output path); 3 where no OpenGL context
can be made or the GPU side fails. Errors are one line on stderr; ``--debug``
adds the traceback.
"""

from __future__ import annotations

import argparse
import sys
import traceback
from collections.abc import Sequence
from dataclasses import replace

from .errors import ContextError, FixedFuncError, RenderError

EXIT_OK = 0
EXIT_TOLERANCE = 1
EXIT_INPUT = 2
EXIT_CONTEXT = 3


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = text.lower().split("x")
        size = (int(w), int(h))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected WIDTHxHEIGHT (e.g. 512x512), got {text!r}"
        ) from None
    if size[0] < 1 or size[1] < 1:
        raise argparse.ArgumentTypeError(f"expected a width and height >= 1, got {text!r}")
    return size


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # exit 2 with one line, as for other bad input
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        sys.exit(EXIT_INPUT)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="glsl-fixedfunc",
        description="Render scenes with OpenGL's fixed-function lighting reproduced in GLSL.",
    )
    p.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    r = sub.add_parser("render", help="render a scene file to a PNG")
    r.add_argument("scene", help="scene file (.toml or .json)")
    r.add_argument("-o", "--output", required=True, help="PNG file to write")
    r.add_argument("--size", type=_size, help="override output.size, as WIDTHxHEIGHT")
    r.add_argument(
        "--shading",
        choices=("flat", "gouraud", "phong", "auto"),
        help="shading for every object; auto: the cheapest within --error-budget",
    )
    r.add_argument(
        "--error-budget",
        type=float,
        metavar="LSB",
        help='the error "auto" shading may make against the exact surface (default 2)',
    )
    r.add_argument("--depth", metavar="OUT.npy", help="also write the float32 depth buffer")
    r.add_argument(
        "--float", dest="float_out", metavar="OUT.npy", help="also write RGBA float32 color"
    )
    r.add_argument("--backend", choices=("egl", "osmesa"), default="egl")
    r.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS
    )

    i = sub.add_parser("info", help="print the OpenGL backend, renderer and version")
    i.add_argument("--backend", choices=("egl", "osmesa"), default="egl")
    i.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS
    )

    _add_optional_commands(sub)
    return p


def _add_optional_commands(sub: argparse._SubParsersAction) -> None:
    """Commands whose modules register themselves (compare, bench, stability)."""
    import importlib

    for name in ("verify.compare", "verify.agreement", "tools.bench", "tools.stability"):
        try:
            module = importlib.import_module(f"glsl_fixedfunc.{name}")
        except ModuleNotFoundError as e:
            if e.name == f"glsl_fixedfunc.{name}":
                continue
            raise
        register = getattr(module, "add_cli", None)
        if register is not None:
            register(sub)


def cmd_render(args: argparse.Namespace) -> int:
    from .loader import load_scene
    from .output import check_writable
    from .renderer import Renderer

    scene = load_scene(args.scene)
    if args.size:
        scene = scene.with_size(*args.size)
    if args.shading:
        scene = scene.with_shading(args.shading)
    if args.error_budget is not None:
        scene = replace(scene, error_budget=args.error_budget)
    outputs = [args.output] + [p for p in (args.depth, args.float_out) if p]
    for path in outputs:
        check_writable(path)
    with Renderer(args.backend) as r:
        image = r.render(scene, float_color=bool(args.float_out))
    image.save(args.output)
    if args.depth:
        image.save_depth(args.depth)
    if args.float_out:
        image.save_float(args.float_out)
    return EXIT_OK


def cmd_info(args: argparse.Namespace) -> int:
    from .renderer import Renderer

    with Renderer(args.backend) as r:
        for k, v in r.info.items():
            print(f"{k}: {v}")
    return EXIT_OK


COMMANDS = {"render": cmd_render, "info": cmd_info}


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    handler = getattr(args, "handler", None) or COMMANDS[args.command]
    try:
        return int(handler(args) or 0)
    except (ContextError, RenderError) as e:
        return _fail(args, e, EXIT_CONTEXT)
    except FixedFuncError as e:
        return _fail(args, e, EXIT_INPUT)
    except KeyboardInterrupt:
        print("glsl-fixedfunc: interrupted", file=sys.stderr)
        return 130


def _fail(args: argparse.Namespace, e: BaseException, code: int) -> int:
    if getattr(args, "debug", False):
        traceback.print_exc()
    print(f"glsl-fixedfunc: error: {e}", file=sys.stderr)
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
