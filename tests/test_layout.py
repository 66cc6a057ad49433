"""The package's three rooms and the direction of their dependencies.

The core (scene model to image) imports nothing from ``verify`` (the
independent oracles) or ``tools`` (benchmark, stability, soak); the software
references import without moderngl. Each module is imported in a fresh
interpreter and ``sys.modules`` is inspected afterwards.
"""

from __future__ import annotations

import json
import pkgutil
import subprocess
import sys

import pytest

import glsl_fixedfunc
import glsl_fixedfunc.verify

CORE = ["glsl_fixedfunc"] + sorted(
    m.name
    for m in pkgutil.walk_packages(glsl_fixedfunc.__path__, "glsl_fixedfunc.")
    if not m.name.startswith(("glsl_fixedfunc.verify", "glsl_fixedfunc.tools"))
    and m.name not in ("glsl_fixedfunc.cli", "glsl_fixedfunc.__main__")
)
"""Every module of the core rooms (the command line is the top layer and may load all)."""


WITHOUT_MODERNGL = [
    "glsl_fixedfunc.gl.egl",
    "glsl_fixedfunc.encoding",
    "glsl_fixedfunc.output.image",
    "glsl_fixedfunc.verify.spec",
    "glsl_fixedfunc.verify.reference",
    "glsl_fixedfunc.verify.analytic",
]


def _loaded_after_import(module: str) -> list[str]:
    code = (
        "import importlib, json, sys\n"
        f"importlib.import_module({module!r})\n"
        "print(json.dumps(sorted(sys.modules)))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60
    )
    return json.loads(out.stdout)


@pytest.mark.parametrize("module", CORE)
def test_core_imports_neither_verify_nor_tools(module):
    loaded = _loaded_after_import(module)
    offending = [
        m for m in loaded if m.startswith(("glsl_fixedfunc.verify", "glsl_fixedfunc.tools"))
    ]
    assert offending == [], f"{module} pulls in {offending}"


@pytest.mark.parametrize("module", WITHOUT_MODERNGL)
def test_references_import_without_moderngl(module):
    loaded = _loaded_after_import(module)
    assert "moderngl" not in loaded, f"{module} imports moderngl"
    assert "glsl_fixedfunc.render.renderer" not in loaded


def test_verify_imports_no_tools():
    for m in pkgutil.iter_modules(glsl_fixedfunc.verify.__path__):
        loaded = _loaded_after_import(f"glsl_fixedfunc.verify.{m.name}")
        assert not [x for x in loaded if x.startswith("glsl_fixedfunc.tools")], m.name
