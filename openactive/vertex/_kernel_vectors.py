"""Layout of the parameter vectors handed to the vertex kernels, and the one place they are packed.

The kernels take two small arrays instead of a dozen scalars: ``fpar`` (float64, indices
``F_*``) and ``ipar`` (int64, indices ``I_*``). :func:`pack` is the only code that fills them;
every caller (the engine, :func:`openactive.vertex.energy.interaction_forces`,
:func:`openactive.vertex.dynamics.active_forces`,
:func:`openactive.vertex.transitions.t1_transitions`) goes through it, leaving at 0 what its
kernels do not read.
"""

from __future__ import annotations

import math

import numpy as np

MODEL_JTVM = 0
MODEL_SPVM = 1
EULER = 0
HEUN = 1

MODELS = {"jtvm": MODEL_JTVM, "spvm": MODEL_SPVM}
"""Model names and their kernel codes."""

INTEGRATORS = {"euler": EULER, "heun": HEUN}
"""Integrator names and their kernel codes."""

# indices into the float parameter vector ``fpar``
F_LX, F_LY, F_KA, F_A0, F_KP, F_P0, F_DTZ, F_F, F_OU_DECAY, F_OU_KICK, F_ANGLE_KICK = range(11)
F_T1_THR, F_T1_LEN = 11, 12
N_FPAR = 13
# indices into the integer parameter vector ``ipar``
I_MODEL, I_INTEGRATOR, I_REMOVE_MEAN = range(3)
N_IPAR = 3


def pack(box: tuple[float, float], *, k: float = 0.0, A0: float = 0.0, s0: float = 0.0,
         dt: float = 0.0, zeta: float = 1.0, f: float = 0.0,
         ou: tuple[float, float] = (0.0, 0.0), angle_kick: float = 0.0,
         t1_threshold: float = 0.0, t1_length: float = 0.0, model: int = MODEL_SPVM,
         integrator: int = EULER, remove_mean_force: bool = False,
         ) -> tuple[np.ndarray, np.ndarray]:
    """The kernels' ``(fpar, ipar)`` vectors.

    Args:
        box: ``(Lx, Ly)`` [length].
        k: stiffness [energy/length^2]; the area modulus is ``k/A0``, the perimeter one ``k``.
        A0: preferred area [length^2].
        s0: target shape index; ``P0 = s0 sqrt(A0)`` [length].
        dt: time step [time]; with ``zeta`` [energy time/length^2] gives ``dt/zeta``.
        f: jtVM tension scale (new T1 tensions) / SPVM propulsion force [energy/length].
        ou: exact OU step ``(decay, kick)`` of the tensions
            (:func:`openactive.vertex.dynamics.ou_coefficients`).
        angle_kick: SPVM angle increment standard deviation ``sqrt(2 D_r dt)``.
        t1_threshold: edge length below which a T1 is made [length].
        t1_length: new edge length after a T1 [length].
        model: ``MODEL_JTVM`` or ``MODEL_SPVM``.
        integrator: ``EULER`` or ``HEUN``.
        remove_mean_force: subtract the mean vertex force on each evaluation.
    """
    fpar = np.zeros(N_FPAR)
    fpar[F_LX], fpar[F_LY] = box
    fpar[F_KA] = k / A0 if A0 != 0.0 else 0.0
    fpar[F_A0] = A0
    fpar[F_KP] = k
    fpar[F_P0] = s0 * math.sqrt(A0)
    fpar[F_DTZ] = dt / zeta
    fpar[F_F] = f
    fpar[F_OU_DECAY], fpar[F_OU_KICK] = ou
    fpar[F_ANGLE_KICK] = angle_kick
    fpar[F_T1_THR] = t1_threshold
    fpar[F_T1_LEN] = t1_length
    ipar = np.zeros(N_IPAR, dtype=np.int64)
    ipar[I_MODEL] = model
    ipar[I_INTEGRATOR] = integrator
    ipar[I_REMOVE_MEAN] = int(bool(remove_mean_force))
    return fpar, ipar
