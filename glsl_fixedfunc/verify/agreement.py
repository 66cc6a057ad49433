"""``glsl-fixedfunc agreement``: the measured agreement with Mesa's fixed-function
pipeline for every configuration of the feature matrix, as a markdown table
(docs/agreement.md, which docs/ACCURACY.md links)."""

from __future__ import annotations

import argparse

from .compare import figures
from .feature_matrix import configurations


def agreement_table(size: int = 96) -> str:
    from ..render.renderer import Renderer
    from .legacy import LegacyRenderer

    rows = [
        "| configuration | flat: max LSB | flat: > 1 LSB | Gouraud: max LSB | Gouraud: > 1 LSB "
        "| coverage differs |",
        "| --- | ---: | ---: | ---: | ---: | ---: |",
    ]
    with Renderer() as r, LegacyRenderer() as o:
        renderer_name = r.info["GL_RENDERER"]
        for name, scene in configurations(size):
            cells = []
            coverage = 0
            for shading in ("flat", "gouraud"):
                s = scene.with_shading(shading)
                f = figures(r.render(s), o.render(s))
                cells += [str(f.max_lsb), f"{f.share_over_1:.3%}"]
                coverage += f.coverage_diff
            rows.append(f"| {name} | " + " | ".join(cells) + f" | {coverage} |")
    rows.append("")
    rows.append(f"{size}x{size} pixels per image; both pipelines on {renderer_name}.")
    return "\n".join(rows)


def add_cli(sub, name: str, help: str) -> None:  # noqa: ANN001 - argparse's subparsers
    """Add the ``agreement`` command (``name``, one line of ``help``) to the command line."""
    p = sub.add_parser(name, help=help)
    p.add_argument("--size", type=int, default=96, help="image width and height (default 96)")
    p.add_argument("--out", metavar="FILE.md", help="also write the table to a file")
    p.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS
    )
    p.set_defaults(handler=_cmd)


def _cmd(args) -> int:  # noqa: ANN001
    from ..output.files import check_writable, save_text

    if args.out:
        check_writable(args.out)
    table = agreement_table(args.size)
    print(table)
    if args.out:
        save_text(args.out, table + "\n")
    return 0
