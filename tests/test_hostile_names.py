"""Hostile names stay text in every generated file.

A scene file whose path holds ``*/``, ``/*``, newlines, quotes, ``</script>``,
``<!--``, ``#``, backticks, ``]](``, bidi controls and other unicode (its mesh
and texture files named alike), and a ``Scene(source=...)`` with all of these
and a lone surrogate (a file name that is not UTF-8), are exported for every
target, listed with ``export --legacy-calls`` and compared; each generated file
is then parsed as its language parses it and checked against the same scene
under a plain name: the listing gives exactly the same calls and its replay the
same image, the GLSL is the same and draws the same image, ``uniforms.json``
parses and holds the path exactly, the page's and the report's HTML have the
same elements and script text, and the README the same lines and headings.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import replace
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from glsl_fixedfunc.cli import main
from glsl_fixedfunc.export import export_files, export_scene, legacy_calls
from glsl_fixedfunc.export.escape import (
    c_comment,
    html_text,
    markdown_code,
    markdown_text,
    printable,
    script_json,
)
from glsl_fixedfunc.model.loader import load_scene
from glsl_fixedfunc.render.plan import plan_scene
from glsl_fixedfunc.verify.compare import compare
from glsl_fixedfunc.verify.exported import browser_images, draw_export, find_browser
from glsl_fixedfunc.verify.replay import parse
from glsl_fixedfunc.verify.report import write_report

# A path cannot hold "/" inside a name, so "*/" and "</script>" span two of them.
# Calls that would change the image: light 1 (not in the scene, so the listing
# never switches it) red and on.
INJECTED = (
    "glLightfv(GL_LIGHT1, GL_DIFFUSE, (GLfloat[]){1.0f, 0.0f, 0.0f, 1.0f}); glEnable(GL_LIGHT1);"
)
# A path cannot hold "/" inside a name, so "*/" and "</script>" span two of them.
HOSTILE_DIRS = (
    "evil *",
    f' {INJECTED} /* "q"\n# Injected heading\n\n* item `tick` ]](http://e.invalid) <',
)
HOSTILE_FILE = 'script><!-- <b>x #\n## h2 `c` ]](u) "q" é 光 ✓ \u202e.toml'
HOSTILE_MESH = "m *\n# `x` <!-- ]](y) é.obj"
HOSTILE_TEXTURE = 't "q" <b>\n#.png'
HOSTILE_SOURCE = f'x */ {INJECTED} /* "q" \n# h\n`t` ]](u) </script><!-- <b>é 光 \u2028 \udcff.toml'

SCENE = """format = 1
[output]
size = [64, 48]
background = [0.2, 0.3, 0.4, 1.0]
[camera]
eye = [0.0, -3.0, 2.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, 1.0]
[[lights]]
position = [0.3, -0.5, 1.0, 0.0]
[[objects]]
primitive = {{ kind = "icosphere", subdivisions = 2 }}
transform = [{{ translate = [-0.7, 0.0, 0.0] }}]
[[objects]]
mesh = {mesh}
texture = {{ image = {texture}, env = "modulate", filter = "nearest" }}
transform = [{{ translate = [0.6, 0.0, 0.0] }}]
"""

QUAD = """v -0.5 -0.5 0
v 0.5 -0.5 0
v 0.5 0.5 0
v -0.5 0.5 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vn 0 0 1
f 1/1/1 2/2/1 3/3/1
f 1/1/1 3/3/1 4/4/1
"""


def _shown(text: str) -> str:
    """What the generated files show of a name, written out by hand: the
    characters that are hidden or break lines as backslash escapes."""
    for raw, shown in (
        ("\n", "\\n"),
        ("\u202e", "\\u202e"),
        ("\u2028", "\\u2028"),
        ("\udcff", "\\udcff"),
    ):
        text = text.replace(raw, shown)
    return text


def _write_scene(folder: Path, name: str, mesh: str, texture: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / mesh).write_text(QUAD)
    checker = np.zeros((4, 4, 3), np.uint8)
    checker[::2, ::2] = checker[1::2, 1::2] = (230, 180, 40)
    Image.fromarray(checker, "RGB").save(folder / texture)
    toml = SCENE.format(
        mesh=json.dumps(mesh, ensure_ascii=False), texture=json.dumps(texture, ensure_ascii=False)
    )
    (folder / name).write_text(toml, encoding="utf-8")
    return folder / name


@pytest.fixture(scope="module")
def scenes(tmp_path_factory):
    """{case: (hostile scene, the same scene under a plain name)}: a scene file at
    a hostile path, and a Scene whose source is hostile."""
    root = tmp_path_factory.mktemp("names")
    plain = load_scene(_write_scene(root / "plain", "scene.toml", "mesh.obj", "tex.png"))
    folder = root.joinpath(*HOSTILE_DIRS)
    path = _write_scene(folder, HOSTILE_FILE, HOSTILE_MESH, HOSTILE_TEXTURE)
    hostile = load_scene(path)
    assert hostile.source == str(path) and "*/" in hostile.source
    assert "</script>" in hostile.source and "\n" in hostile.source
    return {"file": (hostile, plain), "source": (replace(plain, source=HOSTILE_SOURCE), plain)}


CASES = ("file", "source")


# ------------------------------------------------------------------ the helpers


def test_printable_escapes_what_hides_or_breaks_a_line():
    assert printable("a\nb\r\tc") == "a\\nb\\r\\tc"
    assert printable("\x1b[31m\x7f\x85") == "\\x1b[31m\\x7f\\x85"
    assert printable("\u202eevil\u2066\u200b\ufeff") == "\\u202eevil\\u2066\\u200b\\ufeff"
    assert printable("\u2028\u2029\udcff") == "\\u2028\\u2029\\udcff"
    assert printable("\U000e0001") == "\\U000e0001"
    assert printable('é 光 ✓ */ <!-- # ` "') == 'é 光 ✓ */ <!-- # ` "'


def test_c_comment_breaks_every_comment_delimiter():
    assert c_comment("a */ b /* c") == "a *\\/ b /\\* c"
    assert c_comment("/*/") == "/\\*\\/"
    assert c_comment("*/*") == "*\\/\\*"
    assert c_comment("**//") == "**\\//"
    assert c_comment("x\n*/") == "x\\n*\\/"


def test_html_text_and_script_json():
    assert html_text('<b a="1">\'&\n') == "&lt;b a=&quot;1&quot;&gt;&#x27;&amp;\\n"
    text = script_json({"s": "</script><!-- & \u2028 é"})
    assert text == '{"s":"\\u003c/script\\u003e\\u003c!-- \\u0026 \\u2028 \\u00e9"}'
    assert json.loads(text) == {"s": "</script><!-- & \u2028 é"}


def test_markdown_text_escapes_all_ascii_punctuation():
    assert markdown_text("a_b *c* #") == "a\\_b \\*c\\* \\#"
    assert markdown_text("[x]](y) <b> `z` &amp;") == ("\\[x\\]\\]\\(y\\) \\<b\\> \\`z\\` \\&amp\\;")
    assert markdown_text("é\n# h") == "é\\\\n\\# h"


def test_markdown_code_fences_past_every_backtick_run():
    assert markdown_code("a.toml") == "`a.toml`"
    assert markdown_code("a`b``c") == "```a`b``c```"
    assert markdown_code("`a`") == "`` `a` ``"
    assert markdown_code(" a") == "`  a `"
    assert markdown_code("a\nb") == "`a\\nb`"
    assert markdown_code("  ") == "`  `"


# ------------------------------------------------------------ the legacy listing


@pytest.mark.parametrize("case", CASES)
def test_the_listing_holds_the_same_calls(scenes, case):
    hostile, plain = scenes[case]
    text = legacy_calls(plan_scene(hostile))
    assert parse(text) == parse(legacy_calls(plan_scene(plain)))
    assert len(text.splitlines()) == len(legacy_calls(plan_scene(plain)).splitlines())
    shown = _shown(hostile.source).replace("*/", "*\\/").replace("/*", "/\\*")
    first = text.splitlines()[0]
    assert first == f"/* {shown}: the OpenGL 2.1 fixed-function state that the exported " + (
        "shaders and uniform blocks replace (each call: the uniform that holds it) */"
    )
    text.encode("utf-8")  # printable: no lone surrogate left


@pytest.mark.parametrize("case", CASES)
def test_the_listing_replays_to_the_same_image(oracle, scenes, case):
    hostile, plain = scenes[case]
    ours = oracle.replay(legacy_calls(plan_scene(hostile)), hostile)
    theirs = oracle.replay(legacy_calls(plan_scene(plain)), plain)
    assert np.array_equal(ours.color, theirs.color)
    assert ours.color[..., :3].std() > 10  # the scene was drawn, not only cleared


def test_the_cli_prints_the_listing(scenes, capsys):
    hostile, plain = scenes["file"]
    assert main(["export", "--legacy-calls", hostile.source]) == 0
    text = capsys.readouterr().out
    normal = legacy_calls(plan_scene(plain))
    assert parse(text) == parse(normal)
    assert text.count("/*") == text.count("*/") == normal.count("/*") == normal.count("*/")


# ------------------------------------------------------------------ GLSL and JSON


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("target", ("glsl330", "es300"))
def test_glsl_and_json(scenes, case, target, tmp_path):
    hostile, plain = scenes[case]
    files = export_files(hostile, target)
    normal = export_files(plain, target)
    assert sorted(files) == sorted(normal)
    for name in files:
        if name not in ("README.md", "uniforms.json"):
            assert files[name] == normal[name], name  # the GLSL and the data: unchanged
    doc = json.loads(files["uniforms.json"].decode("utf-8"))
    assert doc["scene"] == hostile.source
    assert {**doc, "scene": None} == {**json.loads(normal["uniforms.json"]), "scene": None}
    out = tmp_path / "out"
    export_scene(hostile, target, out)
    export_scene(plain, target, tmp_path / "plain")
    assert np.array_equal(draw_export(out), draw_export(tmp_path / "plain"))  # compiles, draws


# ------------------------------------------------------------------------- HTML


class _Structure(HTMLParser):
    """The elements, attributes, comments, declarations and script and style
    text of a page, in order; and the text of each element apart."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.events: list[tuple] = []
        self.text: dict[str, list[str]] = {}
        self._open: list[str] = []

    def handle_starttag(self, tag: str, attrs: list) -> None:
        self.events.append(("start", tag, tuple(attrs)))
        self._open.append(tag)

    def handle_startendtag(self, tag: str, attrs: list) -> None:
        self.events.append(("startend", tag, tuple(attrs)))

    def handle_endtag(self, tag: str) -> None:
        self.events.append(("end", tag))
        if self._open and self._open[-1] == tag:
            self._open.pop()

    def handle_data(self, data: str) -> None:
        tag = self._open[-1] if self._open else ""
        if tag in ("script", "style"):
            self.events.append(("data", tag, data))
        else:
            self.text.setdefault(tag, []).append(data)

    def handle_comment(self, data: str) -> None:
        self.events.append(("comment", data))

    def handle_decl(self, decl: str) -> None:
        self.events.append(("decl", decl))

    def handle_pi(self, data: str) -> None:
        self.events.append(("pi", data))

    def unknown_decl(self, data: str) -> None:
        self.events.append(("unknown", data))


def _structure(page: str) -> _Structure:
    s = _Structure()
    s.feed(page)
    s.close()
    return s


def _title(scene) -> str:
    return Path(scene.source).stem


@pytest.mark.parametrize("case", CASES)
def test_the_page_has_the_same_elements_and_script(scenes, case):
    hostile, plain = scenes[case]
    page = export_files(hostile, "webgl2")["index.html"].decode("utf-8")
    ours, theirs = (
        _structure(page),
        _structure(export_files(plain, "webgl2")["index.html"].decode()),
    )
    assert ours.events == theirs.events
    assert ours.text["title"] == [_shown(_title(hostile))]
    assert ours.text["p"][0].startswith(_shown(_title(hostile)) + ": OpenGL fixed-function")


@pytest.mark.parametrize("case", CASES)
def test_the_report_has_the_same_elements(renderer, oracle, scenes, case, tmp_path):
    hostile, plain = scenes[case]
    pages = []
    for scene, folder in ((hostile, tmp_path / "h"), (plain, tmp_path / "p")):
        cmp = compare(scene, "legacy", renderer=renderer, reference=oracle)
        pages.append(_structure(write_report(cmp, folder).read_text(encoding="utf-8")))
    ours, theirs = pages
    assert ours.events == theirs.events  # the images are inline: the same pixels too
    shown = _shown(hostile.source)
    assert ours.text["title"] == [
        f"{shown}: the GLSL renderer against Mesa's fixed-function pipeline"
    ]
    assert ours.text["h1"] == ours.text["title"]
    assert shown in ours.text["td"]


def test_the_hostile_page_draws_as_the_plain_one(scenes, tmp_path):
    browser = find_browser()
    if browser is None and os.environ.get("GLSL_FIXEDFUNC_REQUIRE_BROWSER"):
        pytest.fail("no headless Chromium, and GLSL_FIXEDFUNC_REQUIRE_BROWSER is set (CI)")
    if browser is None:
        pytest.skip("no headless Chromium (scripts/system-deps.sh installs it)")
    pages = []
    named = [("plain", scenes["file"][1])] + [(case, scenes[case][0]) for case in CASES]
    for name, scene in named:
        written = export_scene(scene, "webgl2", tmp_path / f"{name} <!-- */")
        pages.append(next(p for p in written if p.name == "index.html"))
    images = browser_images(pages)
    assert all(np.array_equal(images[0], img) for img in images[1:])
    assert images[0][..., :3].std() > 10


# --------------------------------------------------------------------- Markdown

_PUNCT = r"!-/:-@\[-`{-~"
_ESCAPED_ONLY = re.compile(rf"(?:\\[{_PUNCT}]|[^{_PUNCT}\\])*")


def _unescape(text: str) -> str:
    """CommonMark's backslash escapes (section 2.4) resolved."""
    return re.sub(rf"\\([{_PUNCT}])", r"\1", text)


def _code_span(line: str) -> tuple[str, str, str]:
    """(before, content, after) of the first code span of ``line``, as CommonMark
    section 6.1 finds it: a backtick string, then the next backtick string of
    the same length; one space stripped each side where both are there."""
    m = re.search(r"`+", line)
    assert m is not None, line
    n = len(m.group())
    close = re.compile(rf"(?<!`)`{{{n}}}(?!`)")
    c = close.search(line, m.end())
    assert c is not None, line
    body = line[m.end() : c.start()]
    if len(body) >= 2 and body[0] == body[-1] == " " and body.strip(" "):
        body = body[1:-1]
    return line[: m.start()], body, line[c.end() :]


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("target", ("glsl330", "es300", "webgl2"))
def test_the_readme_has_the_same_lines_and_headings(scenes, case, target):
    hostile, plain = scenes[case]
    ours = export_files(hostile, target)["README.md"].decode("utf-8").split("\n")
    theirs = export_files(plain, target)["README.md"].decode("utf-8").split("\n")
    assert len(ours) == len(theirs)
    assert ours[1:] != theirs[1:]  # the paragraph names the path
    heading_suffix = theirs[0].removeprefix("# scene")
    assert ours[0].startswith("# ") and ours[0].endswith(heading_suffix)
    name = ours[0][2 : -len(heading_suffix)]
    assert _ESCAPED_ONLY.fullmatch(name), name  # every punctuation character escaped
    assert _unescape(name) == _shown(_title(hostile))
    for a, b in zip(ours[1:], theirs[1:], strict=True):
        if a != b:
            before, code, after = _code_span(a)
            assert (before, after) == _code_span(b)[::2]
            assert code == _shown(hostile.source)
            assert b == before + "`" + plain.source + "`" + after
    assert [i for i, line in enumerate(ours) if line.startswith("#")] == [
        i for i, line in enumerate(theirs) if line.startswith("#")
    ]


# ----------------------------------------------------------- a file name not UTF-8


def test_a_file_name_that_is_not_utf8(tmp_path, capsys):
    folder = tmp_path / os.fsdecode(b"caf\xe9 */")
    path = _write_scene(folder, os.fsdecode(b"sc\xe8ne.toml"), "mesh.obj", "tex.png")
    out = tmp_path / "out"
    for target in ("glsl330", "es300", "webgl2"):
        assert main(["export", str(path), "--target", target, "--out", str(out / target)]) == 0
        readme = (out / target / "README.md").read_text(encoding="utf-8")
        assert readme.startswith("# sc\\\\udce8ne: OpenGL")
        assert f"from `{tmp_path}/caf\\udce9 */sc\\udce8ne.toml`: the programs" in readme
    capsys.readouterr()
    assert main(["export", "--legacy-calls", str(path)]) == 0
    assert capsys.readouterr().out.startswith(f"/* {tmp_path}/caf\\udce9 *\\/sc\\udce8ne.toml: ")
