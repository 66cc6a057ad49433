"""Replaying ``export --legacy-calls`` on Mesa's fixed-function pipeline.

:func:`parse` reads exactly the C that :mod:`glsl_fixedfunc.export.legacy_calls`
prints: statements ``name(args);`` (several to a line), ``//`` and ``/* */``
comments; arguments that are numbers (with or without an ``f`` suffix), GL_*
names (resolved with PyOpenGL's ``OpenGL.GL``; unknown names are refused),
``A | B`` of names, ``(GLfloat[]){...}`` and ``(GLdouble[]){...}`` array
literals (glClipPlane's), a division of two
numbers (``512.0 / 384.0``) and the names of the vertex data (``positions``,
``normals``, ``colors``, ``texcoords``, ``texcoords1`` .. ``texcoords7``,
``indices``, ``texels``, ``texture``, ``edgeflags``).
It tokenizes and parses; nothing is evaluated as Python.

:func:`execute` issues the parsed calls in the GL context that is current (the
legacy oracle's: :meth:`~glsl_fixedfunc.verify.legacy.LegacyRenderer.replay`).
Each function the listing uses has its argument kinds here, so a wrong count
or kind is an error naming the line and the statement, as is an unknown
function. The vertex data of the k-th ``glDrawElements`` are object k's arrays
of :func:`~glsl_fixedfunc.geometry.triangles.build_mesh` (the arrays the export writes to
``object<k>.vertices.f32`` and ``object<k>.indices.u32``), the texels of a
glTexImage2D those of the active unit's level or cube face
(:func:`~glsl_fixedfunc.geometry.textures.unit_texels`).

The GLU calls (``gluPerspective``, ``gluLookAt``) are computed here from the
GLU 1.3 specification's formulas (section 4.1, Matrix Setup) in float64 and
applied with ``glMultMatrixd``, since libGLU need not be installed. This
repeats those formulas on purpose: it does not use the renderer's
:mod:`glsl_fixedfunc.model.transforms`, so that the replay checks the listing
against the renderer instead of sharing its arithmetic.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..encoding import MAX_TEXTURE_UNITS
from ..errors import FixedFuncError, RenderError
from ..geometry.textures import unit_texels
from ..geometry.triangles import VertexArrays, build_mesh
from ..model.scene import Scene

# GL is None where PyOpenGL is missing: parse() still works, execute() cannot run
from .mesa_context import GL, GLError, flush_material, gl_failure

_FACES = ("POSITIVE_X", "NEGATIVE_X", "POSITIVE_Y", "NEGATIVE_Y", "POSITIVE_Z", "NEGATIVE_Z")
"""GL_TEXTURE_CUBE_MAP_* in the order of ``Texture.cube``."""


class ReplayError(FixedFuncError, ValueError):
    """A listing that is not one ``export --legacy-calls`` prints, or that does
    not fit the scene it is replayed with."""


DATA = (
    "positions",
    "normals",
    "colors",
    "texcoords",
    *(f"texcoords{k}" for k in range(1, MAX_TEXTURE_UNITS)),
    "indices",
    "texels",
    "texture",
    "edgeflags",
)
"""The names the listing gives the vertex data (``texcoordsK``: the mesh's set K
of texture coordinates), the texels, the texture name and the edge flags."""


# ------------------------------------------------------------------- parsing


@dataclass(frozen=True)
class Enum:
    """A GL_* name, or several joined with ``|``, and its value."""

    text: str
    value: int


@dataclass(frozen=True)
class Number:
    text: str
    value: float


@dataclass(frozen=True)
class Array:
    """A ``(GLfloat[]){...}`` literal: its values rounded to float32, as C does; a
    ``(GLdouble[]){...}`` one (``double``): its values as written."""

    values: tuple[float, ...]
    double: bool = False


@dataclass(frozen=True)
class Data:
    """One of :data:`DATA`."""

    name: str


Arg = Enum | Number | Array | Data


@dataclass(frozen=True)
class Statement:
    """One call: the line it starts on, the function, the arguments and its text."""

    line: int
    name: str
    args: tuple[Arg, ...]
    text: str


_TOKEN = re.compile(
    r"""
    (?P<space>[ \t\r]+)
  | (?P<newline>\n)
  | (?P<line_comment>//[^\n]*)
  | (?P<block_comment>/\*.*?\*/)
  | (?P<number>(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?f?)
  | (?P<name>[A-Za-z_][A-Za-z_0-9]*)
  | (?P<punct>[(){}\[\],;|/\-])
    """,
    re.VERBOSE | re.DOTALL,
)


@dataclass(frozen=True)
class _Token:
    kind: str  # "number", "name", "punct"
    text: str
    line: int
    start: int  # offset in the source
    end: int


def _tokens(text: str) -> list[_Token]:
    out: list[_Token] = []
    line, pos = 1, 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            if text.startswith("/*", pos):
                raise ReplayError(f"line {line}: a /* comment that is never closed")
            bad = text[pos : text.find("\n", pos) if "\n" in text[pos:] else len(text)]
            raise ReplayError(f"line {line}: {bad.strip()}: unexpected character {text[pos]!r}")
        kind = m.lastgroup
        assert kind is not None
        if kind in ("number", "name", "punct"):
            out.append(_Token(kind, m.group(), line, m.start(), m.end()))
        line += m.group().count("\n")
        pos = m.end()
    return out


class _Parser:
    """Recursive descent over the tokens of one listing."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.tokens = _tokens(text)
        self.i = 0

    def statements(self) -> list[Statement]:
        out = []
        while self.i < len(self.tokens):
            out.append(self.statement())
        return out

    # --- one statement

    def statement(self) -> Statement:
        first = self.i
        head = self.tokens[first]
        try:
            if head.kind != "name":
                raise _Malformed("expected a function name")
            self.i += 1
            self.expect("(")
            args: list[Arg] = []
            if not self.at(")"):
                args.append(self.arg())
                while self.at(","):
                    self.i += 1
                    args.append(self.arg())
            self.expect(")")
            self.expect(";")
        except _Malformed as e:
            raise ReplayError(
                f"line {head.line}: {self.rest_of_statement(first)}: malformed statement ({e})"
            ) from None
        source = self.text[head.start : self.tokens[self.i - 1].end]
        return Statement(head.line, head.text, tuple(args), source)

    def rest_of_statement(self, first: int) -> str:
        """The statement's text from ``first`` to its ``;`` (or the end of its line)."""
        start = self.tokens[first].start
        end = self.text.find(";", start)
        newline = self.text.find("\n", start)
        if end < 0 or (0 <= newline < end):
            end = newline if newline >= 0 else len(self.text)
        else:
            end += 1
        return self.text[start:end].strip()

    # --- arguments

    def arg(self) -> Arg:
        tok = self.peek()
        if tok.text == "(":
            return self.array()
        if tok.kind == "number" or tok.text == "-":
            value = self.number()
            if self.at("/"):
                self.i += 1
                divisor = self.number()
                if divisor.value == 0.0:
                    raise _Malformed(f"division by zero in {value.text} / {divisor.text}")
                return Number(f"{value.text} / {divisor.text}", value.value / divisor.value)
            return value
        if tok.kind == "name":
            if tok.text.startswith("GL_"):
                names = [self.gl_name()]
                while self.at("|"):
                    self.i += 1
                    names.append(self.gl_name())
                value = 0
                for name in names:
                    value |= _gl_value(name)
                return Enum(" | ".join(names), value)
            self.i += 1
            if tok.text not in DATA:
                raise _Malformed(
                    f"unknown name {tok.text!r}: expected a number, a GL_ name, an array "
                    f"or one of {', '.join(DATA)}"
                )
            return Data(tok.text)
        raise _Malformed(f"unexpected {tok.text!r}")

    def number(self) -> Number:
        sign = 1.0
        prefix = ""
        if self.at("-"):
            self.i += 1
            sign, prefix = -1.0, "-"
        tok = self.peek()
        if tok.kind != "number":
            raise _Malformed(f"expected a number, got {tok.text!r}")
        self.i += 1
        return Number(prefix + tok.text, sign * float(tok.text.rstrip("f")))

    def gl_name(self) -> str:
        tok = self.peek()
        if tok.kind != "name" or not tok.text.startswith("GL_"):
            raise _Malformed(f"expected a GL_ name, got {tok.text!r}")
        self.i += 1
        _gl_value(tok.text)
        return tok.text

    def array(self) -> Array:
        self.expect("(")
        double = self.at("GLdouble")
        for part in ("GLdouble" if double else "GLfloat", "[", "]", ")", "{"):
            self.expect(part)
        values = [self.number().value]
        while self.at(","):
            self.i += 1
            values.append(self.number().value)
        self.expect("}")
        if double:
            return Array(tuple(values), double=True)
        return Array(tuple(float(v) for v in np.asarray(values, dtype=np.float32)))

    # --- tokens

    def peek(self) -> _Token:
        if self.i >= len(self.tokens):
            raise _Malformed("the text ends inside it")
        return self.tokens[self.i]

    def at(self, text: str) -> bool:
        return self.i < len(self.tokens) and self.tokens[self.i].text == text

    def expect(self, text: str) -> None:
        tok = self.peek()
        if tok.text != text:
            raise _Malformed(f"expected {text!r}, got {tok.text!r}")
        self.i += 1


class _Malformed(Exception):
    """Inside the parser: what is wrong, before the line and statement are added."""


def _gl_value(name: str) -> int:
    if GL is None:
        raise _Malformed(f"cannot resolve {name}: PyOpenGL is not installed")
    value = getattr(GL, name, None)
    if value is None or isinstance(value, bool) or not isinstance(value, int):
        raise _Malformed(f"unknown GL name {name}")
    return int(value)


def parse(text: str) -> list[Statement]:
    """The statements of a listing, in order; :class:`ReplayError` names the line
    and the statement of the first one that does not parse."""
    return _Parser(text).statements()


# ------------------------------------------------------------ the GLU matrices


def glu_perspective(fovy: float, aspect: float, near: float, far: float) -> np.ndarray:
    """gluPerspective's matrix (row-major, float64; GLU 1.3 section 4.1):
    f = cot(fovy / 2) and rows (f/aspect, 0, 0, 0), (0, f, 0, 0),
    (0, 0, (far + near)/(near - far), 2 far near/(near - far)), (0, 0, -1, 0)."""
    f = 1.0 / math.tan(math.radians(fovy) / 2.0)
    return np.array(
        [
            [f / aspect, 0.0, 0.0, 0.0],
            [0.0, f, 0.0, 0.0],
            [0.0, 0.0, (far + near) / (near - far), 2.0 * far * near / (near - far)],
            [0.0, 0.0, -1.0, 0.0],
        ]
    )


def glu_look_at(eye: np.ndarray, center: np.ndarray, up: np.ndarray) -> np.ndarray:
    """gluLookAt's matrix (row-major, float64; GLU 1.3 section 4.1): f the unit
    vector from the eye to the center, s = f x up, u = s x f; rows s, u, -f,
    then a translation by -eye.

    The specification leaves s unnormalized (its length is the sine of the angle
    between f and up), which would scale x whenever up is not perpendicular to
    the line of sight; GLU's sample implementation normalizes s, and so does this
    (u is then a unit vector up to rounding, and is normalized too)."""
    f = _unit(center - eye)
    s = _unit(np.cross(f, _unit(up)))
    u = _unit(np.cross(s, f))
    m = np.identity(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    t = np.identity(4)
    t[:3, 3] = -eye
    return m @ t


def _unit(v: np.ndarray) -> np.ndarray:
    n = math.sqrt(float(np.dot(v, v)))
    return v / n if n > 0.0 else v


# ------------------------------------------------------------------ executing

# Argument kinds: e a GL_ name, i an integer (a whole number or a GL_ name),
# n a number, a an array literal, d one of DATA.
_SIGNATURES: dict[str, str] = {
    "glViewport": "iiii",
    "glClearColor": "nnnn",
    "glClear": "e",
    "glEnable": "e",
    "glDisable": "e",
    "glDepthFunc": "e",
    "glMatrixMode": "e",
    "glLoadIdentity": "",
    "glLoadMatrixf": "a",
    "glMultMatrixf": "a",
    "glPushMatrix": "",
    "glPopMatrix": "",
    "glOrtho": "nnnnnn",
    "gluPerspective": "nnnn",
    "gluLookAt": "nnnnnnnnn",
    "glLightfv": "eea",
    "glLightf": "een",
    "glLightModelfv": "ea",
    "glLightModeli": "ei",
    "glFogi": "ei",
    "glFogfv": "ea",
    "glFogf": "en",
    "glShadeModel": "e",
    "glMaterialfv": "eea",
    "glMaterialf": "een",
    "glColorMaterial": "ee",
    "glColor4f": "nnnn",
    "glFrontFace": "e",
    "glCullFace": "e",
    "glEnableClientState": "e",
    "glDisableClientState": "e",
    "glVertexPointer": "ieid",
    "glNormalPointer": "eid",
    "glColorPointer": "ieid",
    "glTexCoordPointer": "ieid",
    "glDrawElements": "eied",
    "glActiveTexture": "e",
    "glClientActiveTexture": "e",
    "glBindTexture": "ed",
    "glPixelStorei": "ei",
    "glTexImage2D": "eieiiieed",
    "glTexParameteri": "eei",
    "glTexParameterf": "een",
    "glTexParameterfv": "eea",
    "glGenerateMipmap": "e",
    "glTexEnvi": "eei",
    "glTexEnvf": "een",
    "glTexEnvfv": "eea",
    "glTexGeni": "eei",
    "glTexGenfv": "eea",
    "glAlphaFunc": "en",
    "glDepthMask": "e",
    "glBlendFuncSeparate": "eeee",
    "glBlendEquationSeparate": "ee",
    "glBlendColor": "nnnn",
    "glColorMask": "eeee",
    "glClipPlane": "eD",
    "glLineWidth": "n",
    "glPointSize": "n",
    "glPolygonMode": "ee",
    "glPolygonOffset": "nn",
    "glNormal3f": "nnn",
    "glEdgeFlagPointer": "id",
}
_KINDS = {
    "e": "a GL_ name",
    "i": "an integer",
    "n": "a number",
    "a": "a (GLfloat[]){...} array",
    "D": "a (GLdouble[]){...} array",
    "d": f"one of {', '.join(DATA)}",
}


def _fits(kind: str, arg: Arg) -> bool:
    if kind == "e":
        return isinstance(arg, Enum)
    if kind == "i":
        return isinstance(arg, Enum) or (isinstance(arg, Number) and arg.value.is_integer())
    if kind == "n":
        return isinstance(arg, Number)
    if kind == "a":
        return isinstance(arg, Array) and not arg.double
    if kind == "D":
        return isinstance(arg, Array) and arg.double
    return isinstance(arg, Data)


def _value(arg: Arg) -> Any:
    if isinstance(arg, Enum):
        return arg.value
    if isinstance(arg, Number):
        return arg.value
    if isinstance(arg, Array):
        return np.asarray(arg.values, dtype=np.float64 if arg.double else np.float32)
    return arg.name


class _Refused(Exception):
    """Inside the interpreter: why a well-formed statement cannot be replayed."""


class _Replay:
    """The state of one replay: which object the vertex data belong to (the
    number of draws so far), the arrays handed to GL (kept alive until the end)
    and the texture names made for ``texture``."""

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self.drawn = 0
        self.keep: list[np.ndarray] = []
        self.textures: list[int] = []
        self.unit = 0  # the active texture unit
        self._meshes: dict[int, VertexArrays] = {}

    # --- the data of the object being set up

    def object(self) -> Any:
        if self.drawn >= len(self.scene.objects):
            raise _Refused(f"the scene has only {len(self.scene.objects)} objects")
        return self.scene.objects[self.drawn]

    def mesh(self) -> VertexArrays:
        mesh = self._meshes.get(self.drawn)
        if mesh is None:
            obj = self.object()
            mesh = build_mesh(obj, obj.shading_mode(self.scene.shading))
            self._meshes[self.drawn] = mesh
        return mesh

    def array(self, name: str) -> np.ndarray:
        mesh = self.mesh()
        field = {"positions": "positions", "normals": "normals", "colors": "colors"}.get(
            name, "uv" + name[len("texcoords") :] if name.startswith("texcoords") else "indices"
        )
        data = getattr(mesh, field)
        if data is None:
            raise _Refused(f"objects[{self.drawn}] has no {name}")
        dtype = np.uint32 if name == "indices" else np.float32
        data = np.ascontiguousarray(data, dtype=dtype)
        self.keep.append(data)
        return data

    # --- the calls that need more than passing their arguments on

    def pointer(self, fn: Callable[..., None], expected: str, args: list[Any]) -> None:
        *head, name = args
        if expected == "texcoords" and name in DATA and name.startswith("texcoords"):
            expected = name  # any set of texture coordinates
        if name != expected:
            raise _Refused(f"expected {expected} as its array, got {name}")
        data = self.array(name)
        size = head[0] if len(head) == 3 else 3  # glNormalPointer has no size
        gl_type, stride = head[-2], head[-1]
        if size != data.shape[1] or gl_type != GL.GL_FLOAT or stride != 0:
            raise _Refused(
                f"{name} of objects[{self.drawn}] are {data.shape[1]} tightly packed "
                "GL_FLOAT values a vertex"
            )
        fn(*[int(v) for v in head], data)

    def edge_flags(self, args: list[Any]) -> None:
        """glEdgeFlagPointer (section 2.6.2): the object's flag per vertex, GLboolean,
        tightly packed."""
        stride, name = args
        if name != "edgeflags" or stride != 0:
            raise _Refused("expected glEdgeFlagPointer(0, edgeflags)")
        flags = self.mesh().vertex_edge_flags
        if flags is None:
            raise _Refused(f"objects[{self.drawn}] has no edge flags")
        data = np.ascontiguousarray(flags, dtype=np.uint8)
        self.keep.append(data)
        GL.glEdgeFlagPointer(0, data)

    def draw(self, args: list[Any]) -> None:
        mode, count, gl_type, name = args
        if name != "indices":
            raise _Refused(f"expected indices as its array, got {name}")
        indices = self.array("indices")
        if count != indices.size or gl_type != GL.GL_UNSIGNED_INT:
            raise _Refused(f"objects[{self.drawn}] has {indices.size} GL_UNSIGNED_INT indices")
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)
        GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, 0)
        GL.glDrawElements(int(mode), int(count), int(gl_type), indices)
        self.drawn += 1

    def bind_texture(self, args: list[Any]) -> None:
        target, name = args
        if name != "texture":
            raise _Refused(f"expected texture as the texture name, got {name}")
        self.object()
        texture = int(GL.glGenTextures(1))
        self.textures.append(texture)
        GL.glBindTexture(int(target), texture)

    def active_texture(self, args: list[Any]) -> None:
        (unit,) = args
        self.unit = int(unit) - GL.GL_TEXTURE0
        GL.glActiveTexture(int(unit))

    def tex_image(self, args: list[Any]) -> None:
        """glTexImage2D of the active unit's texture: ``texels`` are the RGBA8 texels
        of that unit's level (a 2D texture, bottom row first) or cube face (top row
        first, as its file stores it) that the target and level name."""
        *head, name = args
        if name != "texels":
            raise _Refused(f"expected texels as its pixels, got {name}")
        obj = self.object()
        unit = self.unit
        if unit >= len(obj.textures) or obj.textures[unit] is None:
            raise _Refused(f"objects[{self.drawn}] has no texture on unit {unit}")
        texels = unit_texels(obj, unit)
        target, level, internal, width, height, border, fmt, gl_type = head
        faces = [int(getattr(GL, f"GL_TEXTURE_CUBE_MAP_{s}")) for s in _FACES]
        if texels.target == "cube":
            if int(target) not in faces or level != 0:
                raise _Refused(f"unit {unit} of objects[{self.drawn}] is a cube map")
            pixels = texels.images[faces.index(int(target))][::-1]
        else:
            if int(target) != GL.GL_TEXTURE_2D or not 0 <= level < len(texels.images):
                raise _Refused(
                    f"unit {unit} of objects[{self.drawn}] has levels 0 to "
                    f"{len(texels.images) - 1} of a 2D texture"
                )
            pixels = texels.images[int(level)]
        h, w = pixels.shape[:2]
        if (width, height) != (w, h) or (fmt, gl_type) != (GL.GL_RGBA, GL.GL_UNSIGNED_BYTE):
            raise _Refused(
                f"the texels of objects[{self.drawn}] unit {unit} level {int(level)} are "
                f"{w} x {h} GL_RGBA GL_UNSIGNED_BYTE"
            )
        data = np.ascontiguousarray(pixels)
        self.keep.append(data)
        GL.glTexImage2D(*[int(v) for v in head], data)

    def matrix(self, fn: Callable[..., None], values: np.ndarray) -> None:
        if values.size != 16:
            raise _Refused(f"expected 16 values (a 4x4 matrix), got {values.size}")
        fn(values)

    def vector(self, fn: Callable[..., None], args: list[Any]) -> None:
        """glLightfv, glMaterialfv, glFogfv, glLightModelfv, glTexEnvfv: four
        values, three for GL_SPOT_DIRECTION (table 2.10)."""
        *head, values = args
        want = 3 if GL is not None and head[-1] == GL.GL_SPOT_DIRECTION else 4
        if values.size != want:
            raise _Refused(f"expected {want} values, got {values.size}")
        fn(*[int(v) for v in head], values)

    def clip_plane(self, args: list[Any]) -> None:
        """glClipPlane (section 2.12): four GLdouble values; the plane may be named
        GL_CLIP_PLANEi or GL_CLIP_DISTANCEi, as a trace may show it (one value)."""
        plane, values = args
        if values.size != 4:
            raise _Refused(f"expected 4 values, got {values.size}")
        GL.glClipPlane(int(plane), values)

    def finish(self) -> None:
        if self.drawn != len(self.scene.objects):
            raise ReplayError(
                f"the listing draws {self.drawn} objects; the scene has {len(self.scene.objects)}"
            )

    def release(self) -> None:
        if self.textures:
            GL.glDeleteTextures(len(self.textures), self.textures)
            self.textures = []


def _handlers(r: _Replay) -> dict[str, Callable[[list[Any]], None]]:
    def ints(fn: Callable[..., None]) -> Callable[[list[Any]], None]:
        return lambda a: fn(*[int(v) for v in a])

    def floats(fn: Callable[..., None]) -> Callable[[list[Any]], None]:
        return lambda a: fn(*[float(v) for v in a])

    def enum_then_number(fn: Callable[..., None]) -> Callable[[list[Any]], None]:
        return lambda a: fn(*[int(v) for v in a[:-1]], float(a[-1]))

    def perspective(a: list[Any]) -> None:
        GL.glMultMatrixd(np.ascontiguousarray(glu_perspective(*a).T))

    def look_at(a: list[Any]) -> None:
        eye, center, up = (np.array(a[k : k + 3], dtype=np.float64) for k in (0, 3, 6))
        GL.glMultMatrixd(np.ascontiguousarray(glu_look_at(eye, center, up).T))

    def color_material(a: list[Any]) -> None:
        # Mesa 22.3 keeps glMaterial values given outside Begin/End pending and
        # copies them into the material again at the draw's flush, re-applying color
        # tracking only where the current color changed: an object with the color
        # of the one before would be drawn with its glMaterial values instead of its
        # color (mesa_context.flush_material says why). The listing is what a correct GL
        # program issues (section 2.14.3); this flush, before tracking starts, makes
        # Mesa honour that order, as the oracle's own drawing does.
        flush_material()
        GL.glColorMaterial(*[int(v) for v in a])

    return {
        "glViewport": ints(GL.glViewport),
        "glClearColor": floats(GL.glClearColor),
        "glClear": ints(GL.glClear),
        "glEnable": ints(GL.glEnable),
        "glDisable": ints(GL.glDisable),
        "glDepthFunc": ints(GL.glDepthFunc),
        "glMatrixMode": ints(GL.glMatrixMode),
        "glLoadIdentity": lambda a: GL.glLoadIdentity(),
        "glLoadMatrixf": lambda a: r.matrix(GL.glLoadMatrixf, a[0]),
        "glMultMatrixf": lambda a: r.matrix(GL.glMultMatrixf, a[0]),
        "glPushMatrix": lambda a: GL.glPushMatrix(),
        "glPopMatrix": lambda a: GL.glPopMatrix(),
        "glOrtho": floats(GL.glOrtho),
        "gluPerspective": perspective,
        "gluLookAt": look_at,
        "glLightfv": lambda a: r.vector(GL.glLightfv, a),
        "glLightf": enum_then_number(GL.glLightf),
        "glLightModelfv": lambda a: r.vector(GL.glLightModelfv, a),
        "glLightModeli": ints(GL.glLightModeli),
        "glFogi": ints(GL.glFogi),
        "glFogfv": lambda a: r.vector(GL.glFogfv, a),
        "glFogf": enum_then_number(GL.glFogf),
        "glShadeModel": ints(GL.glShadeModel),
        "glMaterialfv": lambda a: r.vector(GL.glMaterialfv, a),
        "glMaterialf": enum_then_number(GL.glMaterialf),
        "glColorMaterial": color_material,
        "glColor4f": floats(GL.glColor4f),
        "glFrontFace": ints(GL.glFrontFace),
        "glCullFace": ints(GL.glCullFace),
        "glEnableClientState": ints(GL.glEnableClientState),
        "glDisableClientState": ints(GL.glDisableClientState),
        "glVertexPointer": lambda a: r.pointer(GL.glVertexPointer, "positions", a),
        "glNormalPointer": lambda a: r.pointer(GL.glNormalPointer, "normals", a),
        "glColorPointer": lambda a: r.pointer(GL.glColorPointer, "colors", a),
        "glTexCoordPointer": lambda a: r.pointer(GL.glTexCoordPointer, "texcoords", a),
        "glDrawElements": r.draw,
        "glActiveTexture": r.active_texture,
        "glClientActiveTexture": ints(GL.glClientActiveTexture),
        "glBindTexture": r.bind_texture,
        "glPixelStorei": ints(GL.glPixelStorei),
        "glTexImage2D": r.tex_image,
        "glTexParameteri": ints(GL.glTexParameteri),
        "glTexParameterf": enum_then_number(GL.glTexParameterf),
        "glTexParameterfv": lambda a: r.vector(GL.glTexParameterfv, a),
        "glGenerateMipmap": ints(GL.glGenerateMipmap),
        "glTexEnvi": ints(GL.glTexEnvi),
        "glTexEnvf": enum_then_number(GL.glTexEnvf),
        "glTexEnvfv": lambda a: r.vector(GL.glTexEnvfv, a),
        "glTexGeni": ints(GL.glTexGeni),
        "glTexGenfv": lambda a: r.vector(GL.glTexGenfv, a),
        "glAlphaFunc": enum_then_number(GL.glAlphaFunc),
        "glDepthMask": ints(GL.glDepthMask),
        "glBlendFuncSeparate": ints(GL.glBlendFuncSeparate),
        "glBlendEquationSeparate": ints(GL.glBlendEquationSeparate),
        "glBlendColor": floats(GL.glBlendColor),
        "glColorMask": ints(GL.glColorMask),
        "glClipPlane": r.clip_plane,
        "glLineWidth": floats(GL.glLineWidth),
        "glPointSize": floats(GL.glPointSize),
        "glPolygonMode": ints(GL.glPolygonMode),
        "glPolygonOffset": floats(GL.glPolygonOffset),
        "glNormal3f": floats(GL.glNormal3f),
        "glEdgeFlagPointer": r.edge_flags,
    }


def check(statements: list[Statement]) -> None:
    """Refuse an unknown function or arguments of the wrong number or kind, naming
    the line and the statement, before anything is issued."""
    for st in statements:
        kinds = _SIGNATURES.get(st.name)
        if kinds is None:
            raise ReplayError(f"line {st.line}: {st.text}: unknown function {st.name}")
        if len(st.args) != len(kinds):
            raise ReplayError(
                f"line {st.line}: {st.text}: {st.name} takes {len(kinds)} arguments, "
                f"got {len(st.args)}"
            )
        for k, (kind, arg) in enumerate(zip(kinds, st.args), start=1):
            if not _fits(kind, arg):
                raise ReplayError(
                    f"line {st.line}: {st.text}: argument {k} of {st.name}: expected {_KINDS[kind]}"
                )


def execute(statements: list[Statement], scene: Scene) -> None:
    """Issue ``statements`` in the current (compatibility-profile) context, with
    ``scene``'s vertex data and texels for the names of :data:`DATA`. A GL error
    (OpenGL 2.1 section 2.5) is a RenderError naming the line, the statement, the
    GL function and the error: ``line 12: glShadeModel(GL_TEXTURE_2D);: the legacy
    oracle's glShadeModel failed: GL_INVALID_ENUM``."""
    check(statements)
    r = _Replay(scene)
    handlers = _handlers(r)
    try:
        for st in statements:
            try:
                handlers[st.name]([_value(a) for a in st.args])
            except _Refused as e:
                raise ReplayError(f"line {st.line}: {st.text}: {e}") from None
            except GLError as e:
                raise RenderError(
                    f"line {st.line}: {st.text}: the legacy oracle's {gl_failure(e)}"
                ) from None
        r.finish()
    finally:
        r.release()
