"""The README and the pages of ``docs/`` say what is true.

- Every ```` ```python ```` block of README.md and of each page under docs/ runs,
  in order, with one namespace per file, from an empty folder that is not the
  repository (as after ``pip install``). A block that is not meant to run is
  fenced ```` ```python norun ```` (GitHub still highlights it); there are
  at most ``MAX_NORUN`` of those, and no other fence may start with ``py``.
- Every image file a block names (a string such as ``"gold.png"``) exists once
  the file's blocks have run, opens as an image and is not one flat color.
- The README has at most 250 lines; its scene file is the demo scene that
  ``make demo`` renders.
- Every relative link (and ``#anchor``) of the README and of docs/ points to an
  existing file (and heading).
- Every command quoted in them exists: ``make X`` as a Makefile target,
  ``glsl-fixedfunc COMMAND --option`` as a command and its options,
  ``python -m MODULE`` as a module; every full scene file shown loads.
- docs/ARCHITECTURE.md names every module of the package and the layer order
  that tests/test_layout.py enforces.
"""

from __future__ import annotations

import argparse
import ast
import importlib.util
import re
import shlex
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from glsl_fixedfunc.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
PAGES = [README, *sorted((ROOT / "docs").rglob("*.md"))]
MAX_README_LINES = 250
MAX_NORUN = 3
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".gif", ".webp", ".tif", ".tiff", ".bmp")


def _name(page: Path) -> str:
    return page.relative_to(ROOT).as_posix()


def fenced_blocks(text: str) -> list[tuple[str, str, int]]:
    """Every fenced code block as (info string, body, line number of the fence)."""
    blocks = []
    info = None
    body: list[str] = []
    start = 0
    for n, line in enumerate(text.splitlines(), 1):
        if line.startswith("```"):
            if info is None:
                info, body, start = line[3:].strip(), [], n
            else:
                blocks.append((info, "\n".join(body) + "\n", start))
                info = None
        elif info is not None:
            body.append(line)
    assert info is None, f"a code block opened at line {start} is never closed"
    return blocks


def prose(text: str) -> str:
    """The text outside fenced code blocks (fenced lines blanked, lines kept)."""
    out, inside = [], False
    for line in text.splitlines():
        if line.startswith("```"):
            inside = not inside
            out.append("")
        else:
            out.append("" if inside else line)
    return "\n".join(out)


def python_blocks(page: Path) -> list[tuple[str, int]]:
    return [
        (body, line)
        for info, body, line in fenced_blocks(page.read_text(encoding="utf-8"))
        if info == "python"
    ]


RUNNABLE = [p for p in PAGES if python_blocks(p)]


# --------------------------------------------------------------------------
# Python blocks
# --------------------------------------------------------------------------


def test_the_readme_and_the_guide_have_python_blocks():
    assert python_blocks(README), "the README's Python example"
    assert len(python_blocks(ROOT / "docs" / "GUIDE.md")) >= 4


def test_fences_are_python_or_marked_norun():
    norun = []
    for page in PAGES:
        for info, _, line in fenced_blocks(page.read_text(encoding="utf-8")):
            if info.startswith("py"):
                assert info in ("python", "python norun"), (
                    f"{_name(page)}:{line}: fence {info!r}: use python (it runs) or "
                    "python norun (it does not)"
                )
            if info == "python norun":
                norun.append(f"{_name(page)}:{line}")
    assert len(norun) <= MAX_NORUN, f"too many blocks that do not run: {norun}"


def _named_images(blocks: list[tuple[str, int]]) -> set[str]:
    names = set()
    for body, _ in blocks:
        for node in ast.walk(ast.parse(body)):
            if isinstance(node, ast.Constant) and isinstance(node.value, str):
                if node.value.lower().endswith(IMAGE_SUFFIXES) and "\n" not in node.value:
                    names.add(node.value)
    return names


def test_readme_example_saves_an_image():
    assert _named_images(python_blocks(README)), "the README's example writes no image"


def run_page(page: Path, folder: Path) -> list[str]:
    """Run the page's Python blocks in order, in one namespace, from ``folder``
    (the current directory); the problems found, empty where there is none."""
    namespace: dict[str, object] = {"__name__": "__docs__"}
    blocks = python_blocks(page)
    for body, line in blocks:
        where = f"{page.name}, the python block at line {line}"
        try:
            exec(compile(body, where, "exec"), namespace)
        except Exception as e:
            return [f"{where} failed: {type(e).__name__}: {e}"]
    problems = []
    for name in sorted(_named_images(blocks)):
        path = folder / name
        if not path.is_file():
            problems.append(f"{page.name} names {name} but no block wrote it")
            continue
        try:
            with Image.open(path) as im:
                pixels = np.asarray(im.convert("RGBA")).reshape(-1, 4)
        except Exception as e:
            problems.append(f"{name} is not an image: {e}")
            continue
        if len(pixels) == 0 or not (pixels != pixels[0]).any():
            problems.append(f"{name} is one flat color: nothing was drawn")
    return problems


@pytest.mark.parametrize("page", RUNNABLE, ids=_name)
def test_every_python_block_runs_from_an_empty_folder(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert run_page(page, tmp_path) == []


def test_the_runner_reports_failures_missing_and_flat_images(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    page = tmp_path / "page.md"
    page.write_text('Text.\n\n```python\nx = 1\n```\n\n```python\nraise ValueError("no")\n```\n')
    assert run_page(page, tmp_path) == [
        "page.md, the python block at line 7 failed: ValueError: no"
    ]
    page.write_text(
        "```python\nfrom PIL import Image\n\n"
        'Image.new("RGB", (4, 4), (9, 9, 9)).save("flat.png")\n'
        'open("text.gif", "w").write("not an image")\n'
        'assert "never.jpg"\n```\n'
    )
    problems = run_page(page, tmp_path)
    assert problems[:2] == [
        "flat.png is one flat color: nothing was drawn",
        "page.md names never.jpg but no block wrote it",
    ]
    assert problems[2].startswith("text.gif is not an image: ") and len(problems) == 3


# --------------------------------------------------------------------------
# The README's size and its scene file
# --------------------------------------------------------------------------


def test_the_readme_is_a_front_door():
    lines = README.read_text(encoding="utf-8").splitlines()
    assert len(lines) <= MAX_README_LINES, f"README.md has {len(lines)} lines"


def test_the_readmes_scene_file_is_the_demo_scene():
    toml_blocks = [
        b for i, b, _ in fenced_blocks(README.read_text(encoding="utf-8")) if i == "toml"
    ]
    assert len(toml_blocks) == 1
    demo = ROOT / "scenes" / "gold_sphere.toml"
    assert toml_blocks[0].strip() == demo.read_text(encoding="utf-8").strip()
    recipe = _makefile_targets()["demo"]
    assert "scenes/gold_sphere.toml" in recipe and "out/gold_sphere.png" in recipe
    assert "make demo    # renders scenes/gold_sphere.toml to out/gold_sphere.png" in "".join(
        b for i, b, _ in fenced_blocks(README.read_text(encoding="utf-8")) if i == "sh"
    )


def test_every_full_scene_file_shown_loads(tmp_path):
    from glsl_fixedfunc import load_scene

    shown = 0
    for page in PAGES:
        for info, body, line in fenced_blocks(page.read_text(encoding="utf-8")):
            if info == "toml" and re.search(r"^format = 1$", body, re.M) and "[...]" not in body:
                path = tmp_path / "shown.toml"
                path.write_text(body, encoding="utf-8")
                scene = load_scene(path)
                assert scene.objects, f"{_name(page)}:{line}: a scene without objects"
                shown += 1
    assert shown >= 2


# --------------------------------------------------------------------------
# Links
# --------------------------------------------------------------------------


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation but - and _ dropped,
    spaces to -."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def anchors(page: Path) -> set[str]:
    found: set[str] = set()
    for line in prose(page.read_text(encoding="utf-8")).splitlines():
        m = re.match(r"#{1,6} (.+?)\s*#*$", line)
        if m:
            base = slug(m.group(1))
            name, k = base, 0
            while name in found:
                k += 1
                name = f"{base}-{k}"
            found.add(name)
    return found


def test_the_slug_is_githubs():
    assert slug("Against Mesa's own fixed-function pipeline") == (
        "against-mesas-own-fixed-function-pipeline"
    )
    assert slug("Frames: a new Scene every frame") == "frames-a-new-scene-every-frame"
    assert slug("Values: clamped, unclamped, refused") == "values-clamped-unclamped-refused"


def links(page: Path) -> list[str]:
    text = prose(page.read_text(encoding="utf-8"))
    text = re.sub(r"`[^`]*`", "", text)  # code spans are not links
    return re.findall(r"\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)", text)


@pytest.mark.parametrize("page", PAGES, ids=_name)
def test_every_relative_link_points_to_an_existing_file(page):
    broken = []
    for target in links(page):
        if re.match(r"[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
            continue
        path_part, _, anchor = target.partition("#")
        dest = (page.parent / path_part).resolve() if path_part else page
        if not dest.exists():
            broken.append(f"{target} (no such file)")
        elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
            broken.append(f"{target} (no heading #{anchor} in {dest.name})")
    assert broken == [], f"{_name(page)}: broken links: {broken}"


def test_the_readme_links_every_page_of_the_docs():
    linked = {(README.parent / t.partition("#")[0]).resolve() for t in links(README)}
    for name in ("GUIDE", "SCENE_FORMAT", "ACCURACY", "SPEED", "BATCHES", "PORTING"):
        assert (ROOT / "docs" / f"{name}.md").resolve() in linked, name


# --------------------------------------------------------------------------
# Commands quoted
# --------------------------------------------------------------------------


def _makefile_targets() -> dict[str, str]:
    """Each target of the Makefile and its recipe."""
    targets: dict[str, str] = {}
    current = None
    for line in (ROOT / "Makefile").read_text(encoding="utf-8").splitlines():
        m = re.match(r"^([A-Za-z][\w.-]*)\s*:(?!=)", line)
        if m:
            current = m.group(1)
            targets.setdefault(current, "")
        elif line.startswith("\t") and current is not None:
            targets[current] += line + "\n"
        else:
            current = None
    return targets


def _commands(page: Path) -> list[str]:
    """The commands a page quotes: the lines of its sh blocks (with their
    continuation lines) and its code spans that start with a command."""
    text = page.read_text(encoding="utf-8")
    found = []
    for info, body, _ in fenced_blocks(text):
        if info not in ("sh", "bash", "console", "shell"):
            continue
        for line in body.splitlines():
            line = re.sub(r"(^|\s)#.*$", "", line).rstrip()
            if not line.strip():
                continue
            if line[0].isspace() and found:
                found[-1] += " " + line.strip()
            else:
                found.append(line.strip().removeprefix("$ "))
    for span in re.findall(r"`([^`]+)`", prose(text)):
        span = " ".join(span.split())
        if span.startswith(("make ", "glsl-fixedfunc ", "python -m ")):
            found.append(span)
    return found


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def _options(parser: argparse.ArgumentParser) -> set[str]:
    return set(parser._option_string_actions)


def command_problems(command: str) -> list[str]:
    targets = _makefile_targets()
    words = command.split()
    problems = []
    if words[0] == "make":
        for word in words[1:]:
            if not word.startswith("-") and "=" not in word and word not in targets:
                problems.append(f"make {word}: no such target")
    elif words[0] == "glsl-fixedfunc":
        top = build_parser()
        if words[1].startswith("-"):
            parser = top
        elif words[1] in _subcommands():
            parser = _subcommands()[words[1]]
        else:
            return [f"glsl-fixedfunc {words[1]}: no such command"]
        for option in re.findall(r"(?<![\w/.%-])(--?[A-Za-z][\w-]*)", " ".join(words[1:])):
            if option not in _options(parser) and option not in _options(top):
                problems.append(f"glsl-fixedfunc {words[1]}: no option {option}")
    elif words[:2] == ["python", "-m"]:
        module = shlex.split(command)[2]
        if importlib.util.find_spec(module) is None:
            problems.append(f"python -m {module}: no such module")
    return problems


def test_the_command_check_catches_what_does_not_exist():
    assert command_problems("make demo test") == []
    assert command_problems("make deploy") == ["make deploy: no such target"]
    assert command_problems("glsl-fixedfunc render SCENE -o OUT.png --size WxH") == []
    assert command_problems("glsl-fixedfunc draw SCENE") == ["glsl-fixedfunc draw: no such command"]
    assert command_problems("glsl-fixedfunc render SCENE --sise 64x64") == [
        "glsl-fixedfunc render: no option --sise"
    ]
    assert command_problems("python -m glsl_fixedfunc.tools.nothing") != []


@pytest.mark.parametrize("page", PAGES, ids=_name)
def test_every_quoted_command_exists(page):
    problems = [p for c in _commands(page) for p in command_problems(c)]
    assert problems == [], f"{_name(page)}: {problems}"


def test_the_readme_quotes_its_two_commands_and_ci_runs_one():
    commands = _commands(README)
    assert "make demo" in commands and "make test" in commands
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert re.search(r"^make test$", ci, re.M)


# --------------------------------------------------------------------------
# The module map
# --------------------------------------------------------------------------


def _layers() -> list[str]:
    """The rooms from the bottom up, as tests/test_layout.py enforces them."""
    tree = ast.parse((ROOT / "tests" / "test_layout.py").read_text(encoding="utf-8"))
    for node in tree.body:
        if isinstance(node, ast.Assign) and getattr(node.targets[0], "id", "") == "LAYERS":
            return [room for rooms in ast.literal_eval(node.value) for room in rooms]
    raise AssertionError("tests/test_layout.py defines no LAYERS")


def test_the_architecture_names_every_module():
    text = (ROOT / "docs" / "ARCHITECTURE.md").read_text(encoding="utf-8")
    package = ROOT / "glsl_fixedfunc"
    missing = []
    for path in sorted(package.rglob("*.py")):
        if path.parent == package and path.name in ("__init__.py", "__main__.py"):
            continue
        rel = path.relative_to(package).as_posix()
        if path.name == "__init__.py":
            rel = rel.removesuffix("__init__.py")
        if f"`{rel}`" not in text:
            missing.append(rel)
    assert missing == [], f"docs/ARCHITECTURE.md does not name {missing}"


def test_the_architecture_shows_the_layer_order():
    text = (ROOT / "docs" / "ARCHITECTURE.md").read_text(encoding="utf-8")
    block = re.search(r"^## Layer order\n.*?^```\n(.*?)^```", text, re.M | re.S)
    assert block, "docs/ARCHITECTURE.md has no 'Layer order' section with its block"
    expected = _layers()
    shown = [w for w in re.findall(r"[\w]+", block.group(1)) if w in expected]
    assert shown == expected
