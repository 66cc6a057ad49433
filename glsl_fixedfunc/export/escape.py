"""Text from outside (a scene file's path, ``Scene.source``) made safe for each
language the project writes.

A path may hold anything but NUL: newlines, ``*/``, quotes, ``</script>``,
``<!--``, ``#``, backticks, ``](``, lone surrogates (the bytes of a file name
that is not UTF-8, as :func:`os.fsdecode` gives them). Each writer puts such
text through the helper of its language, so that the text stays text: it
cannot end a comment, a string or a heading, start a line, or add an element.

- :func:`printable`: the common step. Control and format characters, line and
  paragraph separators and lone surrogates become backslash escapes (``\\n``,
  ``\\x1b``, ``\\u2028``, ``\\udcff``): the result is one line, encodes as
  UTF-8 and shows every character it hides.
- :func:`c_comment`: text inside a C ``/* */`` comment (the legacy listing).
- :func:`html_text`: HTML text and attribute values (the WebGL 2 page, the
  comparison report).
- :func:`script_json`: JSON inside an HTML ``<script>`` element.
- :func:`markdown_text` and :func:`markdown_code`: Markdown text (a heading, a
  paragraph) and a code span (the export's README).

The GLSL sources carry no outside text (their comments name the variant and
what it compiles in), and ``uniforms.json`` holds the path exactly, through
:func:`json.dumps`, which escapes what JSON needs.
"""

from __future__ import annotations

import html
import json
import re
import unicodedata
from typing import Any

_HIDDEN = frozenset(("Cc", "Cf", "Cs", "Zl", "Zp"))
"""Unicode categories escaped by :func:`printable`: control, format (bidi
overrides, zero-width characters), surrogate, line and paragraph separators."""

_SHORT = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}


def _escape_char(ch: str) -> str:
    short = _SHORT.get(ch)
    if short is not None:
        return short
    code = ord(ch)
    if code < 0x100:
        return f"\\x{code:02x}"
    if code < 0x10000:
        return f"\\u{code:04x}"
    return f"\\U{code:08x}"


def printable(text: str) -> str:
    """``text`` on one line with nothing hidden: every character of the
    categories Cc, Cf, Cs, Zl and Zp as a backslash escape, the rest as it is.

    >>> printable("a\\nb\\u202ec\\udcff")
    'a\\\\nb\\\\u202ec\\\\udcff'
    """
    return "".join(_escape_char(ch) if unicodedata.category(ch) in _HIDDEN else ch for ch in text)


_COMMENT_DELIMITER = re.compile(r"(?<=\*)(?=/)|(?<=/)(?=\*)")


def c_comment(text: str) -> str:
    """``text`` for the inside of a C ``/* */`` comment: :func:`printable`
    (one line, so no line splice either), then a backslash between every ``*``
    and ``/`` that touch, in either order, so that no ``*/`` ends the comment
    and no ``/*`` opens one (``a */ b`` gives ``a *\\/ b``)."""
    return _COMMENT_DELIMITER.sub(r"\\", printable(text))


def html_text(text: str) -> str:
    """``text`` for HTML text or a quoted attribute value: :func:`printable`,
    then ``&``, ``<``, ``>``, ``"`` and ``'`` as character references."""
    return html.escape(printable(text), quote=True)


def script_json(value: Any) -> str:
    """``value`` as compact JSON for the inside of an HTML ``<script>`` element:
    ``<``, ``>`` and ``&`` as ``\\u`` escapes (they occur only inside JSON
    strings, where the escape means the same character), so neither
    ``</script>`` nor ``<!--`` can appear; everything beyond ASCII is escaped
    too (:func:`json.dumps`' default), U+2028 and U+2029 included."""
    text = json.dumps(value, separators=(",", ":"), ensure_ascii=True)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


_ASCII_PUNCTUATION = re.compile(r"([!-/:-@\[-`{-~])")


def markdown_text(text: str) -> str:
    """``text`` for Markdown text (a heading, a paragraph): :func:`printable`,
    so it stays on its line, then a backslash before every ASCII punctuation
    character (CommonMark section 2.4: each such escape stands for the
    character), so that nothing in it is a heading's closing ``#``, emphasis, a
    code span, a link, an HTML tag, an entity or an autolink."""
    return _ASCII_PUNCTUATION.sub(r"\\\1", printable(text))


def markdown_code(text: str) -> str:
    """``text`` as a Markdown code span (CommonMark section 6.1): on one line
    (:func:`printable`), fenced by one backtick more than its longest run of
    backticks, and padded with a space on each side where it begins or ends
    with a backtick or a space (the one space each side that the span strips)."""
    body = printable(text)
    runs = [len(r) for r in re.findall(r"`+", body)]
    fence = "`" * (max(runs, default=0) + 1)
    if not body.strip(" "):
        body = body or " "  # all spaces: the span keeps them as they are
    elif body[:1] in ("`", " ") or body[-1:] in ("`", " "):
        body = f" {body} "
    return f"{fence}{body}{fence}"
