"""``openactive.study`` sits at the top of the data flow (docs/architecture.md): it reproduces
the study's scenes over the rest of the package, and no other module of ``openactive`` imports
it (read from every module's AST, relative imports resolved; the check is shown to fail)."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "openactive"
STUDY = "openactive.study"


def _module(path: Path) -> list[str]:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return parts[:-1] if parts[-1] == "__init__" else parts


def imports_study(text: str, module: list[str], is_package: bool = False) -> list[str]:
    """The imports of ``openactive.study`` (or of a module in it) in ``text``, the source of
    the module ``module`` (its dotted name's parts; ``is_package`` for an ``__init__``)."""
    found = []

    def hit(name: str) -> bool:
        return name == STUDY or name.startswith(STUDY + ".")

    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.Import):
            found += [a.name for a in node.names if hit(a.name)]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module if is_package else module[:-1]
                base = base[: len(base) - (node.level - 1)]
                name = ".".join([*base, *([node.module] if node.module else [])])
            else:
                name = node.module or ""
            found += [name] if hit(name) else [f"{name}.{a.name}" for a in node.names
                                               if hit(f"{name}.{a.name}")]
        elif isinstance(node, ast.Call) and node.args and isinstance(node.args[0], ast.Constant):
            arg = node.args[0].value
            if getattr(node.func, "attr", getattr(node.func, "id", "")) in (
                    "import_module", "__import__") and isinstance(arg, str) and hit(arg):
                found.append(arg)
    return found


def test_nothing_outside_openactive_study_imports_it():
    modules = [p for p in sorted(PACKAGE.rglob("*.py"))
               if not str(p.relative_to(ROOT)).startswith("openactive/study/")]
    assert len(modules) > 50
    bad = {str(p.relative_to(ROOT)): found for p in modules
           if (found := imports_study(p.read_text(), _module(p), p.name == "__init__.py"))}
    assert not bad, f"modules below openactive.study import it: {bad}"


def test_the_import_check_can_fail():
    where = ["openactive", "figures", "sweep"]
    for case in ("import openactive.study\n", "from openactive.study.parts import Part\n",
                 "from openactive import study\n", "from .. import study\n",
                 "from ..study import run_scene\n",
                 "import importlib\nimportlib.import_module('openactive.study')\n"):
        assert imports_study(case, where), case
    assert imports_study("from . import study\n", ["openactive"], is_package=True)
    for case in ("from openactive import sweep, theory\n", "from . import summary\n",
                 "import openactive.studying\n"):
        assert not imports_study(case, where), case
