"""``examples/tutorial/tutorial.ipynb`` runs top to bottom (nbclient, a fresh kernel, in a
temporary directory), and what it prints is the physics it describes: pABP's small-q exponent
of S(q) near 2 and above ABP's, freud's psi_6 equal to openactive's, a sweep whose points all
finish, with the crystal at the smallest f. The committed notebook carries no outputs."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

NOTEBOOK = Path(__file__).resolve().parents[2] / "examples" / "tutorial" / "tutorial.ipynb"

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")


def _printed(nb) -> str:
    return "".join(out.get("text", "") for cell in nb.cells if cell.cell_type == "code"
                   for out in cell.get("outputs", []) if out.get("output_type") == "stream"
                   and out.get("name") == "stdout")


def test_the_committed_notebook_has_no_outputs() -> None:
    nb = nbformat.read(NOTEBOOK, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(not c.outputs and c.execution_count is None for c in code)


@pytest.fixture(scope="module")
def printed(tmp_path_factory) -> str:
    nb = nbformat.read(NOTEBOOK, as_version=4)
    work = tmp_path_factory.mktemp("tutorial")
    client = nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(work)}})
    client.execute()  # raises CellExecutionError on the first failing cell
    assert (work / "tutorial-runs" / "snapshots.png").is_file()
    assert (work / "tutorial-runs" / "sweep" / "results.csv").is_file()
    return _printed(nb)


def test_pabp_is_hyperuniform_and_abp_is_not(printed: str) -> None:
    slopes = {m: (float(s), float(e)) for m, s, e in
              re.findall(r"slope\[(\w+)\] = (-?[\d.]+) \+/- ([\d.]+)", printed)}
    assert set(slopes) == {"pabp", "abp"}, printed
    (pabp, pabp_err), (abp, _) = slopes["pabp"], slopes["abp"]
    assert abs(pabp - 2.0) < 0.6 + 3 * pabp_err, printed
    assert pabp > abp + 1.0, printed


def test_freud_agrees_with_openactive(printed: str) -> None:
    difference = re.search(r"max \|psi_6 difference\| = ([\d.e+-]+)", printed)
    assert difference and float(difference.group(1)) < 1e-4, printed
    psi6 = dict(re.findall(r"Psi_6\[(\w+)\] = ([\d.]+)", printed))
    assert float(psi6["pabp"]) > 0.9 and float(psi6["abp"]) > 0.9, printed


def test_the_sweep_finishes_every_point(printed: str) -> None:
    assert "all points ok: True" in printed, printed
    rows = re.findall(r"f = ([\d.]+)\s+Psi_6 = ([\d.]+)", printed)
    assert len(rows) == 4, printed
    assert float(rows[0][1]) > 0.9, printed
