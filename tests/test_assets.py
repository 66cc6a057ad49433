"""The committed mesh and image files are exactly what scripts/make_assets.py makes."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_assets_are_reproducible():
    r = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "make_assets.py"), "--check"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
