"""Dask never hangs: bad scheduler addresses, peers that are not schedulers, clusters
without workers; each is a one-line error within --scheduler-timeout."""

from __future__ import annotations

import http.server
import logging
import socket
import threading
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

distributed = pytest.importorskip("distributed")

from glsl_fixedfunc import Light, Object, Primitive, Scene  # noqa: E402
from glsl_fixedfunc.batch.cluster import SchedulerError, connect, parse_address  # noqa: E402
from glsl_fixedfunc.batch.run import render_many  # noqa: E402
from glsl_fixedfunc.cli import main  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
SCENE = str(ROOT / "scenes" / "spot.toml")
EXPECTED = "expected tcp://HOST:PORT, a Dask scheduler's address (its port is 8786 by default)"
WEB = (
    "answers HTTP (a web server or Dask's dashboard), not a Dask scheduler: "
    "give the scheduler's tcp:// address (port 8786 by default)"
)


def run(capsys, tmp_path, address: str, *more: str) -> tuple[int, str]:
    code = main(["render", SCENE, "--out-dir", str(tmp_path / "o"), "--scheduler", address, *more])
    return code, capsys.readouterr().err


@pytest.mark.parametrize(
    "address, problem",
    [
        ("notanaddress", "no port"),
        ("", "an empty address"),
        ("http://127.0.0.1:1", "http:// is a web address (a dashboard's), not a scheduler's"),
        ("tcp://[::1", "an IPv6 address without its closing ']'"),
        ("tcp://::1:8786", "an IPv6 address goes in brackets ([::1]:8786)"),
        ("tcp://host:port", "the port 'port' is not a number in [1, 65535]"),
        ("tcp://host:0", "the port '0' is not a number in [1, 65535]"),
        ("ws://host:8786", "the protocol ws:// is not one of tcp://, tls://"),
        ("tcp://:8786", "no host name"),
    ],
)
def test_addresses_that_do_not_parse(address, problem, capsys, tmp_path):
    code, err = run(capsys, tmp_path, address)
    assert (code, err) == (
        2,
        f"glsl-fixedfunc: error: --scheduler {address!r}: {problem}: {EXPECTED}\n",
    )
    assert not (tmp_path / "o").exists()


def test_addresses_that_parse():
    assert parse_address("tcp://127.0.0.1:8786") == ("tcp", "127.0.0.1", 8786)
    assert parse_address("host.example:1") == ("tcp", "host.example", 1)
    assert parse_address("TLS://[::1]:8786") == ("tls", "::1", 8786)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_nothing_listening(capsys, tmp_path):
    address = f"tcp://127.0.0.1:{_free_port()}"
    code, err = run(capsys, tmp_path, address, "--scheduler-timeout", "2")
    assert (code, err) == (2, f"glsl-fixedfunc: error: --scheduler {address}: cannot connect: "
                              "Connection refused\n")  # fmt: skip


@pytest.fixture()
def silent():
    """A listener on 127.0.0.1 that accepts connections and never says a word."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    server.settimeout(0.2)
    accepted: list[socket.socket] = []
    stop = threading.Event()

    def accept() -> None:
        while not stop.is_set():
            try:
                accepted.append(server.accept()[0])
            except OSError:
                continue

    thread = threading.Thread(target=accept, daemon=True)
    thread.start()
    yield f"tcp://127.0.0.1:{server.getsockname()[1]}"
    stop.set()
    thread.join(timeout=5)
    for conn in accepted:
        conn.close()
    server.close()


def test_a_peer_that_accepts_and_never_answers(silent, capsys, tmp_path):
    manifest = tmp_path / "m.jsonl"
    manifest.write_text("the previous run\n")
    code, err = run(capsys, tmp_path, silent, "--scheduler-timeout", "1.5",
                    "--manifest", str(manifest))  # fmt: skip
    assert code == 2
    assert err == (
        f"glsl-fixedfunc: error: --scheduler {silent}: accepts connections but sent nothing "
        "in 1.5 s: not a Dask scheduler, or one too busy to answer (--scheduler-timeout)\n"
    )
    assert manifest.read_text() == "the previous run\n"  # nothing replaced
    assert [p.name for p in tmp_path.iterdir()] == ["m.jsonl"]


class _QuietFiles(http.server.SimpleHTTPRequestHandler):
    """``python -m http.server``'s handler, without its log lines on stderr."""

    def log_message(self, *args: object) -> None:
        pass


def test_a_web_server(capsys, tmp_path):
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), _QuietFiles)
    thread = threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.1})
    thread.start()
    try:
        address = f"127.0.0.1:{server.server_address[1]}"
        code, err = run(capsys, tmp_path, address, "--scheduler-timeout", "1")
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=5)
    assert (code, err) == (2, f"glsl-fixedfunc: error: --scheduler {address} {WEB}\n")


@pytest.fixture(scope="module")
def empty_cluster():
    """A scheduler without workers (and its dashboard)."""
    with distributed.LocalCluster(
        n_workers=0, processes=True, dashboard_address="127.0.0.1:0",
        host="127.0.0.1", silence_logs=logging.CRITICAL,
    ) as cluster:  # fmt: skip
        yield cluster


def test_the_dashboard(empty_cluster, capsys, tmp_path):
    port = empty_cluster.scheduler.http_server.port
    address = f"tcp://127.0.0.1:{port}"
    code, err = run(capsys, tmp_path, address, "--scheduler-timeout", "1")
    assert (code, err) == (2, f"glsl-fixedfunc: error: --scheduler {address} {WEB}\n")


def test_a_scheduler_without_workers(empty_cluster, capsys, tmp_path):
    address = empty_cluster.scheduler_address
    code, err = run(capsys, tmp_path, address, "--scheduler-timeout", "1")
    assert (code, err) == (2, f"glsl-fixedfunc: error: the Dask scheduler {address} has no "
                              "workers: none joined in 1 s (--scheduler-timeout)\n")  # fmt: skip


def test_render_many_without_workers(empty_cluster):
    scene = Scene(objects=(Object(primitive=Primitive.make("icosphere")),), lights=(Light(),))
    with connect(empty_cluster.scheduler_address, timeout=5) as client:
        with pytest.raises(SchedulerError) as info:
            list(render_many([scene], client=client, scheduler_timeout=0.5))
    assert str(info.value) == (
        f"the Dask scheduler {empty_cluster.scheduler_address} has no workers: none joined "
        "in 0.5 s (--scheduler-timeout)"
    )


def test_connect_refuses_a_timeout_that_is_not_one():
    with pytest.raises(
        SchedulerError, match=r"^scheduler timeout: expected a number of seconds > 0, got 0$"
    ):
        connect("tcp://127.0.0.1:1", timeout=0)


def test_scheduler_timeout_needs_scheduler(capsys, tmp_path):
    args = ["render", SCENE, "--out-dir", str(tmp_path), "--scheduler-timeout", "3"]
    assert main(args) == 2
    assert capsys.readouterr().err == (
        "glsl-fixedfunc: error: --scheduler-timeout applies to --scheduler\n"
    )
    assert main(["render", SCENE, "-o", str(tmp_path / "x.png"), "--scheduler-timeout", "3"]) == 2
    assert capsys.readouterr().err == (
        "glsl-fixedfunc: error: --scheduler-timeout applies to --out-dir batches\n"
    )


def test_workers_that_all_leave_in_the_middle_of_a_batch():
    """The cluster's only worker retires while scenes wait: the batch stops with the
    error once it has had no worker for the timeout, rather than wait forever."""
    scenes = [
        Scene(objects=(Object(primitive=Primitive.make("icosphere", subdivisions=3)),),
              lights=(Light(),)).with_size(96, 96)
        for _ in range(40)
    ]  # fmt: skip
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None,
        host="127.0.0.1", silence_logs=logging.CRITICAL, env={"LP_NUM_THREADS": "0"},
    ) as cluster, distributed.Client(cluster) as client:  # fmt: skip
        done = 0
        with pytest.raises(SchedulerError) as info:
            for _ in render_many(scenes, client=client, scheduler_timeout=1):
                done += 1
                if done == 1:
                    cluster.scale(0)
    assert 1 <= done < len(scenes)
    assert str(info.value) == (
        f"the Dask scheduler {cluster.scheduler_address} has had no workers for 1 s "
        "(--scheduler-timeout): the batch stops"
    )


@given(
    st.text(alphabet=st.sampled_from(list("tcpls:/[]1278.:-ab h\t%@?#")), max_size=30)
    | st.text(max_size=30)
)
@settings(max_examples=300, deadline=None)
def test_any_address_text_parses_or_is_a_scheduler_error(text):
    try:
        scheme, host, port = parse_address(text)
    except SchedulerError as e:
        assert str(e).startswith(f"scheduler {text!r}: ") and str(e).endswith(EXPECTED)
    else:
        assert scheme in ("tcp", "tls") and host and 1 <= port <= 65535
        assert "/" not in host and not any(c.isspace() for c in host)
