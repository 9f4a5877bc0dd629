"""The vertex models' family (science §2): ``jtvm`` (junction tensions, pair-wise) and ``spvm``
(self-propelled vertices) on a periodic tiling. Their scene keys and defaults, their engine, the
tiling's stability bound and linear response, their throughput and their length scale. The
registry is :mod:`openactive.registry`; nothing here imports the engine or its kernels.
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
from openactive.theory.vertex_response import VERTEX_MODELS

_KEYS = (
    *size_keys(3, low_y=4), tau_key(units.TAU_TISSUES),
    dt_key(0.05, "default: error of <u^2> +0.01 %, T1 counts steady up to 0.05 "
           "(docs/stability.md); the study's engine used 0.01"),
    key("s0", "real", units.SHAPE_INDEX, "target shape index P0/sqrt(A0)", low=0.0,
        low_open=True),
    key("A0", "real", 1.0, "target cell area [length^2]", low=0.0, low_open=True),
    key("t1_threshold", "real", 0.02, "edge length below which a T1 transition happens "
        "[length]", low=0.0, low_open=True),
    key("t1_length", "real", 0.022, "length of the new edge after a T1 [length] (> "
        "t1_threshold, <= sqrt(A0))", low=0.0, low_open=True),
    key("remove_mean_force", "bool", True, "remove the mean vertex force each step (the "
        "study's engine)"),
    INTEGRATOR_KEY,
    *initial_keys("tiling"),
    *ramp_keys(),
)


class TissueFamily(ModelFamily):
    """``jtvm`` and ``spvm``: N cells of a periodic tiling, started from the regular
    hexagonal one with A_i = A0 or from a frame read (``initial = "file"``, see
    :func:`openactive.configuration.read_tissue`), overdamped vertices."""

    models = VERTEX_MODELS
    label = "vertex tissue"
    length_unit = r"$\sqrt{A_0}$"
    keys = {"jtvm": _KEYS, "spvm": (*_KEYS, D_R_KEY)}
    engines = {None: "openactive.vertex.engine:VertexEngine"}
    #: cell-steps/s of one run on one thread at N = 1024, frames every 500 steps, the 2-core
    #: development machine with the other core free (measured 2026-12-15: 7.04e6, 5.61e6)
    throughput = {"jtvm": 7.0e6, "spvm": 5.5e6}
    #: a first run with an empty Numba cache: 13.9 s against 1.6 s (benchmarks/startup.py)
    compile_s = 12.3
    initial_state = "tiling"
    #: at s0 = 3.72 the tiling's linear response holds only for f of order 1e-4 (its shear
    #: modulus is 2.3e-3)
    linear_f_max = 1e-4

    def cross_check(self, v: Mapping[str, Any]) -> None:
        check_initial(v)
        if v["t1_length"] <= v["t1_threshold"]:
            raise SceneError(f"scene key 't1_length' = {v['t1_length']} must exceed "
                             f"'t1_threshold' = {v['t1_threshold']} (else T1s repeat at once)")
        if v["t1_length"] > v["A0"] ** 0.5:
            raise SceneError(f"scene key 't1_length' = {v['t1_length']} must be <= sqrt(A0) = "
                             f"{v['A0'] ** 0.5:g}")

    def stiffness(self, model: str, n_x: int, n_y: int, *, s0: float = units.SHAPE_INDEX,
                  k: float = 1.0, A0: float = 1.0) -> Any:
        """The hexagonal tiling's Hessian at shape index s0."""
        from openactive.theory import VertexLinearResponse

        return VertexLinearResponse(n_x, n_y, 0.0, 1.0, model, s0, k=k, A0=A0)

    def stiffness_params(self, scene: Any) -> dict[str, Any]:
        return {"s0": scene.s0, "k": scene.k, "A0": scene.A0}

    def instability(self) -> str:
        return "the mesh would invert"

    def linear_response(self, scene: Any) -> Any:
        """:class:`~openactive.theory.VertexLinearResponse` of the scene's tiling (applied f =
        force_prefactor f, its tau, s0, stiffness, area, friction and D_r)."""
        from openactive.theory import VertexLinearResponse

        s = scene if isinstance(scene, Mapping) else scene.resolved()
        return VertexLinearResponse(
            int(s["n_x"]), int(s["n_y"]), float(s.get("force_prefactor", 1.0)) * float(s["f"]),
            float(s.get("tau", units.TAU_TISSUES)), s["model"],
            float(s.get("s0", units.SHAPE_INDEX)), s.get("D_r"), k=float(s.get("k", 1.0)),
            A0=float(s.get("A0", 1.0)), zeta=float(s.get("zeta", 1.0)))

    def pair_wise(self, model: str) -> bool:
        return model == "jtvm"

    def small_q_exponent(self, scene: Mapping[str, Any]) -> int:
        """2 for jtVM (edge tensions act on both ends), 0 for SPVM."""
        return 2 if self.pair_wise(scene["model"]) else 0

    def length_scale(self, scene: Mapping[str, Any], box: tuple[float, float],
                     n_x: int) -> float:
        """sqrt(A0), the unit of length of a tissue (F_s at k = 2 pi / sqrt(A0))."""
        return float(scene.get("A0", 1.0)) ** 0.5



TISSUES = TissueFamily()
