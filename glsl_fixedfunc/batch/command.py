"""``glsl-fixedfunc render SCENE [SCENE ...] --out-dir DIR``: the batch command.

Every scene is rendered (a folder argument stands for its ``*.toml`` and
``*.json`` files); a scene that fails prints its one-line error and the others
go on; at the end a summary line (``38 rendered, 2 failed``) and exit status 2
where any failed, 0 otherwise. No OpenGL context at all: exit 3 at once.
"""

from __future__ import annotations

import argparse
import sys
from contextlib import ExitStack

from ..errors import UsageError
from ..output.collisions import Output, check_scene_files
from .jobs import BatchOptions, expand_scene_args, make_jobs, output_paths
from .run import run_batch
from .signals import StopRequest

EXIT_OK = 0
EXIT_FAILED = 2


def options_from(args: argparse.Namespace) -> BatchOptions:
    if args.depth not in (None, True, "npy", "png"):
        raise UsageError(
            "--depth takes no file name with --out-dir: the outputs are named "
            "DIR/<stem>.depth.npy, or with --depth png DIR/<stem>.depth.png"
        )
    if args.float_out not in (None, True):
        raise UsageError(
            "--float takes no file name with --out-dir: the outputs are named DIR/<stem>.float.npy"
        )
    if args.instance not in (None, True):
        raise UsageError(
            "--instance takes no file name with --out-dir: the outputs are named "
            "DIR/<stem>.instance.png"
        )
    if args.normals not in (None, True, "npy", "png"):
        raise UsageError(
            "--normals takes no file name with --out-dir: the outputs are named "
            "DIR/<stem>.normal.npy, or with --normals png DIR/<stem>.normal.png"
        )
    if args.depth == "png" and args.depth_kind == "window":
        raise UsageError(
            "--depth-kind window: a 16-bit depth PNG (--depth png) holds eye or distance "
            "in millimetres; write window depth to .npy"
        )
    return BatchOptions(
        out_dir=args.out_dir,
        size=args.size,
        shading=args.shading,
        error_budget=args.error_budget,
        depth="png" if args.depth == "png" else bool(args.depth),
        depth_kind=args.depth_kind,
        depth_scale=args.depth_scale,
        float_color=bool(args.float_out),
        instance=bool(args.instance),
        normals="png" if args.normals == "png" else bool(args.normals),
        skip_existing=args.skip_existing,
        show_lights=args.show_lights,
        backend=args.backend,
    )


def render_batch(args: argparse.Namespace) -> int:
    if args.out_dir is None:
        raise UsageError(f"{len(args.scene)} scenes need --out-dir DIR (-o takes one scene)")
    if args.output is not None:
        raise UsageError("-o and --out-dir do not go together: -o is for one scene")
    if args.device is not None and args.devices is not None:
        raise UsageError("--device and --devices do not go together")
    if args.orbit is not None:
        raise UsageError("--orbit renders one scene: give it -o, not --out-dir")
    if args.scheduler is not None and args.jobs != 1:
        raise UsageError("--jobs and --scheduler do not go together: Dask's workers render")
    timeout = getattr(args, "scheduler_timeout", None)
    if timeout is not None and args.scheduler is None:
        raise UsageError("--scheduler-timeout applies to --scheduler")
    if args.shading and "," in args.shading:
        raise UsageError(
            "--shading with several modes draws one scene side by side: give it -o, not --out-dir"
        )
    options = options_from(args)
    scenes = expand_scene_args(args.scene)
    outputs = (output_paths(job, options) for job in make_jobs(scenes))
    extra = [Output(args.manifest, "--manifest")] if args.manifest is not None else []
    previous = None
    if args.skip_existing and args.manifest is not None:  # resume from the run before
        from .resume import known_inputs, read_previous

        previous = read_previous(args.manifest)
    known = known_inputs(previous) if previous else None
    check_scene_files(zip(scenes, outputs), extra, known)  # before anything is written
    devices = args.devices or ((args.device,) if args.device is not None else None)
    stop = StopRequest()  # Ctrl-C, SIGTERM, SIGHUP: the scenes in progress finish first
    with stop, ExitStack() as stack:
        client = None
        if args.scheduler is not None:  # before the manifest: a failure here writes nothing
            client = stack.enter_context(_client(args.scheduler, timeout))
        manifest = None
        if args.manifest is not None:
            from .manifest import ManifestWriter

            manifest = stack.enter_context(ManifestWriter(args.manifest))
        from .progress import Progress

        bar = Progress(len(scenes), enabled=False if args.quiet else None)
        stack.callback(bar.close)
        counts = {"rendered": 0, "skipped": 0, "failed": 0}
        for job, outcome in run_batch(
            scenes,
            options,
            jobs=args.jobs,
            client=client,
            devices=devices,
            progress=bar,
            scheduler_timeout=timeout,
            notice=lambda text: bar.line(f"glsl-fixedfunc: --jobs {args.jobs}: {text}"),
            stop=stop.requested,
            previous=previous,
        ):
            counts[outcome.status] += 1
            if manifest is not None:
                manifest.write(job, outcome)
            if outcome.failed:
                bar.line(f"glsl-fixedfunc: error: {outcome.error}")
    stop.deliver()  # a signal that stopped the batch takes its course, the manifest written
    summary = f"{counts['rendered']} rendered, {counts['failed']} failed"
    if counts["skipped"]:
        summary += f", {counts['skipped']} skipped"
    if counts["failed"] or not args.quiet:
        print(summary, file=sys.stderr)
    return EXIT_FAILED if counts["failed"] else EXIT_OK


def _client(address: str, timeout: float | None):  # noqa: ANN202 - a distributed.Client
    """A client of the scheduler at ``address`` (connected within ``timeout`` s)."""
    try:
        from .cluster import DEFAULT_TIMEOUT_S, connect
    except ModuleNotFoundError as e:
        if e.name not in ("distributed", "dask"):
            raise
        raise UsageError(
            "--scheduler needs Dask: pip install 'glsl-fixedfunc[dask]' (dask and distributed)"
        ) from None
    return connect(address, DEFAULT_TIMEOUT_S if timeout is None else timeout, name="--scheduler")
