"""Every route and precision of the disk models against the exact discrete reference.

A weakly driven 8 x 8 crystal (f small: the linear response is exact to O(f^2)) is run on each
route (numba, fused, kernel) and, on the kernel route, each platform and precision present
(CPU's mixed kernels; single, mixed and double on OpenCL, CUDA and HIP). Two observables are
compared with ``stability.discrete_u2`` / ``discrete_u_q2``, the stationary covariance of the same
Euler scheme at the same dt (no time-step error left to absorb):

- <u^2>, the mean square displacement from the sites (centre-of-mass drift removed);
- <|u_q|^2> / N averaged over the eight softest modes (the smallest |q|), where float32 rounding
  of small displacements would show first.

Error bars come from blocks of 100 time units (twice the orientation correlation time
2 tau = 50, so the blocks are close to independent), 40 blocks; |measured - exact| < 4 standard
errors (a 4-sigma gap has probability 6e-5 per observable for a correct route). The comparison
is sharp: the standard error of <u^2> is asserted below 3 % (pABP; measured ~1 %) and 4 % (ABP;
~2.8 %, twice the run) of the value, so a 2.5 % error in f (5 % in <u^2>) fails for pABP and a
6 % one for ABP; the soft modes' error is held below 8 %.
"""

from __future__ import annotations

import numpy as np
import openmm
import pytest

import openactive
from openactive import stability
from openactive.analysis.spectrum import lattice_modes
from openactive.crystal import lattice_wavevectors
from openactive.theory import DiskLinearResponse

N_SIDE = 8
PER_BLOCK, EVERY = 40, 25  # a block: 40 samples 2.5 time units apart
#: blocks per model: ABP's <u^2> sits mostly in its few softest modes (force noise, ~1/q^2),
#: so it fluctuates more and needs twice the run for a similar resolution
BLOCKS = {"pabp": 40, "abp": 80}
SOFT = 8  # modes of smallest |q| averaged for the soft-mode observable
NAMES = ("<u^2>", "soft <|u_q|^2>/N")
#: the largest standard error accepted, relative to the value: the resolution the test needs
#: (measured on every route and precision: pABP 0.9-1.2 % and 4.0-5.8 %, ABP 2.6-3.0 % and
#: 3.3-3.8 %)
RESOLUTION = {"pabp": (0.03, 0.08), "abp": (0.04, 0.08)}
#: weak driving, the same as the numba route's stationary test: linear to O(f^2)
F = {"pabp": 0.01, "abp": 0.005}

_PLATFORMS = {openmm.Platform.getPlatform(i).getName()
              for i in range(openmm.Platform.getNumPlatforms())}


def _routes() -> list[tuple[str, str, str | None]]:
    routes = [("numba", "CPU", None), ("fused", "CPU", None), ("kernel", "CPU", None)]
    for gpu in ("CUDA", "OpenCL", "HIP"):
        if gpu in _PLATFORMS:
            routes += [("kernel", gpu, p) for p in ("single", "mixed", "double")]
    return routes


def _exact(model: str, dt: float, tau: float) -> tuple[float, float, np.ndarray]:
    """(<u^2>, soft-mode <|u_q|^2>/N, the soft modes' mask) of the discretised theory."""
    response = DiskLinearResponse(N_SIDE, N_SIDE, F[model], tau, model)
    u_q2 = stability.discrete_u_q2(response, dt, "euler")
    q = np.linalg.norm(lattice_wavevectors(N_SIDE, N_SIDE, reduce=True), axis=-1)
    order = np.argsort(q, axis=None)[1:SOFT + 1]  # q = 0 first, left out
    mask = np.zeros(q.size, dtype=bool)
    mask[order] = True
    mask = mask.reshape(q.shape)
    return float(np.mean(u_q2)), float(u_q2[mask].mean()), mask


@pytest.mark.parametrize("route, platform, precision", _routes(), ids=lambda v: str(v))
@pytest.mark.parametrize("model", ["pabp", "abp"])
def test_stationary_fluctuations_are_the_exact_discrete_theory(model, route, platform,
                                                                precision):
    sim = openactive.Simulation(openactive.Scene(
        model=model, n_x=N_SIDE, n_y=N_SIDE, f=F[model], dt=0.1, seed=11, threads=1,
        route=route, platform=platform, precision=precision, output_every=EVERY,
        checkpoint_every=EVERY))
    u2_exact, soft_exact, soft = _exact(model, sim.scene.dt, sim.scene.tau)
    ref = sim.state().positions
    n = ref.shape[0]
    sim.run(2000)  # burn-in: 8 tau
    blocks = BLOCKS[model]
    samples = np.empty((blocks * PER_BLOCK, 2))
    for k in range(len(samples)):
        sim.run(EVERY)
        u = sim.state().positions - ref
        u -= u.mean(axis=0)
        power = np.sum(np.abs(lattice_modes(u, N_SIDE, N_SIDE)) ** 2, axis=-1) / n
        samples[k] = np.mean(np.sum(u * u, axis=1)), power[soft].mean()
    means = samples.reshape(blocks, PER_BLOCK, 2).mean(axis=1)
    measured, error = means.mean(axis=0), means.std(axis=0, ddof=1) / np.sqrt(blocks)
    print(f"{model} {route}/{platform}/{precision}: " + ", ".join(
        f"{name} {got / want - 1:+.2%} +- {err / want:.2%}" for name, got, err, want
        in zip(NAMES, measured, error, (u2_exact, soft_exact), strict=True)))
    for name, got, err, want, resolution in zip(NAMES, measured, error, (u2_exact, soft_exact),
                                                RESOLUTION[model], strict=True):
        assert abs(got - want) < 4 * err, (
            f"{route}/{platform}/{precision} {name}: measured {got:.5e} +- {err:.1e}, "
            f"exact {want:.5e} ({got / want - 1:+.2%})")
        assert err < resolution * want, (
            f"{name}: standard error {err / want:.1%} is above the {resolution:.0%} the "
            "test needs to mean something")
