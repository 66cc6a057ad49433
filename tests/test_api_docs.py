"""Every public name has a docstring: what the API reference (``make api``,
``scripts/api_docs.py``, pdoc) shows for it.

The public API is the package's ``__all__``, the shader export's ``__all__``
(``glsl_fixedfunc.export``) and the public names of
``glsl_fixedfunc.render.fixed_function``; for every public class, each public
method, class method, static method and property it defines or inherits from
a class of this package. Names starting with ``_`` are private. A module-level
constant is documented by the string right after its assignment.
"""

from __future__ import annotations

import ast
import dataclasses
import functools
import importlib
import inspect
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import pytest

import glsl_fixedfunc

ROOT = Path(__file__).resolve().parents[1]
PUBLIC_MODULES = (
    "glsl_fixedfunc",
    "glsl_fixedfunc.export",
    "glsl_fixedfunc.render.fixed_function",
)


def public_names(module: ModuleType) -> list[str]:
    names = getattr(module, "__all__", None)
    if names is not None:
        return list(names)
    return [
        n
        for n, v in vars(module).items()
        if not n.startswith("_")
        and getattr(v, "__module__", None) == module.__name__
        and (inspect.isclass(v) or inspect.isfunction(v))
    ]


def own_doc(obj: object) -> str:
    """The object's own docstring: not inherited, not dataclasses' generated one."""
    doc = obj.__doc__ if isinstance(obj, type) else getattr(obj, "__doc__", None)
    if isinstance(obj, type):
        doc = vars(obj).get("__doc__")
        if dataclasses.is_dataclass(obj) and doc and doc.startswith(f"{obj.__name__}("):
            return ""  # the signature dataclasses write where there is no docstring
    return (doc or "").strip()


def members(cls: type) -> list[tuple[str, object]]:
    """The public callables and properties ``cls`` has from classes of this package."""
    found: dict[str, object] = {}
    for klass in cls.__mro__:
        if not klass.__module__.startswith("glsl_fixedfunc"):
            continue
        for name, value in vars(klass).items():
            if name.startswith("_") or name in found:
                continue
            if isinstance(value, (classmethod, staticmethod)):
                value = value.__func__
            elif isinstance(value, property):
                value = value.fget
            elif isinstance(value, functools.cached_property):
                value = value.func
            if inspect.isfunction(value):
                found[name] = value
    return sorted(found.items())


def constant_documented(module: ModuleType, name: str) -> bool:
    """Whether ``name`` is assigned, in ``module`` or the module it is imported
    from, with a string right after the assignment."""
    path = Path(module.__file__)
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for i, node in enumerate(tree.body):
        targets = (
            node.targets
            if isinstance(node, ast.Assign)
            else [node.target]
            if isinstance(node, ast.AnnAssign)
            else []
        )
        if any(getattr(t, "id", None) == name for t in targets):
            after = tree.body[i + 1] if i + 1 < len(tree.body) else None
            return (
                isinstance(after, ast.Expr)
                and isinstance(after.value, ast.Constant)
                and isinstance(after.value.value, str)
                and bool(after.value.value.strip())
            )
        if isinstance(node, ast.ImportFrom) and any(
            (a.asname or a.name) == name for a in node.names
        ):
            package = module.__name__ if path.name == "__init__.py" else module.__package__
            source = importlib.import_module("." * node.level + (node.module or ""), package)
            return constant_documented(source, name)
    return False


def undocumented() -> list[str]:
    missing = []
    for module_name in PUBLIC_MODULES:
        module = importlib.import_module(module_name)
        if not own_doc(module):
            missing.append(module_name)
        for name in public_names(module):
            obj = getattr(module, name)
            where = f"{module_name}.{name}"
            if inspect.isclass(obj) or inspect.isfunction(obj):
                if not own_doc(obj):
                    missing.append(where)
                if inspect.isclass(obj):
                    missing += [f"{where}.{m}" for m, f in members(obj) if not own_doc(f)]
            elif not inspect.ismodule(obj) and not constant_documented(module, name):
                missing.append(where)
    return sorted(set(missing))


def test_the_public_api_includes_what_the_docs_use():
    names = set(glsl_fixedfunc.__all__)
    assert {"Renderer", "Scene", "Light", "Material", "Object", "load_scene", "render_many"} <= (
        names
    )
    for name in glsl_fixedfunc.__all__:
        assert getattr(glsl_fixedfunc, name) is not None, name


def test_every_public_name_has_a_docstring():
    assert undocumented() == []


def test_the_check_sees_a_missing_docstring():
    @dataclasses.dataclass
    class Plain:
        x: int = 0

    class Documented:
        """Has one."""

        def method(self):
            pass

        @property
        def value(self):
            """Has one."""

    Plain.__module__ = Documented.__module__ = "glsl_fixedfunc.example"
    assert own_doc(Plain) == ""  # dataclasses' generated signature is no docstring
    assert [m for m, f in members(Documented) if not own_doc(f)] == ["method"]
    export = importlib.import_module("glsl_fixedfunc.export")
    assert not constant_documented(export, "no_such_name")


@pytest.mark.skipif(importlib.util.find_spec("pdoc") is None, reason="pdoc: the test extra")
def test_the_api_reference_builds(tmp_path):
    out = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "api_docs.py"), str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
    )
    assert out.returncode == 0, out.stderr
    page = (tmp_path / "glsl_fixedfunc.html").read_text(encoding="utf-8")
    for name in glsl_fixedfunc.__all__:
        assert f'id="{name}"' in page, name
    assert (tmp_path / "glsl_fixedfunc" / "export.html").is_file()
    assert (tmp_path / "glsl_fixedfunc" / "render" / "fixed_function.html").is_file()
