"""Resuming a batch from its previous manifest (``--skip-existing`` with
``--manifest FILE``): a scene is skipped without parsing it where the manifest
of the run before says it was rendered (or found up to date) and every file it
recorded is as it was then.

The rule, per scene file: the previous manifest has a line for the same scene
path with status "rendered" or "skipped", the same outputs, the stamps
(:mod:`~glsl_fixedfunc.batch.stamps`: size and mtime_ns) of its inputs (the
scene file, its mesh files, its texture images and the files trimesh resolved
for an ``image = "mesh"`` texture) and of its outputs; each input and each output
still has its recorded size and mtime_ns, and the outputs are newer than the
inputs (as make decides, as the check without a manifest does). A changed
scene file, mesh or texture, a changed or missing output, or a line that is
not there sends the scene down the usual path: parsed, compared by
modification time, rendered where needed. A manifest that is missing, or one
that does not read as this project's manifest (any line that is not a JSON
object with the keys it writes), is not used at all.

Measured on generated scene files whose outputs all exist (2,000 and 20,000,
one mesh-less object each): see docs/BATCHES.md.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable, Mapping

from .jobs import BatchOptions, Job, Outcome, output_paths
from .stamps import Stamp, stamp

Record = Mapping[str, object]

FRESH_S = 1.0
"""A stamp taken this recently is used again rather than taken anew."""


class Previous(dict[str, Record]):
    """The previous manifest's lines by scene path; ``seen`` holds the scene
    files' stamps :func:`known_inputs` has just taken, each used once by
    :func:`still_current` in the same run instead of a second stat."""

    def __init__(self) -> None:
        super().__init__()
        self.seen: dict[str, tuple[Stamp, float]] = {}


def read_previous(path: str | os.PathLike[str] | None) -> Previous | None:
    """The previous manifest's lines by scene path, or None where there is no
    manifest or it is not one (then nothing is skipped from it)."""
    if path is None:
        return None
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    found = Previous()
    for line in text.splitlines():
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
        except ValueError:
            return None
        if not isinstance(rec, dict) or not isinstance(rec.get("scene"), str):
            return None
        if not isinstance(rec.get("outputs"), list) or "status" not in rec:
            return None
        found[rec["scene"]] = rec
    return found


def _stamps(value: object) -> list[Stamp] | None:
    if not isinstance(value, list):
        return None
    out: list[Stamp] = []
    for item in value:
        if type(item) is not list or len(item) != 3:
            return None
        path, size, mtime = item
        if type(path) is not str or type(size) is not int or type(mtime) is not int:
            return None
        out.append((path, size, mtime))
    return out


def still_current(
    job: Job, options: BatchOptions, previous: Mapping[str, Record]
) -> Outcome | None:
    """The "skipped" outcome of ``job`` where its line in the previous manifest
    shows nothing changed since; None where the usual check must decide."""
    rec = previous.get(job.scene) if isinstance(job.scene, str) else None
    seen: dict[str, tuple[Stamp, float]] = getattr(previous, "seen", {})
    if rec is None or rec.get("status") not in ("rendered", "skipped"):
        return None
    if not isinstance(job.scene, str) or options.out_dir is None or job.refusal:
        return None
    inputs, outputs = _stamps(rec.get("inputs")), _stamps(rec.get("output_stamps"))
    if not inputs or not outputs:
        return None
    expected = list(output_paths(job, options).values())
    if [p for p, _, _ in outputs] != expected or rec.get("outputs") != expected:
        return None
    newest = -1
    for recorded in inputs:
        taken = seen.pop(recorded[0], None)
        fresh = taken is not None and time.monotonic() - taken[1] < FRESH_S
        now = taken[0] if fresh else stamp(recorded[0])  # type: ignore[index]
        if now != recorded or now[1] < 0:
            return None
        newest = max(newest, now[2])
    oldest = None
    for recorded in outputs:
        now = stamp(recorded[0])
        if now != recorded or now[1] < 0:
            return None
        oldest = now[2] if oldest is None else min(oldest, now[2])
    if oldest is None or oldest <= newest:
        return None
    return Outcome(
        job.index,
        "skipped",
        outputs=tuple(expected),
        worker="main",
        stamps=(tuple(inputs), tuple(outputs)),
    )


def known_inputs(previous: Previous) -> Callable[[str], list[str] | None]:
    """For the check that no output is an input: the files (after the scene file)
    a scene file was made of, where its manifest line recorded them and the scene
    file still has its recorded stamp (the same file, naming the same meshes and
    textures); None where it must be loaded to know."""

    def files(path: str) -> list[str] | None:
        rec = previous.get(path)
        inputs = _stamps(rec.get("inputs")) if rec is not None else None
        if not inputs or inputs[0][0] != path:
            return None
        now = stamp(path)
        if now != inputs[0]:
            return None
        previous.seen[path] = (now, time.monotonic())  # for still_current, moments later
        return [p for p, _, _ in inputs[1:]]

    return files
