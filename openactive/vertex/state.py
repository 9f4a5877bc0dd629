"""Exact checkpoints of the vertex engine: its state as plain arrays (npz-ready) and back.

A checkpoint holds everything :class:`~openactive.vertex.engine.VertexEngine` needs to continue
a run bit for bit: the mesh (vertex positions and every topology table, which T1s change),
the active variables (jtVM tensions or SPVM angles), the unwrapped centroids with their
periodic images, the reference sites, the step, the T1 counters and both random streams (the
PCG64 state of the tension/angle noise and the key of the counter-based T1 draws). Strings
(model, parameters, RNG state) are 0-d arrays of JSON so that ``numpy.savez`` stores them
without pickling.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from openactive.errors import SimulationError
from openactive.vertex.mesh import MAX_SIDES, Mesh

STATE_KEYS = (
    "model", "parameters", "box", "vertices", "vertex_neighbours", "vertex_cells",
    "vertex_edges", "cell_vertices", "cell_sides", "edge_vertices", "tension", "theta",
    "centroids", "centroid_images", "reference", "step", "time", "t1_count", "t1_refused",
    "t1_checked_step", "rng_state", "t1_key",
)
"""The keys of a vertex checkpoint."""

_TOPOLOGY = ("vertex_neighbours", "vertex_cells", "vertex_edges", "cell_vertices",
             "cell_sides", "edge_vertices")


def to_arrays(*, model: str, parameters: dict[str, Any], mesh: Mesh, tension: np.ndarray,
              theta: np.ndarray, centroids: np.ndarray, centroid_images: np.ndarray,
              reference: np.ndarray, step: int, time: float, counters: np.ndarray,
              rng: np.random.Generator, t1_key: np.uint64) -> dict[str, np.ndarray]:
    """The checkpoint dict (copies of every array; keys :data:`STATE_KEYS`).

    ``counters`` = ``(T1s done, T1s refused, last step whose T1 pass has run)``.
    """
    return {
        "model": np.array(model),
        "parameters": np.array(json.dumps(parameters, sort_keys=True)),
        "box": np.array(mesh.box, dtype=np.float64),
        "vertices": mesh.positions.copy(),
        **{name: getattr(mesh, name).copy() for name in _TOPOLOGY},
        "tension": tension.copy(),
        "theta": theta.copy(),
        "centroids": centroids.copy(),
        "centroid_images": centroid_images.copy(),
        "reference": reference.copy(),
        "step": np.array(step, dtype=np.int64),
        "time": np.array(time, dtype=np.float64),
        "t1_count": np.array(counters[0], dtype=np.int64),
        "t1_refused": np.array(counters[1], dtype=np.int64),
        "t1_checked_step": np.array(counters[2], dtype=np.int64),
        "rng_state": np.array(json.dumps(rng.bit_generator.state)),
        "t1_key": np.array([t1_key], dtype=np.uint64),
    }


def _text(state: dict[str, np.ndarray], key: str) -> str:
    return str(np.asarray(state[key])[()])


def rng_from(state: dict[str, np.ndarray]) -> np.random.Generator:
    """The PCG64 generator saved in ``state["rng_state"]``."""
    rng = np.random.Generator(np.random.PCG64())
    rng.bit_generator.state = json.loads(_text(state, "rng_state"))
    return rng


def validate(state: dict[str, np.ndarray], *, model: str, parameters: dict[str, Any],
             mesh: Mesh, tension_shape: tuple[int, ...], theta_shape: tuple[int, ...],
             ) -> np.random.Generator:
    """Check that ``state`` is a checkpoint this engine can load; return its generator.

    Args:
        state: a :func:`to_arrays` dict (e.g. read back from an npz file).
        model, parameters, mesh: those of the engine that loads it.
        tension_shape, theta_shape: the shapes of its active variables.

    Raises:
        SimulationError: naming what does not match: not a vertex checkpoint (missing keys),
            another model, another size (n_x, n_y), other parameters, a wrong array shape,
            vertices outside the box, an invalid mesh or a bad RNG state.
    """
    missing = [key for key in STATE_KEYS if key not in state]
    if missing:
        raise SimulationError(f"VertexEngine.restore: not a vertex-model checkpoint (missing "
                              f"keys {missing})")
    saved_model = _text(state, "model")
    if saved_model != model:
        raise SimulationError(f"VertexEngine.restore: the checkpoint is of model "
                              f"{saved_model!r}; this engine runs {model!r}")
    try:
        saved = json.loads(_text(state, "parameters"))
    except ValueError as err:
        raise SimulationError(f"VertexEngine.restore: parameters are not JSON: {err}") from None
    size = (saved.get("n_x"), saved.get("n_y"))
    if size != (parameters["n_x"], parameters["n_y"]):
        raise SimulationError(
            f"VertexEngine.restore: the checkpoint has n_x x n_y = {size[0]} x {size[1]} cells; "
            f"this engine has {parameters['n_x']} x {parameters['n_y']}")
    diff = {key: (saved.get(key), value) for key, value in parameters.items()
            if saved.get(key) != value}
    if diff:
        raise SimulationError("VertexEngine.restore: the checkpoint was made with other "
                              f"parameters (checkpoint, engine): {diff}")
    V, N, E = mesh.n_vertices, mesh.n_cells, mesh.n_edges
    want = {
        "vertices": (V, 2), "vertex_neighbours": (V, 3), "vertex_cells": (V, 3),
        "vertex_edges": (V, 3), "cell_vertices": (N, MAX_SIDES), "cell_sides": (N,),
        "edge_vertices": (E, 2), "centroids": (N, 2), "centroid_images": (N, 2),
        "reference": (N, 2), "tension": tension_shape, "theta": theta_shape,
    }
    for key, shape in want.items():
        if np.shape(state[key]) != shape:
            raise SimulationError(f"VertexEngine.restore: {key} must have shape {shape}, got "
                                  f"{np.shape(state[key])}")
    r = np.asarray(state["vertices"], dtype=np.float64)
    if not (np.all(np.isfinite(r)) and np.all(r >= 0.0) and np.all(r <= mesh.box)):
        raise SimulationError("VertexEngine.restore: vertices must be finite and folded into "
                              f"the box [0, {mesh.box[0]:g}] x [0, {mesh.box[1]:g}]")
    candidate = Mesh(r.copy(), *(np.array(state[name], dtype=np.int64) for name in _TOPOLOGY),
                     mesh.box)
    candidate.check("VertexEngine.restore")
    try:
        return rng_from(state)
    except (ValueError, TypeError, KeyError) as err:
        raise SimulationError(f"VertexEngine.restore: rng_state is not a PCG64 state: "
                              f"{err}") from None
