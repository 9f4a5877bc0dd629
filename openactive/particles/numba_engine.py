"""NumbaDiskEngine: the disk models (science §1) stepped by Numba kernels alone
(``route = "numba"``).

OpenMM's CPU platform runs a ``CustomIntegrator`` on its serial reference code, ~80 ns per disk
per step before any force (``benchmarks/RESULTS.md``, the particles profile): more than the
whole step of a tuned code. This route keeps the physics, the float64 force formula and the
schemes of the OpenMM routes and drops that floor: per step, one force pass over a Verlet list
(``_kernels.row_pass``), one drift and one rotation kernel (``integrators/numba_overdamped.py``),
and one NumPy ``Generator`` draw of N standard normals for the angles. The unit vectors
u(theta) are rotated step by step rather than recomputed (see the rotation kernel). Same
scene, same initial state; the noise is another stream, so trajectories agree with the OpenMM
routes in distribution, not bit for bit (tests compare both with the direct pair sum and with
the exact discrete theory).

Exactness and reproducibility: every disk sums its pairs in index order (the Verlet rows are
sorted), every other loop is elementwise and the noise is drawn in order in the main thread,
so a trajectory is bit-identical with any number of threads and whatever the chunks a run is
cut into; the checkpoint (positions, angles, unit vectors, step, the Generator's state)
resumes bit for bit.

Spatial re-ordering (scene key ``sort_every``, as HOOMD's sorter and LAMMPS's
``atom_modify sort``): the disks are stored in the order of the Verlet list's cells, re-sorted
at the first list build and then at the first build at least ``sort_every`` steps after the
last re-sort, so that the pair pass reads neighbours that lie close in memory (the start's
order diffuses away; a disordered start has none). Each disk keeps its index ``i`` (the
user's order, of every array in and out: positions, angles, forces, checkpoints, frames);
the storage order is internal and changes no result: each Verlet row stays sorted by those
indices (``VerletList.rank``), so each disk sums the same pairs in the same order, and the
normals are drawn in index order and read through the permutation. A trajectory is
therefore bit-identical whatever ``sort_every`` (0 = never re-order), the threads and the
chunks, and the checkpoint needs no ordering state. Below :data:`SORT_MIN_N` disks the route
does not re-order (``benchmarks/large_n.py``: no gain at N = 16384, where a cell's
neighbours stay in cache whatever their order, and a possible 0.8-0.85x loss of pABP from
the lattice start that the loaded machine could not separate from its noise).
"""

from __future__ import annotations

import json
import math

import numpy as np

from integrators import numba_overdamped as kernels
from openactive.errors import SimulationError
from openactive.frame import Frame
from openactive.jit import serial_and_threaded
from openactive.particles import _kernels
from openactive.particles._disk_engine import DiskEngineBase
from openactive.particles.initial import finite_array, initial_configuration
from openactive.particles.model import disk_model
from openactive.particles.pair_forces import DiskForces
from openactive.scene import Scene

#: the update kernels of ``integrators/numba_overdamped.py``, serial and threaded
DRIFT = serial_and_threaded(kernels.drift_body)
DRIFT2 = serial_and_threaded(kernels.drift2_body)
ROTATE = serial_and_threaded(kernels.rotate_body)
ROTATE_GATHER = serial_and_threaded(kernels.rotate_gather_body)

#: From this many disks the numba route uses its threaded kernels (measured on 2 free cores,
#: ``benchmarks/RESULTS.md``: 1.2x (ABP) and 1.5x (pABP) faster at N = 1024, 1.7-1.9x at 16384;
#: the fused route keeps ``_kernels.PARALLEL_MIN_N``, its OpenMM threads share the cores).
PARALLEL_MIN_N = 1024

#: From this many disks the route re-orders them in space (``sort_every``; module docstring).
SORT_MIN_N = 65536

#: checkpoint keys of this route (``restore`` tells them from an OpenMM checkpoint)
CHECKPOINT_KEYS = ("numba_positions", "numba_angles", "numba_directions", "numba_step",
                   "numba_rng", "reference")


class NumbaDiskEngine(DiskEngineBase):
    """An ``abp`` / ``pabp`` scene on the ``numba`` route (the engine contract).

    Args:
        scene: a validated :class:`~openactive.Scene` with ``model`` in (abp, pabp) and
            ``route = "numba"``.

    Attributes:
        model: the :class:`~openactive.particles.model.DiskModel` (f as applied).
        neighbour_list: the :class:`~openactive.particles._neighbours.VerletList` of the step
            (``_kernels.verlet_list``, the fused route's skin and cutoff).
    """

    route = "numba"

    @classmethod
    def from_scene(cls, scene: Scene) -> NumbaDiskEngine:
        return cls(scene)

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self.model = m = disk_model(scene, self.route)
        self.box = (float(m.box[0]), float(m.box[1]))
        self.n = m.n
        self._f_self, self._f_pair = (m.f, 0.0) if m.model == "abp" else (0.0, m.f)
        # exact twin for forces() and energy() (independent of the step's pass)
        self._twin = DiskForces(m.D, m.k, m.pair_energy, self._f_self, self._f_pair,
                                           m.Dprime, *self.box)
        self._parallel = self.n >= PARALLEL_MIN_N
        self.neighbour_list = self._verlet_list()
        n = self.n
        #: steps between re-orderings in space (0: never), see the module docstring
        self.sort_every = int(scene.sort_every) if self.n >= SORT_MIN_N else 0
        # storage slot k holds disk _order[k]; disk i sits in slot _slot[i] (None: identity)
        self._order: np.ndarray | None = None
        self._slot: np.ndarray | None = None
        self._sorted_at: int | None = None  # step of the last re-ordering
        self.sorts = 0  # how many re-orderings (for tests and benchmarks)
        self._x, self._y, self._theta = np.empty(n), np.empty(n), np.empty(n)
        # what the force pass reads: wrapped positions, cos and sin theta
        self._xw, self._yw, self._cos, self._sin = (np.empty(n) for _ in range(4))
        self._gx, self._gy, self._noise = np.empty(n), np.empty(n), np.empty(n)
        if m.scheme == "heun":
            self._xs, self._ys, self._g2x, self._g2y = (np.empty(n) for _ in range(4))
        self._rng = np.random.default_rng((scene.seed, 1))  # a stream apart from the start's
        self._step = 0
        positions, angles = initial_configuration(scene, m)
        self._reference = positions.copy()
        self.set_state(positions=positions, angles=angles)

    # ---------------------------------------------------------------------------- stepping
    def run(self, steps: int) -> None:
        """Advance ``steps`` steps (Euler or Heun, see ``integrators/numba_overdamped.py``)."""
        m = self.model
        h = m.dt / m.zeta
        s = math.sqrt(2.0 * m.D_r * m.dt)
        Lx, Ly = self.box
        p = self._parallel
        for _ in range(int(steps)):
            self._rng.standard_normal(self.n, out=self._noise)
            self._force(self._gx, self._gy, carry=())
            if m.scheme == "euler":
                DRIFT[p](self._x, self._y, self._gx, self._gy, h, self._x, self._y,
                         Lx, Ly, self._xw, self._yw)
                self._rotate(s)
            else:
                DRIFT[p](self._x, self._y, self._gx, self._gy, h, self._xs, self._ys,
                         Lx, Ly, self._xw, self._yw)
                self._rotate(s)
                self._force(self._g2x, self._g2y, carry=("_gx", "_gy"))
                DRIFT2[p](self._x, self._y, self._gx, self._gy, self._g2x, self._g2y, 0.5 * h,
                          self._x, self._y, Lx, Ly, self._xw, self._yw)
            self._step += 1

    def _rotate(self, s: float) -> None:
        """The angles' step with this step's normals (drawn in index order)."""
        if self._order is None:
            ROTATE[self._parallel](self._theta, self._noise, s, self._cos, self._sin)
        else:
            ROTATE_GATHER[self._parallel](self._theta, self._noise, self._order, s,
                                          self._cos, self._sin)

    def _force(self, gx: np.ndarray, gy: np.ndarray,
               carry: tuple[str, ...] | None = None) -> None:
        """G = -dU/dr + lambda at the wrapped positions and cos/sin theta, into (gx, gy) (in
        storage order). ``carry`` (from the step; None: never re-order): where the list is
        rebuilt and a re-ordering is due, re-order the disks first, with the state and the
        arrays named in ``carry`` (what the step holds so far)."""
        m = self.model
        nl = self.neighbour_list
        if nl.stale(self._xw, self._yw):
            if carry is not None and self.sort_every > 0 and (
                    self._sorted_at is None or self._step - self._sorted_at >= self.sort_every):
                self._sort(carry)
            nl.rank = self._order
            nl.build(self._xw, self._yw)
        _kernels.row_pass[self._parallel](
            self._xw, self._yw, self._cos, self._sin, nl.start, nl.neighbours, *self.box, m.D,
            m.k, m.pair_energy, self._f_pair, self._f_self, m.Dprime, gx, gy)

    def _sort(self, carry: tuple[str, ...] = ()) -> None:
        """Re-order the stored disks (and the arrays named in ``carry``) by the cells of the
        Verlet list's grid (the list is rebuilt next: its rows hold storage slots)."""
        perm = self.neighbour_list.cell_order(self._xw, self._yw)
        spare = np.empty(self.n)
        for name in ("_x", "_y", "_theta", "_xw", "_yw", "_cos", "_sin", *carry):
            old = getattr(self, name)
            np.take(old, perm, out=spare)
            setattr(self, name, spare)
            spare = old
        self._order = perm if self._order is None else self._order[perm]
        self._slot = np.empty(self.n, dtype=np.int64)
        self._slot[self._order] = np.arange(self.n, dtype=np.int64)
        self._sorted_at = self._step
        self.sorts += 1

    def _verlet_list(self):
        return _kernels.verlet_list(self.n, self.box, self._twin.cutoff(), self._parallel,
                                    cell_ordered=False)

    def _apply_activity(self) -> None:
        m = self.model
        self._f_self, self._f_pair = (m.f, 0.0) if m.model == "abp" else (0.0, m.f)
        self._twin.f_self, self._twin.f_pair = self._f_self, self._f_pair
        if self._twin.cutoff() != self.neighbour_list.cutoff:  # pABP from or to f = 0
            self.neighbour_list = self._verlet_list()

    # ---------------------------------------------------------------------------- protocol
    @property
    def step_count(self) -> int:
        return self._step

    def state(self) -> Frame:
        """The current :class:`~openactive.Frame`: unwrapped positions and angles."""
        return Frame(positions=self.positions(), angles=self.angles(), vertices=None,
                     box=self.box, time=self.time, step_count=self.step_count)

    def _unsorted(self, *stored: np.ndarray) -> np.ndarray:
        """Stored per-disk arrays as the columns of one array in index order (one column:
        ``(N,)``)."""
        out = np.column_stack(stored) if len(stored) > 1 else stored[0].copy()
        return out if self._slot is None else out[self._slot]

    def _stored(self, values: np.ndarray) -> np.ndarray:
        """An index-ordered per-disk array in storage order (a view without re-ordering)."""
        return values if self._order is None else values[self._order]

    def positions(self) -> np.ndarray:
        """``(N, 2)`` unwrapped positions [length], float64."""
        return self._unsorted(self._x, self._y)

    def angles(self) -> np.ndarray:
        """``(N,)`` orientations theta_mu [rad] (not folded into [0, 2 pi))."""
        return self._unsorted(self._theta)

    def directions(self) -> np.ndarray:
        """``(N, 2)`` the unit vectors u_mu as the step rotates them (see
        ``integrators/numba_overdamped.py``: u(theta) up to their rounding)."""
        return self._unsorted(self._cos, self._sin)

    def set_positions(self, positions: np.ndarray) -> None:
        """Set ``(N, 2)`` positions [length]."""
        positions = self._stored(finite_array("positions", positions, (self.n, 2)))
        self._x[:] = positions[:, 0]
        self._y[:] = positions[:, 1]
        self._xw[:] = kernels.wrap(self._x, self.box[0])
        self._yw[:] = kernels.wrap(self._y, self.box[1])

    def set_angles(self, angles: np.ndarray) -> None:
        """Set ``(N,)`` orientations [rad] (and u(theta) exactly)."""
        self._theta[:] = self._stored(finite_array("angles", angles, (self.n,)))
        np.cos(self._theta, out=self._cos)
        np.sin(self._theta, out=self._sin)

    def interaction_forces(self) -> np.ndarray:
        return self._twin.evaluate(self.positions(), self.angles(), active=False)[1][:, :2]

    def active_forces(self) -> np.ndarray:
        return self._twin.evaluate(self.positions(), self.angles(), interaction=False)[1][:, :2]

    def energy(self) -> float:
        """Repulsion energy U [energy]."""
        return float(self._twin.evaluate(self.positions(), self.angles(), active=False)[0])

    # ---------------------------------------------------------------------------- state
    def checkpoint(self) -> dict[str, np.ndarray]:
        """Exact state: unwrapped positions, angles, step and the noise Generator's state."""
        return {"numba_positions": self.positions(), "numba_angles": self.angles(),
                "numba_directions": self.directions(),
                "numba_step": np.array(self._step, dtype=np.int64),
                "numba_rng": np.array(json.dumps(self._rng.bit_generator.state)),
                "reference": self._reference.copy()}

    def restore(self, state: dict[str, np.ndarray]) -> None:
        """Restore :meth:`checkpoint` (a checkpoint of another route or model is refused)."""
        missing = [key for key in CHECKPOINT_KEYS if key not in state]
        if missing:
            route = "an OpenMM route (fused or kernel)" if "openmm_checkpoint" in state \
                else f"another model (it holds {', '.join(sorted(state))})"
            hint = "; set route to the one it ran on" if "openmm_checkpoint" in state else ""
            raise SimulationError(f"the checkpoint was written by {route}, not by the numba "
                                  f"route of {self.scene.model}{hint}")
        positions = np.asarray(state["numba_positions"])
        self._check_checkpoint_n(positions)
        try:
            rng_state = json.loads(str(state["numba_rng"]))
            rng = np.random.default_rng()
            rng.bit_generator.state = rng_state
        except (ValueError, TypeError, KeyError) as exc:
            raise SimulationError(f"the checkpoint's random-number state is corrupt: {exc}") \
                from exc
        directions = np.asarray(state["numba_directions"], dtype=np.float64)
        if directions.shape != (self.n, 2):
            raise SimulationError(f"the checkpoint's directions have shape {directions.shape}; "
                                  f"expected ({self.n}, 2)")
        self.set_state(positions=positions, angles=np.asarray(state["numba_angles"]))
        directions = self._stored(directions)
        self._cos[:] = directions[:, 0]  # the rotated unit vectors, as they were
        self._sin[:] = directions[:, 1]
        self._rng = rng
        self._step = int(state["numba_step"])
        self._reference = np.asarray(state["reference"], dtype=np.float64).copy()

    def metadata(self) -> dict:
        return {**self._metadata(self.route), "platform": "Numba (no OpenMM)",
                "precision": "double (float64 Numba kernels)",
                "noise": "numpy PCG64, one standard normal per disk per step"}
