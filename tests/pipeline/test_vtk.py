"""Tissue frames as VTK polygons (ParaView): meshio reads every cell back, each polygon closes
on the cell's own area and perimeter (the engine's, measured independently), and the series
lists every frame at its time."""

from __future__ import annotations

import numpy as np
import pytest

import openactive
from openactive.cli import main

meshio = pytest.importorskip("meshio")


def test_every_cell_comes_back_closed_with_its_data(tmp_path) -> None:
    from openactive.pipeline.vtk import export_vtk, polygon_area_perimeter

    scene = openactive.Scene(model="jtvm", n_x=8, n_y=8, f=0.3, steps=1200, output_every=600,
                             checkpoint_every=1200, formats=["npz"], seed=2)
    with openactive.Simulation(scene, output=tmp_path / "r") as sim:
        sim.run()
        areas, perimeters = sim.engine.areas(), sim.engine.perimeters()
        t1 = sim.engine.t1_count
    assert t1 > 0  # the tissue has rearranged: cells of other than six sides
    series = export_vtk(tmp_path / "r")
    text = series.read_text()
    assert text.count("<DataSet") == 3 and 'timestep="60.0"' in text
    last = sorted(series.parent.glob("*.vtu"))[-1]
    mesh = meshio.read(str(last))
    cell = np.concatenate(mesh.cell_data["cell"])
    assert sorted(cell) == list(range(64))  # every cell once
    sides = np.concatenate(mesh.cell_data["sides"])
    assert set(sides) != {6}
    area = np.concatenate(mesh.cell_data["area"])
    perim = np.concatenate(mesh.cell_data["perimeter"])
    np.testing.assert_allclose(area, areas[cell], rtol=1e-9)
    np.testing.assert_allclose(perim, perimeters[cell], rtol=1e-9)
    k = 0
    for block in mesh.cells:  # each polygon, read back, is the closed ring of that cell
        assert block.type == "polygon"
        for ring in block.data:
            a, p = polygon_area_perimeter(mesh.points[ring, :2])
            assert a == pytest.approx(areas[cell[k]], rel=1e-9) and a > 0
            assert p == pytest.approx(perimeters[cell[k]], rel=1e-9)
            k += 1
    np.testing.assert_allclose(np.concatenate(mesh.cell_data["shape_index"]),
                               perim / np.sqrt(area), rtol=1e-12)


def test_the_command_line_exports_and_refuses_disks(tmp_path, capsys) -> None:
    for model in ("spvm", "abp"):
        scene = openactive.Scene(model=model, n_x=6, n_y=6, steps=20, output_every=10,
                                 checkpoint_every=20, formats=["npz"])
        with openactive.Simulation(scene, output=tmp_path / model) as sim:
            sim.run()
    assert main(["export", str(tmp_path / "spvm"), "--format", "vtk", "-o",
                 str(tmp_path / "out")]) == 0
    assert (tmp_path / "out" / "tissue.pvd").is_file()
    assert main(["export", str(tmp_path / "abp"), "--format", "vtk"]) == 2
    assert "VTK polygon export is for tissues" in capsys.readouterr().err
