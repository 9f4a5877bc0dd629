"""A Sphinx extension: read the package's docstrings as the plain text they are written in.

The docstrings write absolute values and norms as ``|q|``, ``<|u_q|^2>`` (docs/notation.md);
reStructuredText would read ``|q|`` as a substitution reference, which the package never uses.
Before autodoc parses a docstring, every ``|`` outside inline literals and literal blocks is
escaped, so that it prints as written.
"""

from __future__ import annotations

import re

#: inline literals and roles (``x``, `x`, :role:`x`), which keep their bars as they are
_LITERAL = re.compile(r"(``.+?``|:[\w:]+:`[^`]*`|`[^`]*`_?)")


def _escape(line: str) -> str:
    parts = _LITERAL.split(line)
    return "".join(p if i % 2 else p.replace("|", r"\|") for i, p in enumerate(parts))


def escape_bars(lines: list[str]) -> list[str]:
    """The docstring's ``lines`` with each bar of running text escaped (literal blocks,
    introduced by a line ending in ``::``, and doctest lines are left alone)."""
    out, literal_indent, opener = [], None, None
    for line in lines:
        indent = len(line) - len(line.lstrip())
        if literal_indent is not None and line.strip() and indent <= literal_indent:
            literal_indent = None
        if literal_indent is None and opener is not None and line.strip():
            literal_indent, opener = (opener, None) if indent > opener else (None, None)
        if literal_indent is not None or line.lstrip().startswith(">>>"):
            out.append(line)
        else:
            out.append(_escape(line))
        if literal_indent is None and line.rstrip().endswith("::"):
            opener = indent
    return out


def _process(app, what, name, obj, options, lines: list[str]) -> None:
    lines[:] = escape_bars(lines)


def setup(app):
    app.connect("autodoc-process-docstring", _process)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
