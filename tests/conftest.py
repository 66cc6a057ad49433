"""Shared fixtures: one GLSL renderer (and one legacy-GL oracle) per test session."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "scenes"

# PyOpenGL picks its platform at first import: the oracle needs EGL.
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


@pytest.fixture(scope="session")
def renderer():
    from glsl_fixedfunc.render.renderer import Renderer

    r = Renderer()
    yield r
    r.close()


@pytest.fixture(scope="session")
def oracle():
    from glsl_fixedfunc.verify.legacy import LegacyRenderer

    o = LegacyRenderer()
    yield o
    o.close()
