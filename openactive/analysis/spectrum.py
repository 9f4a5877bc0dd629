"""Displacements from the lattice and their Fourier spectrum <|u_q|^2> (science §3, §4).

    u_i = r_i - r_i^0 - (centre-of-mass drift),     u_q = sum_i exp(-i q . r_i^0) u_i.

The reference sites are the triangular lattice of :mod:`openactive.crystal` (cell centroids of
the hexagonal tiling for vertex models, same numbering); u_q is its exact O(N log N) lattice
transform (:func:`openactive.crystal.lattice_fft`).
"""

from __future__ import annotations

import numpy as np

from openactive.analysis._compute import Compute
from openactive.analysis._fft import fft
from openactive.analysis.structure import radial_average
from openactive.analysis.system import from_system
from openactive.crystal import (
    lattice_box,
    lattice_fft,
    lattice_wavevectors,
    minimum_image,
    nearest_lattice_vector,
)


def displacements(
    positions: np.ndarray, reference: np.ndarray, box: tuple[float, float] | None = None
) -> np.ndarray:
    """Displacements from the reference sites with the centre-of-mass drift removed (science §4).

    Args:
        positions: ``(N, 2)`` or ``(T, N, 2) numpy.ndarray`` unwrapped positions [length].
        reference: ``(N, 2) numpy.ndarray`` reference sites r_i^0 [length].
        box: optional ``(Lx, Ly)`` [length]: if given, ``r_i - r_i^0`` is first mapped to its
            minimum image (for wrapped input; only valid while every |u_i| < L/2).

    Returns:
        ``u``, same shape as ``positions`` [length], with ``sum_i u_i = 0`` in every frame.
    """
    pos = np.asarray(positions, dtype=np.float64)
    ref = np.asarray(reference, dtype=np.float64)
    if pos.shape[-2:] != ref.shape or ref.ndim != 2 or ref.shape[1] != 2:
        raise ValueError(
            f"positions {pos.shape} and reference {ref.shape} do not match: need (..., N, 2) "
            "and (N, 2)"
        )
    u = pos - ref
    if box is not None:
        u = minimum_image(u, box)
    return u - u.mean(axis=-2, keepdims=True)


def mean_u2(displacements: np.ndarray) -> float:
    """<u^2> = mean over sites (and frames) of |u_i|^2 [length^2] (science §3)."""
    u = np.asarray(displacements, dtype=np.float64)
    return float(np.mean(np.sum(u * u, axis=-1)))


def nearest_site_displacements(
    displacements: np.ndarray, a: float
) -> tuple[np.ndarray, np.ndarray]:
    """Displacements from each particle's nearest lattice site, and who changed site.

    ``u_i - R_i``, ``R_i`` the triangular-lattice vector (spacing ``a``) nearest to ``u_i``
    (:func:`openactive.crystal.nearest_lattice_vector`), recentred to zero mean: a particle
    that moved on by a lattice vector, exchanging sites with others, adds nothing. This is the
    crystal's elastic displacement while its particles trade places; ``u_i`` itself counts
    every such move.

    Args:
        displacements: ``(..., N, 2)`` u_i [length] (:func:`displacements`).
        a: lattice spacing [length], ``Lx / n_x`` of the reference crystal.

    Returns:
        ``(u_site (..., N, 2) [length], changed (..., N) bool)``: ``changed`` marks R_i != 0,
        the particles nearer another site than their own.
    """
    u = np.asarray(displacements, dtype=np.float64)
    R = nearest_lattice_vector(u, a)
    site = u - R
    return site - site.mean(axis=-2, keepdims=True), np.any(R != 0.0, axis=-1)


def site_change_series(
    positions: np.ndarray, reference: np.ndarray, a: float
) -> dict[str, np.ndarray]:
    """Per frame of ``(T, N, 2)`` positions [length]: ``"u2"``, <u^2> from the ``reference``
    sites (:func:`displacements`, :func:`mean_u2`); ``"u2_nearest_site"``, <u^2> from each
    particle's nearest site, and ``"hopped_fraction"``, the fraction nearer another site than
    their own (:func:`nearest_site_displacements`, spacing ``a``). Each ``(T,)``."""
    out = {k: np.empty(len(positions)) for k in ("u2", "u2_nearest_site", "hopped_fraction")}
    for k, p in enumerate(positions):
        u = displacements(p, reference)
        site, changed = nearest_site_displacements(u, a)
        out["u2"][k], out["u2_nearest_site"][k] = mean_u2(u), mean_u2(site)
        out["hopped_fraction"][k] = np.mean(changed)
    return out


def lattice_modes(displacements: np.ndarray, n_x: int, n_y: int) -> np.ndarray:
    """u_q for every lattice mode, ``(..., n_y, n_x, 2)`` complex, indexed ``[n, m]`` as
    :func:`openactive.crystal.lattice_wavevectors`.

    ``u_q = sum_i exp(-i q_nm . (r_i^0 - r_0^0)) u_i`` (the constant site offset is a global
    phase), by :func:`openactive.crystal.lattice_fft`.
    """
    n_x, n_y = int(n_x), int(n_y)
    u = np.asarray(displacements, dtype=np.float64)
    if u.shape[-2:] != (n_x * n_y, 2):
        raise ValueError(
            f"displacements of shape {u.shape} do not match an n_x x n_y = {n_x} x {n_y} "
            f"lattice: need (..., {n_x * n_y}, 2)"
        )
    grid = np.moveaxis(u.reshape(u.shape[:-2] + (n_y, n_x, 2)), -1, -3)  # [..., d, row, col]
    return np.moveaxis(lattice_fft(grid, n_x, n_y, fft=fft), -3, -1)  # [..., n, m, d]


def displacement_spectrum(
    displacements: np.ndarray,
    n_x: int,
    n_y: int,
    box: tuple[float, float] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """<|u_q|^2> over the lattice's wavevectors (science §3, §4).

    Args:
        displacements: ``(N, 2)`` or ``(T, N, 2) numpy.ndarray`` u_i [length] in the site order
            of the lattice builder (e.g. from :func:`displacements`); frames are averaged.
        n_x, n_y: lattice shape, ``N = n_x n_y``.
        box: ``(Lx, Ly)`` [length] to express q in; default the unit-spacing lattice
            ``(n_x, n_y sqrt(3)/2)``. The values of ``u2q`` do not depend on it.

    Returns:
        ``(q, u2q)``: ``(N - 1, 2)`` wavevectors [1/length] folded into the first Brillouin
        zone (:func:`openactive.crystal.lattice_wavevectors` with ``reduce=True``), flattened
        with m slowest, q = 0 left out, and ``(N - 1,)`` ``<|u_qx|^2 + |u_qy|^2>`` [length^2].
    """
    a = _spacing(n_x, n_y, box)
    uq = lattice_modes(displacements, n_x, n_y)
    power = np.sum(uq.real**2 + uq.imag**2, axis=-1)
    if power.ndim == 3:
        power = power.mean(axis=0)
    q = lattice_wavevectors(n_x, n_y, a, reduce=True)
    # flattened with m slowest (the layout of analysis/spectrum.npz), q = 0 first
    q = np.swapaxes(q, 0, 1).reshape(-1, 2)[1:]
    return q, np.swapaxes(power, 0, 1).ravel()[1:]


def _spacing(n_x: int, n_y: int, box: tuple[float, float] | None) -> float:
    """The lattice spacing a of the n_x x n_y lattice in ``box`` (1 if None); the box must be
    that lattice's, ``(n_x a, n_y a sqrt(3)/2)``."""
    lattice_box(n_x, n_y, 1.0)  # checks the shape
    if box is None:
        return 1.0
    Lx, Ly = (float(v) for v in np.asarray(box, dtype=np.float64).ravel()[:2])
    a = Lx / n_x
    expected = lattice_box(n_x, n_y, a)[1]
    if not (np.isfinite(a) and a > 0 and abs(Ly - expected) <= 1e-9 * expected):
        raise ValueError(
            f"box {box!r} is not the box of an n_x x n_y = {n_x} x {n_y} triangular lattice, "
            f"(n_x a, n_y a sqrt(3)/2) = ({Lx!r}, {expected!r}) for a = Lx / n_x"
        )
    return a


class DisplacementSpectrum(Compute):
    """<|u_q|^2> and <u^2> of science §3-4 accumulated over frames.

    ``u_i = r_i - r_i^0 - (centre-of-mass drift)`` (:func:`displacements`),
    ``u_q = sum_i exp(-i q . r_i^0) u_i`` on the N modes of the lattice
    (:func:`displacement_spectrum`), averaged over the frames of every
    ``compute(..., reset=False)`` call.

    Args:
        reference: ``(N, 2)`` reference sites r_i^0 [length], numbered as
            :func:`openactive.crystal.triangular_lattice`.
        n_x, n_y: lattice shape, ``N = n_x n_y``.
        box: ``(Lx, Ly)`` [length] of that lattice (sets the units of q).
        dq: shell width of :attr:`u2q_radial` [1/length], default 0.01.
    """

    def __init__(self, reference: np.ndarray, n_x: int, n_y: int, box: tuple[float, float],
                 dq: float = 0.01) -> None:
        ref = np.asarray(reference, dtype=np.float64)
        if ref.shape != (int(n_x) * int(n_y), 2):
            raise ValueError(
                f"reference of shape {ref.shape} does not match an n_x x n_y = {n_x} x {n_y} "
                f"lattice: need ({int(n_x) * int(n_y)}, 2)"
            )
        if not np.isfinite(dq) or dq <= 0:
            raise ValueError(f"dq must be a finite number > 0 [1/length], got {dq!r}")
        self._a = _spacing(n_x, n_y, box)
        self._ref, self._n_x, self._n_y = ref, int(n_x), int(n_y)
        self._box = (float(box[0]), float(box[1]))
        self._dq = float(dq)
        self._n_frames = 0

    def compute(self, system, reset: bool = True) -> DisplacementSpectrum:
        """Add the frame(s) of ``system`` (unwrapped positions; see
        :func:`~openactive.analysis.from_system`)."""
        _, pos = from_system(system)
        u = displacements(pos, self._ref)
        frames = u if u.ndim == 3 else u[None]
        uq = lattice_modes(frames, self._n_x, self._n_y)
        power = np.sum(uq.real**2 + uq.imag**2, axis=-1).sum(axis=0)
        u_sq = np.sum(u * u, axis=-1)
        if reset or self._n_frames == 0:
            self._power, self._u2_sum, self._u2_count, self._n_frames = power, 0.0, 0, 0
        else:
            self._power = self._power + power
        self._u2_sum += np.sum(u_sq)
        self._u2_count += u_sq.size
        self._n_frames += frames.shape[0]
        return self

    @property
    def reference(self) -> np.ndarray:
        """``(N, 2)`` reference sites [length]."""
        return self._ref

    @property
    def q(self) -> np.ndarray:
        """``(N - 1, 2)`` wavevectors [1/length] in the first Brillouin zone, m slowest."""
        q = lattice_wavevectors(self._n_x, self._n_y, self._a, reduce=True)
        return np.swapaxes(q, 0, 1).reshape(-1, 2)[1:]

    @property
    def u2q(self) -> np.ndarray:
        """``(N - 1,)`` <|u_qx|^2 + |u_qy|^2> [length^2] at :attr:`q`."""
        self._require("u2q")
        return np.swapaxes(self._power / self._n_frames, 0, 1).ravel()[1:]

    @property
    def q_radial(self) -> np.ndarray:
        """Shell centres [1/length] of :attr:`u2q_radial`."""
        return radial_average(self.q, self.u2q, self._dq)[0]

    @property
    def u2q_radial(self) -> np.ndarray:
        """<|u_q|^2> averaged over the shells of width dq."""
        return radial_average(self.q, self.u2q, self._dq)[1]

    @property
    def u2(self) -> float:
        """<u^2> [length^2], the mean of |u_i|^2 over sites and frames."""
        self._require("u2")
        return float(self._u2_sum / self._u2_count)

    def _repr_args(self) -> str:
        return (f"reference=<({self._ref.shape[0]}, 2) array>, n_x={self._n_x!r}, "
                f"n_y={self._n_y!r}, box={self._box!r}, dq={self._dq!r}")
