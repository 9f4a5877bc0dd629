"""Initial states of the vertex models (science §2): the regular hexagonal tiling
(:meth:`~openactive.vertex.mesh.Mesh.hexagonal`, the engine's default) or a frame read from a
file (``initial = "file"``, :func:`openactive.configuration.read_tissue`)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from openactive.configuration import read_tissue
from openactive.errors import SceneError, SimulationError
from openactive.vertex.mesh import Mesh, hexagonal_box

if TYPE_CHECKING:  # pragma: no cover
    from openactive.scene import Scene

__all__ = ["from_file"]


def from_file(scene: Scene) -> dict[str, Any]:
    """The engine's start read from ``initial_file``: ``{"mesh", "centroids", "angles"}``
    (:class:`~openactive.vertex.engine.VertexEngine`'s arguments). Its cell count and box must
    be the scene's (n_x, n_y and A0 set them; the mesh takes the scene's float64 box); the
    topology is rebuilt from the frame's cells and the mesh checked.

    Raises:
        SceneError: naming ``initial_file`` and what does not fit.
    """
    label = f"scene key 'initial_file' = {scene.initial_file!r}"
    start = read_tissue(scene.initial_file, scene.initial_frame)
    n = scene.n_x * scene.n_y
    if start.cells.shape[0] != n:
        raise SceneError(f"{label} holds {start.cells.shape[0]} cells; the scene has N = "
                         f"n_x n_y = {n} (n_x = {scene.n_x}, n_y = {scene.n_y})")
    box = hexagonal_box(scene.n_x, scene.n_y, scene.A0)
    if not np.allclose(start.box, box, rtol=1e-6, atol=0):
        raise SceneError(f"{label} has the box {start.box[0]:.6g} x {start.box[1]:.6g}; the "
                         f"scene's is {box[0]:.6g} x {box[1]:.6g} (n_x, n_y and A0 set it)")
    try:
        mesh = Mesh.from_cells(start.vertices, start.cells, box)
        mesh.check(f"frame at step {start.step}")
    except (ValueError, SimulationError) as exc:
        raise SceneError(f"{label} holds no valid tiling: {exc}") from None
    return {"mesh": mesh, "centroids": start.centroids,
            "angles": start.angles if scene.model == "spvm" else None}
