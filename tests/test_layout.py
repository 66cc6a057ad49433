"""The package's three rooms and the direction of their dependencies.

The core (scene model to image) imports nothing from ``verify`` (the
independent oracles) or ``tools`` (benchmark, stability, soak); the software
references import without moderngl. Each module is imported in a fresh
interpreter and ``sys.modules`` is inspected afterwards.
"""

from __future__ import annotations

import ast
import json
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

import glsl_fixedfunc
import glsl_fixedfunc.verify

CORE = ["glsl_fixedfunc"] + sorted(
    m.name
    for m in pkgutil.walk_packages(glsl_fixedfunc.__path__, "glsl_fixedfunc.")
    if not m.name.startswith(("glsl_fixedfunc.verify", "glsl_fixedfunc.tools"))
    and m.name not in ("glsl_fixedfunc.cli", "glsl_fixedfunc.__main__")
)
"""Every module of the core rooms (the command line is the top layer and may load all)."""


WITHOUT_MODERNGL = [
    "glsl_fixedfunc.gl.egl",
    "glsl_fixedfunc.encoding",
    "glsl_fixedfunc.output.image",
    "glsl_fixedfunc.verify.spec",
    "glsl_fixedfunc.verify.reference",
    "glsl_fixedfunc.verify.analytic",
]


def _loaded_after_import(module: str) -> list[str]:
    code = (
        "import importlib, json, sys\n"
        f"importlib.import_module({module!r})\n"
        "print(json.dumps(sorted(sys.modules)))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60
    )
    return json.loads(out.stdout)


@pytest.mark.parametrize("module", CORE)
def test_core_imports_neither_verify_nor_tools(module):
    loaded = _loaded_after_import(module)
    offending = [
        m for m in loaded if m.startswith(("glsl_fixedfunc.verify", "glsl_fixedfunc.tools"))
    ]
    assert offending == [], f"{module} pulls in {offending}"


@pytest.mark.parametrize("module", WITHOUT_MODERNGL)
def test_references_import_without_moderngl(module):
    loaded = _loaded_after_import(module)
    assert "moderngl" not in loaded, f"{module} imports moderngl"
    assert "glsl_fixedfunc.render.renderer" not in loaded


def test_verify_imports_no_tools():
    for m in pkgutil.iter_modules(glsl_fixedfunc.verify.__path__):
        loaded = _loaded_after_import(f"glsl_fixedfunc.verify.{m.name}")
        assert not [x for x in loaded if x.startswith("glsl_fixedfunc.tools")], m.name


# --------------------------------------------------------------------------
# The import graph, read from the source: every import statement counts,
# those inside functions and under TYPE_CHECKING included.
# --------------------------------------------------------------------------

PACKAGE_DIR = Path(glsl_fixedfunc.__file__).resolve().parent

LAYERS = (
    ("version", "errors", "encoding", "lru"),
    ("model",),
    ("geometry",),
    ("shading",),
    ("gl",),
    ("output",),
    ("passes",),
    ("render",),
    ("batch",),
    ("export",),
    ("verify",),
    ("port",),
    ("tools",),
    ("cli", "__main__"),
)
"""The rooms from the bottom up: a module may import its own room and those below."""


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE_DIR.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _import_graph() -> dict[str, set[str]]:
    modules = {_module_name(p): p for p in PACKAGE_DIR.rglob("*.py")}
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        targets: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[: len(package.split(".")) - node.level + 1]
                    module = ".".join(base + ([node.module] if node.module else []))
                else:
                    module = node.module or ""
                for alias in node.names:
                    sub = f"{module}.{alias.name}"
                    targets.add(sub if sub in modules else module)
            elif isinstance(node, ast.Import):
                targets.update(alias.name for alias in node.names)
            elif isinstance(node, ast.Call) and getattr(node.func, "attr", "") == "import_module":
                arg = node.args[0] if node.args else None
                if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                    targets.add(arg.value)
        graph[name] = {t for t in targets if t in modules and t != name}
    return graph


def _room(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def _layer(module: str) -> int:
    room = _room(module)
    return next(i for i, rooms in enumerate(LAYERS) if room in rooms)


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_graph_reader_sees_imports_inside_functions():
    graph = _import_graph()
    # cli imports the batch command only inside cmd_render
    assert "glsl_fixedfunc.batch.command" in graph["glsl_fixedfunc.cli"]
    # and the optional commands through importlib with their module names
    assert "glsl_fixedfunc.verify.compare" not in graph["glsl_fixedfunc.cli"]


def test_no_import_cycles():
    assert _cycles(_import_graph()) == []


def test_every_room_has_a_layer():
    rooms = {_room(m) for m in _import_graph()} - {""}
    placed = {room for rooms_ in LAYERS for room in rooms_}
    assert rooms <= placed, f"rooms without a layer: {sorted(rooms - placed)}"


def test_imports_point_down_the_layers():
    graph = _import_graph()
    upward = sorted(
        f"{m} -> {t}"
        for m, targets in graph.items()
        if m != "glsl_fixedfunc"
        for t in targets
        if t == "glsl_fixedfunc" or _layer(t) > _layer(m)
    )
    assert upward == []


def test_render_command_loads_neither_verify_nor_tools():
    code = (
        "import sys\n"
        "from glsl_fixedfunc.cli import build_parser, command_of\n"
        "argv = ['render', 'x.toml', '-o', 'x.png']\n"
        "build_parser(command_of(argv)).parse_args(argv)\n"
        "print([m for m in sys.modules if m.startswith(('glsl_fixedfunc.verify',"
        " 'glsl_fixedfunc.tools', 'glsl_fixedfunc.export'))])\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_help_lists_every_command_without_importing_them():
    code = (
        "import sys, contextlib, io\n"
        "from glsl_fixedfunc.cli import build_parser\n"
        "buf = io.StringIO()\n"
        "with contextlib.redirect_stdout(buf), contextlib.suppress(SystemExit):\n"
        "    build_parser('').parse_args(['--help'])\n"
        "print(any(m.startswith('glsl_fixedfunc.verify') for m in sys.modules))\n"
        "print(buf.getvalue())\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    loaded, text = out.stdout.split("\n", 1)
    assert loaded == "False"
    for command in ("render", "info", "export", "compare", "agreement", "bench", "stability"):
        assert command in text
