"""openactive: simulate and analyse 2D active solids and tissues driven by pair-wise
(action–reaction) and particle-wise active forces. Units: ``openactive/units.py``."""

# GNU OpenMP's wait policy is chosen before any OpenMP runtime loads: its default (spin, then
# sleep) where the cores are free, PASSIVE where other jobs are running on them, unless the user
# exported one or OPENACTIVE_WAIT_POLICY fixes it (openactive.threads.choose_wait_policy;
# benchmarks/RESULTS.md, thread settings).
from openactive import threads as _threads

_threads.choose_wait_policy()

from typing import TYPE_CHECKING  # noqa: E402

from openactive._lazy import lazy_getattr  # noqa: E402
from openactive._version import __version__  # noqa: E402
from openactive.errors import NotComputedError, SceneError, SimulationError  # noqa: E402

if TYPE_CHECKING:  # pragma: no cover
    from openactive.frame import Frame
    from openactive.scene import Scene
    from openactive.simulation import Simulation
    from openactive.sweep import Sweep
    from openactive.trajectory.reader import Trajectory

#: The public classes, imported on first use (``import openactive`` itself stays light, so
#: the command line answers Ctrl-C at start-up with one line, and a numba run loads no OpenMM).
_LAZY = {"Frame": "openactive.frame", "Scene": "openactive.scene",
         "Simulation": "openactive.simulation", "Sweep": "openactive.sweep",
         "Trajectory": "openactive.trajectory.reader"}


__getattr__ = lazy_getattr(__name__, _LAZY, globals())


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
