"""The harmonic lattice's family (science §3): its scene keys and engine; integrated exactly, so it
has no time-step bound. The registry is :mod:`openactive.registry`."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from openactive import units
from openactive.keys import dt_key, key, size_keys, tau_key
from openactive.registry import ModelFamily
from openactive.theory.lattice import NOISES

KEYS = (
    *size_keys(2), tau_key(units.TAU_DISKS),
    dt_key(0.01, "the output cadence only: the update is exact for any dt"),
    key("noise", "choice", "stress", "`stress` (link stresses), `force` (site forces) or "
        "`fdt` (white noise at T1, T2)", choices=NOISES),
    key("sigma", "real", 1.0, "link-stress amplitude [energy/length] (stress noise)", low=0.0),
    key("gamma", "real", 0.0, "pair friction (science §3)", low=0.0),
    key("T1", "real", 0.0, "particle white-noise temperature kB T1 [energy] (fdt)", low=0.0),
    key("T2", "real", 0.0, "link white-noise temperature kB T2 [energy] (fdt)", low=0.0),
)


class LatticeFamily(ModelFamily):
    """The exact harmonic lattice, ``lattice``: sites on a triangular lattice of spacing 1."""

    models = ("lattice",)
    label = "exact harmonic lattice"
    length_unit = "a"
    keys = {"lattice": KEYS}
    engines = {None: "openactive.lattice.engine:LatticeEngine"}
    #: site-steps/s on one thread (``benchmarks/sweep.py``, the 2-core development machine)
    throughput = {"lattice": 4.7e6}
    exact = True

    def small_q_exponent(self, scene: Mapping[str, Any]) -> int:
        """2 for link stresses and for FDT noise without particle noise (T1 = 0), else 0."""
        noise = scene.get("noise", "stress")
        return 2 if noise == "stress" or (noise == "fdt" and not scene.get("T1")) else 0

    def stiffness(self, model: str, n_x: int, n_y: int, **params: Any) -> Any:
        raise ValueError("the harmonic lattice is integrated exactly: it has no time-step "
                         "bound")


LATTICE = LatticeFamily()
