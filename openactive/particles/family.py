"""The disk models' family (science §1): ``pabp`` (pair-wise active forces) and ``abp``
(self-propelled disks) on a triangular crystal. Their scene keys and defaults, their routes
and engine classes, the crystal's stability bound and linear response, their throughput and
their length scale. The registry is :mod:`openactive.registry`; nothing here imports an engine.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from openactive import units
from openactive.errors import SceneError
from openactive.keys import (
    D_R_KEY,
    INTEGRATOR_KEY,
    check_initial,
    dt_key,
    initial_keys,
    key,
    ramp_keys,
    size_keys,
    tau_key,
)
from openactive.registry import ModelFamily
from openactive.theory.disk_response import DISK_MODELS

PLATFORMS = ("CPU", "Reference", "CUDA", "OpenCL", "HIP")
#: OpenMM platforms whose default route is the kernel route (no host copies per step)
GPU_PLATFORMS = ("CUDA", "OpenCL", "HIP")
PRECISIONS = ("single", "mixed", "double")
ROUTES = ("auto", "fused", "kernel", "numba")

_KEYS = (
    *size_keys(4), tau_key(units.TAU_DISKS),
    # the cheapest setting whose <u^2> error is within 1 % (docs/speed_accuracy.png)
    dt_key(0.1, "default: Euler's error of <u^2> is +0.1 % (docs/speed_accuracy.png), "
           "the stability bound 0.34 at phi = 1"),
    key("phi", "real", 1.0, "packing fraction N pi (D/2)^2 / (Lx Ly)", low=0.0, high=2.0,
        low_open=True),
    key("D", "real", units.DISK_DIAMETER, "disk diameter [length]", low=0.0, low_open=True),
    key("pair_energy", "real", 0.5, "c in the pair energy c k (D − r)^2 (per unordered pair)",
        low=0.0, low_open=True),
    D_R_KEY, INTEGRATOR_KEY,
    key("platform", "choice", "CPU", "OpenMM platform", choices=PLATFORMS, fold_case=True),
    key("precision", "choice", None, "unset = the platform's default; `single`, `mixed`, "
        "`double` on CUDA/OpenCL/HIP", choices=PRECISIONS),
    key("route", "choice", "auto", "`numba` (float64 Numba kernels alone, no OpenMM; default "
        "on CPU), `fused` (float64 Numba pass behind OpenMM's PythonForce; default on "
        "Reference) or `kernel` (OpenMM's own kernels; default on GPUs)", choices=ROUTES),
    *initial_keys("lattice", "disordered"),
    *ramp_keys(),
    key("sort_every", "int", 1000, "numba route, from N = 65536 disks: the disks are stored "
        "in the order of the neighbour list's cells, re-sorted at the first list build at "
        "least this many steps after the last (0 = never); speed only: a trajectory is "
        "bit-identical whatever the value", low=0, high=10**12),
)
_DPRIME = key("dprime_ratio", "real", units.DPRIME_RATIO, "D'/D, the range of the "
              "pair-activity weight beta (science §1)", low=0.0, high=10.0, low_open=True)


def choose_route(scene: Any) -> str:
    """The route of a disk scene: ``route = "auto"`` is the numba route on the CPU (the
    fastest there: no OpenMM floor, ``benchmarks/RESULTS.md``), the fused float64 route on
    Reference, OpenMM's kernels on GPUs; any other value is kept."""
    if scene.route != "auto":
        return scene.route
    if scene.platform in GPU_PLATFORMS:
        return "kernel"
    return "numba" if scene.platform == "CPU" and scene.precision is None else "fused"


class DiskFamily(ModelFamily):
    """``pabp`` (the default model) and ``abp``: N disks of diameter D on a triangular
    crystal at packing fraction phi, overdamped, with an angle each."""

    models = DISK_MODELS
    label = "disks"
    length_unit = "D/2"
    keys = {"abp": _KEYS, "pabp": (*_KEYS, _DPRIME)}
    engines = {"numba": "openactive.particles.numba_engine:NumbaDiskEngine",
               "fused": "openactive.particles.openmm.engine:FusedDiskEngine",
               "kernel": "openactive.particles.openmm.engine:KernelDiskEngine"}
    #: particle-steps/s of one run on one thread at N = 1024, frames every 500 steps, numba
    #: route, the 2-core development machine with the other core free (measured 2026-12-15:
    #: 1.61e7 and 9.25e6), rounded down; GPU platforms and other machines differ
    throughput = {"abp": 1.6e7, "pabp": 9.0e6}
    #: a first run with an empty Numba cache: 4.9 s against 2.3 s (benchmarks/startup.py)
    compile_s = 2.6
    #: the crystal's linear response holds up to an applied f ~ 0.04-0.05 (README,
    #: benchmarks/RESULTS.md)
    linear_f_max = 0.05

    def route(self, scene: Any) -> str:
        return choose_route(scene)

    def cross_check(self, v: Mapping[str, Any]) -> None:
        check_initial(v)
        precision, platform = v["precision"], v["platform"]
        if v["route"] == "numba" and (platform != "CPU" or precision is not None):
            raise SceneError(f"scene key 'route' = 'numba' runs float64 Numba kernels on the "
                             f"CPU without OpenMM: leave 'platform' = 'CPU' (now {platform!r}) "
                             f"and 'precision' unset (now {precision!r})")
        if precision is not None and platform == "Reference" and precision != "double":
            raise SceneError(f"scene key 'precision' = {precision!r}: the Reference platform "
                             "is always 'double'")
        if precision in ("single", "double") and platform == "CPU":
            raise SceneError(f"scene key 'precision' = {precision!r} is not available on the "
                             "CPU platform (its kernels are 'mixed', the fused route double); "
                             "leave it unset, or use platform = 'Reference' for double")

    def stiffness(self, model: str, n_x: int, n_y: int, *, phi: float = 1.0,
                  D: float = units.DISK_DIAMETER, k: float = 1.0,
                  pair_energy: float = 0.5) -> Any:
        """The crystal's Hessian (bond stiffness U'' = 2 c k), None without contacts."""
        from openactive.crystal import lattice_spacing
        from openactive.theory import DiskLinearResponse

        if lattice_spacing(phi, D) >= D:
            return None
        return DiskLinearResponse(n_x, n_y, 0.0, 1.0, model, phi, D=D, k=2.0 * pair_energy * k)

    def stiffness_params(self, scene: Any) -> dict[str, Any]:
        return {"phi": scene.phi, "D": scene.D, "k": scene.k, "pair_energy": scene.pair_energy}

    def instability(self) -> str:
        return ("the crystal would lock into a period-2 oscillation with <u^2> ~30x too large, "
                "which no NaN check catches")

    def linear_response(self, scene: Any) -> Any:
        """:class:`~openactive.theory.DiskLinearResponse` of the scene's crystal, its f, tau,
        conventions (force_prefactor, D_r), stiffness and range."""
        from openactive.theory import DiskLinearResponse

        scene = _as_mapping(scene)
        D = float(scene.get("D", units.DISK_DIAMETER))
        ratio = scene.get("dprime_ratio", units.DPRIME_RATIO)
        return DiskLinearResponse(
            int(scene["n_x"]), int(scene["n_y"]), float(scene.get("f", 0.05)),
            float(scene.get("tau", units.TAU_DISKS)), scene["model"],
            float(scene.get("phi", 1.0)), float(scene.get("force_prefactor", 1.0)),
            scene.get("D_r"), k=2.0 * float(scene.get("pair_energy", 0.5))
            * float(scene.get("k", 1.0)), zeta=float(scene.get("zeta", 1.0)), D=D,
            D_prime=float(ratio) * D)

    def pair_wise(self, model: str) -> bool:
        return model == "pabp"

    def small_q_exponent(self, scene: Mapping[str, Any]) -> int:
        """2 for pABP (its active forces sum to zero pair by pair), 0 for ABP."""
        return 2 if self.pair_wise(scene["model"]) else 0

    def length_scale(self, scene: Mapping[str, Any], box: tuple[float, float],
                     n_x: int) -> float:
        """The disk diameter D (F_s at k = 2 pi / D)."""
        return float(scene.get("D", units.DISK_DIAMETER))



def _as_mapping(scene: Any) -> Mapping[str, Any]:
    """A Scene's keys as a mapping (a trajectory's scene already is one)."""
    return scene if isinstance(scene, Mapping) else scene.resolved()


DISKS = DiskFamily()
