"""openactive: simulate and analyse 2D active solids and tissues driven by pair-wise
(action–reaction) and particle-wise active forces. The science is in SPEC.md; units in
``openactive/units.py``."""

import os

# OpenMP threads that spin while they wait (the default) slow a 2-core machine tenfold when
# OpenMM's threads or another process hold a core; waiting passively costs microseconds.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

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
