"""Force-group numbers the integrator programs evaluate (``getState(groups=...)`` and the
``f0`` / ``f1`` variables of a ``CustomIntegrator``). The forces that fill them are built in
:mod:`openactive.particles.openmm.forces`, which reads these numbers from here.

* group 0: the in-plane interaction force (the harmonic repulsion; on the fused route the
  repulsion *and* the active force in one Numba pass);
* group 1: the pABP z-route force of the kernel route.
"""

INTERACTION_GROUP = 0
ACTIVE_GROUP = 1
