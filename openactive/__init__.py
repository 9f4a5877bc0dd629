"""openactive: simulate and analyse 2D active solids and tissues driven by pair-wise
(action–reaction) and particle-wise active forces. The science is in SPEC.md; units in
``openactive/units.py``."""

# OpenMP's wait policy is left at GNU libgomp's default (spin briefly, then sleep): on 2 free
# cores the threaded kernels ran 1.2-1.9x faster with it than with OMP_WAIT_POLICY=PASSIVE,
# whose wake-up at each parallel region cost ~60 us here (benchmarks/RESULTS.md). On a machine
# shared with other jobs, export OMP_WAIT_POLICY=PASSIVE before starting Python.
from openactive._version import __version__
from openactive.errors import NotComputedError, SceneError, SimulationError
from openactive.frame import Frame
from openactive.scene import Scene
from openactive.simulation import Simulation
from openactive.sweep import Sweep
from openactive.trajectory.reader import Trajectory

__all__ = [
    "Frame",
    "NotComputedError",
    "Scene",
    "SceneError",
    "Simulation",
    "SimulationError",
    "Sweep",
    "Trajectory",
    "__version__",
]
