"""Exact simulation of the harmonic triangular lattice of science §3, mode by mode in Fourier space.

Equation of motion (science §3)::

    zeta du_i/dt - gamma lap du_i/dt = k lap u_i + lambda_i

on the n_x x n_y triangular lattice of :func:`openactive.crystal.triangular_lattice`
(site ``i = row * n_x + col``), periodic, driven by OU stress noise, OU force noise or white
FDT noise (conventions: :mod:`openactive.theory.lattice`). With
``u_q = sum_i exp(-i q . r_i^0) u_i`` every mode obeys the linear SDE

    du_q/dt = -Gamma_q u_q + y_q,    Gamma_q = k Q^2 / (zeta + gamma Q^2),
    y_q = lambda_q / (zeta + gamma Q^2),

with ``y_q`` an OU process (stress, force) or white noise (fdt). The pair ``(u_q, y_q)`` is
advanced by its exact discrete-time update (Gaussian transition of a linear SDE, no
time-step error: :mod:`openactive.lattice.exact_update`), so ``dt`` sets only the output
cadence; the noise increments come from Fourier transforms of real white-noise fields, which
gives them the Hermitian symmetry of a real field for free. Cost per step: a handful of FFTs
of N points; N = 10^6 is routine.
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING

import numpy as np

from openactive import checks
from openactive.crystal import (
    lattice_fft,
    lattice_ifft,
    lattice_laplacian_symbol,
    lattice_wavevectors,
    mode_phases,
    triangular_lattice,
)
from openactive.errors import SimulationError
from openactive.frame import Frame
from openactive.lattice.exact_update import ou_driven_update, white_update
from openactive.theory.lattice import NOISES, lattice_spectrum

if TYPE_CHECKING:  # pragma: no cover
    from openactive.scene import Scene

__all__ = ["LatticeEngine"]

_STATE_KEYS = ("u_q", "y_q", "rng_state", "time", "step", "params")
_STARTS = ("lattice", "stationary")
_IN_USE = {
    "stress": ("sigma", "tau", "k", "zeta", "gamma"),
    "force": ("f", "tau", "k", "zeta", "gamma"),
    "fdt": ("T1", "T2", "k", "zeta", "gamma"),
}


def _check_int(name: str, value, low: int, even: bool = False) -> int:
    return checks.integer(f"LatticeEngine: {name}", value, low, even=even)


def _check_float(name: str, value, *, positive: bool) -> float:
    return checks.real(f"LatticeEngine: {name}", value, 0.0, low_open=positive)


class LatticeEngine:
    """The harmonic triangular lattice of science §3, simulated exactly in Fourier space.

    ``zeta du_i/dt - gamma lap du_i/dt = k lap u_i + lambda_i`` (science §3; noise conventions in
    :mod:`openactive.theory.lattice`, whose :func:`~openactive.theory.lattice_spectrum` is the
    stationary spectrum this engine samples). Positions ``r0 + u`` are unwrapped; the q = 0
    mode (centre of mass) is simulated too: it random-walks under force noise and under T1,
    and stays put under stress noise and T2.

    Args:
        n_x: columns, integer >= 2.
        n_y: rows, even integer >= 2 (N = n_x n_y sites).
        noise: ``"stress"`` | ``"force"`` | ``"fdt"``.
        sigma: link-stress amplitude [energy/length], >= 0 (stress noise only; default 0).
        f: site-force amplitude [energy/length], >= 0 (force noise only; default 0).
        tau: OU correlation time [time], > 0 (stress and force noise; default 25).
        k: spring constant [energy/length^2], > 0 (default 1).
        zeta: particle friction, > 0 (default 1).
        gamma: pair friction, >= 0 (default 0).
        T1: particle white-noise temperature kB T1 [energy], >= 0 (fdt only; default 0).
        T2: link white-noise temperature kB T2 [energy], >= 0 (fdt only; default 0).
        dt: output interval [time], > 0; the update is exact for any dt.
        a: lattice spacing [length], > 0 (default 1).
        seed: integer >= 0 seeding ``numpy.random.default_rng`` (PCG64).
        start: ``"lattice"`` (default: u = 0, OU noise drawn from its stationary law, like the
            random initial angles of ABP) or ``"stationary"`` (every mode with Gamma_q > 0 drawn
            from its exact stationary law, so a run needs no equilibration).

    Parameters of the other noise kinds (e.g. ``f`` and ``T1`` with ``noise="stress"``; ``tau``
    with ``"fdt"``) are validated but have no effect; :meth:`conventions` lists the ones in use.
    """

    def __init__(
        self,
        *,
        n_x: int,
        n_y: int,
        noise: str,
        sigma: float = 0.0,
        f: float = 0.0,
        tau: float = 25.0,
        k: float = 1.0,
        zeta: float = 1.0,
        gamma: float = 0.0,
        T1: float = 0.0,
        T2: float = 0.0,
        dt: float,
        a: float = 1.0,
        seed: int,
        start: str = "lattice",
    ) -> None:
        self._n_x = _check_int("n_x", n_x, 2)
        self._n_y = _check_int("n_y", n_y, 2, even=True)
        if noise not in NOISES:
            raise ValueError(f"noise must be one of {NOISES}, got {noise!r}")
        if start not in _STARTS:
            raise ValueError(f"start must be one of {_STARTS}, got {start!r}")
        self._noise = noise
        self._start = start
        p = {
            "sigma": _check_float("sigma", sigma, positive=False),
            "f": _check_float("f", f, positive=False),
            "tau": _check_float("tau", tau, positive=True),
            "k": _check_float("k", k, positive=True),
            "zeta": _check_float("zeta", zeta, positive=True),
            "gamma": _check_float("gamma", gamma, positive=False),
            "T1": _check_float("T1", T1, positive=False),
            "T2": _check_float("T2", T2, positive=False),
        }
        self._p = p
        self._dt = _check_float("dt", dt, positive=True)
        self._a = _check_float("a", a, positive=True)
        self._seed = _check_int("seed", seed, 0)
        self._rng = np.random.default_rng(self._seed)
        self._r0, box = triangular_lattice(self._n_x, self._n_y, self._a)
        self._box = (float(box[0]), float(box[1]))
        self._n_xr = self._n_x // 2 + 1
        self._Q2 = lattice_laplacian_symbol(*mode_phases(self._n_x, self._n_y, half=True))
        self._setup_coefficients()
        self._step = 0
        self._cache_step = -1
        self._cache_u: np.ndarray | None = None
        self._initialise()

    # --- Fourier transforms over the site grid (phase e^{-i q.r0} of the staggered rows) ---
    def _forward(self, w: np.ndarray) -> np.ndarray:
        """Real fields ``(..., n_y, n_x)`` -> modes ``(..., n_y, n_x//2+1)``:
        ``w_q = sum_i exp(-i q . (r_i^0 - r_0^0)) w_i`` (:func:`openactive.crystal.lattice_fft`)."""
        return lattice_fft(w, self._n_x, self._n_y, half=True)

    def _inverse(self, W: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`_forward` (real output, ``(..., n_y, n_x)``)."""
        return lattice_ifft(W, self._n_x, self._n_y, half=True)

    def _noise_fields(self, count: int) -> np.ndarray:
        """``count`` independent unit white-noise fields per component, in Fourier space:
        ``(count, 2, n_y, n_x//2+1)`` complex with ``<|z_q|^2> = N``."""
        w = self._rng.standard_normal((count, 2, self._n_y, self._n_x))
        return self._forward(w)

    def _setup_coefficients(self) -> None:
        p, Q2, h = self._p, self._Q2, self._dt
        zeta_eff = p["zeta"] + p["gamma"] * Q2
        self._rate = p["k"] * Q2 / zeta_eff
        if self._noise in ("stress", "force"):
            if self._noise == "stress":
                s2 = p["sigma"] ** 2 * Q2 / (2 * self._a**2 * zeta_eff**2)
            else:
                s2 = p["f"] ** 2 / (2 * zeta_eff**2)
            self._s2 = s2
            nu = 1.0 / p["tau"]
            c = ou_driven_update(self._rate, nu, h)
            l_yy = np.sqrt(s2 * c["qyy"])
            l_xy = np.sqrt(s2) * c["qxy"] / np.sqrt(c["qyy"])
            l_xx = np.sqrt(s2 * np.maximum(c["qxx"] - c["qxy"] ** 2 / c["qyy"], 0.0))
            self._coef = {
                "ex": c["ex"], "ey": c["ey"], "phi": c["phi"],
                "l_yy": l_yy, "l_xy": l_xy, "l_xx": l_xx,
            }  # fmt: skip
        else:
            # per-component noise intensity (convention of theory.lattice: totals over x, y)
            D = (p["T1"] * p["zeta"] + p["T2"] * p["gamma"] * Q2) / zeta_eff**2
            self._D = D
            c = white_update(self._rate, h)
            self._coef = {"ex": c["ex"], "l": np.sqrt(D * c["q"])}

    def _initialise(self) -> None:
        shape = (2, self._n_y, self._n_xr)
        self._u = np.zeros(shape, dtype=np.complex128)
        moving = self._rate > 0
        rate = np.where(moving, self._rate, 1.0)
        if self._noise in ("stress", "force"):
            z = self._noise_fields(2)
            nu = 1.0 / self._p["tau"]
            s = np.sqrt(self._s2)
            self._y = s * z[1]
            if self._start == "stationary":
                a_xy = np.where(moving, s / (rate + nu), 0.0)
                a_xx = np.where(moving, s * np.sqrt(nu / rate) / (rate + nu), 0.0)
                self._u = a_xy * z[1] + a_xx * z[0]
        else:
            self._y = np.zeros((0,), dtype=np.complex128)
            if self._start == "stationary":
                z = self._noise_fields(1)
                self._u = np.where(moving, np.sqrt(self._D / (2 * rate)), 0.0) * z[0]

    # --- public surface ---
    @property
    def time(self) -> float:
        """Simulated time [time] = step_count * dt."""
        return self._step * self._dt

    @property
    def step_count(self) -> int:
        """Number of steps taken."""
        return self._step

    @property
    def box(self) -> tuple[float, float]:
        """``(Lx, Ly)`` [length]."""
        return self._box

    @property
    def dt(self) -> float:
        """Output interval [time]."""
        return self._dt

    @property
    def n(self) -> int:
        """N = n_x n_y."""
        return self._n_x * self._n_y

    @classmethod
    def from_scene(cls, scene: Scene) -> LatticeEngine:
        """The engine of a ``lattice`` scene (the engine contract); a = 1."""
        return cls(n_x=scene.n_x, n_y=scene.n_y, noise=scene.noise, sigma=scene.sigma,
                   f=scene.force_prefactor * scene.f, tau=scene.tau, k=scene.k,
                   zeta=scene.zeta, gamma=scene.gamma, T1=scene.T1, T2=scene.T2, dt=scene.dt,
                   seed=scene.seed)

    def activity(self) -> dict[str, float]:
        """``{"f": f, "tau": tau}`` of this run (f as applied; the lattice takes no ramps)."""
        return {"f": self._p["f"], "tau": self._p["tau"]}

    def set_activity(self, *, f: float | None = None, tau: float | None = None) -> None:
        """Refused: the exact update's coefficients hold one f and tau for the whole run."""
        raise SimulationError("the exact lattice engine takes no ramps of f or tau: its exact "
                              "update is set up for one f and tau")

    def run(self, steps: int) -> None:
        """Advance ``steps`` intervals of ``dt``, each by the exact update (so the realisation
        does not depend on how the steps are grouped into calls)."""
        self.step(steps)

    def step(self, n: int = 1) -> None:
        """Advance ``n`` intervals of ``dt`` (the same as :meth:`run`)."""
        n = _check_int("n", n, 0)
        c = self._coef
        for _ in range(n):
            if self._noise in ("stress", "force"):
                z = self._noise_fields(2)
                u = c["ex"] * self._u + c["phi"] * self._y + c["l_xy"] * z[1] + c["l_xx"] * z[0]
                self._y = c["ey"] * self._y + c["l_yy"] * z[1]
                self._u = u
            else:
                z = self._noise_fields(1)
                self._u = c["ex"] * self._u + c["l"] * z[0]
            self._step += 1

    def displacements(self) -> np.ndarray:
        """``(N, 2) numpy.ndarray`` u_i [length] (centre-of-mass motion included)."""
        if self._cache_step != self._step or self._cache_u is None:
            u = self._inverse(self._u)
            self._cache_u = np.ascontiguousarray(u.reshape(2, -1).T)
            self._cache_step = self._step
        return self._cache_u.copy()

    def positions(self) -> np.ndarray:
        """``(N, 2) numpy.ndarray`` unwrapped positions r_i^0 + u_i [length]."""
        return self._r0 + self.displacements()

    def reference(self) -> np.ndarray:
        """``(N, 2) numpy.ndarray`` lattice sites r_i^0 [length] (``triangular_lattice``)."""
        return self._r0.copy()

    def spectrum(self) -> np.ndarray:
        """The stationary ``<|u_q|^2>/N`` this engine samples, on its mode grid
        ``(n_y, n_x//2+1)`` (index [n, m] of :func:`~openactive.crystal.lattice_wavevectors`
        with ``half=True``); from :func:`~openactive.theory.lattice_spectrum`."""
        q = lattice_wavevectors(self._n_x, self._n_y, self._a, half=True)
        return lattice_spectrum(q, self._a, self._noise, **self._p)

    def _params_json(self) -> str:
        return json.dumps(
            {
                "n_x": self._n_x, "n_y": self._n_y, "noise": self._noise, "dt": self._dt,
                "a": self._a, "seed": self._seed, "start": self._start, **self._p,
            },
            sort_keys=True,
        )  # fmt: skip

    def state(self) -> Frame:
        """The current :class:`~openactive.Frame`: positions r_i^0 + u_i [length]."""
        return Frame(positions=self.positions(), angles=None, vertices=None, box=self._box,
                     time=self.time, step_count=self._step)

    def set_state(self, *, positions: np.ndarray | None = None,
                  angles: np.ndarray | None = None,
                  vertices: np.ndarray | None = None) -> None:
        """Set the site positions [length] (u_i = positions - r_i^0); sites have no angles or
        vertices."""
        if angles is not None or vertices is not None:
            raise SimulationError("model 'lattice' has neither angles nor vertices; set "
                                  "positions")
        if positions is None:
            return
        n = self.n
        pos = np.asarray(positions, dtype=np.float64)
        if pos.shape != (n, 2) or not np.all(np.isfinite(pos)):
            raise ValueError(f"positions must be a finite ({n}, 2) array, got shape {pos.shape}")
        u = (pos - self._r0).T.reshape(2, self._n_y, self._n_x)
        self._u = self._forward(u).astype(np.complex128)
        self._cache_step = -1

    def forces(self) -> dict[str, np.ndarray]:
        """``{"interaction": k lap u_i, "active": lambda_i}`` per site [energy/length]. The
        active force is the OU noise (stress or force); white (fdt) noise has no
        instantaneous value and is a SimulationError."""
        field = self._inverse(-self._p["k"] * self._Q2 * self._u)
        out = {"interaction": np.ascontiguousarray(field.reshape(2, -1).T)}
        if self._noise == "fdt":
            raise SimulationError("the fdt lattice is driven by white noise, which has no "
                                  "instantaneous force; use noise = 'stress' or 'force'")
        zeta_eff = self._p["zeta"] + self._p["gamma"] * self._Q2
        active = self._inverse(zeta_eff * self._y)
        out["active"] = np.ascontiguousarray(active.reshape(2, -1).T)
        return out

    def energy(self) -> float:
        """Harmonic energy U = (k/2) sum over bonds |u_j - u_i|^2 = -(1/2) sum_i u_i . F_i
        [energy]."""
        field = self._inverse(-self._p["k"] * self._Q2 * self._u).reshape(2, -1).T
        return float(-0.5 * np.sum(self.displacements() * field))

    def check(self) -> None:
        """Raise SimulationError if a mode amplitude is not finite."""
        if not np.all(np.isfinite(self._u)):
            raise SimulationError(f"step {self._step}: a lattice mode is not finite")

    def checkpoint(self) -> dict[str, np.ndarray]:
        """Exact state: mode amplitudes ``u_q``, OU noise modes ``y_q`` (empty for fdt), the
        PCG64 state as a 0-d JSON string array, ``time``, ``step`` and the parameters (JSON).
        :meth:`restore` of it continues bit-identically."""
        return {
            "u_q": self._u.copy(),
            "y_q": self._y.copy(),
            "rng_state": np.array(json.dumps(self._rng.bit_generator.state)),
            "time": np.array(self.time, dtype=np.float64),
            "step": np.array(self._step, dtype=np.int64),
            "params": np.array(self._params_json()),
        }

    def restore(self, state: dict[str, np.ndarray]) -> None:
        """Restore a :meth:`checkpoint` dict from an engine built with the same parameters
        (the seed may differ: the generator state is restored). Raises SimulationError on a
        missing key, a shape mismatch or different parameters."""
        missing = [key for key in _STATE_KEYS if key not in state]
        if missing:
            raise SimulationError(f"the checkpoint is not of a lattice run: it lacks "
                                  f"{missing}; expected keys {_STATE_KEYS}")
        mine = json.loads(self._params_json())
        theirs = json.loads(str(np.asarray(state["params"])))
        mine.pop("seed")
        theirs.pop("seed", None)
        if mine != theirs:
            diff = {k: (theirs.get(k), mine.get(k)) for k in mine if theirs.get(k) != mine[k]}
            raise SimulationError(f"the checkpoint was written with other parameters "
                                  f"(checkpoint, engine): {diff}")
        u = np.asarray(state["u_q"])
        y = np.asarray(state["y_q"])
        if u.shape != self._u.shape or y.shape != self._y.shape:
            raise SimulationError(
                f"checkpoint arrays have shapes u_q {u.shape}, y_q {y.shape}; "
                f"this engine needs {self._u.shape}, {self._y.shape}"
            )
        self._u = u.astype(np.complex128, copy=True)
        self._y = y.astype(np.complex128, copy=True)
        self._rng.bit_generator.state = json.loads(str(np.asarray(state["rng_state"])))
        self._step = int(np.asarray(state["step"]))
        self._cache_step = -1

    def metadata(self) -> dict:
        """The conventions of this run, for the metadata (plain JSON-able dict)."""
        return {
            "model": "lattice",
            "equation": "zeta du_i/dt - gamma lap du_i/dt = k lap u_i + lambda_i (science §3)",
            "noise": self._noise,
            "noise_normalisation": {
                "stress": "link OU stresses, <sigma.sigma> = sigma^2 a^-2 exp(-|t|/tau) per link",
                "force": "site OU forces, <f.f> = f^2 exp(-|t|/tau) per site",
                "fdt": "white noise, <xi.xi> = 2 T1 zeta per site + 2 T2 gamma per link "
                "(sums over x, y: each Cartesian component is at temperature T/2)",
            }[self._noise],
            "dot_products": "sum over the two Cartesian components",
            "kB": 1.0,
            "fourier": "u_q = sum_i exp(-i q.r_i^0) u_i, q = (2 pi m/Lx, 2 pi n/Ly)",
            "integrator": "exact Gaussian transition per Fourier mode; dt is the output interval",
            "centre_of_mass": "q = 0 mode simulated (moves under force noise and T1)",
            "start": self._start,
            "parameters_in_use": list(_IN_USE[self._noise]),
            "rng": "numpy PCG64, noise drawn as real white fields and Fourier transformed",
            **{key: value for key, value in self._p.items()},
            "a": self._a,
            "dt": self._dt,
        }

    def __repr__(self) -> str:
        p = self._p
        return (
            f"LatticeEngine(n_x={self._n_x}, n_y={self._n_y}, noise={self._noise!r}, "
            f"sigma={p['sigma']!r}, f={p['f']!r}, tau={p['tau']!r}, k={p['k']!r}, "
            f"zeta={p['zeta']!r}, gamma={p['gamma']!r}, T1={p['T1']!r}, T2={p['T2']!r}, "
            f"dt={self._dt!r}, a={self._a!r}, seed={self._seed!r}, start={self._start!r})"
        )
