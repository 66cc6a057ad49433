"""A small GLSL preprocessor that keeps comments: one variant's source, resolved.

The renderer hands the GL compiler an assembled source (``shaders.assemble``):
the key's ``#define`` lines, ``#line`` markers and the shared GLSL with its
``#if`` blocks. :func:`resolve` runs the preprocessor's job in Python (GLSL ES
3.00 section 3.4, the C preprocessor's rules): conditionals are decided,
object-like and function-like macros expanded, ``#define``/``#undef``/
``#line`` lines consumed. Unlike a compiler's preprocessor it leaves the
comments where they are, so the result reads like the source it came from.

Limits, checked: a function-like macro's arguments must be on the line that
names it, and a name in an ``#if`` expression must be defined (GLSL ES gives an
error there rather than C's 0).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ..errors import FixedFuncError

_IDENT = re.compile(r"[A-Za-z_]\w*")
_TOKEN = re.compile(r"[A-Za-z_]\w*|\d+[uU]?|&&|\|\||==|!=|<=|>=|<<|>>|\S")


class PreprocessError(FixedFuncError):
    """A construct :func:`resolve` does not handle, or a malformed directive."""


@dataclass(frozen=True)
class Macro:
    name: str
    params: tuple[str, ...] | None  # None: object-like
    body: str


def _split_comment(line: str, in_block: bool) -> tuple[list[tuple[str, bool]], bool]:
    """``line`` cut into (text, is_comment) pieces; whether a /* */ comment is
    still open at its end."""
    pieces: list[tuple[str, bool]] = []
    i = 0
    while i < len(line):
        if in_block:
            end = line.find("*/", i)
            if end < 0:
                pieces.append((line[i:], True))
                return pieces, True
            pieces.append((line[i : end + 2], True))
            i = end + 2
            in_block = False
            continue
        line_c = line.find("//", i)
        block_c = line.find("/*", i)
        starts = [p for p in (line_c, block_c) if p >= 0]
        if not starts:
            pieces.append((line[i:], False))
            break
        start = min(starts)
        if start > i:
            pieces.append((line[i:start], False))
        if start == line_c:
            pieces.append((line[start:], True))
            break
        in_block = True
        i = start
        end = line.find("*/", i + 2)
        if end < 0:
            pieces.append((line[i:], True))
            return pieces, True
        pieces.append((line[i : end + 2], True))
        i = end + 2
        in_block = False
    return pieces, in_block


class _Expander:
    def __init__(self, macros: dict[str, Macro]) -> None:
        self.macros = macros

    def expand(self, text: str, hidden: frozenset[str] = frozenset()) -> str:
        """``text`` with every macro expanded, rescanned (C's rules, with the
        names being expanded hidden from their own bodies)."""
        out: list[str] = []
        i = 0
        while i < len(text):
            m = _IDENT.match(text, i)
            if m is None or (i > 0 and (text[i - 1].isalnum() or text[i - 1] == "_")):
                if m is not None:  # the tail of a number or a longer word
                    out.append(m.group(0))
                    i = m.end()
                else:
                    out.append(text[i])
                    i += 1
                continue
            name = m.group(0)
            macro = self.macros.get(name)
            if macro is None or name in hidden:
                out.append(name)
                i = m.end()
                continue
            if macro.params is None:
                out.append(self.expand(macro.body, hidden | {name}))
                i = m.end()
                continue
            j = m.end()
            while j < len(text) and text[j] in " \t":
                j += 1
            if j >= len(text) or text[j] != "(":
                out.append(name)  # a function-like macro's name alone is not a call
                i = m.end()
                continue
            args, end = _arguments(text, j, name)
            if len(args) != len(macro.params) and not (macro.params == () and args == [""]):
                raise PreprocessError(
                    f"macro {name} takes {len(macro.params)} arguments, got {len(args)}"
                )
            expanded_args = [self.expand(a.strip(), hidden) for a in args]
            body = _substitute(macro.body, dict(zip(macro.params, expanded_args)))
            out.append(self.expand(body, hidden | {name}))
            i = end
        return "".join(out)


def _arguments(text: str, open_paren: int, name: str) -> tuple[list[str], int]:
    depth = 0
    args: list[str] = []
    current: list[str] = []
    for k in range(open_paren, len(text)):
        c = text[k]
        if c == "(":
            depth += 1
            if depth == 1:
                continue
        elif c == ")":
            depth -= 1
            if depth == 0:
                args.append("".join(current))
                return args, k + 1
        elif c == "," and depth == 1:
            args.append("".join(current))
            current = []
            continue
        current.append(c)
    raise PreprocessError(f"the arguments of macro {name} must end on the line that names it")


def _substitute(body: str, values: dict[str, str]) -> str:
    return _IDENT.sub(lambda m: values.get(m.group(0), m.group(0)), body)


def _parse_define(rest: str) -> Macro:
    m = re.match(r"([A-Za-z_]\w*)(\(([^)]*)\))?\s*(.*)$", rest, re.S)
    if m is None:
        raise PreprocessError(f"malformed #define {rest!r}")
    params = None
    if m.group(2) is not None:
        params = tuple(p.strip() for p in m.group(3).split(",") if p.strip())
    return Macro(m.group(1), params, m.group(4).strip())


def _evaluate(expr: str, expander: _Expander) -> bool:
    """An #if expression: ``defined`` first, then macros, then integer arithmetic."""

    def is_defined(m: re.Match[str]) -> str:
        return "1" if m.group(1) in expander.macros else "0"

    expr = re.sub(r"\bdefined\s*\(\s*([A-Za-z_]\w*)\s*\)", is_defined, expr)
    expr = re.sub(r"\bdefined\s+([A-Za-z_]\w*)", is_defined, expr)
    expr = expander.expand(expr)
    python: list[str] = []
    for tok in _TOKEN.findall(expr):
        if tok[0].isdigit():
            python.append(tok.rstrip("uU"))
        elif tok in ("true", "false"):
            python.append("1" if tok == "true" else "0")
        elif _IDENT.fullmatch(tok):
            raise PreprocessError(f"undefined name {tok} in #if {expr.strip()}")
        elif tok == "&&":
            python.append(" and ")
        elif tok == "||":
            python.append(" or ")
        elif tok == "!":
            python.append(" not ")
        elif tok in ("==", "!=", "<", ">", "<=", ">=", "(", ")", "+", "-", "*", "%", "<<", ">>"):
            python.append(tok)
        elif tok == "/":
            python.append("//")
        else:
            raise PreprocessError(f"cannot evaluate #if {expr.strip()}")
    try:
        return bool(eval("".join(python), {"__builtins__": {}}, {}))  # noqa: S307 - digits and operators only
    except Exception:
        raise PreprocessError(f"cannot evaluate #if {expr.strip()}") from None


def _logical_lines(source: str) -> list[str]:
    """Lines, with backslash-newline continuations joined (section 3.1)."""
    return source.replace("\\\n", "").split("\n")


def resolve(source: str) -> str:
    """``source`` preprocessed, comments kept: conditionals decided, macros
    expanded, ``#define``/``#undef``/``#line`` consumed. ``#version``,
    ``#extension`` and ``#pragma`` lines stay. Runs of blank lines left by
    removed blocks shrink to one."""
    macros: dict[str, Macro] = {}
    expander = _Expander(macros)
    # each level: (this branch is taken, some branch of this #if was taken, parent active)
    stack: list[tuple[bool, bool, bool]] = []
    active = True
    in_block = False
    out: list[str] = []
    for line in _logical_lines(source):
        stripped = line.strip()
        if not in_block and stripped.startswith("#"):
            pieces, _ = _split_comment(stripped, False)
            directive = "".join(t for t, is_comment in pieces if not is_comment).strip()
            m = re.match(r"#\s*(\w+)\s*(.*)$", directive, re.S)
            word, rest = (m.group(1), m.group(2).strip()) if m else ("", "")
            if word in ("if", "ifdef", "ifndef"):
                if not active:
                    stack.append((False, True, False))
                else:
                    if word == "if":
                        taken = _evaluate(rest, expander)
                    else:
                        taken = (rest.split()[0] in macros) == (word == "ifdef")
                    stack.append((taken, taken, True))
                    active = taken
                continue
            if word in ("elif", "else"):
                if not stack:
                    raise PreprocessError(f"#{word} without #if")
                _, done, parent = stack[-1]
                taken = parent and not done and (word == "else" or _evaluate(rest, expander))
                stack[-1] = (taken, done or taken, parent)
                active = taken
                continue
            if word == "endif":
                if not stack:
                    raise PreprocessError("#endif without #if")
                stack.pop()
                active = stack[-1][0] if stack else True
                continue
            if not active:
                continue
            if word == "define":
                macro = _parse_define(rest)
                macros[macro.name] = macro
                while out and out[-1].lstrip().startswith("//"):
                    out.pop()  # the comment that explains the #define goes with it
                continue
            if word == "undef":
                macros.pop(rest.split()[0], None)
                continue
            if word == "line":
                continue
            if word == "error":
                raise PreprocessError(f"#error {rest}")
            out.append(line)  # version, extension, pragma
            continue
        pieces, in_block = _split_comment(line, in_block)
        if not active:
            continue
        out.append(_split_statements(pieces, expander))
    if stack:
        raise PreprocessError("#if without #endif")
    return _squeeze_blank_lines(out)


def _split_statements(pieces: list[tuple[str, bool]], expander: _Expander) -> str:
    """One line's code expanded, its comments kept; where an expansion made
    several statements of one line (``FOR_EACH_LIGHT(ADD_LIGHT)``), one per line
    at the line's indentation, a trailing comment after the last."""
    code = [(expander.expand(p), p) for p, is_comment in pieces if not is_comment]
    if len(code) != 1 or code[0][0].count(";") <= max(1, code[0][1].count(";")):
        return "".join(p if is_comment else expander.expand(p) for p, is_comment in pieces)
    text = code[0][0]
    indent = text[: len(text) - len(text.lstrip())]
    statements: list[str] = []
    depth = 0
    current: list[str] = []
    for c in text.strip():
        current.append(c)
        if c in "({[":
            depth += 1
        elif c in ")}]":
            depth -= 1
        elif c == ";" and depth == 0:
            statements.append("".join(current).strip())
            current = []
    if "".join(current).strip():
        statements.append("".join(current).strip())
    lines = [indent + s for s in statements]
    comments = "".join(p for p, is_comment in pieces if is_comment)
    if comments:
        lines[-1] += "  " + comments
    return "\n".join(lines)


def _squeeze_blank_lines(lines: list[str]) -> str:
    out: list[str] = []
    for line in lines:
        line = line.rstrip()
        if not line and (not out or not out[-1]):
            continue
        out.append(line)
    while out and not out[-1]:
        out.pop()
    return "\n".join(out) + "\n"


# ------------------------------------------------ folding constant branches

_IF = re.compile(r"^(\s*)(\} else )?if \((.*)\) \{\s*(//.*)?$")
_CONSTANT_TOKEN = re.compile(r"true|false|\d+|&&|\|\||==|!=|<=|>=|[<>!()]")
_TERNARY = re.compile(r"\b(true|false) \? ([\w.\[\]]+) : ([\w.\[\]]+)")


def _constant(expr: str) -> bool | None:
    """The value of a condition made of literals only (``0 != 0``, ``true && true``),
    else None."""
    tokens = _TOKEN.findall(expr)
    if not tokens or any(not _CONSTANT_TOKEN.fullmatch(t) for t in tokens):
        return None
    if "".join(tokens) != re.sub(r"\s+", "", expr):
        return None
    python = []
    for t in tokens:
        python.append(
            {"true": "1", "false": "0", "&&": " and ", "||": " or ", "!": " not "}.get(t, t)
        )
    try:
        return bool(eval("".join(python), {"__builtins__": {}}, {}))  # noqa: S307 - literals only
    except Exception:
        return None


def _code(line: str) -> str:
    return line.split("//", 1)[0]


def _block_end(lines: list[str], start: int) -> int:
    """The line that closes the block opened at the end of ``lines[start]``."""
    depth = 1
    for k in range(start + 1, len(lines)):
        code = _code(lines[k])
        for c in code:
            if c == "{":
                depth += 1
            elif c == "}":
                depth -= 1
                if depth == 0:
                    return k
    raise PreprocessError("unbalanced braces")


def _dedent(lines: list[str]) -> list[str]:
    return [line[4:] if line.startswith("    ") else line.lstrip() for line in lines]


def fold_constant_branches(text: str) -> str:
    """``if`` statements whose condition the constants decided (``if (false)``,
    ``if (0 != 0)``) replaced by the branch taken, and ``true ? a : b`` by its
    operand: what the compiler folds anyway, left out so the file shows only
    the code this variant runs. Braced ``if`` / ``else if`` / ``else`` chains
    with each brace on the line of its keyword, as ``shaders/*.glsl`` writes them."""
    lines = text.split("\n")
    while True:
        for i, line in enumerate(lines):
            m = _IF.match(line)
            if m is None or m.group(2):
                continue
            value = _constant(m.group(3))
            if value is None:
                continue
            indent, comment = m.group(1), m.group(4)
            end = _block_end(lines, i)
            body = _dedent(lines[i + 1 : end])
            if comment:
                body.insert(0, f"{indent}{comment}")
            closing = lines[end].strip()
            if value:
                # the taken branch replaces the whole chain
                last = end
                while _code(lines[last]).strip() != "}":
                    last = _block_end(lines, last)
                lines[i : last + 1] = body
            elif closing == "}":
                lines[i : end + 1] = []
            elif closing.startswith("} else if ("):
                lines[i : end + 1] = [indent + closing[len("} else ") :]]
            else:  # "} else {"
                last = _block_end(lines, end)
                lines[i : last + 1] = _dedent(lines[end + 1 : last])
            break
        else:
            break
    out = "\n".join(lines)
    while True:
        folded = _TERNARY.sub(lambda m: m.group(2) if m.group(1) == "true" else m.group(3), out)
        if folded == out:
            return folded
        out = folded
