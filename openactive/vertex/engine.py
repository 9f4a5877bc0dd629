"""The vertex-model engine: jtVM and SPVM on a periodic tiling with T1 transitions (SPEC §2).

:class:`VertexEngine` owns a :class:`~openactive.vertex.mesh.Mesh`, the active variables
(one OU tension per edge, or one angle per vertex), the random stream and the unwrapped cell
centroids, and advances them with the Numba driver :func:`openactive.vertex._kernels.run_steps`.
``Simulation`` wraps it in the common run loop (writers, checkpoints, CLI).
"""

from __future__ import annotations

import json
import math
import numbers

import numba
import numpy as np

from openactive.errors import SimulationError
from openactive.particles.initial import triangular_lattice
from openactive.vertex import _kernels as K
from openactive.vertex.dynamics import (
    INTEGRATORS,
    MODELS,
    angle_kick,
    default_D_r,
    ou_coefficients,
)
from openactive.vertex.energy import interaction_forces as _interaction_forces
from openactive.vertex.mesh import MAX_SIDES, Mesh, describe_check, lattice_spacing

PARALLEL_MIN_CELLS = 4096
"""With ``parallel=None`` the threaded kernels are used from this many cells up.

Threads pay only when the cores are free: with GNU OpenMP's default spinning waits a step can
become 10x slower when another process holds a core; ``OMP_WAIT_POLICY=PASSIVE`` (set before
the first parallel call) avoids that, or pass ``parallel=False``.
"""

_NOISE_BLOCK = 1 << 21  # normals drawn per block (16 MiB)

_STATE_KEYS = (
    "model", "parameters", "box", "vertices", "vertex_neighbours", "vertex_cells",
    "vertex_edges", "cell_vertices", "cell_sides", "edge_vertices", "tension", "theta",
    "centroids", "centroid_images", "reference", "step", "time", "t1_count", "t1_refused",
    "t1_checked_step", "rng_state", "t1_key",
)


def _finite(name: str, value: object, *, low: float, strict: bool = True,
            high: float | None = None) -> float:
    """Return ``value`` as a float, or raise ValueError naming it and the allowed range."""
    rng = f"{'>' if strict else '>='} {low:g}" + (f" and < {high:g}" if high is not None else "")
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"VertexEngine: {name} must be a real number {rng}, got {value!r}")
    x = float(value)
    ok = math.isfinite(x) and (x > low if strict else x >= low)
    if high is not None:
        ok = ok and x < high
    if not ok:
        raise ValueError(f"VertexEngine: {name} must be a finite number {rng}, got {value!r}")
    return x


class VertexEngine:
    """Junction-tension (jtVM) or self-propelled-vertex (SPVM) vertex model, SPEC §2.

    Equation of motion (no translational noise), ``U`` from :mod:`openactive.vertex.energy`::

        zeta dr_mu/dt = -dU/dr_mu + lambda_mu,
        U = sum_i [k/(2 A0) (A_i - A0)^2 + k/2 (P_i - s0 sqrt(A0))^2],
        jtVM: lambda_mu = sum_{mu-nu} T_mu_nu l_hat_mu_nu,  tau dT/dt = -T + sqrt(2 f^2 tau) eta,
        SPVM: lambda_mu = f u(theta_mu),                   dtheta/dt = sqrt(2 D_r) eta,

    with the tensions (angles) advanced exactly and T1 transitions checked on every step (see
    :mod:`openactive.vertex.dynamics`, :mod:`openactive.vertex.transitions`). The start is the
    regular hexagonal tiling of :meth:`Mesh.hexagonal` (force-free, rigid for s0 < 3.81);
    initial tensions are drawn from the stationary N(0, f^2), initial angles uniformly.

    Args:
        model: ``"jtvm"`` (pair-wise) or ``"spvm"`` (particle-wise).
        n_x: cells per row, >= 3.
        n_y: rows, even, >= 4. ``N = n_x n_y`` cells, ``2N`` vertices, ``3N`` edges.
        f: jtVM tension standard deviation / SPVM propulsion force [energy/length], >= 0.
        tau: tension correlation time / angle time scale [time], > 0 (SPEC default 5).
        dt: time step [time], > 0 (the study: 0.01).
        s0: target shape index P0/sqrt(A0), > 0; default 3.72.
        k: stiffness [energy/length^2], > 0; default 1 (k A0 = 1 in reduced units).
        A0: preferred area [length^2], > 0; default 1.
        zeta: friction [energy time/length^2], > 0; default 1.
        t1_threshold: edge length [length] below which a T1 is made, > 0; default 0.02.
        t1_length: length of the new edge [length], > t1_threshold and < sqrt(A0);
            default 0.022.
        D_r: SPVM angle diffusion [1/time], >= 0; None (default) gives SPEC's 1/(2 tau); the
            study used 1/tau. Ignored by jtVM.
        integrator: ``"euler"`` (Euler-Maruyama, default) or ``"heun"``.
        remove_mean_force: subtract the mean vertex force on every force evaluation
            (default True, as in the study).
        seed: seed of the random stream, an integer >= 0; default 0.
        parallel: use the threaded kernels; None (default) picks them from
            :data:`PARALLEL_MIN_CELLS` cells up. Results do not depend on this choice.

    Raises:
        ValueError: an argument is out of range (the message names it, its value and range).
    """

    def __init__(
        self,
        *,
        model: str,
        n_x: int,
        n_y: int,
        f: float,
        tau: float,
        dt: float,
        s0: float = 3.72,
        k: float = 1.0,
        A0: float = 1.0,
        zeta: float = 1.0,
        t1_threshold: float = 0.02,
        t1_length: float = 0.022,
        D_r: float | None = None,
        integrator: str = "euler",
        remove_mean_force: bool = True,
        seed: int = 0,
        parallel: bool | None = None,
    ) -> None:
        if model not in MODELS:
            raise ValueError(f"VertexEngine: model must be one of {sorted(MODELS)}, "
                             f"got {model!r}")
        if integrator not in INTEGRATORS:
            raise ValueError(f"VertexEngine: integrator must be one of {sorted(INTEGRATORS)}, "
                             f"got {integrator!r}")
        if isinstance(n_x, bool) or not isinstance(n_x, numbers.Integral) or n_x < 3:
            raise ValueError(f"VertexEngine: n_x must be an integer >= 3, got {n_x!r}")
        if (isinstance(n_y, bool) or not isinstance(n_y, numbers.Integral) or n_y < 4
                or n_y % 2):
            raise ValueError(f"VertexEngine: n_y must be an even integer >= 4, got {n_y!r}")
        self._model = model
        self._n_x, self._n_y = int(n_x), int(n_y)
        self._f = _finite("f", f, low=0.0, strict=False)
        self._tau = _finite("tau", tau, low=0.0)
        self._dt = _finite("dt", dt, low=0.0)
        self._s0 = _finite("s0", s0, low=0.0)
        self._k = _finite("k", k, low=0.0)
        self._A0 = _finite("A0", A0, low=0.0)
        self._zeta = _finite("zeta", zeta, low=0.0)
        self._t1_threshold = _finite("t1_threshold", t1_threshold, low=0.0)
        self._t1_length = _finite("t1_length", t1_length, low=self._t1_threshold,
                                  high=math.sqrt(self._A0))
        if D_r is None:
            self._D_r = default_D_r(self._tau)
            self._D_r_convention = "SPEC: D_r = 1/(2 tau)"
        else:
            self._D_r = _finite("D_r", D_r, low=0.0, strict=False)
            if math.isclose(self._D_r, 1.0 / self._tau, rel_tol=1e-12):
                self._D_r_convention = "study: D_r = 1/tau"
            elif math.isclose(self._D_r, 0.5 / self._tau, rel_tol=1e-12):
                self._D_r_convention = "SPEC: D_r = 1/(2 tau)"
            else:
                self._D_r_convention = "custom"
        self._integrator = integrator
        if not isinstance(remove_mean_force, (bool, np.bool_)):
            raise ValueError("VertexEngine: remove_mean_force must be True or False, "
                             f"got {remove_mean_force!r}")
        self._remove_mean_force = bool(remove_mean_force)
        if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
            raise ValueError(f"VertexEngine: seed must be an integer >= 0, got {seed!r}")
        self._seed = int(seed)
        if parallel is not None and not isinstance(parallel, (bool, np.bool_)):
            raise ValueError(f"VertexEngine: parallel must be None, True or False, "
                             f"got {parallel!r}")

        self._mesh = Mesh.hexagonal(self._n_x, self._n_y, self._A0)
        V, N, E = self._mesh.n_vertices, self._mesh.n_cells, self._mesh.n_edges
        if parallel is None:
            parallel = N >= PARALLEL_MIN_CELLS and numba.get_num_threads() > 1
        self._parallel = bool(parallel)

        ss = np.random.SeedSequence(self._seed)
        self._rng = np.random.Generator(np.random.PCG64(ss))
        self._t1_key = np.uint64(
            np.random.SeedSequence(self._seed, spawn_key=(0x71,)).generate_state(1, np.uint64)[0]
        )
        if model == "jtvm":
            self._tension = self._f * self._rng.standard_normal(E)
            self._theta = np.zeros(0)
        else:
            self._tension = np.zeros(0)
            self._theta = self._rng.uniform(0.0, 2.0 * np.pi, V)

        self._fpar = np.zeros(K.N_FPAR)
        fp = self._fpar
        fp[K.F_LX], fp[K.F_LY] = self._mesh.box
        fp[K.F_KA] = self._k / self._A0
        fp[K.F_A0] = self._A0
        fp[K.F_KP] = self._k
        fp[K.F_P0] = self._s0 * math.sqrt(self._A0)
        fp[K.F_DTZ] = self._dt / self._zeta
        fp[K.F_F] = self._f
        fp[K.F_OU_DECAY], fp[K.F_OU_KICK] = ou_coefficients(self._f, self._tau, self._dt)
        fp[K.F_ANGLE_KICK] = angle_kick(self._D_r, self._dt)
        fp[K.F_T1_THR] = self._t1_threshold
        fp[K.F_T1_LEN] = self._t1_length
        self._ipar = np.zeros(K.N_IPAR, dtype=np.int64)
        self._ipar[K.I_MODEL] = MODELS[model]
        self._ipar[K.I_INTEGRATOR] = INTEGRATORS[integrator]
        self._ipar[K.I_PARALLEL] = int(self._parallel)
        self._ipar[K.I_REMOVE_MEAN] = int(self._remove_mean_force)

        self._step = 0
        # T1s done, T1s refused, last step index whose T1 pass has run (-1: none)
        self._counters = np.array([0, 0, -1], dtype=np.int64)
        self._area = np.empty(N)
        self._perim = np.empty(N)
        self._force = np.empty((V, 2))
        self._force2 = np.empty((V, 2))
        self._pos_tmp = np.empty((V, 2))
        self._status = np.zeros(3, dtype=np.int64)
        self._noise_buf = np.empty((0, 0))
        self._saved: list[np.ndarray] | None = None  # rollback buffers of step()
        self._saved_step = 0
        self._saved_rng: dict = {}

        # unwrapped centroids start on the triangular lattice (cell i = row * n_x + col)
        r0, _ = triangular_lattice(self._n_x, self._n_y, lattice_spacing(self._A0))
        _, _, raw = self._mesh.geometry()
        L = np.asarray(self._mesh.box)
        self._cent_img = np.floor((r0 - raw) / L + 0.5).astype(np.int64)
        self._cent = raw + self._cent_img * L
        self._reference = self._cent.copy()
        self._mesh.check("VertexEngine: initial tiling")

    # ------------------------------------------------------------------ description
    def __repr__(self) -> str:
        D_r = None if self._D_r_convention.startswith("SPEC") and self._D_r == default_D_r(
            self._tau) else self._D_r
        return (f"VertexEngine(model={self._model!r}, n_x={self._n_x}, n_y={self._n_y}, "
                f"f={self._f!r}, tau={self._tau!r}, dt={self._dt!r}, s0={self._s0!r}, "
                f"k={self._k!r}, A0={self._A0!r}, zeta={self._zeta!r}, "
                f"t1_threshold={self._t1_threshold!r}, t1_length={self._t1_length!r}, "
                f"D_r={D_r!r}, integrator={self._integrator!r}, "
                f"remove_mean_force={self._remove_mean_force!r}, seed={self._seed!r})")

    def _parameters(self) -> dict:
        return {
            "model": self._model, "n_x": self._n_x, "n_y": self._n_y, "f": self._f,
            "tau": self._tau, "dt": self._dt, "s0": self._s0, "k": self._k, "A0": self._A0,
            "zeta": self._zeta, "t1_threshold": self._t1_threshold,
            "t1_length": self._t1_length, "D_r": self._D_r, "integrator": self._integrator,
            "remove_mean_force": self._remove_mean_force, "seed": self._seed,
        }

    def conventions(self) -> dict:
        """Model conventions for run metadata (JSON-serialisable)."""
        return {
            "model": self._model,
            "energy": "U = sum_i [k/(2 A0) (A_i - A0)^2 + k/2 (P_i - P0)^2]",
            "P0": self._s0 * math.sqrt(self._A0),
            "active_force": ("jtVM: lambda_mu = sum_edges T_mu_nu l_hat_mu_nu (pair-wise)"
                             if self._model == "jtvm" else
                             "SPVM: lambda_mu = f u(theta_mu) (particle-wise)"),
            "tension_variance": self._f ** 2 if self._model == "jtvm" else None,
            "tension_correlation_time": self._tau if self._model == "jtvm" else None,
            "tension_update": "exact OU: T <- T e^{-dt/tau} + f sqrt(1 - e^{-2 dt/tau}) N(0,1)",
            "D_r": self._D_r if self._model == "spvm" else None,
            "D_r_convention": self._D_r_convention if self._model == "spvm" else None,
            "t1_threshold": self._t1_threshold,
            "t1_length": self._t1_length,
            "t1_new_tension": "stationary N(0, f^2), counter-based draw (seed, step, edge)",
            "t1_checked": "every step",
            "max_sides": MAX_SIDES,
            "integrator": self._integrator,
            "remove_mean_force": self._remove_mean_force,
            "lattice_spacing": lattice_spacing(self._A0),
            "centroid": "area centroid (SPEC §2), unwrapped, cell i = row * n_x + col",
            "rng": "numpy PCG64 (tensions/angles), SplitMix64 hash (T1 tensions)",
        }

    # ------------------------------------------------------------------ sizes and time
    @property
    def model(self) -> str:
        """``"jtvm"`` or ``"spvm"``."""
        return self._model

    @property
    def box(self) -> tuple[float, float]:
        """``(Lx, Ly)`` [length]."""
        return self._mesh.box

    @property
    def n_cells(self) -> int:
        """Number of cells N."""
        return self._mesh.n_cells

    @property
    def n_vertices(self) -> int:
        """Number of vertices V = 2N."""
        return self._mesh.n_vertices

    @property
    def n_edges(self) -> int:
        """Number of edges E = 3N."""
        return self._mesh.n_edges

    @property
    def step_count(self) -> int:
        """Steps taken."""
        return self._step

    @property
    def time(self) -> float:
        """Simulated time ``step_count * dt`` [time]."""
        return self._step * self._dt

    @property
    def dt(self) -> float:
        """Time step [time]."""
        return self._dt

    @property
    def t1_count(self) -> int:
        """Cumulative number of T1 transitions."""
        return int(self._counters[0])

    @property
    def t1_refused(self) -> int:
        """Cumulative number of refused T1 attempts (short edge of a triangular cell, ...)."""
        return int(self._counters[1])

    @property
    def mesh(self) -> Mesh:
        """The tiling (live object; do not modify it, use :meth:`set_vertices`)."""
        return self._mesh

    @property
    def tensions(self) -> np.ndarray:
        """jtVM edge tensions ``(E,)`` [energy/length] (a copy; empty for SPVM)."""
        return self._tension.copy()

    @property
    def angles(self) -> np.ndarray:
        """SPVM vertex angles ``(V,)`` [rad], unwrapped (a copy; empty for jtVM)."""
        return self._theta.copy()

    # ------------------------------------------------------------------ observables
    def centroids(self) -> np.ndarray:
        """Unwrapped area centroids of the cells, ``(N, 2)`` [length] (SPEC §2).

        Tracked continuously: on every step each centroid moves to the periodic image nearest
        its previous value, so displacements from :meth:`reference` are meaningful.
        """
        return self._cent.copy()

    def positions(self) -> np.ndarray:
        """The engine protocol's positions: the cell centroids (:meth:`centroids`)."""
        return self.centroids()

    def reference(self) -> np.ndarray:
        """Initial centroids ``(N, 2)`` [length]: the triangular lattice of spacing
        ``a = sqrt(2/sqrt(3) A0)`` numbered ``i = row * n_x + col``."""
        return self._reference.copy()

    def vertices(self) -> np.ndarray:
        """Vertex positions ``(V, 2)`` [length], folded into the box."""
        return self._mesh.positions.copy()

    def set_vertices(self, positions: np.ndarray, check: bool = True) -> None:
        """Replace the vertex positions (topology unchanged).

        Args:
            positions: ``(V, 2)`` finite positions [length] (folded into the box).
            check: validate the resulting mesh (default True). With False an invalid mesh is
                accepted, and :meth:`check` or the next :meth:`step` reports it.

        Raises:
            ValueError: wrong shape, non-finite values, or (with ``check``) an invalid mesh;
                the engine is then unchanged. Centroids move to the image nearest their
                previous values.
        """
        p = np.asarray(positions, dtype=np.float64)
        V = self.n_vertices
        if p.shape != (V, 2):
            raise ValueError(f"set_vertices: positions must have shape ({V}, 2), got {p.shape}")
        if not np.all(np.isfinite(p)):
            raise ValueError("set_vertices: positions must be finite (found NaN or inf)")
        L = np.asarray(self._mesh.box)
        old = self._mesh.positions.copy()
        new = np.mod(p, L)
        new = np.where(new >= L, new - L, new)  # mod(-tiny, L) rounds to L
        self._mesh.positions[:] = new
        if check:
            code, index, value = self._check_code()
            if code != K.CHECK_OK:
                self._mesh.positions[:] = old
                raise ValueError("set_vertices: " + describe_check(code, index, value,
                                                                   self._mesh.box))
        _, _, raw = self._mesh.geometry()
        if np.all(np.isfinite(raw)):
            K.track_centroids(raw, self._cent, self._cent_img, *self._mesh.box)
        self._counters[2] = -1  # new positions: the next step checks for T1s again

    def energy(self) -> float:
        """Elastic energy U [energy] (SPEC §2)."""
        A, P, _, _ = K.geometry(self._mesh.positions, self._mesh.cell_vertices,
                                self._mesh.cell_sides, *self._mesh.box)
        return float(K.energy(A, P, self._fpar[K.F_KA], self._A0, self._k,
                              self._fpar[K.F_P0]))

    def areas(self) -> np.ndarray:
        """Cell areas ``(N,)`` [length^2]."""
        return self._mesh.areas()

    def perimeters(self) -> np.ndarray:
        """Cell perimeters ``(N,)`` [length]."""
        return self._mesh.perimeters()

    def interaction_forces(self) -> np.ndarray:
        """``-dU/dr`` per vertex, ``(V, 2)`` [energy/length] (analytic)."""
        return _interaction_forces(self._mesh, self._k, self._A0, self._s0)

    def active_forces(self) -> np.ndarray:
        """Active forces lambda per vertex, ``(V, 2)`` [energy/length] (jtVM tensions along the
        edges, or SPVM ``f u(theta)``); the dynamics additionally subtract the mean total
        force when ``remove_mean_force`` is on."""
        A, P, _, _ = K.geometry(self._mesh.positions, self._mesh.cell_vertices,
                                self._mesh.cell_sides, *self._mesh.box)
        _, f_act = K.forces(self._mesh.positions, self._mesh.vertex_neighbours,
                            self._mesh.vertex_cells, self._mesh.vertex_edges, A, P, self._fpar,
                            self._ipar[K.I_MODEL], self._tension, self._theta)
        return f_act

    # ------------------------------------------------------------------ checks
    def _check_code(self) -> tuple[int, int, float]:
        m = self._mesh
        code, index, value = K.check_mesh(m.positions, m.vertex_neighbours, m.vertex_cells,
                                          m.vertex_edges, m.cell_vertices, m.cell_sides,
                                          m.edge_vertices, *m.box)
        return int(code), int(index), float(value)

    def check(self) -> None:
        """Raise :class:`SimulationError` if the mesh is invalid or a value is not finite.

        See :meth:`Mesh.check` for what is checked.
        """
        code, index, value = self._check_code()
        if code != K.CHECK_OK:
            raise SimulationError(f"step {self._step} (t = {self.time:g}): "
                                  + describe_check(code, index, value, self._mesh.box))
        for name, arr in (("tension", self._tension), ("angle", self._theta),
                          ("centroid", self._cent)):
            if not np.all(np.isfinite(arr)):
                raise SimulationError(f"step {self._step} (t = {self.time:g}): a {name} is not "
                                      "finite (the run blew up); reduce dt")

    # ------------------------------------------------------------------ dynamics
    def _noise(self, n: int) -> np.ndarray:
        """Normals for ``n`` steps, ``(n, E)`` (jtVM) or ``(n, V)`` (SPVM), from the stream."""
        if self._model == "jtvm" and self._f == 0.0:
            return np.zeros((n, 0))  # tensions are exactly 0; draw nothing
        width = self.n_edges if self._model == "jtvm" else self.n_vertices
        if self._noise_buf.shape[0] < n or self._noise_buf.shape[1] != width:
            self._noise_buf = np.empty((n, width))
        out = self._noise_buf[:n]
        self._rng.standard_normal(out=out)
        return out

    def step(self, n: int = 1, check: bool = True) -> None:
        """Advance ``n`` time steps (T1 checks on every step).

        Args:
            n: number of steps, an integer >= 0.
            check: run the full mesh check of :meth:`check` at the end (default True). Areas
                are checked on every step regardless.

        Raises:
            ValueError: ``n`` is not an integer >= 0.
            SimulationError: the mesh became invalid (an inverted cell, NaN, a cell with too
                many sides). The engine is then reset to its state before this call, so
                that it still holds the last good state.
        """
        if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 0:
            raise ValueError(f"VertexEngine.step: n must be an integer >= 0, got {n!r}")
        n = int(n)
        if n == 0:
            return
        self._save()
        width = self.n_edges if self._model == "jtvm" else self.n_vertices
        block = max(1, min(n, _NOISE_BLOCK // width))
        done = 0
        m = self._mesh
        while done < n:
            b = min(block, n - done)
            noise = self._noise(b)
            K.run_steps(m.positions, self._pos_tmp, m.vertex_neighbours, m.vertex_cells,
                        m.vertex_edges, m.cell_vertices, m.cell_sides, m.edge_vertices,
                        self._tension, self._theta, noise, np.int64(b),
                        np.int64(self._step), self._fpar, self._ipar, self._t1_key,
                        self._area, self._perim, self._cent, self._cent_img, self._force,
                        self._force2, self._counters, self._status)
            code, s, index = (int(x) for x in self._status)
            if code != K.OK:
                bad_step = self._step + s
                self._roll_back()
                if code == K.ERR_AREA:
                    what = (f"cell {index} has a non-positive or non-finite area "
                            "(inverted cell or blow-up)")
                else:
                    what = f"a T1 on edge {index} would give a cell more than {MAX_SIDES} sides"
                raise SimulationError(
                    f"invalid vertex mesh at step {bad_step} (t = {bad_step * self._dt:g}): "
                    f"{what}. The engine was reset to step {self._step}, its state before "
                    "this call; try a smaller dt or f, or a larger t1_threshold.")
            self._step += b
            done += b
        if check:
            try:
                self.check()
            except SimulationError as err:
                self._roll_back()
                raise SimulationError(f"{err}. The engine was reset to step {self._step}, its "
                                      "state before this call.") from None

    # ------------------------------------------------------------------ state
    def _live_arrays(self) -> list[np.ndarray]:
        m = self._mesh
        return [m.positions, m.vertex_neighbours, m.vertex_cells, m.vertex_edges,
                m.cell_vertices, m.cell_sides, m.edge_vertices, self._tension, self._theta,
                self._cent, self._cent_img, self._counters]

    def _save(self) -> None:
        """Copy the mutable state into preallocated buffers (for :meth:`_roll_back`)."""
        live = self._live_arrays()
        if self._saved is None:
            self._saved = [np.empty_like(a) for a in live]
        for dst, src in zip(self._saved, live, strict=True):
            np.copyto(dst, src)
        self._saved_step = self._step
        self._saved_rng = self._rng.bit_generator.state

    def _roll_back(self) -> None:
        """Return to the state of the last :meth:`_save`."""
        for dst, src in zip(self._live_arrays(), self._saved, strict=True):
            np.copyto(dst, src)
        self._step = self._saved_step
        self._rng.bit_generator.state = self._saved_rng

    def get_state(self) -> dict[str, np.ndarray]:
        """Everything needed to continue the run bit-for-bit, as a dict of arrays (npz-ready).

        Keys: ``model``, ``parameters`` (0-d JSON strings), ``box``, ``vertices``, the topology
        arrays, ``tension``, ``theta``, ``centroids``, ``centroid_images``, ``reference``,
        ``step``, ``time``, ``t1_count``, ``t1_refused``, ``t1_checked_step`` (0-d),
        ``rng_state`` (0-d JSON of the PCG64 state) and ``t1_key``.
        """
        m = self._mesh
        return {
            "model": np.array(self._model),
            "parameters": np.array(json.dumps(self._parameters(), sort_keys=True)),
            "box": np.array(m.box, dtype=np.float64),
            "vertices": m.positions.copy(),
            "vertex_neighbours": m.vertex_neighbours.copy(),
            "vertex_cells": m.vertex_cells.copy(),
            "vertex_edges": m.vertex_edges.copy(),
            "cell_vertices": m.cell_vertices.copy(),
            "cell_sides": m.cell_sides.copy(),
            "edge_vertices": m.edge_vertices.copy(),
            "tension": self._tension.copy(),
            "theta": self._theta.copy(),
            "centroids": self._cent.copy(),
            "centroid_images": self._cent_img.copy(),
            "reference": self._reference.copy(),
            "step": np.array(self._step, dtype=np.int64),
            "time": np.array(self.time, dtype=np.float64),
            "t1_count": np.array(self._counters[0], dtype=np.int64),
            "t1_refused": np.array(self._counters[1], dtype=np.int64),
            "t1_checked_step": np.array(self._counters[2], dtype=np.int64),
            "rng_state": np.array(json.dumps(self._rng.bit_generator.state)),
            "t1_key": np.array([self._t1_key], dtype=np.uint64),
        }

    def set_state(self, state: dict[str, np.ndarray]) -> None:
        """Restore a :meth:`get_state` dict (e.g. loaded from an npz checkpoint).

        The engine must have been built with the same parameters.

        Raises:
            ValueError: a key is missing, a shape or the parameters do not match, or the
                restored mesh is invalid (the engine is then unchanged).
        """
        missing = [key for key in _STATE_KEYS if key not in state]
        if missing:
            raise ValueError(f"set_state: missing keys {missing}")
        params = json.loads(str(np.asarray(state["parameters"])[()]))
        mine = self._parameters()
        diff = {key: (params.get(key), mine[key]) for key in mine if params.get(key) != mine[key]}
        if diff:
            raise ValueError("set_state: the state was made with other parameters "
                             f"(state, engine): {diff}")
        m = self._mesh
        V, N, E = m.n_vertices, m.n_cells, m.n_edges
        want = {
            "vertices": (V, 2), "vertex_neighbours": (V, 3), "vertex_cells": (V, 3),
            "vertex_edges": (V, 3), "cell_vertices": (N, MAX_SIDES), "cell_sides": (N,),
            "edge_vertices": (E, 2), "centroids": (N, 2), "centroid_images": (N, 2),
            "reference": (N, 2), "tension": self._tension.shape, "theta": self._theta.shape,
        }
        for key, shape in want.items():
            if np.shape(state[key]) != shape:
                raise ValueError(f"set_state: {key} must have shape {shape}, "
                                 f"got {np.shape(state[key])}")
        r = np.asarray(state["vertices"], dtype=np.float64)
        if not (np.all(np.isfinite(r)) and np.all(r >= 0.0) and np.all(r <= m.box)):
            raise ValueError("set_state: vertices must be finite and folded into the box "
                             f"[0, {m.box[0]:g}] x [0, {m.box[1]:g}]")
        new = Mesh(np.array(state["vertices"], dtype=np.float64),
                   np.array(state["vertex_neighbours"], dtype=np.int64),
                   np.array(state["vertex_cells"], dtype=np.int64),
                   np.array(state["vertex_edges"], dtype=np.int64),
                   np.array(state["cell_vertices"], dtype=np.int64),
                   np.array(state["cell_sides"], dtype=np.int64),
                   np.array(state["edge_vertices"], dtype=np.int64), m.box)
        try:
            new.check("set_state")
        except SimulationError as err:
            raise ValueError(str(err)) from None
        try:
            rng = np.random.Generator(np.random.PCG64())
            rng.bit_generator.state = json.loads(str(np.asarray(state["rng_state"])[()]))
        except (ValueError, TypeError, KeyError) as err:
            raise ValueError(f"set_state: rng_state is not a PCG64 state: {err}") from None
        self._restore(state, rng)

    def _restore(self, state: dict[str, np.ndarray], rng: np.random.Generator | None = None,
                 ) -> None:
        """Copy a state into the engine without any checks (used to roll back)."""
        if rng is None:
            rng = np.random.Generator(np.random.PCG64())
            rng.bit_generator.state = json.loads(str(np.asarray(state["rng_state"])[()]))
        m = self._mesh
        # copies, so the caller's arrays are never aliased
        for name in ("positions", "vertex_neighbours", "vertex_cells", "vertex_edges",
                     "cell_vertices", "cell_sides", "edge_vertices"):
            key = "vertices" if name == "positions" else name
            getattr(m, name)[:] = np.asarray(state[key])
        self._tension[:] = np.asarray(state["tension"], dtype=np.float64)
        self._theta[:] = np.asarray(state["theta"], dtype=np.float64)
        self._cent[:] = np.asarray(state["centroids"], dtype=np.float64)
        self._cent_img[:] = np.asarray(state["centroid_images"], dtype=np.int64)
        self._reference[:] = np.asarray(state["reference"], dtype=np.float64)
        self._step = int(np.asarray(state["step"])[()])
        self._counters[0] = int(np.asarray(state["t1_count"])[()])
        self._counters[1] = int(np.asarray(state["t1_refused"])[()])
        self._counters[2] = int(np.asarray(state["t1_checked_step"])[()])
        self._t1_key = np.uint64(np.asarray(state["t1_key"]).ravel()[0])
        self._rng = rng
