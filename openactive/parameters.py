"""Scene keys, declared once: which keys each model uses, their types, defaults, ranges and units.

This is the single source of the scene keys (HOOMD's ``ParameterDict`` idea without its
machinery). :class:`~openactive.Scene` validates, stores and writes exactly the keys of its
model (:data:`COMMON` plus that model's entry of :data:`MODEL_KEYS`); a key of another model is
an error naming the model that uses it; the README's key table is :func:`key_table` (a test
checks that they agree). Reduced units (``docs/notation.md``): disks D/2 = 1, k (D/2)^2 = 1,
zeta/k = 1; tissues sqrt(A0) = 1, k A0 = 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from openactive import checks
from openactive.errors import SceneError

PLATFORMS = ("CPU", "Reference", "CUDA", "OpenCL", "HIP")
PRECISIONS = ("single", "mixed", "double")
INTEGRATORS = ("euler", "heun")
INITIAL_STATES = ("lattice", "disordered")
ROUTES = ("auto", "fused", "kernel", "numba")
NOISES = ("stress", "force", "fdt")
FORMATS = ("npz", "dcd", "gsd")
MAX_SITES = 1 << 20


@dataclass(frozen=True)
class Parameter:
    """One scene key.

    Attributes:
        name: the TOML key.
        kind: ``"int"``, ``"real"``, ``"choice"``, ``"bool"`` or ``"formats"`` (a list of
            :data:`FORMATS`).
        default: the default (None: unset, e.g. ``D_r`` = 1/(2 tau), or a run length given by
            the other of ``steps`` / ``duration``).
        doc: one line for the key table, with the unit in brackets.
        low, high, low_open: the allowed range of a number.
        choices: the allowed values of a choice.
        even: an integer must be even.
    """

    name: str
    kind: str
    default: Any
    doc: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    choices: tuple[str, ...] = ()
    even: bool = False
    fold_case: bool = False

    def check(self, value: Any) -> Any:
        """``value`` validated and converted to a plain Python value (None allowed only where
        the default is None)."""
        label = f"scene key {self.name!r}"
        if value is None:
            if self.default is None:
                return None
            raise SceneError(f"{label} must be set (default {self.default!r})")
        if self.kind == "int":
            return checks.integer(label, value, None if self.low is None else int(self.low),
                                  None if self.high is None else int(self.high),
                                  even=self.even, error=SceneError)
        if self.kind == "real":
            return checks.real(label, value, -math.inf if self.low is None else self.low,
                               math.inf if self.high is None else self.high,
                               low_open=self.low_open, error=SceneError)
        if self.kind == "choice":
            return checks.choice(label, value, self.choices, fold_case=self.fold_case,
                                 error=SceneError)
        if self.kind == "bool":
            return checks.boolean(label, value, error=SceneError)
        if self.kind == "formats":
            if isinstance(value, str) or not isinstance(value, (list, tuple)) or not value:
                raise SceneError(f"{label} = {value!r} must be a non-empty list drawn from "
                                 f"{list(FORMATS)}")
            out = [checks.choice(label, v, FORMATS, error=SceneError) for v in value]
            if len(set(out)) != len(out):
                raise SceneError(f"{label} = {value!r} lists a format twice")
            return [f for f in FORMATS if f in out]
        raise AssertionError(self.kind)  # pragma: no cover

    @property
    def allowed(self) -> str:
        """The allowed values, for the key table."""
        if self.kind == "choice":
            return " \\| ".join(f"`{c}`" for c in self.choices)
        if self.kind == "bool":
            return "true \\| false"
        if self.kind == "formats":
            return "subset of " + ", ".join(f"`{f}`" for f in FORMATS)
        def num(v: float) -> str:
            return f"{int(v)}" if self.kind == "int" and abs(v) < 1e10 else f"{v:g}"

        lo = "" if self.low is None else f"{num(self.low)} {'<' if self.low_open else '<='} "
        hi = "" if self.high is None else f" <= {num(self.high)}"
        return f"{lo}{self.name}{hi}" if (lo or hi) else "any"


def _p(name: str, kind: str, default: Any, doc: str, **kw: Any) -> Parameter:
    return Parameter(name, kind, default, doc, **kw)


def _size(low: int) -> tuple[Parameter, Parameter]:
    return (_p("n_x", "int", 16, "lattice columns; N = n_x n_y", low=low, high=4096),
            _p("n_y", "int", 16, "lattice rows (even)", low=max(low, 2), high=4096, even=True))


def _tau(default: float) -> Parameter:
    return _p("tau", "real", default, "persistence time [time]", low=0.0, low_open=True)


def _dt(default: float, why: str) -> Parameter:
    return _p("dt", "real", default, f"time step [time]; {why}", low=0.0, low_open=True)


#: Default steps, from the speed-accuracy chart (docs/speed_accuracy.png): the cheapest setting
#: whose <u^2> error is within 1 % of the exact value (Euler; Heun is never cheaper there).
_DT_DISK = _dt(0.1, "default: Euler's error of <u^2> is +0.1 % (docs/speed_accuracy.png), "
               "the stability bound 0.34 at phi = 1")
_DT_VERTEX = _dt(0.05, "default: error of <u^2> +0.01 %, T1 counts steady up to 0.05 "
                 "(docs/stability.md); the study's engine used 0.01")
_DT_LATTICE = _dt(0.01, "the output cadence only: the update is exact for any dt")


_D_R = _p("D_r", "real", None, "rotational diffusion [1/time]; unset = 1/(2 tau) (SPEC §1); "
          "the study's vertex engine used 1/tau", low=0.0)
_INTEGRATOR = _p("integrator", "choice", "euler", "`euler` (Euler–Maruyama) or `heun` "
                 "(stochastic Heun, second order in the drift)", choices=INTEGRATORS)

#: Keys every model has.
COMMON: tuple[Parameter, ...] = (
    _p("model", "choice", "pabp", "`abp`, `pabp` (disks, OpenMM), `jtvm`, `spvm` (vertex), "
       "`lattice` (exact harmonic lattice)", choices=("abp", "pabp", "jtvm", "spvm", "lattice")),
    _p("f", "real", 0.05, "active-force amplitude [energy/length] (jtVM: tension amplitude)",
       low=0.0),
    _p("force_prefactor", "real", 1.0, "multiplies f (1 = SPEC's formula; 0.5 = the study's "
       "pABP engine, whose f = 0.1 is our 0.05)", low=0.0, low_open=True),
    _p("k", "real", 1.0, "stiffness [energy/length^2]", low=0.0, low_open=True),
    _p("zeta", "real", 1.0, "friction [energy time/length^2]", low=0.0, low_open=True),
    _p("steps", "int", None, "run length in steps (give steps or duration; neither = 1000)",
       low=1, high=10**12),
    _p("duration", "real", None, "run length [time] (rounded to whole steps)", low=0.0,
       low_open=True),
    _p("seed", "int", 0, "random seed (same seed, same trajectory)", low=0, high=2**31 - 2),
    _p("threads", "int", None, "CPU threads of every pool of the run (OpenMM, Numba, FFTW, "
       "finufft); unset = all cores", low=1, high=1024),
    _p("output_every", "int", 100, "steps between frames", low=1, high=10**12),
    _p("checkpoint_every", "int", 1000, "steps between checkpoints (a multiple of "
       "output_every)", low=1, high=10**12),
    _p("formats", "formats", ["npz", "dcd", "gsd"], "trajectory formats written: `npz` "
       "(float64 frames), `dcd` (+ topology.pdb, mdtraj/VMD), `gsd` (HOOMD, OVITO, freud)"),
    _p("allow_unstable_dt", "bool", False, "run even if dt exceeds the linear stability bound "
       "of the integrator (estimated from the Hessian when the scene is built)"),
)

_DISK = (
    *_size(4), _tau(25.0), _DT_DISK,
    _p("phi", "real", 1.0, "packing fraction N pi (D/2)^2 / (Lx Ly)", low=0.0, high=2.0,
       low_open=True),
    _p("D", "real", 2.0, "disk diameter [length]", low=0.0, low_open=True),
    _p("pair_energy", "real", 0.5, "c in the pair energy c k (D − r)^2 (per unordered pair)",
       low=0.0, low_open=True),
    _D_R, _INTEGRATOR,
    _p("platform", "choice", "CPU", "OpenMM platform", choices=PLATFORMS, fold_case=True),
    _p("precision", "choice", None, "unset = the platform's default; `single`, `mixed`, "
       "`double` on CUDA/OpenCL/HIP", choices=PRECISIONS),
    _p("route", "choice", "auto", "`numba` (float64 Numba kernels alone, no OpenMM; default "
       "on CPU), `fused` (float64 Numba pass behind OpenMM's PythonForce; default on "
       "Reference) or `kernel` (OpenMM's own kernels; default on GPUs)",
       choices=ROUTES),
    _p("initial", "choice", "lattice", "`lattice` (perfect triangular crystal) or "
       "`disordered` (random, then relaxed)", choices=INITIAL_STATES),
)
_DPRIME = _p("dprime_ratio", "real", 1.5, "D'/D, the range of the pair-activity weight beta "
             "(SPEC §1)", low=0.0, high=10.0, low_open=True)

_VERTEX = (
    *_size(3), _tau(5.0), _DT_VERTEX,
    _p("s0", "real", 3.72, "target shape index P0/sqrt(A0)", low=0.0, low_open=True),
    _p("A0", "real", 1.0, "target cell area [length^2]", low=0.0, low_open=True),
    _p("t1_threshold", "real", 0.02, "edge length below which a T1 transition happens "
       "[length]", low=0.0, low_open=True),
    _p("t1_length", "real", 0.022, "length of the new edge after a T1 [length] (> "
       "t1_threshold, <= sqrt(A0))", low=0.0, low_open=True),
    _p("remove_mean_force", "bool", True, "remove the mean vertex force each step (the "
       "study's engine)"),
    _INTEGRATOR,
)
_VERTEX_N_Y = _p("n_y", "int", 16, "lattice rows (even)", low=4, high=4096, even=True)

_LATTICE = (
    *_size(2), _tau(25.0), _DT_LATTICE,
    _p("noise", "choice", "stress", "`stress` (link stresses), `force` (site forces) or "
       "`fdt` (white noise at T1, T2)", choices=NOISES),
    _p("sigma", "real", 1.0, "link-stress amplitude [energy/length] (stress noise)", low=0.0),
    _p("gamma", "real", 0.0, "pair friction (SPEC §3)", low=0.0),
    _p("T1", "real", 0.0, "particle white-noise temperature kB T1 [energy] (fdt)", low=0.0),
    _p("T2", "real", 0.0, "link white-noise temperature kB T2 [energy] (fdt)", low=0.0),
)


def _replace(keys: tuple[Parameter, ...], new: Parameter) -> tuple[Parameter, ...]:
    return tuple(new if p.name == new.name else p for p in keys)


#: The keys of each model beyond :data:`COMMON`.
MODEL_KEYS: dict[str, tuple[Parameter, ...]] = {
    "abp": _DISK,
    "pabp": (*_DISK, _DPRIME),
    "jtvm": _replace(_VERTEX, _VERTEX_N_Y),
    "spvm": (*_replace(_VERTEX, _VERTEX_N_Y), _D_R),
    "lattice": _LATTICE,
}
MODELS: tuple[str, ...] = tuple(MODEL_KEYS)
#: The model families: OpenMM disks, vertex tissues, the exact harmonic lattice.
DISK_MODELS: tuple[str, ...] = ("abp", "pabp")
VERTEX_MODELS: tuple[str, ...] = ("jtvm", "spvm")
LATTICE_MODELS: tuple[str, ...] = ("lattice",)


def keys_of(model: str) -> dict[str, Parameter]:
    """Every key of ``model`` (common first), by name."""
    out = {p.name: p for p in COMMON}
    out.update({p.name: p for p in MODEL_KEYS[model]})
    return out


def models_using(name: str) -> list[str]:
    """The models that have key ``name``."""
    return [m for m in MODELS if name in keys_of(m)]


def all_keys() -> set[str]:
    """Every key of every model."""
    return {name for m in MODELS for name in keys_of(m)}


def key_table() -> str:
    """The README's key table (markdown), generated from the declarations. Where models
    declare a key differently (a default or a range), each variant is listed with its models."""
    rows = ["| key | models | default | allowed | meaning |", "|---|---|---|---|---|"]
    seen: set[str] = set()
    for model in MODELS:
        for p in keys_of(model).values():
            if p.name in seen:
                continue
            seen.add(p.name)
            users = models_using(p.name)
            who = "all" if len(users) == len(MODELS) else ", ".join(users)
            defaults: dict[str, list[str]] = {}
            ranges: dict[str, list[str]] = {}
            for m in users:
                q = keys_of(m)[p.name]
                d = "unset" if q.default is None else "`" + repr(q.default).replace("'", '"') + "`"
                defaults.setdefault(d, []).append(m)
                ranges.setdefault(q.allowed, []).append(m)
            default, allowed = (
                next(iter(v)) if len(v) == 1
                else "; ".join(f"{x} ({', '.join(ms)})" for x, ms in v.items())
                for v in (defaults, ranges))
            rows.append(f"| `{p.name}` | {who} | {default} | {allowed} | {p.doc} |")
    return "\n".join(rows)
