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
          "openactive.threads", "openactive.keys", "openactive.registry", "openactive.tissue",
          "openactive.run_directory", "openactive.jit", "openactive.configuration"}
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


#: where a model's knowledge lives: its family, its engines, its theory
MODEL_PACKAGES = ("openactive/particles/", "openactive/vertex/", "openactive/lattice/",
                  "openactive/theory/")


def _model_tests(text: str, label: str, names: set[str]) -> list[str]:
    """Lines of a module's ``text`` that test a model name or family: a comparison (``==``, ``!=``,
    ``in``) with a model-name string or a ``*_MODELS`` tuple, a dict keyed by model names,
    or an import of a ``*_MODELS`` tuple."""
    tree = ast.parse(text)
    hits = []

    def is_name(node: ast.AST) -> bool:
        if isinstance(node, ast.Constant) and node.value in names:
            return True
        if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
            return any(is_name(e) for e in node.elts)
        return isinstance(node, (ast.Name, ast.Attribute)) and \
            getattr(node, "id", getattr(node, "attr", "")).endswith("_MODELS")

    for node in ast.walk(tree):
        if isinstance(node, ast.Compare) and any(is_name(n) for n in
                                                 [node.left, *node.comparators]):
            hits.append(node.lineno)
        elif isinstance(node, ast.Dict) and sum(is_name(k) for k in node.keys if k) >= 2:
            hits.append(node.lineno)
        elif isinstance(node, ast.ImportFrom) and any(a.name.endswith("_MODELS")
                                                      for a in node.names):
            hits.append(node.lineno)
    return [f"{label}:{line}" for line in sorted(set(hits))]


def test_no_module_outside_the_model_packages_tests_a_model_name() -> None:
    """Model knowledge lives in the model's family (openactive.registry): no other library
    module compares a model name or keeps a table keyed by model names."""
    from openactive import registry

    names = set(registry.models())
    outside = [p for p in sorted((ROOT / "openactive").rglob("*.py"))
               if not str(p.relative_to(ROOT)).startswith(MODEL_PACKAGES)]
    found = [hit for p in outside
             for hit in _model_tests(p.read_text(), str(p.relative_to(ROOT)), names)]
    assert not found, f"model names tested outside the model packages: {found}"


def test_the_model_name_check_finds_a_model_test() -> None:
    """The check above can fail: it finds each kind of model test, and not a docstring."""
    cases = ['if model == "abp": pass\n', 'x = m in DISK_MODELS\n',
             'T = {"abp": 1, "pabp": 2}\n', 'from openactive.theory import DISK_MODELS\n',
             'ok = model in ("abp", "jtvm")\n']
    for case in cases:
        assert _model_tests(case, "probe", {"abp", "pabp", "jtvm"}), case
    assert not _model_tests('"""model == "abp" in a docstring"""\n', "probe", {"abp"})


def test_the_architecture_page_names_only_files_that_exist() -> None:
    """docs/architecture.md is where a newcomer looks first: every file it names is there."""
    import re

    text = (ROOT / "docs" / "architecture.md").read_text()
    named = set(re.findall(r"`([\w/.]*?\.py)`", text)) | set(
        re.findall(r"`((?:openactive|integrators|examples|docs)/[\w/]+/)`", text))
    files = [str(p.relative_to(ROOT)) for d in ("openactive", "integrators", "docs", "examples")
             for p in (ROOT / d).rglob("*")]
    missing = sorted(n for n in named
                     if not any(f == n.rstrip("/") or f.endswith("/" + n.rstrip("/"))
                                for f in files))
    assert not missing, f"docs/architecture.md names files that do not exist: {missing}"


def test_every_science_reference_names_a_section_of_docs_science() -> None:
    """Code, docs, figures and metadata cite "science §n": docs/science.md has a section n for
    every one, and nothing cites the team's outside document by section."""
    import re
    import subprocess

    headings = set(re.findall(r"^## (\d+)\. ", (ROOT / "docs" / "science.md").read_text(),
                              flags=re.M))
    listed = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True)
    if listed.returncode != 0:
        pytest.skip("not a git checkout")
    cited, outside = set(), []
    for name in listed.stdout.split():
        if Path(name).suffix not in (".py", ".md", ".toml", ".sh"):
            continue
        text = (ROOT / name).read_text()
        cited |= {(name, n) for n in re.findall(r"science §(\d+)", text)}
        outside += [name for _ in re.findall(r"SPEC §\d", text)]
    missing = sorted({f"{name}: §{n}" for name, n in cited if n not in headings})
    assert cited and not missing, f"science § references to no section: {missing[:10]}"
    assert not outside, f"files citing SPEC sections: {sorted(set(outside))[:10]}"
    assert headings == {"1", "2", "3", "4", "5"}
