"""The elastic moduli a disk crystal's displacement spectrum measures (science §3), beside the
Hessian's that its linear theory uses: :func:`measured_moduli`."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from openactive.analysis.elastic import moduli_from_spectrum, polarized_spectrum
from openactive.study.points import linear_response

#: The modes used: |q| up to this many times the smallest |q| of the lattice.
Q_MAX_FACTOR = 1.8


def measured_moduli(displacements: np.ndarray, scene: Mapping[str, Any],
                    box: tuple[float, float], q_max: float | None = None) -> dict[str, Any]:
    """Bulk and shear moduli from the polarised displacement spectrum of a disk crystal's
    frames, the model's noise (its linear response's amplitude and rate) given, and the
    Hessian's moduli at its lattice (:meth:`DiskLinearResponse.elastic_moduli`) beside them.

    Args:
        displacements: ``(T, N, 2)`` u_i [length] from the reference sites.
        scene: the run's scene keys (model, n_x, n_y, f, tau, conventions).
        box: ``(Lx, Ly)`` [length].
        q_max: the largest |q| used [1/length]; default :data:`Q_MAX_FACTOR` x the smallest.

    Returns:
        ``{"B", "mu", "B_err", "mu_err", "modes", "q_max", "B_hessian", "mu_hessian"}``
        [energy/length^2].

    Raises:
        AttributeError: the model's linear response has no polarised noise (the tissues:
            their centroids are not the modes).
    """
    n_x, n_y = int(scene["n_x"]), int(scene["n_y"])
    q, L, T = polarized_spectrum(displacements, n_x, n_y, box)
    k = np.linalg.norm(q, axis=-1)
    q_max = float(Q_MAX_FACTOR * k[k > 0].min()) if q_max is None else float(q_max)
    lr = linear_response(dict(scene))
    out = moduli_from_spectrum(q, L, T, n_x * n_y, lr.polarised_noise(q), lr.noise_rate,
                               lr.zeta, lr.site_area, q_max)
    B, mu = lr.elastic_moduli()
    return {**out, "q_max": q_max, "B_hessian": B, "mu_hessian": mu}
