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

CORE = [
    "glsl_fixedfunc",
    "glsl_fixedfunc.auto",
    "glsl_fixedfunc.batch",
    "glsl_fixedfunc.batch_cli",
    "glsl_fixedfunc.camera",
    "glsl_fixedfunc.context",
    "glsl_fixedfunc.current",
    "glsl_fixedfunc.dask_batch",
    "glsl_fixedfunc.devices",
    "glsl_fixedfunc.egl",
    "glsl_fixedfunc.encoding",
    "glsl_fixedfunc.errors",
    "glsl_fixedfunc.fixed_function",
    "glsl_fixedfunc.geometry",
    "glsl_fixedfunc.gl_names",
    "glsl_fixedfunc.image",
    "glsl_fixedfunc.loader",
    "glsl_fixedfunc.lru",
    "glsl_fixedfunc.manifest",
    "glsl_fixedfunc.materials",
    "glsl_fixedfunc.mesh",
    "glsl_fixedfunc.output",
    "glsl_fixedfunc.plan",
    "glsl_fixedfunc.postfilter",
    "glsl_fixedfunc.progress",
    "glsl_fixedfunc.renderer",
    "glsl_fixedfunc.resolve",
    "glsl_fixedfunc.scene",
    "glsl_fixedfunc.screen",
    "glsl_fixedfunc.shader_key",
    "glsl_fixedfunc.shaders",
    "glsl_fixedfunc.std140",
    "glsl_fixedfunc.texture_cache",
    "glsl_fixedfunc.textures",
    "glsl_fixedfunc.targets",
    "glsl_fixedfunc.transforms",
    "glsl_fixedfunc.uniforms",
    "glsl_fixedfunc.workers",
]

CORE_PACKAGES = [
    "glsl_fixedfunc.export",
    "glsl_fixedfunc.export.legacy_calls",
    "glsl_fixedfunc.export.page",
    "glsl_fixedfunc.export.preprocess",
    "glsl_fixedfunc.export.readme",
    "glsl_fixedfunc.export.sources",
    "glsl_fixedfunc.export.values",
]
"""Core subpackages (the shader export), module by module."""

WITHOUT_MODERNGL = [
    "glsl_fixedfunc.egl",
    "glsl_fixedfunc.encoding",
    "glsl_fixedfunc.image",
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


def _top_level_modules() -> list[str]:
    return sorted(
        f"glsl_fixedfunc.{m.name}"
        for m in pkgutil.iter_modules(glsl_fixedfunc.__path__)
        if not m.ispkg and m.name not in ("cli", "__main__")
    )


def test_core_list_is_every_top_level_module():
    """A new top-level module is core and must be added here (or moved)."""
    assert _top_level_modules() == sorted(CORE[1:])


@pytest.mark.parametrize("module", CORE + CORE_PACKAGES)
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
    assert "glsl_fixedfunc.renderer" not in loaded


def test_verify_imports_no_tools():
    for m in pkgutil.iter_modules(glsl_fixedfunc.verify.__path__):
        loaded = _loaded_after_import(f"glsl_fixedfunc.verify.{m.name}")
        assert not [x for x in loaded if x.startswith("glsl_fixedfunc.tools")], m.name
