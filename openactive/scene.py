"""Scene: every parameter of a run, read from TOML or keyword arguments, validated, nothing else.

A scene is flat: each key of the TOML file is one field below. Defaults are SPEC.md's
(§1 disks, §2 vertex models, §3 harmonic lattice); ``None`` marks a default that depends on the
model (``tau``: 25 for disks and the lattice, 5 for vertex models). Every field is checked in
``__post_init__``, before any work: a bad value raises :class:`~openactive.SceneError` naming
the key, the value and the allowed range.

Conventions (SPEC §1): ``force_prefactor`` multiplies f in the active force (1 = SPEC's formula;
the study's pABP engine used 1/2, so its "f = 0.1" is ``f = 0.1, force_prefactor = 0.5``);
``D_r`` is the rotational diffusion coefficient (None = 1/(2 tau), SPEC's formula; the study's
vertex engine used 1/tau). Both are written to the run metadata.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import tomli_w

from openactive.errors import SceneError

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover
    import tomli as tomllib

PARTICLE_MODELS = ("abp", "pabp")
VERTEX_MODELS = ("jtvm", "spvm")
LATTICE_MODELS = ("lattice",)
MODELS = PARTICLE_MODELS + VERTEX_MODELS + LATTICE_MODELS
PLATFORMS = ("CPU", "Reference", "CUDA", "OpenCL")
PRECISIONS = ("single", "mixed", "double")
INTEGRATORS = ("euler", "heun")
INITIAL_STATES = ("lattice", "disordered")
ROUTES = ("auto", "fused", "kernel")
NOISES = ("stress", "force", "fdt")
MAX_SITES = 1 << 20


@dataclass
class Scene:
    """All parameters of one run (reduced units, see ``openactive/units.py``).

    Attributes:
        model: ``"abp"`` | ``"pabp"`` (disks, OpenMM), ``"jtvm"`` | ``"spvm"`` (vertex, Numba),
            ``"lattice"`` (exact harmonic lattice).
        n_x, n_y: lattice columns and rows (n_y even); N = n_x n_y particles or cells.
        phi: packing fraction of the disk lattice, N pi (D/2)^2 / (Lx Ly), in (0, 2].
        f: active-force amplitude [energy/length] (jtVM: tension amplitude [energy/length]).
        tau: persistence time [time]; None = 25 (disks, lattice) or 5 (vertex).
        D: disk diameter [length]. dprime_ratio: D'/D, range of beta (SPEC §1, 1.5).
        k: stiffness. zeta: friction. pair_energy: c in the pair energy c k (D - r)^2 (1/2).
        force_prefactor: multiplies f in the active force (1 = SPEC, 1/2 = the study's pABP).
        D_r: rotational diffusion [1/time]; None = 1/(2 tau).
        dt: time step [time]. steps / duration: run length in steps or [time] (give one).
        seed: random seed, 0 <= seed < 2^31 - 1.
        platform: OpenMM platform (disks). precision: None (platform default) or
            single | mixed | double (CUDA, OpenCL; Reference is always double).
        threads: CPU threads (None = all cores). route: ``"auto"`` | ``"fused"`` | ``"kernel"``
            (how the active force is evaluated, see ``integrators/``).
        integrator: ``"euler"`` (Euler–Maruyama) or ``"heun"`` (stochastic Heun).
        initial: ``"lattice"`` or ``"disordered"`` (random positions, then relaxed).
        output_every: steps between frames. checkpoint_every: steps between checkpoints
            (a multiple of output_every).
        s0, A0, t1_threshold, t1_length, remove_mean_force: vertex models (SPEC §2).
        noise, sigma, gamma, T1, T2: harmonic lattice (SPEC §3).
    """

    model: str = "pabp"
    n_x: int = 16
    n_y: int = 16
    phi: float = 1.0
    f: float = 0.05
    tau: float | None = None
    D: float = 2.0
    dprime_ratio: float = 1.5
    k: float = 1.0
    zeta: float = 1.0
    pair_energy: float = 0.5
    force_prefactor: float = 1.0
    D_r: float | None = None
    dt: float = 0.01
    steps: int | None = None
    duration: float | None = None
    seed: int = 0
    platform: str = "CPU"
    precision: str | None = None
    threads: int | None = None
    route: str = "auto"
    integrator: str = "euler"
    initial: str = "lattice"
    output_every: int = 100
    checkpoint_every: int = 1000
    # vertex models (SPEC §2)
    s0: float = 3.72
    A0: float = 1.0
    t1_threshold: float = 0.02
    t1_length: float = 0.022
    remove_mean_force: bool = True
    # harmonic lattice (SPEC §3)
    noise: str = "stress"
    sigma: float = 1.0
    gamma: float = 0.0
    T1: float = 0.0
    T2: float = 0.0

    def __post_init__(self) -> None:
        self._validate()

    # ------------------------------------------------------------------------------ derived
    @property
    def n(self) -> int:
        """Number of particles / cells / sites, n_x n_y."""
        return self.n_x * self.n_y

    @property
    def tau_value(self) -> float:
        """tau with the model's default filled in [time]."""
        if self.tau is not None:
            return float(self.tau)
        return 5.0 if self.model in VERTEX_MODELS else 25.0

    @property
    def D_r_value(self) -> float:
        """D_r with the default 1/(2 tau) filled in [1/time]."""
        return float(self.D_r) if self.D_r is not None else 1.0 / (2.0 * self.tau_value)

    @property
    def total_steps(self) -> int:
        """Run length in steps (``steps``, or ``duration / dt`` rounded; 1000 if neither)."""
        if self.steps is not None:
            return int(self.steps)
        if self.duration is not None:
            return int(round(self.duration / self.dt))
        return 1000

    def conventions(self) -> dict[str, Any]:
        """The conventions this scene runs under (written to metadata.json)."""
        return {
            "force_prefactor": self.force_prefactor,
            "D_r": self.D_r_value,
            "D_r_convention": "1/(2 tau)" if self.D_r is None else "explicit",
            "pair_energy": self.pair_energy,
            "tau": self.tau_value,
        }

    # ------------------------------------------------------------------------------ IO
    def to_dict(self) -> dict[str, Any]:
        """Plain dict of the fields (None values left out, as TOML has no null)."""
        out = {}
        for f_ in dataclasses.fields(self):
            if f_.name.startswith("_"):
                continue
            value = getattr(self, f_.name)
            if value is not None:
                out[f_.name] = value
        return out

    def resolved(self) -> dict[str, Any]:
        """:meth:`to_dict` with the model defaults filled in (what a run directory stores)."""
        out = self.to_dict()
        out["tau"] = self.tau_value
        out["D_r"] = self.D_r_value
        out["steps"] = self.total_steps
        out.pop("duration", None)
        return out

    def save(self, path: str | Path, resolved: bool = False) -> None:
        """Write the scene as TOML (atomically); ``resolved=True`` writes :meth:`resolved`."""
        from openactive.writers._atomic import atomic_write_bytes

        data = self.resolved() if resolved else self.to_dict()
        atomic_write_bytes(Path(path), tomli_w.dumps(data).encode())

    @classmethod
    def load(cls, path: str | Path) -> Scene:
        """Read a TOML scene; unknown keys, bad values and unreadable files are SceneErrors."""
        p = Path(path)
        try:
            data = tomllib.loads(p.read_text())
        except FileNotFoundError:
            raise SceneError(f"scene file {str(p)!r} does not exist") from None
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise SceneError(f"scene file {str(p)!r} is not valid TOML: {exc}") from None
        if "scene" in data and isinstance(data["scene"], dict) and len(data) == 1:
            data = data["scene"]
        return cls.from_dict(data)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Scene:
        """Build a scene from a plain dict, rejecting unknown keys by name."""
        known = {f_.name for f_ in dataclasses.fields(cls) if not f_.name.startswith("_")}
        unknown = sorted(set(data) - known)
        if unknown:
            raise SceneError(
                f"unknown scene key(s) {unknown}; allowed keys are: {', '.join(sorted(known))}"
            )
        return cls(**data)

    def replace(self, **changes: Any) -> Scene:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    # ------------------------------------------------------------------------------ checks
    def _validate(self) -> None:  # noqa: C901 - a flat list of checks reads best
        _choice("model", self.model, MODELS)
        _int("n_x", self.n_x, 2, 4096)
        _int("n_y", self.n_y, 2, 4096)
        if self.n_y % 2:
            raise SceneError(f"scene key 'n_y' = {self.n_y} must be even (the lattice is periodic "
                             f"only with an even number of rows); use e.g. n_y = {self.n_y + 1}")
        if self.n_x * self.n_y > MAX_SITES:
            raise SceneError(f"scene keys 'n_x' * 'n_y' = {self.n_x * self.n_y} exceeds the "
                             f"largest supported N = {MAX_SITES}")
        if self.model in VERTEX_MODELS and self.n_x < 3:
            raise SceneError(f"scene key 'n_x' = {self.n_x}: vertex models need n_x >= 3")
        _real("phi", self.phi, 0.0, 2.0, low_open=True)
        _real("f", self.f, 0.0, math.inf)
        if self.tau is not None:
            _real("tau", self.tau, 0.0, math.inf, low_open=True)
        _real("D", self.D, 0.0, math.inf, low_open=True)
        _real("dprime_ratio", self.dprime_ratio, 0.0, 10.0, low_open=True)
        _real("k", self.k, 0.0, math.inf, low_open=True)
        _real("zeta", self.zeta, 0.0, math.inf, low_open=True)
        _real("pair_energy", self.pair_energy, 0.0, math.inf, low_open=True)
        _real("force_prefactor", self.force_prefactor, 0.0, math.inf, low_open=True)
        if self.D_r is not None:
            _real("D_r", self.D_r, 0.0, math.inf)
        _real("dt", self.dt, 0.0, math.inf, low_open=True)
        if self.steps is not None and self.duration is not None:
            raise SceneError("scene keys 'steps' and 'duration' are both set; give only one")
        if self.steps is not None:
            _int("steps", self.steps, 0, 10**12)
        if self.duration is not None:
            _real("duration", self.duration, 0.0, math.inf)
        _int("seed", self.seed, 0, 2**31 - 2)
        self.platform = _choice("platform", self.platform, PLATFORMS, fold_case=True)
        if self.precision is not None:
            _choice("precision", self.precision, PRECISIONS)
            if self.platform == "Reference" and self.precision != "double":
                raise SceneError(f"scene key 'precision' = {self.precision!r}: the Reference "
                                 "platform is always 'double'")
            if self.platform == "CPU" and self.precision == "double":
                raise SceneError("scene key 'precision' = 'double' is not available on the CPU "
                                 "platform; use platform = 'Reference' for double precision")
        if self.threads is not None:
            _int("threads", self.threads, 1, 1024)
        _choice("route", self.route, ROUTES)
        _choice("integrator", self.integrator, INTEGRATORS)
        _choice("initial", self.initial, INITIAL_STATES)
        _int("output_every", self.output_every, 1, 10**12)
        _int("checkpoint_every", self.checkpoint_every, 1, 10**12)
        if self.checkpoint_every % self.output_every:
            raise SceneError(f"scene key 'checkpoint_every' = {self.checkpoint_every} must be a "
                             f"multiple of 'output_every' = {self.output_every}")
        _real("s0", self.s0, 0.0, math.inf, low_open=True)
        _real("A0", self.A0, 0.0, math.inf, low_open=True)
        _real("t1_threshold", self.t1_threshold, 0.0, math.inf, low_open=True)
        _real("t1_length", self.t1_length, 0.0, math.inf, low_open=True)
        if self.t1_length <= self.t1_threshold:
            raise SceneError(f"scene key 't1_length' = {self.t1_length} must exceed "
                             f"'t1_threshold' = {self.t1_threshold} (else T1s repeat at once)")
        if not isinstance(self.remove_mean_force, bool):
            raise SceneError(f"scene key 'remove_mean_force' = {self.remove_mean_force!r} must "
                             "be true or false")
        _choice("noise", self.noise, NOISES)
        for name in ("sigma", "gamma", "T1", "T2"):
            _real(name, getattr(self, name), 0.0, math.inf)


def _choice(name: str, value: Any, allowed: tuple[str, ...], fold_case: bool = False) -> str:
    if isinstance(value, str):
        if value in allowed:
            return value
        if fold_case:
            for a in allowed:
                if a.lower() == value.lower():
                    return a
    raise SceneError(f"scene key {name!r} = {value!r} is not allowed; choose one of "
                     f"{', '.join(repr(a) for a in allowed)}")


def _int(name: str, value: Any, low: int, high: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int):
        raise SceneError(f"scene key {name!r} = {value!r} must be an integer in [{low}, {high}]")
    if not low <= value <= high:
        raise SceneError(f"scene key {name!r} = {value} is out of range; allowed: "
                         f"{low} <= {name} <= {high}")


def _real(name: str, value: Any, low: float, high: float, low_open: bool = False) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SceneError(f"scene key {name!r} = {value!r} must be a number")
    bad_low = value <= low if low_open else value < low
    if not math.isfinite(value) or bad_low or value > high:
        left = f"{low} < {name}" if low_open else f"{low} <= {name}"
        right = "" if math.isinf(high) else f" <= {high}"
        raise SceneError(f"scene key {name!r} = {value} is out of range; allowed: {left}{right}"
                         " (finite)")
