"""Compile a legacy program of this folder with gcc and trace it with apitrace.

    python tests/legacy_programs/build.py NAME [OUTDIR]

writes OUTDIR/NAME (the program) and OUTDIR/NAME.trace. The tests use
:func:`traced` through the ``legacy_trace`` fixture of tests/conftest.py (once
per program and test session). Tracing needs ``EGL_PLATFORM=surfaceless``:
with the default platform eglInitialize fails on a machine without a display.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
PROGRAMS = tuple(sorted(p.stem for p in HERE.glob("*.c")))
"""The programs of this folder, by name (the C file's stem)."""

LIBS = ("-lEGL", "-lGL", "-lGLU", "-lm")
TRACER = "egltrace.so"
TIMEOUT_S = 120


class ToolMissing(RuntimeError):
    """gcc, apitrace or its EGL tracer is not installed (the tests skip, or fail in CI)."""


def missing_tools() -> str | None:
    """Why programs cannot be built and traced here, or None when they can."""
    if shutil.which("gcc") is None:
        return "gcc is not installed (scripts/system-deps.sh installs it)"
    if shutil.which("apitrace") is None:
        return "apitrace is not installed (Debian packages apitrace and apitrace-tracers)"
    if not any(Path("/usr/lib").glob(f"*/apitrace/wrappers/{TRACER}")) and not any(
        Path("/usr/lib").glob(f"apitrace/wrappers/{TRACER}")
    ):
        return "apitrace's EGL tracer is not installed (Debian package apitrace-tracers)"
    return None


def compile_program(name: str, out_dir: Path) -> Path:
    """gcc NAME.c -> out_dir/NAME; RuntimeError with gcc's output on failure."""
    source = HERE / f"{name}.c"
    if not source.is_file():
        raise FileNotFoundError(f"no legacy program {source}")
    exe = out_dir / name
    cmd = ["gcc", "-std=c99", "-O1", "-Wall", "-o", str(exe), str(source), *LIBS]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT_S)
    if run.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{run.stdout}{run.stderr}")
    return exe


def trace_program(exe: Path, trace: Path) -> Path:
    """Run ``exe`` under ``apitrace trace --api egl`` into ``trace``."""
    env = dict(os.environ, EGL_PLATFORM="surfaceless")
    cmd = ["apitrace", "trace", "--api", "egl", "-o", str(trace), str(exe)]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT_S, env=env,
                         cwd=exe.parent)  # fmt: skip
    if run.returncode != 0 or not trace.is_file():
        raise RuntimeError(f"{' '.join(cmd)} failed ({run.returncode}):\n{run.stdout}{run.stderr}")
    return trace


def traced(name: str, out_dir: Path) -> Path:
    """Compile and trace program ``name`` into ``out_dir``; the trace's path."""
    reason = missing_tools()
    if reason is not None:
        raise ToolMissing(reason)
    out_dir.mkdir(parents=True, exist_ok=True)
    trace = out_dir / f"{name}.trace"
    if trace.is_file():
        return trace
    exe = compile_program(name, out_dir)
    return trace_program(exe, trace)


def main(argv: list[str]) -> int:
    if not argv or argv[0] not in PROGRAMS:
        print(f"usage: build.py NAME [OUTDIR], NAME one of {', '.join(PROGRAMS)}", file=sys.stderr)
        return 2
    out = Path(argv[1]) if len(argv) > 1 else Path.cwd()
    print(traced(argv[0], out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
