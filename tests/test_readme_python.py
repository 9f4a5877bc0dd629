"""The README's Python blocks run as written (the quick start, the custom writer)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_python_block_runs(index, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)  # whatever a block writes goes here
    exec(compile(BLOCKS[index], f"README.md python block {index}", "exec"), {})
