"""The project's own files: license, citation, changelog, type marker, version, CLI help."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

import openactive

ROOT = Path(__file__).resolve().parents[1]


def test_license_citation_and_changelog_agree_with_the_package() -> None:
    yaml = pytest.importorskip("yaml")
    assert "MIT License" in (ROOT / "LICENSE").read_text()
    meta = (ROOT / "pyproject.toml").read_text()
    assert 'license = { text = "MIT" }' in meta
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0" and cff["version"] == openactive.__version__
    assert cff["license"] == "MIT"
    study = cff["references"][0]
    assert study["doi"] == "10.1039/d5sm00208g" and "2410.14840" in str(study["identifiers"])
    assert f"## {openactive.__version__}" in (ROOT / "CHANGELOG.md").read_text()


def test_the_package_is_typed() -> None:
    marker = Path(openactive.__file__).with_name("py.typed")
    assert marker.is_file()
    assert '"openactive" = ["py.typed"]' in (ROOT / "pyproject.toml").read_text()


def test_the_help_lists_the_analyses_and_has_no_markup() -> None:
    from openactive.pipeline import DEFAULT_WHAT, WHAT

    def help_of(*argv: str) -> str:
        return subprocess.run([sys.executable, "-m", "openactive.cli", *argv, "--help"],
                              capture_output=True, text=True, check=True).stdout

    text = " ".join(help_of("analyze").split())
    for name in WHAT:
        assert name in text
    assert "default: " + ", ".join(DEFAULT_WHAT) in text and "movie only when asked" in text
    for argv in ((), ("run",), ("resume",), ("analyze",), ("sweep",)):
        assert not re.search(r"``|:func:|:class:", help_of(*argv)), argv
