"""The examples are short scripts over the library (``openactive.study`` and the rest of
``openactive``), imported as a package: no file under ``examples/`` edits ``sys.path``, none
of their code files is longer than MAX_LINES, no script imports another example module, and
neither the scripts nor ``openactive/study`` name a run directory's files by hand (the names
are :mod:`openactive.run_directory`'s, read through ``RunDirectory`` and ``Trajectory``).
Every check is shown to fail on a probe."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

from openactive import run_directory as layout

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
STUDY = ROOT / "openactive" / "study"
#: The longest a script (or shell script) under examples/ may be [lines].
MAX_LINES = 400
TEXT = (".py", ".sh", ".md", ".toml", ".txt")
SCRIPTS = sorted(EXAMPLES.rglob("*.py"))
CODE = SCRIPTS + sorted(EXAMPLES.rglob("*.sh"))
#: The names of a run directory's files and folders (what must go through RunDirectory).
RUN_FILES = (layout.SCENE, layout.METADATA, layout.REFERENCE, layout.CHECKPOINT,
             layout.TOPOLOGY, layout.GSD, layout.GSD_INDEX)
RUN_FOLDERS = (layout.FRAMES, layout.TRAJECTORY, layout.ANALYSIS)


def _rel(path: Path) -> str:
    return str(path.relative_to(ROOT))


def example_modules() -> set[str]:
    """The names an example module could be imported by: every script's stem and every
    directory under examples/ (a scene as a package, ``u2_vs_N.run``)."""
    names = {p.stem for p in SCRIPTS} | {"examples"}
    names |= {p.name for p in EXAMPLES.rglob("*") if p.is_dir() and not p.name.startswith(".")}
    return names - {"__pycache__"}


def edits_sys_path(text: str) -> bool:
    return re.search(r"sys\.path\.(insert|append|extend)\b", text) is not None


def imported_examples(text: str, names: set[str]) -> list[str]:
    """The example modules ``text`` imports: ``import``, ``from ... import``, relative
    imports, and ``importlib.import_module`` / ``__import__`` of a string."""
    found = []
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.Import):
            found += [a.name for a in node.names if a.name.split(".")[0] in names]
        elif isinstance(node, ast.ImportFrom):
            if node.level > 0 or (node.module or "").split(".")[0] in names:
                found.append("." * node.level + (node.module or ""))
        elif isinstance(node, ast.Call) and node.args and isinstance(node.args[0], ast.Constant):
            fn = node.func
            called = getattr(fn, "attr", getattr(fn, "id", ""))
            arg = node.args[0].value
            if called in ("import_module", "__import__") and isinstance(arg, str) and \
                    arg.split(".")[0] in names:
                found.append(arg)
    return found


def _docstrings(tree: ast.AST) -> set[int]:
    ids = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                ids.add(id(body[0].value))
    return ids


def named_run_files(text: str) -> list[str]:
    """The string literals of ``text`` (docstrings aside) that name a run directory's file
    (``"checkpoint.npz"``, ``f"{d}/analysis/x.npz"``) or use one of its folders as a path
    part (``d / "frames"``, ``"analysis/summary.json"``)."""
    tree = ast.parse(text)
    skip = _docstrings(tree)
    parts: set[int] = set()  # literals used as a path operand or joined as a path
    for node in ast.walk(tree):
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Div):
            parts |= {id(n) for n in (node.left, node.right) if isinstance(n, ast.Constant)}
        elif isinstance(node, ast.Call) and getattr(node.func, "attr", getattr(
                node.func, "id", "")) in ("join", "joinpath", "Path", "PurePath"):
            parts |= {id(a) for a in node.args if isinstance(a, ast.Constant)}
    folder = re.compile(r"(^|/)(" + "|".join(map(re.escape, RUN_FOLDERS)) + r")/")
    found = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Constant) or not isinstance(node.value, str) or \
                id(node) in skip:
            continue
        s = node.value
        if any(name in s for name in RUN_FILES) or folder.search(s) or \
                (id(node) in parts and s in RUN_FOLDERS):
            found.append(s)
    return found


def test_no_file_under_examples_edits_sys_path():
    files = [p for p in sorted(EXAMPLES.rglob("*")) if p.suffix in TEXT and p.is_file()]
    assert len(files) > 30
    bad = [_rel(p) for p in files if edits_sys_path(p.read_text())]
    assert not bad, f"sys.path edited in {bad}: import openactive (and openactive.study)"


def test_no_script_under_examples_is_longer_than_max_lines():
    long = {_rel(p): n for p in CODE if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert not long, f"longer than {MAX_LINES} lines: {long} (move the library-worthy part " \
                     "into openactive/study)"


@pytest.mark.parametrize("path", SCRIPTS, ids=_rel)
def test_no_example_imports_another_example_module(path):
    found = imported_examples(path.read_text(), example_modules())
    assert not found, f"{_rel(path)} imports example modules {found}"


@pytest.mark.parametrize("path", SCRIPTS + sorted(STUDY.rglob("*.py")), ids=_rel)
def test_no_script_names_a_run_directorys_files(path):
    found = named_run_files(path.read_text())
    assert not found, f"{_rel(path)} names run-directory files {found}: use " \
                      "openactive.run_directory.RunDirectory or openactive.Trajectory"


def test_the_checks_can_fail():
    names = {"run", "u2_vs_N", "finite_time", "_scene_runner"}
    assert edits_sys_path("import sys\nsys.path.insert(0, 'x')\n")
    assert not edits_sys_path("import sys\nprint(sys.path)\n")
    for case in ("import _scene_runner as sr\n", "from u2_vs_N.run import MODELS\n",
                 "import finite_time\n", "from . import run\n",
                 "import importlib\nm = importlib.import_module('u2_vs_N.run')\n"):
        assert imported_examples(case, names), case
    assert not imported_examples("from openactive import study\nimport numpy\n", names)
    for case in ('p = d / "checkpoint.npz"\n', 'p = d / "frames"\n',
                 'p = f"{d}/analysis/correlation.npz"\n', 'x = json.load(open("metadata.json"))\n',
                 'p = os.path.join(d, "trajectory")\n', 'p = "analysis/summary.json"\n'):
        assert named_run_files(case), case
    for case in ('"""Reads analysis/order.npz and metadata.json."""\n',
                 'c = corr["frames"]\n', 'out = {"frames": 3, "analysis": 1}\n',
                 'p = d / "runs" / "seed=1"\n'):
        assert not named_run_files(case), case
