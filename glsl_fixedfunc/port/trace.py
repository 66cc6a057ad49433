"""Reading an apitrace trace: the calls as ``apitrace pickle`` writes them, streamed.

apitrace's own tool does the parsing (``apitrace pickle TRACE`` writes one
pickle, protocol 2, per call: ``(number, name, [(arg, value), ...], ret,
flags)``). Those pickles come from a user's file, so they are read with a
restricted unpickler: the only class it lets through is apitrace's
``unpickle.Pointer``, mapped to :class:`Pointer`; every other global is refused.
Values arrive exact: floats as the float32/float64 the program passed, enums and
bitmasks as raw ints, blobs (``pixels``, array data) as bytes, arrays as
tuples, structs as dicts.

The stream is read call by call from the subprocess's stdout, so memory stays
bounded whatever the trace's size, and the process is killed as soon as the
caller stops (``until``, or a generator closed early): nothing after the chosen
frame is read.
"""

from __future__ import annotations

import io
import os
import pickle
import re
import shutil
import signal
import subprocess
import tempfile
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import FixedFuncError, shorten

APITRACE_MISSING = (
    "apitrace is not installed: install the Debian packages apitrace and apitrace-tracers"
)
"""What every entry point says when the ``apitrace`` command is not on PATH."""

CALL_FLAG_FAKE = 1 << 0
"""apitrace's flag for calls it inserted itself (the glViewport after a MakeCurrent)."""
CALL_FLAG_END_FRAME = 1 << 5
"""apitrace's flag for the calls that end a frame (eglSwapBuffers, glXSwapBuffers)."""

SWAP_CALLS = frozenset({"eglSwapBuffers", "glXSwapBuffers", "eglSwapBuffersWithDamageEXT",
                        "eglSwapBuffersWithDamageKHR", "wglSwapBuffers"})  # fmt: skip
"""The calls a frame ends at (also recognised by apitrace's end-of-frame flag)."""

EGL_WIDTH = 0x3057
EGL_HEIGHT = 0x3056
EGL_NONE = 0x3038

_TRUNCATED = "unexpected end of file"
_STDERR_SHOWN = 300


class PortInputError(FixedFuncError, ValueError):
    """A trace the port cannot read: not a trace, truncated, a frame out of range,
    apitrace missing. The message names the file and what was expected (exit 2)."""


@dataclass(frozen=True, slots=True)
class Pointer:
    """An opaque pointer of the traced program (a handle, or an address apitrace
    did not follow). apitrace writes NULL as a plain ``0``, not as a Pointer."""

    address: int

    def __bool__(self) -> bool:
        return self.address != 0

    def __repr__(self) -> str:
        return "NULL" if self.address == 0 else f"Pointer({self.address:#x})"


@dataclass(frozen=True, slots=True)
class Call:
    """One traced call: its number in the trace, the function's name, its arguments
    in order as ``(name, value)`` pairs, its return value (None for void) and
    apitrace's call flags (:data:`CALL_FLAG_FAKE`, :data:`CALL_FLAG_END_FRAME`, ...)."""

    number: int
    name: str
    args: tuple[tuple[str, Any], ...]
    ret: Any = None
    flags: int = 0

    def arg(self, name: str, default: Any = ...) -> Any:
        """The value of argument ``name``; ``default`` when given and there is none,
        else KeyError naming the call."""
        for key, value in self.args:
            if key == name:
                return value
        if default is not ...:
            return default
        raise KeyError(f"call {self.number} {self.name} has no argument {name!r}")

    def __getitem__(self, name: str) -> Any:
        return self.arg(name)

    @property
    def values(self) -> tuple[Any, ...]:
        """The argument values in order, without their names."""
        return tuple(value for _, value in self.args)

    @property
    def fake(self) -> bool:
        """True for a call apitrace inserted (not made by the program)."""
        return bool(self.flags & CALL_FLAG_FAKE)

    @property
    def ends_frame(self) -> bool:
        """True for a swap: the call a frame ends at."""
        return bool(self.flags & CALL_FLAG_END_FRAME) or self.name in SWAP_CALLS


class _TraceUnpickler(pickle.Unpickler):
    """Only apitrace's plain types: atoms, lists, tuples, dicts, bytes and
    ``unpickle.Pointer``; any other global is refused before it is looked up."""

    def find_class(self, module: str, name: str) -> Any:
        if (module, name) == ("unpickle", "Pointer"):
            return Pointer
        raise pickle.UnpicklingError(f"refused global {module}.{name}")


def _freeze(value: Any) -> Any:
    """Lists (apitrace's arrays) become tuples, recursively; dicts keep their keys."""
    if isinstance(value, list | tuple):
        return tuple(_freeze(v) for v in value)
    if isinstance(value, dict):
        return {k: _freeze(v) for k, v in value.items()}
    return value


def apitrace_command() -> str:
    """The path of the ``apitrace`` command; PortInputError naming the packages when missing."""
    found = shutil.which("apitrace")
    if found is None:
        raise PortInputError(APITRACE_MISSING)
    return found


def check_trace_file(path: str | os.PathLike[str]) -> Path:
    """``path`` as a Path once it is a readable regular file; PortInputError otherwise."""
    p = Path(path)
    if not p.exists():
        raise PortInputError(f"{p}: expected an apitrace trace, but there is no such file")
    if not p.is_file():
        raise PortInputError(f"{p}: expected an apitrace trace file, got a directory or device")
    try:
        with p.open("rb") as f:
            f.read(1)
    except OSError as e:
        raise PortInputError(f"{p}: expected a readable apitrace trace ({e.strerror})") from None
    return p


def read_calls(path: str | os.PathLike[str], *, until: int | None = None) -> Iterator[Call]:
    """The calls of the trace at ``path`` in order, streamed from ``apitrace pickle``.

    With ``until``, the last call yielded is the one numbered ``until`` (or the
    last before it): the process is killed there and the rest of the trace is
    never read. Closing the iterator early does the same. Raises PortInputError
    when apitrace is missing, the file is not a trace (no calls at all) or the
    trace is truncated (apitrace hit the end of the file inside a call; raised
    after the last complete call was yielded).
    """
    for number, name, args, ret, flags in _pickled(path, until):
        try:
            pairs = tuple(
                (key, value if type(value) not in _CONTAINERS else _freeze(value))
                for key, value in args
            )
            if type(ret) in _CONTAINERS:
                ret = _freeze(ret)
        except (TypeError, ValueError, RecursionError):
            raise PortInputError(
                f"{path}: expected call {number} {name}'s arguments as (name, value) pairs "
                "of apitrace's plain values"
            ) from None
        yield Call(number, name, pairs, ret, flags)


_CONTAINERS = (list, tuple, dict)


def _pickled(path: str | os.PathLike[str], until: int | None) -> Iterator[tuple]:
    """The raw call tuples ``(number, name, args, ret, flags)``, checked for shape."""
    p = check_trace_file(path)
    apitrace = apitrace_command()
    with tempfile.TemporaryFile() as err:
        proc = subprocess.Popen(
            [apitrace, "pickle", os.fspath(p)],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=err,  # a file, not a pipe: nothing to drain, no deadlock
        )
        assert proc.stdout is not None
        stream = io.BufferedReader(proc.stdout, buffer_size=1 << 16)
        load = _TraceUnpickler(stream, encoding="utf-8", errors="surrogateescape").load
        count = 0
        last = -1
        stopped = False
        try:
            while True:
                try:
                    obj = load()
                except EOFError:
                    break
                except (pickle.UnpicklingError, ValueError, TypeError, AttributeError,
                        IndexError, KeyError, MemoryError) as e:  # fmt: skip
                    raise PortInputError(
                        f"{p}: expected apitrace's pickled calls after call {last}, got "
                        f"something else ({shorten(str(e), _STDERR_SHOWN)})"
                    ) from None
                if (
                    type(obj) is not tuple
                    or len(obj) != 5
                    or type(obj[0]) is not int
                    or type(obj[1]) is not str
                    or type(obj[2]) is not list
                    or type(obj[4]) is not int
                ):
                    raise PortInputError(
                        f"{p}: expected apitrace's calls (number, name, arguments, return "
                        f"value, flags) after call {last}, got {shorten(repr(obj), 80)}"
                    )
                if until is not None and obj[0] > until:
                    stopped = True
                    break
                count += 1
                last = obj[0]
                yield obj
                if until is not None and last >= until:
                    stopped = True
                    break
        finally:
            if proc.poll() is None:
                proc.kill()
            proc.wait()
            stream.close()
        if stopped:
            return
        err.seek(0)
        message = err.read(64 << 10).decode("utf-8", "replace").strip()
    if _TRUNCATED in message:
        where = f"after call {last}" if count else "before its first call"
        raise PortInputError(
            f"{p}: expected a complete apitrace trace, but it is truncated: apitrace "
            f"reached the end of the file {where} ({count} calls read)"
        )
    if proc.returncode != 0 or count == 0:
        detail = _apitrace_said(message, proc.returncode)
        raise PortInputError(
            f"{p}: expected an apitrace trace (as `apitrace trace` writes), but apitrace "
            f"read no calls from it{detail}"
        )


def _apitrace_said(stderr: str, returncode: int) -> str:
    """`` (apitrace: error: ...)`` from apitrace's own error lines, or the signal it
    died of (its decoders assert on some garbage); empty when it said nothing."""
    said = [m[1] for m in re.finditer(r"^((?:error|warning): .*)$", stderr, re.M)]
    parts = [shorten(said[0], _STDERR_SHOWN)] if said else []
    if returncode < 0:
        try:
            parts.append(f"stopped by {signal.Signals(-returncode).name}")
        except ValueError:
            parts.append(f"stopped by signal {-returncode}")
    elif returncode > 0:
        parts.append(f"exit status {returncode}")
    return f" (apitrace: {'; '.join(parts)})" if parts else ""


def frame_ends(path: str | os.PathLike[str], *, calls: Iterable[Call] | None = None) -> list[int]:
    """The call numbers of the swaps (eglSwapBuffers, glXSwapBuffers) of the trace:
    frame N ends at ``frame_ends(path)[N]``. Reads the whole trace (or ``calls``)."""
    if calls is not None:
        return [c.number for c in calls if c.ends_frame]
    swaps = SWAP_CALLS
    return [
        number
        for number, name, _, _, flags in _pickled(path, None)
        if flags & CALL_FLAG_END_FRAME or name in swaps
    ]


def frame_call(path: str | os.PathLike[str], frame: int | None,
               ends: list[int] | None = None) -> int:  # fmt: skip
    """The call number of the swap that ends frame ``frame`` (0-based; None: the last
    frame); PortInputError naming the range when it is out of range."""
    if ends is None:
        ends = frame_ends(path)
    if not ends:
        raise PortInputError(
            f"{path}: expected a trace with at least one frame (a frame ends at each "
            "eglSwapBuffers / glXSwapBuffers), but it has no swap"
        )
    if frame is None:
        return ends[-1]
    if not 0 <= frame < len(ends):
        count = len(ends)
        raise PortInputError(
            f"{path}: --frame {frame}: expected a frame number from 0 to {count - 1} "
            f"(the trace has {count} frame{'s' if count != 1 else ''}), got {frame}"
        )
    return ends[frame]


def surface_size(
    calls: Iterable[Call], *, path: str | os.PathLike[str] | None = None
) -> tuple[int, int]:
    """The (width, height) the traced frames were drawn at: the attributes of the
    first eglCreatePbufferSurface, otherwise the first glViewport (apitrace inserts
    one with the drawable's size after each MakeCurrent)."""
    for call in calls:
        if call.name == "eglCreatePbufferSurface":
            attribs = call.arg("attrib_list", ()) or ()
            found = _egl_attribs(attribs)
            if EGL_WIDTH in found and EGL_HEIGHT in found:
                return int(found[EGL_WIDTH]), int(found[EGL_HEIGHT])
        elif call.name == "glViewport":
            return int(call.arg("width")), int(call.arg("height"))
    where = f"{path}: " if path is not None else ""
    raise PortInputError(
        f"{where}expected an eglCreatePbufferSurface with EGL_WIDTH and EGL_HEIGHT or a "
        "glViewport giving the surface size, found neither"
    )


def _egl_attribs(attribs: Any) -> dict[int, Any]:
    found: dict[int, Any] = {}
    if not isinstance(attribs, tuple):
        return found
    for i in range(0, len(attribs) - 1, 2):
        key = attribs[i]
        if key == EGL_NONE:
            break
        found[key] = attribs[i + 1]
    return found
