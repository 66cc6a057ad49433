"""Batches on a Dask ``distributed`` cluster (``--scheduler ADDRESS``, ``client=``).

Needs the ``dask`` extra (``pip install 'glsl-fixedfunc[dask]'``: dask and
distributed); imported only when a client is given.

Each worker keeps one Renderer for its lifetime through a worker plugin,
:class:`RendererPlugin`: the plugin owns a thread that makes the Renderer
when the worker starts, runs every scene that worker is given (an OpenGL
context is current in one thread, so tasks hand their scene to it whatever
thread Dask runs them in) and closes it when the worker stops. A worker that
Dask restarts gets the plugin again.

Scenes travel as :class:`~glsl_fixedfunc.model.scene.Scene` objects, pickled:
scene files are read here, in the client, so a file that does not load fails
here and is reported as that scene's failure. A scene's mesh and texture
files are read by the worker, at the absolute path the client resolved: they
must be visible there at the same path (a shared file system, or the same
machine). With an output folder, the workers write the outputs there (it too
must be shared); without one, the images come back as arrays.

Dask retries a task whose worker died (up to ``distributed.scheduler.allowed-failures``
times): a scene is lost only when it keeps killing workers, and it is then
reported as failed. Results are yielded in the order of the scenes, with at
most ``WINDOW_PER_WORKER`` scenes per worker submitted ahead of the oldest one
not yet yielded.

Nothing waits without a bound (``scheduler_timeout``, ``--scheduler-timeout``,
:data:`DEFAULT_TIMEOUT_S` seconds by default): :func:`connect` checks the
address, that something answers there within the time and that it speaks
Dask's protocol (a web server, Dask's dashboard among them, is named as such),
and :func:`run_on_dask` waits that long for a first worker, and gives up
when the cluster has had no worker for that long in the middle of a batch.
"""

from __future__ import annotations

import os
import queue
import socket
import threading
import time
from collections import deque
from collections.abc import Callable, Iterator
from concurrent.futures import Future
from typing import TYPE_CHECKING, Any

from distributed import Client, WorkerPlugin, get_worker

from ..errors import FixedFuncError
from .jobs import BatchOptions, Job, Outcome, failed_outcome, prepare, run_job

if TYPE_CHECKING:
    from ..render.renderer import Renderer

PLUGIN_NAME = "glsl-fixedfunc-renderer"
WINDOW_PER_WORKER = 4
DEFAULT_TIMEOUT_S = 10.0
"""How long connecting to a scheduler, or waiting for a worker, may take."""
DEFAULT_PORT = 8786
"""The port a Dask scheduler listens on unless told otherwise (8787 is its dashboard)."""
PROTOCOLS = ("tcp", "tls")
"""The address schemes :func:`connect` takes."""
POLL_S = 1.0
"""How often a batch waiting on a scene checks that the cluster still has workers."""
_GREETING_SHARE = 0.75
"""Of the time to connect, the share given to the scheduler's first message; the rest
goes to asking, when nothing came, whether the other end is a web server."""
_HTTP_PROBE = b"HEAD / HTTP/1.0\r\n\r\n"
_LARGEST_GREETING = 1 << 20
"""A scheduler's first message (its handshake) is well under this many bytes."""


class SchedulerError(FixedFuncError):
    """A Dask scheduler that cannot be used: an address that does not parse, a peer
    that does not answer as a scheduler in time, a cluster without workers."""


def _address_error(name: str, address: str, problem: str) -> SchedulerError:
    return SchedulerError(
        f"{name} {address!r}: {problem}: expected tcp://HOST:PORT, a Dask scheduler's "
        f"address (its port is {DEFAULT_PORT} by default)"
    )


def parse_address(address: str, name: str = "scheduler") -> tuple[str, str, int]:
    """``(scheme, host, port)`` of a scheduler address: ``tcp://HOST:PORT``,
    ``tls://HOST:PORT`` or ``HOST:PORT`` (tcp), an IPv6 host in brackets
    (``tcp://[::1]:8786``). Anything else is a :class:`SchedulerError` saying what
    is wrong; ``name`` is how the messages call the address (``--scheduler``)."""
    if not isinstance(address, str):
        raise SchedulerError(f"{name}: expected an address string, got {type(address).__name__}")
    text = address.strip()
    if not text:
        raise _address_error(name, address, "an empty address")
    scheme, sep, rest = text.partition("://")
    if not sep:
        scheme, rest = "tcp", text
    scheme = scheme.lower()
    if scheme in ("http", "https"):
        raise _address_error(
            name, address, f"{scheme}:// is a web address (a dashboard's), not a scheduler's"
        )
    if scheme not in PROTOCOLS:
        known = ", ".join(f"{p}://" for p in PROTOCOLS)
        raise _address_error(name, address, f"the protocol {scheme}:// is not one of {known}")
    if "/" in rest:
        raise _address_error(name, address, "a path after the port")
    if rest.startswith("["):
        close = rest.find("]")
        if close < 0:
            raise _address_error(name, address, "an IPv6 address without its closing ']'")
        host, after = rest[1:close], rest[close + 1 :]
        if not after.startswith(":"):
            raise _address_error(name, address, "no port")
        port_text = after[1:]
    else:
        host, sep, port_text = rest.rpartition(":")
        if not sep:
            raise _address_error(name, address, "no port")
        if ":" in host:
            raise _address_error(name, address, "an IPv6 address goes in brackets ([::1]:8786)")
    if not host or any(c.isspace() for c in host):
        raise _address_error(name, address, "no host name")
    port = int(port_text) if port_text.isdigit() else 0
    if not 1 <= port <= 65535:
        raise _address_error(name, address, f"the port {port_text!r} is not a number in [1, 65535]")
    return scheme, host, port


def connect(address: str, timeout: float = DEFAULT_TIMEOUT_S, *, name: str = "scheduler") -> Client:
    """A ``distributed.Client`` connected to the scheduler at ``address``, in at most
    about ``timeout`` seconds, or a :class:`SchedulerError` naming what is there
    instead: nothing listening, a peer that accepts and never answers, a web server
    (Dask's dashboard too). A tcp:// peer must send Dask's handshake unasked, as a
    scheduler does at once; only where nothing came is it asked, with an HTTP
    request, whether it is a web server."""
    if isinstance(timeout, bool) or not isinstance(timeout, (int, float)) or not timeout > 0:
        raise SchedulerError(f"{name} timeout: expected a number of seconds > 0, got {timeout!r}")
    scheme, host, port = parse_address(address, name)
    shown = f"{name} {address}"
    deadline = time.monotonic() + timeout
    if scheme == "tcp":
        _bounded(lambda: _probe(shown, host, port, deadline, timeout), deadline, shown, timeout)
    target = f"{scheme}://[{host}]:{port}" if ":" in host else f"{scheme}://{host}:{port}"
    left = max(deadline - time.monotonic(), 0.5)
    try:
        return _bounded(lambda: Client(target, timeout=left), deadline + 0.5, shown, timeout)
    except SchedulerError:
        raise
    except MemoryError:  # a peer whose first bytes read as an enormous message length
        raise SchedulerError(f"{shown}: answers, but not as a Dask scheduler does") from None
    except (OSError, TimeoutError) as e:
        raise SchedulerError(f"{shown}: cannot connect: {e}") from None
    except Exception as e:  # whatever the peer's bytes made distributed raise
        raise SchedulerError(f"{shown}: not a Dask scheduler: {type(e).__name__}: {e}") from None


def _bounded(fn: Callable[[], Any], deadline: float, shown: str, timeout: float) -> Any:
    """``fn()`` in a thread of its own, given until ``deadline`` (name lookups and
    distributed's handshake have no time limit of their own)."""
    result: dict[str, Any] = {}

    def run() -> None:
        try:
            result["value"] = fn()
        except BaseException as e:  # handed to the caller
            result["error"] = e

    thread = threading.Thread(target=run, name="glsl-fixedfunc connect", daemon=True)
    thread.start()
    thread.join(max(deadline - time.monotonic(), 0.0) + 0.25)
    if thread.is_alive():
        raise SchedulerError(f"{shown}: no answer in {timeout:g} s (--scheduler-timeout)")
    if "error" in result:
        raise result["error"]
    return result["value"]


def _probe(shown: str, host: str, port: int, deadline: float, timeout: float) -> None:
    """Raise a SchedulerError unless the tcp peer at ``host:port`` greets like a
    Dask scheduler (an 8-byte little-endian length, then that many bytes)."""
    try:
        sock = socket.create_connection(
            (host, port), timeout=max(deadline - time.monotonic(), 0.01)
        )
    except socket.gaierror as e:
        raise SchedulerError(f"{shown}: cannot find the host {host!r}: {e.strerror or e}") from None
    except TimeoutError:
        raise SchedulerError(f"{shown}: no connection in {timeout:g} s") from None
    except OSError as e:
        raise SchedulerError(f"{shown}: cannot connect: {e.strerror or e}") from None
    web = (
        f"{shown} answers HTTP (a web server or Dask's dashboard), not a Dask scheduler: "
        f"give the scheduler's tcp:// address (port {DEFAULT_PORT} by default)"
    )
    with sock:
        left = deadline - time.monotonic()
        greeting = _read(sock, 8, time.monotonic() + left * _GREETING_SHARE)
        if greeting is None:  # nothing came: a scheduler would have spoken first
            try:
                sock.sendall(_HTTP_PROBE)
                answer = _read(sock, 5, deadline)
            except OSError:
                answer = None
            if answer is not None and answer.startswith(b"HTTP/"):
                raise SchedulerError(web)
            raise SchedulerError(
                f"{shown}: accepts connections but sent nothing in {timeout:g} s: not a Dask "
                "scheduler, or one too busy to answer (--scheduler-timeout)"
            )
        if greeting.startswith(b"HTTP/"):
            raise SchedulerError(web)
        if len(greeting) < 8:
            raise SchedulerError(f"{shown}: closed the connection without Dask's handshake")
        size = int.from_bytes(greeting[:8], "little")
        if not 8 <= size <= _LARGEST_GREETING:
            raise SchedulerError(
                f"{shown}: answers, but not as a Dask scheduler does (its first bytes: "
                f"{greeting[:16]!r})"
            )


def _read(sock: socket.socket, count: int, deadline: float) -> bytes | None:
    """Up to ``count`` bytes (fewer where the peer closed), or None where nothing at
    all came before ``deadline``."""
    data = b""
    while len(data) < count:
        left = deadline - time.monotonic()
        if left <= 0:
            break
        sock.settimeout(left)
        try:
            chunk = sock.recv(count - len(data))
        except TimeoutError:
            break
        except OSError:
            return data
        if not chunk:
            return data
        data += chunk
    return data or None


class _RenderThread:
    """A thread that owns one Renderer and runs calls on it, one at a time."""

    def __init__(self, backend: str, device: int | None, threads: int | None) -> None:
        self._calls: queue.Queue[tuple[Callable[..., Any], tuple, Future] | None] = queue.Queue()
        self._ready: Future = Future()
        self.renderer: Renderer | None = None
        self._thread = threading.Thread(
            target=self._main, args=(backend, device, threads), name="glsl-fixedfunc", daemon=True
        )
        self._thread.start()

    def _main(self, backend: str, device: int | None, threads: int | None) -> None:
        if threads is not None:
            os.environ["LP_NUM_THREADS"] = str(threads)
        from ..render.renderer import Renderer

        try:
            renderer = Renderer(backend, device=device)
        except FixedFuncError as e:
            self._ready.set_exception(e)
            return
        self.renderer = renderer
        self._ready.set_result(renderer.info["GL_RENDERER"])
        with renderer:
            while (call := self._calls.get()) is not None:
                fn, args, result = call
                try:
                    result.set_result(fn(renderer, *args))
                except BaseException as e:  # handed to the caller
                    result.set_exception(e)

    def call(self, fn: Callable[..., Any], *args: Any) -> Any:
        """``fn(renderer, *args)`` in the Renderer's thread."""
        self._ready.result()  # raises the Renderer's creation error
        result: Future = Future()
        self._calls.put((fn, args, result))
        return result.result()

    def close(self) -> None:
        self._calls.put(None)
        self._thread.join(timeout=30.0)


class RendererPlugin(WorkerPlugin):
    """One Renderer per Dask worker, made at worker start (or when the plugin is
    registered) and closed at its stop.

    ``threads``: ``LP_NUM_THREADS`` for llvmpipe in the worker (None: as the
    worker's environment has it)."""

    def __init__(
        self, backend: str = "egl", device: int | None = None, threads: int | None = None
    ) -> None:
        self.backend = backend
        self.device = device
        self.threads = threads
        self._thread: _RenderThread | None = None

    def setup(self, worker: Any) -> None:
        self._thread = _RenderThread(self.backend, self.device, self.threads)

    def teardown(self, worker: Any) -> None:
        if self._thread is not None:
            self._thread.close()
            self._thread = None

    def run(self, job: Job, options: BatchOptions, worker: str) -> Outcome:
        assert self._thread is not None, "the plugin was not set up"
        try:
            return self._thread.call(run_job, job, options, worker)
        except FixedFuncError as e:  # no Renderer on this worker
            return failed_outcome(job, e, worker=worker)

    def __getstate__(self) -> dict[str, Any]:
        return {"backend": self.backend, "device": self.device, "threads": self.threads}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(**state)


def plugin_name(backend: str, device: int | None, threads: int | None) -> str:
    """The plugin's name for these settings: registered once per cluster, so a
    worker keeps its Renderer from batch to batch."""
    return f"{PLUGIN_NAME}-{backend}-{device}-{threads}"


def _has_plugin(dask_scheduler: Any, name: str) -> bool:
    return name in dask_scheduler.worker_plugins


def render_task(job: Job, options: BatchOptions, name: str) -> Outcome:
    """The Dask task of one scene: run on the worker's Renderer."""
    worker = get_worker()
    plugin = worker.plugins.get(name)
    if plugin is None:  # pragma: no cover - registered before any task is submitted
        raise RuntimeError(f"the {name} worker plugin is not registered")
    return plugin.run(job, options, worker.address)


def run_on_dask(
    client: Client,
    jobs: Iterator[Job],
    options: BatchOptions,
    *,
    devices: tuple[int, ...] | None = None,
    threads: int | None = None,
    timeout: float = DEFAULT_TIMEOUT_S,
) -> Iterator[Outcome]:
    """The jobs' outcomes in order, rendered by ``client``'s workers. ``timeout``:
    how long to wait for a first worker, and how long the cluster may be without
    any while a scene waits, before a :class:`SchedulerError`."""
    if devices and len(devices) > 1:
        raise FixedFuncError(
            "--devices spreads local workers; on Dask give each worker its device "
            "(one device number for all, or GLCONTEXT_DEVICE_INDEX in each worker's environment)"
        )
    device = devices[0] if devices else None
    workers = _await_workers(client, timeout)
    name = plugin_name(options.backend, device, threads)
    if not client.run_on_scheduler(_has_plugin, name=name):
        client.register_plugin(RendererPlugin(options.backend, device, threads), name=name)
    window = WINDOW_PER_WORKER * workers
    in_flight: deque[tuple[Job, Any]] = deque()
    exhausted = False
    while True:
        while not exhausted and len(in_flight) < window:
            job = next(jobs, None)
            if job is None:
                exhausted = True
                break
            in_flight.append((job, _submit(client, job, options, name)))
        if not in_flight:
            return
        job, future = in_flight.popleft()
        if isinstance(future, Outcome):
            yield future
            continue
        try:
            yield _result(client, future, timeout)
        except SchedulerError:
            raise
        except Exception as e:  # KilledWorker after repeated deaths, a lost scheduler
            yield failed_outcome(job, e, worker="dask")
        finally:
            future.release()


def _worker_count(client: Client) -> int:
    return len(client.scheduler_info().get("workers", {}))


def _await_workers(client: Client, timeout: float) -> int:
    """The number of the cluster's workers, once there is one; a SchedulerError
    where none joins within ``timeout`` seconds."""
    count = _worker_count(client)
    if count:
        return count
    try:
        client.wait_for_workers(1, timeout=timeout)
    except TimeoutError:
        raise SchedulerError(
            f"the Dask scheduler {client.scheduler.address} has no workers: none joined in "
            f"{timeout:g} s (--scheduler-timeout)"
        ) from None
    return max(1, _worker_count(client))


def _result(client: Client, future: Any, timeout: float) -> Outcome:
    """``future``'s outcome, waiting as long as the scene takes while the cluster
    has workers; a SchedulerError once it has had none for ``timeout`` seconds."""
    alone_since: float | None = None
    while True:
        try:
            return future.result(timeout=min(POLL_S, timeout))
        except TimeoutError:
            if future.done():
                return future.result()
        now = time.monotonic()
        if _worker_count(client):
            alone_since = None
        elif alone_since is None:
            alone_since = now
        elif now - alone_since >= timeout:
            raise SchedulerError(
                f"the Dask scheduler {client.scheduler.address} has had no workers for "
                f"{timeout:g} s (--scheduler-timeout): the batch stops"
            )


def _submit(client: Client, job: Job, options: BatchOptions, name: str) -> Any:
    """A future for ``job``; a scene file is loaded first, here (a failure to
    load is the job's Outcome at once)."""
    if not isinstance(job.scene, str) or job.refusal:
        shipped = job
    else:
        try:
            shipped = Job(job.index, prepare(job.scene), job.stem)
        except FixedFuncError as e:
            return failed_outcome(job, e, worker="client")
    return client.submit(render_task, shipped, options, name, pure=False)
