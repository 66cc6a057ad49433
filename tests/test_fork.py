"""fork(): a child of a process that had an OpenGL context gets a clear
RenderError at once (Mesa's threads do not survive fork, and the first
read-back would hang for ever); a child of a process that never had one
renders. Each case runs in a fresh interpreter under a timeout, so a
regression fails the test instead of hanging the suite."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

TIMEOUT = 120  # seconds for the whole interpreter; a hang fails, never blocks

SCRIPT = textwrap.dedent(
    """
    import multiprocessing, os, sys
    from glsl_fixedfunc.errors import RenderError
    from glsl_fixedfunc.render.renderer import Renderer
    from glsl_fixedfunc.tools.soak import mixed_scenes

    backend, case = sys.argv[1], sys.argv[2]
    scene = mixed_scenes()[0]
    parent = None
    if case != "fresh":
        parent = Renderer(backend)
        want = int(parent.render(scene).color.sum())
        if case == "pool":
            parent.close()  # even a closed one

    def child():
        try:
            if case == "parents":
                return "rendered %d" % parent.render(scene).color.sum()
            with Renderer(backend) as r:
                return "rendered %d" % r.render(scene).color.sum()
        except RenderError as e:
            return "RenderError: %s" % e

    if case == "pool":
        with multiprocessing.get_context("fork").Pool(1) as pool:
            print(pool.apply_async(child).get(timeout=60))
    else:
        read, write = os.pipe()
        pid = os.fork()
        if pid == 0:
            os.close(read)
            os.write(write, child().encode())
            os._exit(0)
        os.close(write)
        with os.fdopen(read) as f:
            print(f.read())
        os.waitpid(pid, 0)
    # the parent is unharmed
    with Renderer(backend) as r:
        print("parent %d" % r.render(scene).color.sum())
    """
)


def _run(backend: str, case: str) -> list[str]:
    proc = subprocess.run(
        [sys.executable, "-c", SCRIPT, backend, case],
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.strip().splitlines()


@pytest.mark.parametrize(
    "backend,case",
    [("egl", "parents"), ("osmesa", "new"), ("egl", "pool")],
)
def test_a_forked_child_gets_a_clear_error(backend, case):
    child, parent = _run(backend, case)
    assert child.startswith("RenderError: ")
    assert "spawn or forkserver start method" in child
    if case == "parents":
        assert "a Renderer made before fork() cannot be used in the child process" in child
    else:
        assert "forked from one that had created an OpenGL context" in child
    assert parent.startswith("parent ") and int(parent.split()[1]) > 0


def test_a_child_forked_before_any_context_renders():
    child, parent = _run("egl", "fresh")
    assert child.startswith("rendered ")
    assert child.split()[1] == parent.split()[1]  # the same image as the parent's
