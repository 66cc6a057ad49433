"""An image size as the command line writes it, ``WIDTHxHEIGHT``.

The one parser for every command that overrides ``output.size``
(``render --size``, ``compare --size``), below both the command line and the
verification room, so that neither imports the other for it.
"""

from __future__ import annotations

import argparse


def parse_size(text: str) -> tuple[int, int]:
    """``"512x384"`` as ``(512, 384)`` (``X`` too), for argparse's ``type=``: an
    ArgumentTypeError names what was expected and what was given."""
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
