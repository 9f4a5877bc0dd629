"""Data flows one way (docs/architecture.md): scene -> engine -> run -> trajectory ->
analysis -> figures. Read every module's imports (its AST, so nothing is executed) and check
that no layer reaches back up the chain."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: the ground floor: what every layer may use, and which uses no layer above it
GROUND = {"openactive._version", "openactive.errors", "openactive.checks", "openactive.atomic",
          "openactive.crystal", "openactive.units", "openactive.frame", "openactive.trigger",
          "openactive.threads", "openactive.parameters", "openactive.tissue",
          "openactive.run_directory", "openactive.jit"}
UPPER = ("openactive.simulation", "openactive.engine", "openactive.particles",
         "openactive.vertex", "openactive.lattice", "openactive.writers",
         "openactive.trajectory", "openactive.analysis", "openactive.pipeline",
         "openactive.figures", "openactive.summary", "openactive.sweep", "openactive.cli",
         "openactive.theory", "openactive.stability", "openmm", "integrators")

#: layer (module prefix) -> prefixes it must not import
FORBIDDEN = {
    "integrators": ("openactive",),
    "openactive.particles": ("openactive.simulation", "openactive.writers",
                             "openactive.trajectory", "openactive.analysis",
                             "openactive.pipeline", "openactive.figures", "openactive.sweep"),
    "openactive.vertex": ("openmm", "openactive.particles", "openactive.simulation",
                          "openactive.writers", "openactive.trajectory", "openactive.analysis",
                          "openactive.pipeline", "openactive.figures", "openactive.sweep"),
    "openactive.lattice": ("openmm", "openactive.particles", "openactive.simulation",
                           "openactive.writers", "openactive.trajectory",
                           "openactive.analysis", "openactive.pipeline", "openactive.figures"),
    "openactive.theory": ("openmm", "openactive.particles", "openactive.vertex",
                          "openactive.simulation", "openactive.writers",
                          "openactive.analysis", "openactive.pipeline", "openactive.figures"),
    "openactive.writers": ("openactive.simulation", "openactive.analysis",
                           "openactive.pipeline", "openactive.figures", "openactive.sweep"),
    "openactive.trajectory": ("openmm", "openactive.simulation", "openactive.particles",
                              "openactive.vertex", "openactive.lattice", "openactive.analysis",
                              "openactive.pipeline", "openactive.figures"),
    "openactive.analysis": ("openmm", "openactive.simulation", "openactive.particles",
                            "openactive.vertex", "openactive.lattice", "openactive.writers",
                            "openactive.pipeline", "openactive.figures", "openactive.sweep"),
    "openactive.figures": ("openmm", "openactive.simulation", "openactive.particles",
                           "openactive.vertex", "openactive.lattice", "openactive.analysis",
                           "openactive.pipeline", "openactive.sweep"),
    "openactive.scene": UPPER,
    **{g: UPPER for g in GROUND},
}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
            out.update(f"{node.module}.{alias.name}" for alias in node.names)
    return out


MODULES = sorted(p for d in ("openactive", "integrators") for p in (ROOT / d).rglob("*.py"))


@pytest.mark.parametrize("path", MODULES, ids=[_module_name(p) for p in MODULES])
def test_no_module_imports_a_layer_above_it(path: Path) -> None:
    name = _module_name(path)
    rules = [bad for layer, bad in FORBIDDEN.items()
             if name == layer or name.startswith(layer + ".")]
    wrong = sorted(imp for imp in _imports(path) for bad in rules for b in bad
                   if (imp == b or imp.startswith(b + ".")) and not
                   (imp == "openactive.run_directory" or imp in GROUND or imp == "openactive"))
    assert not wrong, f"{name} imports {wrong}, a layer above it"


def test_no_file_of_the_project_cites_an_issue_number():
    """Users cannot open the project's issues: files say what the code does instead."""
    import re
    import subprocess
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    listed = subprocess.run(["git", "ls-files"], cwd=root, capture_output=True, text=True)
    if listed.returncode != 0:
        pytest.skip("not a git checkout")
    pattern = re.compile(r"\bissues? [0-9]+(\.[0-9]+)?\b", re.IGNORECASE)
    cited = []
    for name in listed.stdout.split():
        path = root / name
        if path.suffix not in (".py", ".md", ".toml", ".sh", ".txt", ".json", ".cff", ""):
            continue
        try:
            text = path.read_text()
        except (UnicodeDecodeError, OSError):
            continue
        cited += [f"{name}:{i}" for i, line in enumerate(text.splitlines(), 1)
                  if pattern.search(line)]
    assert not cited, f"issue numbers cited in {cited[:10]}"
