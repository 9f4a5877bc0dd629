"""A Sphinx extension: the scene-key table, generated from the model families at build time.

A page holding the line ``<!-- openactive:key-table -->`` gets, in its place, the Markdown table
of :func:`openactive.registry.key_table` (the same table the README carries between its
``key-table`` markers), so the documentation never holds a pasted copy.
"""

from __future__ import annotations

MARKER = "<!-- openactive:key-table -->"


def _insert_key_table(app, docname: str, source: list[str]) -> None:
    if MARKER in source[0]:
        from openactive.registry import key_table

        source[0] = source[0].replace(MARKER, key_table())


def setup(app):
    app.connect("source-read", _insert_key_table)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
