"""Figures draw from arrays (no physics) and write PNGs; analysis never imports OpenMM."""

import ast
from pathlib import Path

import numpy as np

import openactive.analysis
import openactive.figures
from openactive.figures import (
    plot_correlations,
    plot_displacement_spectrum,
    plot_dynamics,
    plot_order_timeseries,
    plot_snapshots,
    plot_structure_factor,
    save,
)
from openactive.particles.initial import triangular_lattice


def imports(package):
    names = set()
    for path in Path(package.__file__).parent.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names.update(alias.name for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module:
                names.add(node.module)
    return names


def test_layering():
    assert not any(n.split(".")[0] == "openmm" for n in imports(openactive.analysis))
    fig_imports = imports(openactive.figures)
    assert not any(n.startswith("openactive.analysis") for n in fig_imports)
    assert not any(n.startswith("openmm") for n in fig_imports)
    # matplotlib only lazily, inside functions
    for path in Path(openactive.figures.__file__).parent.glob("*.py"):
        tree = ast.parse(path.read_text())
        for node in tree.body:
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                mod = node.module if isinstance(node, ast.ImportFrom) else node.names[0].name
                assert not (mod or "").startswith("matplotlib"), path.name


def test_every_figure_writes_a_png(tmp_path):
    r, box = triangular_lattice(6, 6, 1.0)
    rng = np.random.default_rng(0)
    psi = np.exp(1j * rng.uniform(-np.pi, np.pi, len(r)))
    z = rng.integers(4, 9, len(r))
    plot_snapshots(r, box, psi, psi, z, path=tmp_path / "snap.png")
    q = np.geomspace(0.05, 5, 50)
    save(plot_structure_factor(q, 0.1 + q**2).figure, tmp_path / "sq.png")
    qv = rng.uniform(-3, 3, (100, 2))
    save(plot_displacement_spectrum(qv, 1 / np.sum(qv**2, axis=1)).figure, tmp_path / "uq.png")
    rr = np.linspace(0.05, 5, 50)
    save(plot_correlations(rr, {"C6": np.exp(-rr), "Cq0": rr**-0.3}).figure, tmp_path / "c.png")
    t = np.geomspace(1, 100, 20)
    plot_dynamics(t, 0.1 * t, np.exp(-t / 10), path=tmp_path / "dyn.png")
    save(plot_order_timeseries(t, np.exp(-t / 50)).figure, tmp_path / "ts.png")
    for name in ("snap", "sq", "uq", "c", "dyn", "ts"):
        data = (tmp_path / f"{name}.png").read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 2000
    assert not list(tmp_path.glob(".*"))
