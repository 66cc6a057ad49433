"""The comparison report: ``report.html``, self-contained, with the three images.

The page carries its images inline as PNG data URLs, so it can be moved, mailed
or attached to a ticket on its own; ``ours.png``, ``reference.png`` and
``diff.png`` are written beside it too. The figures table uses plain labels and
units, the notes say where the reference could not draw the scene as asked and
where Mesa departs from the specification, and a legend gives the heatmap's
scale.
"""

from __future__ import annotations

import base64
import html
import io
import math
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from ..export.escape import printable

if TYPE_CHECKING:
    from ..model.scene import Scene
    from ..output.image import Image


class Compared(Protocol):
    """What the report reads of a comparison. The report sits below the module
    that compares (:mod:`glsl_fixedfunc.verify.compare`, whose ``Comparison``
    this describes, writes the report), so it names the attributes it reads
    instead of importing the class."""

    @property
    def scene(self) -> Scene: ...
    @property
    def against(self) -> str: ...
    @property
    def figures(self) -> Any: ...  # compare.Figures
    @property
    def ours(self) -> Image: ...
    @property
    def reference(self) -> Image: ...
    @property
    def notes(self) -> tuple[str, ...]: ...
    @property
    def tolerance(self) -> int: ...
    @property
    def max_share(self) -> float: ...
    @property
    def per_pixel(self) -> np.ndarray: ...
    @property
    def departures(self) -> tuple[Any, ...]: ...  # compare.DepartureNote
    @property
    def passed(self) -> bool: ...


AMPLIFY = 32.0
"""The heatmap's gain: a difference of d LSB is drawn at d * AMPLIFY / 255 of full scale."""

COVERAGE_RGB = (255, 0, 255)

REFERENCE_LABELS = {
    "legacy": "Mesa's fixed-function pipeline",
    "reference": "float64 reference rasterizer",
    "analytic": "exact surfaces (ray cast)",
}


def heat_rgb(lsb: np.ndarray, amplify: float = AMPLIFY) -> np.ndarray:
    """The heatmap's colors for differences in LSB: black at 0, through red (at
    255 / (2 * amplify) LSB) to yellow (255 / amplify LSB and more)."""
    d = np.clip(np.asarray(lsb, np.float64) * amplify / 255.0, 0.0, 1.0)
    rgb = np.zeros(d.shape + (3,), dtype=np.float64)
    rgb[..., 0] = np.clip(d * 2.0, 0.0, 1.0)
    rgb[..., 1] = np.clip(d * 2.0 - 1.0, 0.0, 1.0)
    return (rgb * 255.0 + 0.5).astype(np.uint8)


def heatmap(cmp: Compared, amplify: float = AMPLIFY) -> np.ndarray:
    """An RGB image of the difference per pixel (:func:`heat_rgb`); pixels covered
    in one image only in magenta."""
    rgb = heat_rgb(cmp.per_pixel, amplify)
    cov = (cmp.ours.depth < 1.0) != (cmp.reference.depth < 1.0)
    rgb[cov] = COVERAGE_RGB
    return rgb


def png_bytes(rgb: np.ndarray) -> bytes:
    from PIL import Image as PILImage

    arr = np.ascontiguousarray(rgb)
    buf = io.BytesIO()
    PILImage.fromarray(arr, "RGBA" if arr.shape[2] == 4 else "RGB").save(buf, format="PNG")
    return buf.getvalue()


REPORT_FILES = ("ours.png", "reference.png", "diff.png", "report.html")
"""The files a report writes into its folder."""


def check_report_paths(scene: Scene, out_dir: str | os.PathLike) -> None:
    """That no file of the report in ``out_dir`` is one of the scene's files (its
    scene file, meshes and the files trimesh resolved for them, texture images)."""
    from ..output.collisions import Output, check_separate, scene_inputs

    outputs = [Output(os.path.join(os.fspath(out_dir), n), "--out") for n in REPORT_FILES]
    check_separate(outputs, scene_inputs(scene))


def write_report(cmp: Compared, out_dir: str | os.PathLike) -> Path:
    """ours.png, reference.png, diff.png and the self-contained report.html in
    ``out_dir``; returns the path of report.html. None of them may be one of the
    scene's files (:func:`check_report_paths`)."""
    from ..output.files import make_folder, save_text, write_atomic

    check_report_paths(cmp.scene, out_dir)
    out = make_folder(out_dir)
    images = {
        "ours.png": png_bytes(cmp.ours.color),
        "reference.png": png_bytes(cmp.reference.color),
        "diff.png": png_bytes(heatmap(cmp)),
    }
    for name, data in images.items():
        write_atomic(out / name, lambda f, data=data: f.write(data))
    save_text(out / "report.html", page(cmp, images))
    return out / "report.html"


def _data_url(data: bytes) -> str:
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


def _pct(x: float) -> str:
    return f"{x * 100:.4f} %"


def _share(x: float, covered: int) -> str:
    """A share of the covered pixels, with how many they are."""
    if not covered:
        return "none: no pixel is covered in either image"
    return f"{_pct(x)} of the {covered} covered pixels"


def figure_rows(cmp: Compared) -> list[tuple[str, str]]:
    """(label, value with its unit) for the report's table."""
    f = cmp.figures
    width, height = cmp.scene.output.size
    rows = [
        ("Scene", printable(cmp.scene.source) if cmp.scene.source else "(built in Python)"),
        ("Compared with", REFERENCE_LABELS.get(cmp.against, cmp.against)),
        ("Image size", f"{width} × {height} pixels"),
        ("Largest difference", f"{f.max_lsb} LSB (steps of 1/255, any channel)"),
        ("Pixels covered in either image", f"{f.covered} of {f.pixels}"),
        ("Pixels more than 1 LSB off", _share(f.share_over_1, f.covered)),
        ("Pixels more than 2 LSB off", _share(f.share_over_2, f.covered)),
        ("Mean difference", f"{f.mean_lsb:.4f} LSB (all channels and pixels)"),
        (
            "PSNR (RGB)",
            "∞ dB (identical)" if math.isinf(f.psnr_db) else f"{f.psnr_db:.2f} dB",
        ),
        ("Pixels covered in one image only", f"{f.coverage_diff} of {f.pixels}"),
    ]
    if f.float_mean_lsb is not None:
        rows.append(
            (
                "Before 8-bit rounding: mean / 99th percentile",
                f"{f.float_mean_lsb:.4f} / {f.float_p99_lsb:.4f} LSB",
            )
        )
    rows.append(
        (
            "Tolerance",
            f"at most {_pct(cmp.max_share)} of the covered pixels over {cmp.tolerance} LSB "
            f"and {_pct(cmp.max_share / 5)} over {cmp.tolerance + 1} LSB; "
            "no pass where nothing is covered",
        )
    )
    rows.append(("Result", "pass" if cmp.passed else "fail"))
    return rows


def _legend() -> str:
    """Swatches of the heatmap's colors at 0 .. 8 LSB, and the coverage color."""
    steps = list(range(9))
    colors = heat_rgb(np.asarray(steps, np.float64))
    cells = []
    for lsb, (r, g, b) in zip(steps, colors, strict=True):
        label = f"≥ {lsb}" if lsb == steps[-1] else str(lsb)
        cells.append(f'<span class="sw"><i style="background:rgb({r},{g},{b})"></i>{label}</span>')
    r, g, b = COVERAGE_RGB
    swatch = f'<i style="background:rgb({r},{g},{b})"></i>'
    cells.append(f'<span class="sw">{swatch}covered in one image only</span>')
    return (
        '<div class="legend"><b>Heatmap scale, LSB:</b> '
        + "".join(cells)
        + f"<br><small>a difference of d LSB is drawn at d × {AMPLIFY:g} / 255 of full "
        "scale: black where equal, red at 4 LSB, yellow from 8 LSB</small></div>"
    )


def _notes(cmp: Compared) -> str:
    items = [f"<li>{html.escape(n)}</li>" for n in cmp.notes]
    for d in cmp.departures:
        dep = d.departure
        keys = "".join(f"<li><code>{html.escape(k)}</code></li>" for k in dep.keys)
        limit = ""
        if d.at_limit is not None:
            f = d.at_limit
            limit = (
                f"<br>Against {html.escape(dep.limit)}: largest difference {f.max_lsb} LSB, "
                f"{_share(f.share_over_1, f.covered)} over 1 LSB, {f.coverage_diff} pixels "
                "covered in one image only."
            )
        items.append(
            f"<li><b>{html.escape(dep.heading)}: {html.escape(dep.name)}.</b> "
            f"{html.escape(dep.what)}.{limit}<br>Triggered by:<ul>{keys}</ul></li>"
        )
    return "<ul>" + ("".join(items) or "<li>none</li>") + "</ul>"


def page(cmp: Compared, images: dict[str, bytes]) -> str:
    """The HTML of the report, images inline."""
    against = REFERENCE_LABELS.get(cmp.against, cmp.against)
    name = printable(cmp.scene.source) if cmp.scene.source else "scene"
    title = f"{name}: the GLSL renderer against {against}"
    width, height = cmp.scene.output.size
    shown = max(192, min(width, 384))  # CSS pixels per image, nearest-neighbour scaled
    figures = "".join(
        f'<figure><img src="{_data_url(images[name])}" alt="{html.escape(caption)}" '
        f'width="{shown}" height="{round(shown * height / width)}">'
        f"<figcaption>{html.escape(caption)}</figcaption></figure>"
        for name, caption in (
            ("ours.png", "ours (GLSL renderer)"),
            ("reference.png", against),
            ("diff.png", f"difference, × {AMPLIFY:g} (see the scale below)"),
        )
    )
    rows = "".join(
        f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>" for k, v in figure_rows(cmp)
    )
    verdict = "PASS" if cmp.passed else "FAIL"
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>
body{{font-family:sans-serif;margin:16px;background:#fff;color:#222}}
.images{{display:flex;gap:16px;flex-wrap:nowrap}}
figure{{margin:0}} figcaption{{font-size:90%;color:#444}}
img{{image-rendering:pixelated;display:block}}
.legend{{margin:8px 0 16px}} .sw{{display:inline-block;margin-right:10px}}
.sw i{{display:inline-block;width:14px;height:14px;border:1px solid #888;
vertical-align:middle;margin-right:3px}}
td,th{{text-align:left;padding:2px 12px;vertical-align:top}}
.pass{{color:#080}} .fail{{color:#b00}}
</style></head>
<body><h1>{html.escape(title)}</h1>
<p class="{verdict.lower()}"><b>{verdict}</b></p>
<div class="images">{figures}</div>
{_legend()}
<table>{rows}</table>
<h2>Notes</h2>{_notes(cmp)}
<p><small>The images are inline; ours.png, reference.png and diff.png were written
beside this page too.</small></p>
</body></html>
"""
