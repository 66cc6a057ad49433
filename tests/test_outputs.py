"""Output files: several outputs of one run are renamed into place only when all
were written; only regular files are replaced; long names, unwritable folders,
the same path twice and SIGTERM/SIGHUP leave every existing file as it was and
no temporary file behind."""

from __future__ import annotations

import errno
import os
import signal
import stat
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from glsl_fixedfunc.cli import main
from glsl_fixedfunc.errors import OutputError
from glsl_fixedfunc.output import files as output_files

ROOT = Path(__file__).resolve().parent.parent
DEMO = str(ROOT / "scenes" / "gold_sphere.toml")
SMALL = ["--size", "24x16"]
ERR = "glsl-fixedfunc: error: "


def _keep(folder: Path) -> dict[str, bytes]:
    files = {"keep.png": b"the old picture", "keep.npy": b"the old depth"}
    for name, data in files.items():
        (folder / name).write_bytes(data)
    return files


def _unchanged(folder: Path, files: dict[str, bytes]) -> None:
    for name, data in files.items():
        assert (folder / name).read_bytes() == data
    assert sorted(p.name for p in folder.iterdir()) == sorted(files)  # no temporaries


def _render(folder: Path, *extra: str) -> list[str]:
    return ["render", DEMO, *SMALL, "-o", str(folder / "keep.png"), *extra]


def test_a_failed_second_write_leaves_the_first_output_as_it_was(tmp_path, monkeypatch, capsys):
    files = _keep(tmp_path)

    def full_disk(f, array):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(np, "save", full_disk)
    assert main(_render(tmp_path, "--depth", str(tmp_path / "keep.npy"))) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"{ERR}{tmp_path / 'keep.npy'}: cannot write: No space left on device"
    _unchanged(tmp_path, files)


def test_a_failed_rename_puts_back_the_outputs_already_renamed(tmp_path, monkeypatch, capsys):
    files = _keep(tmp_path)
    real = os.replace
    calls = []

    def second_fails(src, dst):
        calls.append(dst)
        if len(calls) == 2:
            raise OSError(errno.EIO, os.strerror(errno.EIO))
        return real(src, dst)

    monkeypatch.setattr(output_files.os, "replace", second_fails)
    assert main(_render(tmp_path, "--depth", str(tmp_path / "keep.npy"))) == 2
    assert capsys.readouterr().err.strip().endswith("keep.npy: cannot write: Input/output error")
    _unchanged(tmp_path, files)


def test_a_name_too_long_fails_before_rendering(tmp_path, capsys):
    files = _keep(tmp_path)
    long = tmp_path / ("d" * 256 + ".npy")
    assert main(_render(tmp_path, "--depth", str(long))) == 2
    assert capsys.readouterr().err.strip() == (
        f"{ERR}{long}: the file name is 260 bytes long; the file system allows at most 255"
    )
    _unchanged(tmp_path, files)


@pytest.mark.parametrize("length", [242, 250, 255])
def test_names_up_to_255_bytes_are_written(tmp_path, length):
    name = "x" * (length - 4) + ".png"
    assert main(["render", DEMO, *SMALL, "-o", str(tmp_path / name)]) == 0
    assert [p.name for p in tmp_path.iterdir()] == [name]
    assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_same_path_twice_is_an_error(tmp_path, capsys):
    files = _keep(tmp_path)
    assert main(_render(tmp_path, "--depth", str(tmp_path / "keep.png"))) == 2
    assert capsys.readouterr().err.strip() == (
        f"{ERR}{tmp_path / 'keep.png'}: the output --depth is the same file as the output -o "
        f"{tmp_path / 'keep.png'}: give each output its own path"
    )
    _unchanged(tmp_path, files)


def test_a_folder_where_no_temporary_file_can_be_made(tmp_path, capsys):
    if not os.path.exists("/proc/version"):
        pytest.skip("needs Linux's /proc")
    files = _keep(tmp_path)
    assert main(_render(tmp_path, "--float", "/proc/version")) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"{ERR}/proc/version: ")
    assert "\n" not in err
    _unchanged(tmp_path, files)


def test_a_fifo_is_refused(tmp_path, capsys):
    fifo = tmp_path / "pipe.png"
    os.mkfifo(fifo)
    assert main(["render", DEMO, *SMALL, "-o", str(fifo)]) == 2
    assert capsys.readouterr().err.strip() == (
        f"{ERR}{fifo}: not a regular file (a FIFO): only regular files are replaced"
    )
    assert fifo.is_fifo()


def test_a_device_node_is_refused(tmp_path, capsys):
    # a node of its own (the null device's numbers): never the system's /dev/null
    node = tmp_path / "null.png"
    try:
        os.mknod(node, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    except PermissionError:
        pytest.skip("making a device node needs root")
    assert main(["render", DEMO, *SMALL, "-o", str(node)]) == 2
    assert capsys.readouterr().err.strip() == (
        f"{ERR}{node}: not a regular file (a character device): only regular files are replaced"
    )
    assert node.is_char_device()


def test_a_symlink_is_followed(tmp_path):
    target = tmp_path / "real.png"
    target.write_bytes(b"old")
    link = tmp_path / "link.png"
    link.symlink_to(target)
    assert main(["render", DEMO, *SMALL, "-o", str(link)]) == 0
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert target.read_bytes()[:4] == b"\x89PNG"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.png", "real.png"]


def test_write_all_from_the_api(tmp_path):
    a, b = tmp_path / "a.txt", tmp_path / "b.txt"
    a.write_text("old a")

    def boom(f):
        raise OutputError("b.txt: stop")

    with pytest.raises(OutputError):
        output_files.write_all([(a, lambda f: f.write(b"new a")), (b, boom)])
    assert a.read_text() == "old a" and not b.exists()
    output_files.write_all([(a, lambda f: f.write(b"new a")), (b, lambda f: f.write(b"new b"))])
    assert (a.read_text(), b.read_text()) == ("new a", "new b")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "b.txt"]


SIGNAL_SCRIPT = textwrap.dedent(
    """
    import os, signal, sys, time
    import numpy as np
    from glsl_fixedfunc.cli import main

    sig = getattr(signal, sys.argv[1])
    real_save = np.save

    def slow_save(f, array):  # the signal arrives in the middle of a write
        f.write(b"partial")
        os.kill(os.getpid(), sig)
        time.sleep(30)

    np.save = slow_save
    sys.exit(main(sys.argv[2:]))
    """
)


@pytest.mark.parametrize("name", ["SIGTERM", "SIGHUP"])
def test_sigterm_and_sighup_remove_the_temporary_files(tmp_path, name):
    files = _keep(tmp_path)
    proc = subprocess.run(
        [sys.executable, "-c", SIGNAL_SCRIPT, name, *_render(tmp_path, "--depth")]
        + [str(tmp_path / "keep.npy")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 128 + getattr(signal, name), proc.stderr
    assert proc.stderr.strip() == f"glsl-fixedfunc: {name}: stopped"
    _unchanged(tmp_path, files)
