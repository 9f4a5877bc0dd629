"""The kernel route opens on every OpenMM platform present, in every precision it offers, with
exactly the Context properties the platform lists (``Platform.getPropertyNames()``): OpenCL has
no ``DeterministicForces``, the CPU platform no ``Precision``, Reference no properties at all."""

from __future__ import annotations

import numpy as np
import openmm
import pytest

import openactive
from openactive.particles.openmm.engine import WANTED_PROPERTIES, platform_properties

#: the precisions each platform offers: CPU's kernels are always mixed and Reference always
#: double (the Scene refuses the others there); the GPU platforms offer all three.
OFFERED = {"Reference": (None, "double"), "CPU": (None, "mixed"),
           "CUDA": (None, "single", "mixed", "double"),
           "OpenCL": (None, "single", "mixed", "double"),
           "HIP": (None, "single", "mixed", "double")}
DEFAULT_PRECISION = {"Reference": "double", "CPU": "mixed"}


def _cases() -> list[tuple[str, str | None]]:
    names = [openmm.Platform.getPlatform(i).getName()
             for i in range(openmm.Platform.getNumPlatforms())]
    return [(name, precision) for name in names for precision in OFFERED.get(name, (None,))]


@pytest.mark.parametrize("name, precision", _cases(), ids=lambda v: str(v))
@pytest.mark.parametrize("model", ["abp", "pabp"])
def test_kernel_route_context_on_every_platform_and_precision(name, precision, model):
    platform = openmm.Platform.getPlatformByName(name)
    listed = set(platform.getPropertyNames())
    wanted = platform_properties(platform, precision)
    assert set(wanted) <= listed, "a property the platform does not list was asked for"
    for key, value in WANTED_PROPERTIES.items():
        assert (wanted.get(key) == value) == (key in listed)
    if precision is not None:
        assert (wanted.get("Precision") == precision) == ("Precision" in listed)

    sim = openactive.Simulation(openactive.Scene(
        model=model, n_x=8, n_y=8, f=0.1, dt=0.01, route="kernel", platform=name,
        precision=precision, seed=2, output_every=10, checkpoint_every=10))
    engine = sim.engine
    context = engine.context
    assert context.getPlatform().getName() == name
    for key, value in wanted.items():
        assert context.getPlatform().getPropertyValue(context, key) == value, key
    expected = precision or DEFAULT_PRECISION.get(name)
    if expected is not None:
        assert engine.metadata()["precision"].split()[0] == expected
    start = sim.state().positions
    sim.run(5)
    moved = sim.state().positions - start
    assert np.all(np.isfinite(moved)) and np.abs(moved).max() > 0


def test_unavailable_platform_names_its_install_line():
    names = {openmm.Platform.getPlatform(i).getName()
             for i in range(openmm.Platform.getNumPlatforms())}
    missing = [n for n in ("CUDA", "HIP", "OpenCL") if n not in names]
    if not missing:
        pytest.skip("every GPU platform is present here")
    name = missing[0]
    with pytest.raises(openactive.errors.SimulationError, match=rf"{name}.*not available.*install"):
        openactive.Simulation(openactive.Scene(model="pabp", n_x=8, n_y=8, route="kernel",
                                               platform=name))
