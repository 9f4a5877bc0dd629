"""Initial states of the disk models (science §1), shared by every route: the perfect triangular
lattice (whose sites and numbering live in :mod:`openactive.crystal`), the disordered start
(random positions, then relaxed) or a frame read from a file, and uniform angles."""

from __future__ import annotations

import numpy as np
import scipy.optimize

from openactive.checks import finite_array
from openactive.configuration import read_configuration
from openactive.crystal import lattice_spacing, triangular_lattice
from openactive.errors import SceneError
from openactive.particles.model import DiskModel
from openactive.particles.pair_forces import DiskForces
from openactive.scene import Scene

__all__ = ["random_positions", "relax", "initial_configuration", "finite_array"]


def random_positions(n: int, box: tuple[float, float], rng: np.random.Generator) -> np.ndarray:
    """``n`` positions uniform in the box, ``(n, 2)``; relax them before use (:func:`relax`)."""
    return rng.uniform(0.0, 1.0, size=(n, 2)) * np.asarray(box, dtype=np.float64)


def relax(model: DiskModel, positions: np.ndarray, gtol: float = 1e-8) -> np.ndarray:
    """Minimise the repulsion energy of ``model`` from ``(N, 2)`` positions (L-BFGS)."""
    relaxer = DiskForces(model.D, model.k, model.pair_energy, 0.0, 0.0,
                         model.Dprime, *model.box)
    zeros = np.zeros(positions.shape[0])

    def fun(flat: np.ndarray) -> tuple[float, np.ndarray]:
        energy, force = relaxer.evaluate(flat.reshape(-1, 2), zeros, active=False)
        return energy, -force[:, :2].ravel()

    result = scipy.optimize.minimize(fun, positions.ravel(), jac=True, method="L-BFGS-B",
                                     options={"gtol": gtol, "ftol": 1e-16, "maxiter": 20000})
    return result.x.reshape(-1, 2)


def initial_configuration(scene: Scene, model: DiskModel) -> tuple[np.ndarray, np.ndarray]:
    """``(positions (N, 2), angles (N,))`` of the scene's start, from ``default_rng(seed)``:
    the lattice or the relaxed disordered start (which draws its positions first), then angles
    uniform on [0, 2 pi). Every route starts from the same state for the same seed."""
    rng = np.random.default_rng(scene.seed)
    lattice, _ = triangular_lattice(scene.n_x, scene.n_y, lattice_spacing(scene.phi, scene.D))
    if scene.initial == "file":
        return from_file(scene, model, rng)
    if scene.initial == "lattice":
        positions = lattice
    else:
        positions = relax(model, random_positions(model.n, model.box, rng))
    return positions, rng.uniform(0.0, 2.0 * np.pi, model.n)


def from_file(scene: Scene, model: DiskModel, rng: np.random.Generator
              ) -> tuple[np.ndarray, np.ndarray]:
    """The start read from ``initial_file`` (:func:`openactive.configuration.
    read_configuration`): its N and box must be the scene's; angles drawn uniformly where the
    file has none."""
    positions, angles, box = read_configuration(scene.initial_file, scene.initial_frame)
    if positions.shape != (model.n, 2):
        raise SceneError(f"scene key 'initial_file' = {scene.initial_file!r} holds "
                         f"{positions.shape[0]} particles; the scene has N = n_x n_y = "
                         f"{model.n}")
    if not np.allclose(box, model.box, rtol=1e-6, atol=0):
        raise SceneError(f"scene key 'initial_file' = {scene.initial_file!r} has the box "
                         f"{box[0]:.6g} x {box[1]:.6g}; the scene's is {model.box[0]:.6g} x "
                         f"{model.box[1]:.6g} (n_x, n_y, phi and D set it)")
    if angles is None:
        angles = rng.uniform(0.0, 2.0 * np.pi, model.n)
    return finite_array("initial positions", positions, (model.n, 2)), \
        finite_array("initial angles", angles, (model.n,))

