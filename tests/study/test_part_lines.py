"""The progress lines of a scene's parts run together."""

from __future__ import annotations


def test_parts_run_together_print_labelled_lines() -> None:
    import io

    from openactive.study.scenes import PartLines

    out = io.StringIO()
    lines = PartLines("pabp", out)
    assert not lines.isatty()
    lines.write("sweep: 1/4 done\n")
    lines.write("sweep: 2/4 done\n\n")
    assert out.getvalue() == "[pabp] sweep: 1/4 done\n[pabp] sweep: 2/4 done\n"
