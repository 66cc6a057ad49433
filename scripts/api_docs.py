"""The API reference, generated from the docstrings with pdoc: ``make api``.

``python scripts/api_docs.py [OUT]`` writes HTML into OUT (default
``build/api``): the package's public names (``glsl_fixedfunc.__all__``), the
shader export and ``FixedFunction``'s module. The package loads some of its
public names on first use (the renderer pulls in moderngl); they are resolved
first so that pdoc, which reads a module's namespace, finds every one.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import pdoc
import pdoc.render

import glsl_fixedfunc

PUBLIC_MODULES = (
    "glsl_fixedfunc",
    "glsl_fixedfunc.export",
    "glsl_fixedfunc.render.fixed_function",
)
"""The modules of the reference, in the order of its index."""


def build(out: Path) -> list[str]:
    """Write the reference into ``out``; returns pdoc's warnings (none expected)."""
    for name in glsl_fixedfunc.__all__:
        vars(glsl_fixedfunc).setdefault(name, getattr(glsl_fixedfunc, name))
    pdoc.render.configure(docformat="restructuredtext", show_source=False)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        pdoc.pdoc(*PUBLIC_MODULES, output_directory=out)
    return [str(w.message) for w in caught]


def main(argv: list[str]) -> int:
    out = Path(argv[0] if argv else "build/api")
    problems = build(out)
    for message in problems:
        print(f"api: {message}", file=sys.stderr)
    print(f"wrote the API reference to {out / 'index.html'}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
