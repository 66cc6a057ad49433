"""The batch room's imports go one way: stamps <- jobs <- pool, cluster, resume <- run <- command.

Read from the source (``ast``), imports inside functions included, so a cycle
hidden in a function body is found as well as one at module level.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "glsl_fixedfunc"
BATCH = PACKAGE / "batch"

ORDER = [
    "signals", "progress", "stamps", "jobs", "manifest", "resume", "pool", "cluster", "run",
    "command",
]  # fmt: skip
"""The batch modules, lowest first: each may import only those before it."""

HIGHER = ("export", "verify", "tools", "cli")
"""The rooms above batch in the layer order."""


def imported_modules(path: Path) -> set[str]:
    """Every ``glsl_fixedfunc`` module ``path`` imports, anywhere in the file."""
    parts = ["glsl_fixedfunc", *path.relative_to(PACKAGE).with_suffix("").parts]
    package = parts[:-1]  # the package a relative import starts from
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("glsl_fixedfunc"))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            if not module.startswith("glsl_fixedfunc"):
                continue
            found.add(module)
            found.update(f"{module}.{a.name}" for a in node.names)  # from . import pool
    return found


def batch_imports(name: str) -> set[str]:
    """The batch modules ``batch/<name>.py`` imports."""
    prefix = "glsl_fixedfunc.batch."
    return {
        m[len(prefix) :].split(".")[0]
        for m in imported_modules(BATCH / f"{name}.py")
        if m.startswith(prefix) and (BATCH / f"{m[len(prefix) :].split('.')[0]}.py").exists()
    } - {name}


def test_every_batch_module_is_placed():
    assert sorted(p.stem for p in BATCH.glob("*.py") if p.stem != "__init__") == sorted(ORDER)


def test_batch_imports_only_lower_batch_modules():
    for i, name in enumerate(ORDER):
        above = batch_imports(name) - set(ORDER[:i])
        assert above == set(), f"batch/{name}.py imports {sorted(above)}, which sit above it"


def test_jobs_knows_neither_the_pool_nor_dask():
    assert batch_imports("jobs") == {"stamps"}  # file stamps, which import nothing
    assert batch_imports("stamps") == set()
    assert batch_imports("pool") == {"jobs", "signals"}
    assert batch_imports("cluster") == {"jobs"}


def test_batch_imports_no_higher_room():
    for path in BATCH.glob("*.py"):
        higher = sorted(
            m for m in imported_modules(path) if m.split(".")[1:2] and m.split(".")[1] in HIGHER
        )
        assert higher == [], f"{path.name} imports {higher}"


def test_the_scanner_sees_imports_inside_functions(tmp_path):
    """The scanner itself: an import in a function body counts."""
    module = PACKAGE / "batch" / "jobs.py"
    found = imported_modules(module)
    assert "glsl_fixedfunc.model.loader" in found  # imported inside prepare()
    assert "glsl_fixedfunc.render.renderer" in imported_modules(BATCH / "run.py")  # in _run_here
