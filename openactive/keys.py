"""Scene keys: what a key is (:class:`Parameter`), the keys every model has (:data:`COMMON`),
and the builders the model families use to declare theirs.

Each family declares its own models' keys beside its engines (``particles/family.py``,
``vertex/family.py``, ``lattice/family.py``, HOOMD's ``ParameterDict`` idea without its
machinery); :mod:`openactive.registry` assembles them, and :class:`~openactive.Scene` validates,
stores and writes exactly the keys of its model. Reduced units: :mod:`openactive.units`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from openactive import checks
from openactive.errors import SceneError

INTEGRATORS = ("euler", "heun")
FORMATS = ("npz", "dcd", "gsd")
MAX_SITES = 1 << 20


@dataclass(frozen=True)
class Parameter:
    """One scene key.

    Attributes:
        name: the TOML key.
        kind: ``"int"``, ``"real"``, ``"choice"``, ``"bool"``, ``"text"`` (a non-empty
            string, e.g. a path), ``"formats"`` (a list of :data:`FORMATS`) or ``"ramp"``
            (``[[time, value], ...]`` knots, :mod:`openactive.ramp`; ``low``/``low_open``
            bound the values).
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
        if self.kind == "text":
            if not isinstance(value, str) or not value.strip():
                raise SceneError(f"{label} = {value!r} must be a non-empty string")
            return value
        if self.kind == "formats":
            if isinstance(value, str) or not isinstance(value, (list, tuple)) or not value:
                raise SceneError(f"{label} = {value!r} must be a non-empty list drawn from "
                                 f"{list(FORMATS)}")
            out = [checks.choice(label, v, FORMATS, error=SceneError) for v in value]
            if len(set(out)) != len(out):
                raise SceneError(f"{label} = {value!r} lists a format twice")
            return [f for f in FORMATS if f in out]
        if self.kind == "ramp":
            from openactive.ramp import check_knots

            return check_knots(label, value, -math.inf if self.low is None else self.low,
                               self.low_open)
        raise AssertionError(self.kind)  # pragma: no cover

    @property
    def allowed(self) -> str:
        """The allowed values, for the key table."""
        if self.kind == "choice":
            return " \\| ".join(f"`{c}`" for c in self.choices)
        if self.kind == "bool":
            return "true \\| false"
        if self.kind == "text":
            return "a path"
        if self.kind == "formats":
            return "subset of " + ", ".join(f"`{f}`" for f in FORMATS)
        if self.kind == "ramp":
            bound = "" if self.low is None else f", values {'>' if self.low_open else '>='} " \
                f"{self.low:g}"
            return f"`[[t, value], ...]`, t increasing{bound}"
        def num(v: float) -> str:
            return f"{int(v)}" if self.kind == "int" and abs(v) < 1e10 else f"{v:g}"

        lo = "" if self.low is None else f"{num(self.low)} {'<' if self.low_open else '<='} "
        hi = "" if self.high is None else f" <= {num(self.high)}"
        return f"{lo}{self.name}{hi}" if (lo or hi) else "any"


def key(name: str, kind: str, default: Any, doc: str, **kw: Any) -> Parameter:
    """A :class:`Parameter` (the families' shorthand)."""
    return Parameter(name, kind, default, doc, **kw)


def size_keys(low: int, low_y: int | None = None) -> tuple[Parameter, Parameter]:
    """``n_x``, ``n_y`` (even) of a lattice or tiling, at least ``low`` (``low_y`` rows)."""
    return (key("n_x", "int", 16, "lattice columns; N = n_x n_y", low=low, high=4096),
            key("n_y", "int", 16, "lattice rows (even)", low=max(low, 2) if low_y is None
                else low_y, high=4096, even=True))


def tau_key(default: float) -> Parameter:
    """``tau``, the persistence time, with a model's default."""
    return key("tau", "real", default, "persistence time [time]", low=0.0, low_open=True)


def dt_key(default: float, why: str) -> Parameter:
    """``dt``, the time step, with a model's default and why it is that."""
    return key("dt", "real", default, f"time step [time]; {why}", low=0.0, low_open=True)


#: The starts ``initial`` can name besides ``file``, and what each is (one doc for every family).
STARTS = {"lattice": "perfect triangular crystal, disks",
          "disordered": "random, then relaxed, disks",
          "tiling": "the regular hexagonal tiling, tissues"}


def initial_keys(*starts: str) -> tuple[Parameter, Parameter, Parameter]:
    """``initial`` (the first of ``starts`` the default, or ``file``), ``initial_file`` and
    ``initial_frame``: a start from a frame written before (:mod:`openactive.configuration`);
    the family's :meth:`~openactive.registry.ModelFamily.cross_check` calls
    :func:`check_initial`."""
    every = ", ".join(f"`{s}` ({what})" for s, what in STARTS.items())
    return (
        key("initial", "choice", starts[0], f"{every} or `file` (a frame of `initial_file`)",
            choices=(*starts, "file")),
        key("initial_file", "text", None, "with `initial = \"file\"`: a run directory or a "
            ".gsd file to start from (disks: its positions, and angles where it has them; "
            "tissues: its vertices and cells); its positions (cell centroids) become the "
            "reference sites"),
        key("initial_frame", "int", -1, "the frame of `initial_file` (negative: from the end)",
            low=-(10**9), high=10**9),
    )


def check_initial(values: Any) -> None:
    """``initial = "file"`` and ``initial_file`` go together (a :class:`SceneError`)."""
    if (values["initial"] == "file") != (values["initial_file"] is not None):
        raise SceneError("scene keys 'initial' = \"file\" and 'initial_file' go together: "
                         f"got initial = {values['initial']!r}, initial_file = "
                         f"{values['initial_file']!r}")


#: Rotational diffusion of the angle models (disks, SPVM): unset = :func:`units.default_D_r`.
D_R_KEY = key("D_r", "real", None, "rotational diffusion [1/time]; unset = 1/(2 tau) (science §1); "
              "the study's vertex engine used 1/tau", low=0.0)
def ramp_keys() -> tuple[Parameter, ...]:
    """``f_ramp``, ``tau_ramp``, ``ramp_shape`` and ``ramp_every``: f and tau in time
    (:mod:`openactive.ramp`), for the models whose engines take them."""
    return (
        key("f_ramp", "ramp", None, "f in time: `[[t, f], ...]` knots [time, energy/length]; "
            "f = its value at t = 0; unset = constant f", low=0.0),
        key("tau_ramp", "ramp", None, "tau in time: `[[t, tau], ...]` knots [time] (needs "
            "`D_r` unset); unset = constant tau", low=0.0, low_open=True),
        key("ramp_shape", "choice", "linear", "`linear` (between knots) or `steps` (each "
            "knot's value held until the next)", choices=("linear", "steps")),
        key("ramp_every", "int", 100, "steps per block of a ramp: each block runs at the "
            "ramp's value at its start", low=1, high=10**9),
    )


INTEGRATOR_KEY = key("integrator", "choice", "euler", "`euler` (Euler–Maruyama) or `heun` "
                     "(stochastic Heun, second order in the drift)", choices=INTEGRATORS)

#: Keys every model has (``model`` itself is added by :mod:`openactive.registry`, from the
#: registered models).
COMMON: tuple[Parameter, ...] = (
    key("f", "real", 0.05, "active-force amplitude [energy/length] (jtVM: tension amplitude)",
        low=0.0),
    key("force_prefactor", "real", 1.0, "multiplies f (1 = the formula of science §1; 0.5 = the "
        "study's pABP engine, whose f = 0.1 is our 0.05)", low=0.0, low_open=True),
    key("k", "real", 1.0, "stiffness [energy/length^2]", low=0.0, low_open=True),
    key("zeta", "real", 1.0, "friction [energy time/length^2]", low=0.0, low_open=True),
    key("steps", "int", None, "run length in steps (give steps or duration; neither = 1000)",
        low=1, high=10**12),
    key("duration", "real", None, "run length [time] (rounded to whole steps)", low=0.0,
        low_open=True),
    key("seed", "int", 0, "random seed (same seed, same trajectory)", low=0, high=2**31 - 2),
    key("threads", "int", None, "CPU threads of every pool of the run (OpenMM, Numba, FFTW, "
        "finufft); unset = all cores", low=1, high=1024),
    key("output_every", "int", 100, "steps between frames", low=1, high=10**12),
    key("checkpoint_every", "int", 1000, "steps between checkpoints (a multiple of "
        "output_every)", low=1, high=10**12),
    key("log_every", "int", None, "steps between rows of state.csv (step, time, energy, "
        "Psi_6, Psi_q0, <u^2>, T1 count, steps/s; also in each GSD frame's log/); unset = no "
        "log", low=1, high=10**12),
    key("formats", "formats", ["npz", "dcd", "gsd"], "trajectory formats written: `npz` "
        "(float64 frames), `dcd` (+ topology.pdb, mdtraj/VMD), `gsd` (HOOMD, OVITO, freud)"),
    key("allow_unstable_dt", "bool", False, "run even if dt exceeds the linear stability bound "
        "of the integrator (estimated from the Hessian when the scene is built)"),
)


def replace(keys: tuple[Parameter, ...], new: Parameter) -> tuple[Parameter, ...]:
    """``keys`` with the key named like ``new`` replaced by it."""
    return tuple(new if p.name == new.name else p for p in keys)
