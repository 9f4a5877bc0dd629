"""openactive: simulate and analyse 2D active solids and tissues driven by pair-wise
(action–reaction) and particle-wise active forces. The science is in SPEC.md; units in
``openactive/units.py``."""

# GNU OpenMP's wait policy is chosen before any OpenMP runtime loads: its default (spin, then
# sleep) where the cores are free, PASSIVE where other jobs are running on them, unless the user
# exported one or OPENACTIVE_WAIT_POLICY fixes it (openactive.threads.choose_wait_policy;
# benchmarks/RESULTS.md, thread settings).
from openactive import threads as _threads

_threads.choose_wait_policy()

from openactive._version import __version__  # noqa: E402
from openactive.errors import NotComputedError, SceneError, SimulationError  # noqa: E402
from openactive.frame import Frame  # noqa: E402
from openactive.scene import Scene  # noqa: E402
from openactive.simulation import Simulation  # noqa: E402
from openactive.sweep import Sweep  # noqa: E402
from openactive.trajectory.reader import Trajectory  # noqa: E402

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
