"""The comparison harness: our render of a scene against a reference render.

References: ``legacy`` (Mesa's own fixed-function pipeline, through a
compatibility-profile context), ``reference`` (the float64 software
rasterizer) and ``analytic`` (ray-cast exact surfaces). The figures:

- ``covered``: the pixels covered by an object in either image (from the depth
  buffers: below the clear value 1);
- ``max_lsb``: the largest difference of any channel, in 8-bit steps (LSB),
  over all pixels, background included;
- ``share_over_1`` / ``share_over_2``: the share of the covered pixels whose
  largest channel difference exceeds 1 / 2 LSB (NaN where nothing is covered:
  there is no share to take);
- ``mean_lsb``: the mean absolute difference over all channels and pixels;
- ``psnr_db``: PSNR of the RGB channels (``inf`` for identical images);
- ``coverage_diff``: pixels covered by an object in one image and background in
  the other (from the depth buffers);
- with float targets on both sides, ``float_mean_lsb`` and ``float_p99_lsb``:
  the same errors before quantization, so that errors below 1 LSB show.

A comparison passes when at most ``max_share`` of the covered pixels differ by
more than ``tolerance`` LSB and at most ``max_share / 5`` by more than
``tolerance + 1`` (the defaults, 1 LSB, 0.5 % and 0.1 %, are the acceptance
bounds for flat and Gouraud shading against Mesa). Two images that cover no
pixel do not pass: they show nothing of the lighting to agree on.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..model.scene import Scene
from ..model.sizes import parse_size
from ..output.image import Image
from ..render.renderer import Renderer
from .departures import Departure, find_departures
from .report import check_report_paths, heatmap, write_report

__all__ = [
    "Comparison",
    "Figures",
    "compare",
    "covered_pixels",
    "figures",
    "heatmap",
    "passes",
    "write_report",
]

AGAINST = ("legacy", "reference", "analytic")


@dataclass(frozen=True)
class Figures:
    max_lsb: int
    share_over_1: float
    share_over_2: float
    mean_lsb: float
    psnr_db: float
    coverage_diff: int
    pixels: int
    covered: int = 0
    float_mean_lsb: float | None = None
    float_p99_lsb: float | None = None

    def as_dict(self) -> dict[str, object]:
        d = dict(self.__dict__)
        if math.isinf(self.psnr_db):
            d["psnr_db"] = "inf"
        for key in ("share_over_1", "share_over_2"):
            if math.isnan(d[key]):
                d[key] = None  # nothing covered: no share (JSON has no NaN)
        return d


@dataclass(frozen=True)
class DepartureNote:
    """A departure of Mesa's from the specification that the scene hits, with the
    figures of ours against Mesa at the limit (None where there is no limit)."""

    departure: Departure
    at_limit: Figures | None = None

    def text(self) -> str:
        d = self.departure
        text = d.note()
        if self.at_limit is not None:
            f = self.at_limit
            text += (
                f". Against {d.limit}: max {f.max_lsb} LSB, {f.share_over_1:.4%} of covered "
                f"pixels over 1 LSB, coverage differs on {f.coverage_diff} pixels"
            )
        return text

    def as_dict(self) -> dict[str, object]:
        d = self.departure
        return {
            "departure": d.name,
            "keys": list(d.keys),
            "what": d.what,
            "limit": d.limit or None,
            "at_limit": self.at_limit.as_dict() if self.at_limit is not None else None,
        }


@dataclass(frozen=True)
class Comparison:
    scene: Scene
    against: str
    figures: Figures
    ours: Image
    reference: Image
    notes: tuple[str, ...] = ()
    tolerance: int = 1
    max_share: float = 0.005
    per_pixel: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    departures: tuple[DepartureNote, ...] = ()

    @property
    def passed(self) -> bool:
        covered = covered_pixels(self.ours, self.reference)
        return passes(self.per_pixel, self.tolerance, self.max_share, covered=covered)

    def as_dict(self) -> dict[str, object]:
        return {
            "scene": self.scene.source,
            "against": self.against,
            **self.figures.as_dict(),
            "tolerance": self.tolerance,
            "max_share": self.max_share,
            "passed": self.passed,
            "notes": list(self.notes) + [d.text() for d in self.departures],
            "departures": [d.as_dict() for d in self.departures],
        }

    def all_notes(self) -> tuple[str, ...]:
        """The reference's notes, then one per departure of Mesa's the scene hits."""
        return self.notes + tuple(d.text() for d in self.departures)


def per_pixel_lsb(ours: Image, ref: Image) -> np.ndarray:
    """The largest channel difference of each pixel, in LSB."""
    return np.abs(ours.color.astype(np.int16) - ref.color.astype(np.int16)).max(axis=2)


def covered_pixels(ours: Image, ref: Image) -> np.ndarray:
    """The pixels covered by an object in either image (depth below its clear
    value 1 in one depth buffer or the other)."""
    return (np.asarray(ours.depth) < 1.0) | (np.asarray(ref.depth) < 1.0)


def passes(
    per_pixel: np.ndarray,
    tolerance: int = 1,
    max_share: float = 0.005,
    *,
    covered: np.ndarray,
) -> bool:
    """At most ``max_share`` of the ``covered`` pixels more than ``tolerance``
    LSB off and at most ``max_share / 5`` more than ``tolerance + 1``; False
    where no pixel is covered."""
    covered = np.asarray(covered, dtype=bool)
    if covered.shape != per_pixel.shape:
        raise ValueError(f"coverage {covered.shape} and differences {per_pixel.shape} differ")
    if not covered.any():
        return False
    d = per_pixel[covered]
    return bool((d > tolerance).mean() <= max_share and (d > tolerance + 1).mean() <= max_share / 5)


def figures(ours: Image, ref: Image) -> Figures:
    if ours.color.shape != ref.color.shape:
        raise ValueError(f"image sizes differ: {ours.color.shape} vs {ref.color.shape}")
    diff = np.abs(ours.color.astype(np.int16) - ref.color.astype(np.int16))
    per_pixel = diff.max(axis=2)
    mse = float((diff[..., :3].astype(np.float64) ** 2).mean())
    psnr = math.inf if mse == 0.0 else 10.0 * math.log10(255.0**2 / mse)
    coverage = int(((ours.depth < 1.0) != (ref.depth < 1.0)).sum())
    covered = covered_pixels(ours, ref)
    n_covered = int(covered.sum())
    on_covered = per_pixel[covered]
    f_mean = f_p99 = None
    if ours.float_color is not None and ref.float_color is not None:
        both = (ours.depth < 1.0) & (ref.depth < 1.0)
        if both.any():
            fd = (
                np.abs(ours.float_color.astype(np.float64) - ref.float_color.astype(np.float64))[
                    both
                ]
                * 255.0
            )
            f_mean = float(fd.mean())
            f_p99 = float(np.percentile(fd.max(axis=1), 99))
    return Figures(
        max_lsb=int(per_pixel.max()),
        share_over_1=float((on_covered > 1).mean()) if n_covered else math.nan,
        share_over_2=float((on_covered > 2).mean()) if n_covered else math.nan,
        mean_lsb=float(diff.mean()),
        psnr_db=psnr,
        coverage_diff=coverage,
        pixels=int(per_pixel.size),
        covered=n_covered,
        float_mean_lsb=f_mean,
        float_p99_lsb=f_p99,
    )


def reference_renderer(against: str) -> object:
    """A renderer object with ``render(scene)`` for ``against``."""
    if against == "legacy":
        from .legacy import LegacyRenderer

        return LegacyRenderer()
    if against == "reference":
        from .reference import ReferenceRenderer

        return ReferenceRenderer()
    if against == "analytic":
        from .analytic import AnalyticRenderer

        return AnalyticRenderer()
    raise ValueError(f"against must be one of {', '.join(AGAINST)}, got {against!r}")


def compare(
    scene: Scene,
    against: str = "legacy",
    *,
    renderer: Renderer | None = None,
    reference: object | None = None,
    tolerance: int = 1,
    max_share: float = 0.005,
) -> Comparison:
    """Render ``scene`` both ways and measure the difference."""
    want_float = against != "legacy"
    own_r = renderer is None
    own_ref = reference is None
    r = renderer if renderer is not None else Renderer()
    ref = reference if reference is not None else reference_renderer(against)
    departures: list[DepartureNote] = []
    filtered = scene.output.antialias != "none"
    # the oracles draw as fixed-function GL does, without a post filter: the
    # lighting is compared on the image before it
    drawn = replace(scene, output=replace(scene.output, antialias="none")) if filtered else scene
    try:
        ours = r.render(drawn, float_color=want_float)
        theirs = ref.render(drawn)  # type: ignore[attr-defined]
        if against == "legacy":
            departures = _departure_notes(drawn, ours, ref)
    finally:
        if own_r:
            r.close()
        if own_ref:
            ref.close()  # type: ignore[attr-defined]
    notes = tuple(getattr(theirs, "notes", ()) or getattr(ref, "last_notes", ()) or ())
    if scene.output.samples and against != "legacy":
        notes += (f"the {against} renderer samples once per pixel; ours used MSAA",)
    if filtered:
        notes += ('compared before the post filter (output.antialias = "post"), which GL has not',)
    return Comparison(
        scene,
        against,
        figures(ours, theirs),
        ours,
        theirs,
        notes,
        tolerance,
        max_share,
        per_pixel_lsb(ours, theirs),
        tuple(departures),
    )


def _departure_notes(scene: Scene, ours: Image, oracle: object) -> list[DepartureNote]:
    """Mesa's departures that ``scene`` hits, each compared at its limit (one Mesa
    render per distinct limit scene)."""
    notes = []
    at_limit: dict[int, Figures] = {}
    for d in find_departures(scene):
        f = None
        if d.limit_scene is not None:
            key = id(d.limit_scene)
            if key not in at_limit:
                at_limit[key] = figures(ours, oracle.render(d.limit_scene))  # type: ignore[attr-defined]
            f = at_limit[key]
        notes.append(DepartureNote(d, f))
    return notes


def _fmt(v: object) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


# ---------------------------------------------------------------- CLI


def add_cli(sub, name: str, help: str) -> None:  # noqa: ANN001 - argparse's subparsers
    """Add the ``compare`` command (``name``, one line of ``help``) to the command line."""
    import argparse

    p = sub.add_parser(name, help=help)
    p.add_argument("scene", help="scene file (.toml or .json)")
    p.add_argument(
        "--against",
        choices=AGAINST,
        default="legacy",
        help="legacy: Mesa's fixed-function pipeline; reference: the float64 rasterizer; "
        "analytic: the ray-cast exact surface (default legacy)",
    )
    p.add_argument(
        "--out", metavar="DIR", help="write ours.png, reference.png, diff.png, report.html"
    )
    p.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    p.add_argument(
        "--tolerance",
        type=_tolerance_arg,
        default=1,
        metavar="LSB",
        help="per-pixel difference (8-bit steps) a pixel may have and still agree (default 1)",
    )
    p.add_argument(
        "--max-share",
        type=_share_arg,
        default=0.005,
        metavar="FRACTION",
        help="share of pixels that may differ by more than --tolerance (and a fifth of it "
        "by more than --tolerance + 1) for the comparison to pass; exit 1 otherwise "
        "(default 0.005)",
    )
    p.add_argument("--size", type=parse_size, help="override output.size, as WIDTHxHEIGHT")
    p.add_argument(
        "--shading", choices=("flat", "gouraud", "phong"), help="shading for every object"
    )
    p.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS
    )
    p.set_defaults(handler=_cmd_compare)


def _tolerance_arg(text: str) -> int:
    """--tolerance: an integer number of LSB in [0, 255]."""
    import argparse

    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 0 <= value <= 255:
        raise argparse.ArgumentTypeError(f"expected an integer in [0, 255] (LSB), got {text!r}")
    return value


def _share_arg(text: str) -> float:
    """--max-share: a fraction of the pixels, a number in [0, 1]."""
    import argparse

    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0.0 <= value <= 1.0:  # NaN fails too
        raise argparse.ArgumentTypeError(
            f"expected a fraction of the pixels in [0, 1], got {text!r}"
        )
    return value


def _cmd_compare(args) -> int:  # noqa: ANN001
    from ..model.loader import load_scene

    scene = load_scene(args.scene)
    if args.size:
        scene = scene.with_size(*args.size)
    if args.shading:
        scene = scene.with_shading(args.shading)
    if args.out:
        _check_dir(args.out)
        check_report_paths(scene, args.out)
    cmp = compare(scene, args.against, tolerance=args.tolerance, max_share=args.max_share)
    if args.out:
        write_report(cmp, args.out)
    if args.json:
        print(json.dumps(cmp.as_dict()))
    else:
        print(format_text(cmp))
    return 0 if cmp.passed else 1


def _check_dir(path: str) -> None:
    from ..errors import OutputError

    p = Path(path)
    if p.exists() and not p.is_dir():
        raise OutputError(f"{p}: expected a folder for the report, got a file")
    parent = p if p.exists() else p.parent
    if str(parent) and parent.exists() and not os.access(parent, os.W_OK):
        raise OutputError(f"{p}: the folder is not writable")


def format_text(cmp: Comparison) -> str:
    f = cmp.figures
    lines = [
        f"{cmp.scene.source or 'scene'} against {cmp.against}: {'PASS' if cmp.passed else 'FAIL'}",
        f"  covered pixels      {f.covered} of {f.pixels}",
        f"  max difference      {f.max_lsb} LSB",
        f"  pixels over 1 LSB   {_share(f.share_over_1)} of the covered",
        f"  pixels over 2 LSB   {_share(f.share_over_2)} of the covered",
        f"  mean difference     {f.mean_lsb:.4f} LSB",
        f"  PSNR                {_fmt(f.psnr_db)} dB",
        f"  coverage differs    {f.coverage_diff} of {f.pixels} pixels",
    ]
    if f.float_mean_lsb is not None:
        lines.append(f"  float mean / p99    {f.float_mean_lsb:.4f} / {f.float_p99_lsb:.4f} LSB")
    if not f.covered:
        lines.append("  note: neither image covers a pixel: nothing to compare")
    lines += [f"  note: {n}" for n in cmp.all_notes()]
    return "\n".join(lines)


def _share(x: float) -> str:
    return "none (nothing covered)" if math.isnan(x) else f"{x:.4%}"
