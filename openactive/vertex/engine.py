"""The vertex-model engine: jtVM and SPVM on a periodic tiling with T1 transitions (science §2).

:class:`VertexEngine` owns a :class:`~openactive.vertex.mesh.Mesh`, the active variables
(one OU tension per edge, or one angle per vertex), the random stream and the unwrapped cell
centroids, and advances them with the Numba driver :func:`openactive.vertex._step.run_steps`.
It satisfies :class:`openactive.engine.Engine`, so ``Simulation`` runs it like any other model;
its parameters are :class:`~openactive.vertex.parameters.VertexParameters`, what its state
measures (sizes, centroids, areas, energy, forces) :class:`~openactive.vertex.observables.
TissueObservables`, its exact checkpoints :mod:`openactive.vertex.state`, and the normals it
draws ahead of the kernel :mod:`openactive.vertex._normals`.
"""

from __future__ import annotations

import dataclasses
import numbers
from typing import TYPE_CHECKING, Any

import numba
import numpy as np

from openactive import checks
from openactive.crystal import triangular_lattice
from openactive.errors import SceneError, SimulationError
from openactive.units import SHAPE_INDEX, default_D_r
from openactive.vertex import _checks, _geometry, _step
from openactive.vertex import state as _state
from openactive.vertex._normals import NormalBlocks
from openactive.vertex.mesh import (
    MAX_SIDES,
    Mesh,
    describe_check,
    hexagonal_box,
    lattice_spacing,
)
from openactive.vertex.observables import TissueObservables
from openactive.vertex.parameters import VertexParameters

if TYPE_CHECKING:  # pragma: no cover
    from openactive.scene import Scene

PARALLEL_MIN_CELLS = {"jtvm": 1728, "spvm": 432}
"""With ``parallel=None`` the threaded kernel is used from this many cells up (and only with
more than one Numba thread); below, the serial one. Pass ``parallel=`` to override.

The measured crossovers of ``benchmarks/vertex.py`` on 2 free cores (``benchmarks/RESULTS.md``,
OpenMP's default wait policy): at N = 108, the study's size, the threaded kernel is 1.4-1.7x
slower (its parallel regions per step cost more than the step itself); it is faster from 1728
cells (jtVM) and 432 (SPVM, whose per-vertex cos/sin parallelise well) at every larger N
measured, up to 1.6x. The serial kernel has the helper thread that draws normals on the second
core. Threads pay only when the cores are free: on cores other jobs are using, GNU OpenMP's
spinning waits can make a step several times slower, which is why ``import openactive`` sets
``OMP_WAIT_POLICY=PASSIVE`` when it finds the cores busy
(:func:`openactive.threads.choose_wait_policy`), at a wake-up cost per parallel region.
"""


class VertexEngine(TissueObservables):
    """Junction-tension (jtVM) or self-propelled-vertex (SPVM) vertex model, science §2.

    Equation of motion (no translational noise), ``U`` from :mod:`openactive.vertex.energy`::

        zeta dr_mu/dt = -dU/dr_mu + lambda_mu,
        U = sum_i [k/(2 A0) (A_i - A0)^2 + k/2 (P_i - s0 sqrt(A0))^2],
        jtVM: lambda_mu = sum_{mu-nu} T_mu_nu l_hat_mu_nu,  tau dT/dt = -T + sqrt(2 f^2 tau) eta,
        SPVM: lambda_mu = f u(theta_mu),                   dtheta/dt = sqrt(2 D_r) eta,

    with the tensions (angles) advanced exactly and T1 transitions checked on every step (see
    :mod:`openactive.vertex.dynamics`, :mod:`openactive.vertex.transitions`). The start is the
    regular hexagonal tiling of :meth:`Mesh.hexagonal` (force-free, rigid for s0 < 3.81), or
    a given ``mesh`` (a frame read, :mod:`openactive.configuration`); initial tensions are
    drawn from the stationary N(0, f^2), initial angles uniformly unless given.

    Args:
        model: ``"jtvm"`` (pair-wise) or ``"spvm"`` (particle-wise).
        n_x: cells per row, >= 3.
        n_y: rows, even, >= 4. ``N = n_x n_y`` cells, ``2N`` vertices, ``3N`` edges.
        f: jtVM tension standard deviation / SPVM propulsion force [energy/length], >= 0.
        tau: tension correlation time / angle time scale [time], > 0 (default 5, science §2).
        dt: time step [time], > 0 (the study: 0.01).
        s0: target shape index P0/sqrt(A0), > 0; default
            :data:`openactive.units.SHAPE_INDEX` (3.72).
        k: stiffness [energy/length^2], > 0; default 1 (k A0 = 1 in reduced units).
        A0: preferred area [length^2], > 0; default 1.
        zeta: friction [energy time/length^2], > 0; default 1.
        t1_threshold: edge length [length] below which a T1 is made, > 0; default 0.02.
        t1_length: length of the new edge [length], > t1_threshold and < sqrt(A0);
            default 0.022.
        D_r: SPVM angle diffusion [1/time], >= 0; None (default) gives 1/(2 tau) (science
            §1); the study used 1/tau. Ignored by jtVM.
        integrator: ``"euler"`` (Euler-Maruyama, default) or ``"heun"``.
        remove_mean_force: subtract the mean vertex force on every force evaluation
            (default True, as in the study).
        seed: seed of the random stream, an integer >= 0; default 0.
        parallel: use the threaded kernels; None (default) picks them from
            :data:`PARALLEL_MIN_CELLS` cells up (per model). Results do not depend on this choice.
        mesh: the start, a valid tiling of ``n_x n_y`` cells in the box of :func:`hexagonal_box
            <openactive.vertex.mesh.hexagonal_box>` (a copy is used); None (default): the
            hexagonal tiling.
        centroids: with ``mesh``, ``(N, 2)`` unwrapped centroids [length] that choose each
            cell centroid's periodic image (the centroids are computed from the vertices and
            must agree with these to 1e-3 sqrt(A0)); they become the reference sites. None:
            the images nearest the hexagonal tiling's centres.
        angles: SPVM only, ``(V,)`` initial vertex angles [rad]; None: uniform.

    Raises:
        ValueError: an argument is out of range (the message names it, its value and range).
        SimulationError: the given ``mesh`` is not a valid tiling (:meth:`Mesh.check`).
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
        s0: float = SHAPE_INDEX,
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
        mesh: Mesh | None = None,
        centroids: np.ndarray | None = None,
        angles: np.ndarray | None = None,
    ) -> None:
        self._p = p = VertexParameters(
            model=model, n_x=n_x, n_y=n_y, f=f, tau=tau, dt=dt, s0=s0, k=k, A0=A0, zeta=zeta,
            t1_threshold=t1_threshold, t1_length=t1_length, D_r=D_r, integrator=integrator,
            remove_mean_force=remove_mean_force, seed=seed)
        self._base = p  # the parameters a checkpoint is matched against (a ramp moves _p)
        self._prefactor = 1.0  # force_prefactor of the scene (set by from_scene)
        self._dt = p.dt
        if parallel is not None:
            parallel = checks.boolean("VertexEngine: parallel", parallel)

        if angles is not None and p.model != "spvm":
            raise ValueError(f"VertexEngine: the {p.model} model has no vertex angles")
        self._mesh = (Mesh.hexagonal(p.n_x, p.n_y, p.A0) if mesh is None
                      else _start_mesh(mesh, p))
        V, N, E = self._mesh.n_vertices, self._mesh.n_cells, self._mesh.n_edges
        if parallel is None:
            parallel = N >= PARALLEL_MIN_CELLS[p.model] and numba.get_num_threads() > 1
        self._parallel = parallel

        ss = np.random.SeedSequence(p.seed)
        self._rng = np.random.Generator(np.random.PCG64(ss))
        self._t1_key = np.uint64(
            np.random.SeedSequence(p.seed, spawn_key=(0x71,)).generate_state(1, np.uint64)[0]
        )
        if p.model == "jtvm":
            self._tension = p.f * self._rng.standard_normal(E)
            self._theta = np.zeros(0)
        else:
            self._tension = np.zeros(0)
            self._theta = (self._rng.uniform(0.0, 2.0 * np.pi, V) if angles is None else
                           checks.finite_array("initial angles", angles, (V,)).copy())

        self._fpar, self._ipar = p.kernel_vectors(self._mesh.box)

        self._step = 0
        # T1s done, T1s refused, last step index whose T1 pass has run (-1: none)
        self._counters = np.array([0, 0, -1], dtype=np.int64)
        self._area = np.empty(N)
        self._perim = np.empty(N)
        self._force = np.empty((V, 2))
        self._force2 = np.empty((V, 2))
        self._pos_tmp = np.empty((V, 2))
        self._status = np.zeros(3, dtype=np.int64)
        self._normals = NormalBlocks()
        self._saved: list[np.ndarray] | None = None  # rollback buffers of step()
        self._saved_step = 0
        self._saved_rng: dict = {}

        self._mesh.check("VertexEngine: initial tiling")
        # unwrapped centroids start at the images of the given ones, or nearest the triangular
        # lattice (cell i = row * n_x + col)
        if centroids is None:
            r0, _ = triangular_lattice(p.n_x, p.n_y, lattice_spacing(p.A0))
        else:
            r0 = checks.finite_array("initial centroids", centroids, (N, 2))
        _, _, raw = self._mesh.geometry()
        L = np.asarray(self._mesh.box)
        self._cent_img = np.floor((r0 - raw) / L + 0.5).astype(np.int64)
        self._cent = raw + self._cent_img * L
        if centroids is not None:
            off = np.hypot(*(self._cent - r0).T)
            if off.max() > 1e-3 * np.sqrt(p.A0):
                i = int(np.argmax(off))
                raise ValueError(f"VertexEngine: the centroid given for cell {i} is "
                                 f"{off[i]:.3g} from the centroid of its vertices (the "
                                 "centroids and the mesh are not of the same frame)")
        self._reference = self._cent.copy()

    @classmethod
    def from_scene(cls, scene: Scene) -> VertexEngine:
        """The engine of a validated jtVM/SPVM scene.

        The applied force amplitude is ``scene.force_prefactor * scene.f``; ``D_r`` is the
        scene's (1/(2 tau), science §1, filled in when unset). With ``initial = "file"`` the
        start is the frame read (:func:`openactive.vertex.initial.from_file`). A value the
        Scene accepts but the engine cannot (e.g. ``n_y = 2``) is a
        :class:`~openactive.SceneError`.
        """
        start: dict[str, Any] = {}
        if scene.initial == "file":
            from openactive.vertex.initial import from_file

            start = from_file(scene)
        try:
            engine = cls(model=scene.model, n_x=scene.n_x, n_y=scene.n_y,
                         f=scene.force_prefactor * scene.f, tau=scene.tau, dt=scene.dt,
                         s0=scene.s0, k=scene.k, A0=scene.A0, zeta=scene.zeta,
                         t1_threshold=scene.t1_threshold, t1_length=scene.t1_length,
                         D_r=scene.D_r_value, integrator=scene.integrator,
                         remove_mean_force=scene.remove_mean_force, seed=scene.seed, **start)
        except ValueError as exc:
            if isinstance(exc, SceneError):
                raise
            raise SceneError(f"scene rejected by the {scene.model} engine: {exc}") from exc
        engine._prefactor = scene.force_prefactor
        return engine

    # ------------------------------------------------------------------ description
    def __repr__(self) -> str:
        p = self._p
        D_r = None if p.D_r_convention.startswith("default") and p.D_r == default_D_r(
            p.tau) else p.D_r
        return (f"VertexEngine(model={p.model!r}, n_x={p.n_x}, n_y={p.n_y}, "
                f"f={p.f!r}, tau={p.tau!r}, dt={p.dt!r}, s0={p.s0!r}, "
                f"k={p.k!r}, A0={p.A0!r}, zeta={p.zeta!r}, "
                f"t1_threshold={p.t1_threshold!r}, t1_length={p.t1_length!r}, "
                f"D_r={D_r!r}, integrator={p.integrator!r}, "
                f"remove_mean_force={p.remove_mean_force!r}, seed={p.seed!r})")

    @property
    def parameters(self) -> VertexParameters:
        """The validated parameters of this run (:class:`VertexParameters`)."""
        return self._p

    def metadata(self) -> dict[str, Any]:
        """Model conventions for the run metadata (JSON-serialisable,
        :meth:`VertexParameters.metadata`)."""
        return self._base.metadata()

    def activity(self) -> dict[str, float]:
        """``{"f": f, "tau": tau}`` applied now (f in the scene's convention, before
        ``force_prefactor``; :mod:`openactive.ramp`)."""
        return {"f": self._p.f / self._prefactor, "tau": self._p.tau}

    def set_activity(self, *, f: float | None = None, tau: float | None = None) -> None:
        """Apply f (the scene's convention) and/or tau from the next step on. jtVM's tensions
        keep their values and relax to the new N(0, f^2) over tau (their exact OU update at
        the new f and tau); a tau ramp moves SPVM's D_r = 1/(2 tau) with it."""
        changes: dict[str, Any] = {}
        if f is not None:
            changes["f"] = self._prefactor * float(f)
        if tau is not None:
            changes["tau"] = float(tau)
            changes["D_r"] = None  # the default 1/(2 tau) at the new tau
        self._p = dataclasses.replace(self._p, **changes)
        self._fpar, self._ipar = self._p.kernel_vectors(self._mesh.box)

    def set_state(self, *, positions: np.ndarray | None = None,
                  angles: np.ndarray | None = None, vertices: np.ndarray | None = None) -> None:
        """Set the vertex positions (:meth:`set_vertices`); a tissue has no settable
        ``positions`` (its centroids follow the vertices) and no ``angles``.

        Raises:
            SimulationError: ``positions`` or ``angles`` given.
            ValueError: bad vertices (see :meth:`set_vertices`).
        """
        if positions is not None:
            raise SimulationError(f"the {self._p.model} model has no settable positions (they "
                                  "are the cell centroids, which follow the vertices); use "
                                  "set_vertices, or set_state(vertices=...)")
        if angles is not None:
            raise SimulationError(f"the {self._p.model} model has no particle angles")
        if vertices is not None:
            self.set_vertices(vertices)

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
            if code != _checks.CHECK_OK:
                self._mesh.positions[:] = old
                raise ValueError("set_vertices: " + describe_check(code, index, value,
                                                                   self._mesh.box))
        _, _, raw = self._mesh.geometry()
        if np.all(np.isfinite(raw)):
            _geometry.track_centroids(raw, self._cent, self._cent_img, *self._mesh.box)
        self._counters[2] = -1  # new positions: the next step checks for T1s again

    # ------------------------------------------------------------------ checks
    def _check_code(self) -> tuple[int, int, float]:
        m = self._mesh
        code, index, value = _checks.check_mesh(m.positions, m.vertex_neighbours,
                                                m.vertex_cells, m.vertex_edges,
                                                m.cell_vertices, m.cell_sides,
                                                m.edge_vertices, *m.box)
        return int(code), int(index), float(value)

    def check(self) -> None:
        """Raise :class:`SimulationError` if the mesh is invalid or a value is not finite.

        See :meth:`Mesh.check` for what is checked.
        """
        code, index, value = self._check_code()
        if code != _checks.CHECK_OK:
            raise SimulationError(f"step {self._step} (t = {self.time:g}): "
                                  + describe_check(code, index, value, self._mesh.box))
        for name, arr in (("tension", self._tension), ("angle", self._theta),
                          ("centroid", self._cent)):
            if not np.all(np.isfinite(arr)):
                raise SimulationError(f"step {self._step} (t = {self.time:g}): a {name} is not "
                                      "finite (the run blew up); reduce dt")

    # ------------------------------------------------------------------ dynamics
    def _noise_width(self) -> int:
        """Normals per step: ``E`` (jtVM), ``V`` (SPVM), 0 (jtVM at f = 0)."""
        if self._p.model == "jtvm":
            return self.n_edges if self._p.f != 0.0 else 0
        return self.n_vertices

    def run(self, steps: int) -> None:
        """Advance ``steps`` time steps (the :class:`~openactive.engine.Engine` contract; the
        same as :meth:`step` with its full mesh check at the end)."""
        self.step(steps)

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
        m = self._mesh

        def kernel(noise: np.ndarray, b: int) -> bool:
            """``b`` steps with these normals; False (step not advanced) on a bad mesh."""
            _step.run_steps(self._parallel, m.positions, self._pos_tmp, m.vertex_neighbours,
                            m.vertex_cells, m.vertex_edges, m.cell_vertices, m.cell_sides,
                            m.edge_vertices, self._tension, self._theta, noise, np.int64(b),
                            np.int64(self._step), self._fpar, self._ipar, self._t1_key,
                            self._area, self._perim, self._cent, self._cent_img, self._force,
                            self._force2, self._counters, self._status)
            if self._status[0] != _checks.OK:
                return False
            self._step += b
            return True

        if not self._normals.run(self._rng, n, self._noise_width(), kernel):
            code, s, index = (int(x) for x in self._status)
            bad_step = self._step + s
            self._roll_back()
            if code == _checks.ERR_AREA:
                what = (f"cell {index} has a non-positive or non-finite area "
                        "(inverted cell or blow-up)")
            else:
                what = f"a T1 on edge {index} would give a cell more than {MAX_SIDES} sides"
            raise SimulationError(
                f"invalid vertex mesh at step {bad_step} (t = {bad_step * self._dt:g}): "
                f"{what}. The engine was reset to step {self._step}, its state before "
                "this call; try a smaller dt or f, or a larger t1_threshold.")
        if check:
            try:
                self.check()
            except SimulationError as err:
                self._roll_back()
                raise SimulationError(f"{err}. The engine was reset to step {self._step}, its "
                                      "state before this call.") from None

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

    # ------------------------------------------------------------------ checkpoints
    def checkpoint(self) -> dict[str, np.ndarray]:
        """Everything needed to continue the run bit for bit, as a dict of arrays
        (npz-ready; keys :data:`openactive.vertex.state.STATE_KEYS`)."""
        return _state.to_arrays(
            model=self._p.model, parameters=self._base.as_dict(), mesh=self._mesh,
            tension=self._tension, theta=self._theta, centroids=self._cent,
            centroid_images=self._cent_img, reference=self._reference, step=self._step,
            time=self.time, counters=self._counters, rng=self._rng, t1_key=self._t1_key)

    def restore(self, state: dict[str, np.ndarray]) -> None:
        """Load a :meth:`checkpoint` dict (e.g. read back from an npz file).

        Raises:
            SimulationError: the state is not a vertex checkpoint, is of another model, size
                or parameters, or holds an invalid mesh (the engine is then unchanged).
        """
        rng = _state.validate(state, model=self._p.model, parameters=self._base.as_dict(),
                              mesh=self._mesh, tension_shape=self._tension.shape,
                              theta_shape=self._theta.shape)
        m = self._mesh
        # copies, so the caller's arrays are never aliased
        for name in ("positions", "vertex_neighbours", "vertex_cells", "vertex_edges",
                     "cell_vertices", "cell_sides", "edge_vertices"):
            getattr(m, name)[:] = np.asarray(state["vertices" if name == "positions" else name])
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


def _start_mesh(mesh: Mesh, p: VertexParameters) -> Mesh:
    """A copy of a given start ``mesh``, checked against the parameters' size and box."""
    if not isinstance(mesh, Mesh):
        raise ValueError(f"VertexEngine: mesh must be a Mesh, got {type(mesh).__name__}")
    if mesh.n_cells != p.n_x * p.n_y:
        raise ValueError(f"VertexEngine: the mesh has {mesh.n_cells} cells; n_x n_y = "
                         f"{p.n_x * p.n_y}")
    box = hexagonal_box(p.n_x, p.n_y, p.A0)
    if mesh.box != box:
        raise ValueError(f"VertexEngine: the mesh's box is {mesh.box[0]:.17g} x "
                         f"{mesh.box[1]:.17g}; n_x, n_y and A0 give {box[0]:.17g} x "
                         f"{box[1]:.17g}")
    return mesh.copy()

