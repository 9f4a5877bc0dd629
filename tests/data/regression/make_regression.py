"""Regenerate the frozen regression data (behaviour frozen before a redesign, then kept).

Runs one small fixed-seed scene of every model and route through ``Simulation`` into a temporary
run directory, then ``analyze`` on it, and stores the frames and the analysis results in
``tests/data/regression/<case>.npz``. ``tests/test_regression.py`` reruns the same cases and
compares. Regenerate only when a change of behaviour is intended, and say so in the commit:

    python tests/data/regression/make_regression.py            # all cases
    python tests/data/regression/make_regression.py pabp_fused # one case
    python tests/data/regression/make_regression.py --extend   # add new outputs only

``--extend`` is for a change that adds outputs and keeps the others: it reruns each case, checks
that every frozen array is reproduced (:func:`compare`, as the test does), and adds the new
arrays to the file, leaving the frozen ones and ``__meta__`` as they are.
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent

_COMMON = dict(n_x=8, n_y=8, dt=0.01, steps=400, output_every=50, checkpoint_every=200,
               seed=7)

#: case name -> scene keys. Each case is small (a few seconds) but exercises its whole engine.
CASES: dict[str, dict] = {
    "abp_fused": dict(model="abp", f=0.05, route="fused", **_COMMON),
    "pabp_fused": dict(model="pabp", f=0.1, force_prefactor=0.5, route="fused", **_COMMON),
    "pabp_fused_heun": dict(model="pabp", f=0.1, integrator="heun", route="fused", **_COMMON),
    "pabp_disordered": dict(model="pabp", f=0.05, route="fused", initial="disordered",
                            **_COMMON),
    "abp_numba": dict(model="abp", f=0.05, route="numba", **_COMMON),
    "pabp_numba": dict(model="pabp", f=0.1, force_prefactor=0.5, route="numba", **_COMMON),
    "abp_numba_heun": dict(model="abp", f=0.05, integrator="heun", route="numba", **_COMMON),
    "pabp_numba_heun": dict(model="pabp", f=0.1, integrator="heun", route="numba", **_COMMON),
    "abp_kernel": dict(model="abp", f=0.05, route="kernel", platform="Reference", **_COMMON),
    "pabp_kernel": dict(model="pabp", f=0.1, route="kernel", platform="Reference", **_COMMON),
    "pabp_kernel_cpu": dict(model="pabp", f=0.1, route="kernel", platform="CPU", **_COMMON),
    "jtvm": dict(model="jtvm", f=0.02, n_x=6, n_y=6, dt=0.01, steps=400, output_every=50,
                 checkpoint_every=200, seed=7),
    "spvm": dict(model="spvm", f=0.02, D_r=0.2, n_x=6, n_y=6, dt=0.01, steps=400,
                 output_every=50,
                 checkpoint_every=200, seed=7),
    "lattice": dict(model="lattice", noise="stress", sigma=0.1, **_COMMON),
}

#: What each case's frames go through decides how exactly they can reproduce on another x86-64
#: CPU (the README of this folder says how this was checked):
#:
#: - ``exact``: our own Numba kernels alone (the numba disk route, the vertex engine). Numba
#:   compiles IEEE arithmetic without fast-math, so no operation is fused or reordered, and the
#:   parallel loops write per particle (no reduction whose order follows the thread count):
#:   compared bit for bit.
#: - ``openmm``: OpenMM's float64 CustomIntegrator and Reference kernels. Lepton JIT-compiles
#:   the integrator's expressions for the CPU at hand and glibc's libm picks its sin, cos, log
#:   and exp by CPU features, so a step may round differently by an ulp or so. The crystal's
#:   overdamped dynamics is contractive (|1 - dt lambda| < 1 for every Hessian eigenvalue lambda
#:   below the stability bound), so those differences add up at most linearly: 400 steps x 4
#:   ulp of coordinates below 16 (ulp 3.6e-15) = 5.7e-12, hence ``OPENMM_ATOL``.
#: - ``fft``: the harmonic lattice's exact mode update goes through numpy's FFT, whose SIMD
#:   kernels differ by CPU. A transform of n points rounds at ~eps log2(n) of the largest
#:   entry; the lattice's modes decay, so nothing grows: ``FFT_ULPS`` ulp of the largest
#:   coordinate.
#: - ``lbfgs``: the disordered start is relaxed by scipy's L-BFGS-B, whose iteration path
#:   follows BLAS rounding. It stops where the largest gradient component is <= gtol, i.e.
#:   within |g| / lambda_min <= sqrt(2N) gtol / lambda_min of the minimum in the Hessian's
#:   nonzero modes (the rigid translation is fixed: every gradient has zero sum). Two CPUs'
#:   starts then differ by up to twice that, and the short run after it (t = 4 at f = 0.05) is
#:   contractive too; :func:`lbfgs_tolerance` computes the bound from the frozen start.
#: - ``float32``: OpenMM's CPU kernels (float32, multithreaded sums): 1e-4 relative.
KIND = {"abp_numba": "exact", "pabp_numba": "exact", "abp_numba_heun": "exact",
        "pabp_numba_heun": "exact", "jtvm": "exact", "spvm": "exact",
        "abp_fused": "openmm", "pabp_fused": "openmm", "pabp_fused_heun": "openmm",
        "abp_kernel": "openmm", "pabp_kernel": "openmm",
        "lattice": "fft", "pabp_disordered": "lbfgs", "pabp_kernel_cpu": "float32"}
OPENMM_ATOL = 1e-11
FFT_ULPS = 64
FLOAT32_RTOL = 1e-4

#: analysis results: finufft's threaded sums and Qhull differ at ~1e-16 from run to run. Where
#: the frames themselves agree only to ``atol`` (lbfgs), each analysed quantity, a smooth
#: function of displacements of size u_rms ~ 0.05 or of wavevectors up to q_max = 5, moves by
#: at most ~ atol / 0.05 relative: the analysis tolerance is then ``20 atol`` relative.
ANALYSIS_RTOL, ANALYSIS_ATOL = 1e-9, 1e-12

#: analysis options held fixed so the data does not depend on pipeline defaults.
ANALYSIS = dict(q_max=5.0, steady_fraction=0.5, max_frames=50, correlation_frames=5)


def lbfgs_tolerance(reference: np.ndarray, scene: dict, gtol: float = 1e-8) -> float:
    """Absolute position tolerance of the L-BFGS-relaxed start ``reference`` ``(N, 2)``:
    2 sqrt(2N) gtol / lambda_min, lambda_min the smallest nonzero eigenvalue of the repulsion's
    Hessian there (central differences of the float64 forces, step 1e-6: good to ~1e-6
    relative, far below the factor 2 of margin)."""
    import openactive
    from openactive.particles.model import disk_model
    from openactive.particles.pair_forces import DiskForces

    model = disk_model(openactive.Scene(**scene), "fused")
    relaxer = DiskForces(model.D, model.k, model.pair_energy, 0.0, 0.0,
                                    model.Dprime, *model.box)
    zeros = np.zeros(len(reference))

    def gradient(flat: np.ndarray) -> np.ndarray:
        return -relaxer.evaluate(flat.reshape(-1, 2), zeros, active=False)[1][:, :2].ravel()

    x, h = reference.ravel(), 1e-6
    hessian = np.empty((x.size, x.size))
    for i in range(x.size):
        step = np.zeros(x.size)
        step[i] = h
        hessian[:, i] = (gradient(x + step) - gradient(x - step)) / (2 * h)
    eigenvalues = np.linalg.eigvalsh(0.5 * (hessian + hessian.T))
    lambda_min = eigenvalues[eigenvalues > 1e-6 * eigenvalues[-1]][0]
    return float(2 * 2 * np.sqrt(x.size) * gtol / lambda_min)


def analyze(directory: Path) -> dict:
    try:
        from openactive.pipeline import analyze_run  # after the redesign
    except ImportError:
        from openactive.analysis.pipeline import analyze_run
    return analyze_run(directory, progress=False, figures=False, **ANALYSIS)


def run_case(name: str, workdir: Path) -> dict[str, np.ndarray]:
    """Run case ``name`` in ``workdir`` and return every array to compare."""
    import openactive

    directory = workdir / name
    sim = openactive.Simulation(openactive.Scene(**CASES[name]), output=directory)
    sim.run()
    traj = openactive.Trajectory.open(directory)
    out: dict[str, np.ndarray] = {
        "frames/steps": traj.steps, "frames/times": traj.times,
        "frames/positions": traj.positions, "frames/reference": traj.reference,
        "frames/box": np.asarray(traj.box),
    }
    if traj.angles is not None:
        out["frames/angles"] = traj.angles
    if traj.vertices is not None:
        out["frames/vertices"] = traj.vertices
    summary = analyze(directory)
    for key, value in summary.items():
        if key in ("files", "directory"):
            continue
        arr = np.asarray(value)
        if arr.dtype.kind in "fiub":
            out[f"summary/{key}"] = arr
    for npz in sorted((directory / "analysis").glob("*.npz")):
        with np.load(npz) as data:
            for key in data.files:
                out[f"{npz.stem}/{key}"] = data[key]
    return out


def tolerances(case: str, frozen: dict[str, np.ndarray]) -> tuple[float, float, float, float]:
    """``(frames rtol, frames atol, analysis rtol, analysis atol)`` of ``case`` (see :data:`KIND`);
    ``frames rtol = atol = 0`` means bit for bit."""
    kind = KIND[case]
    if kind == "exact":
        return 0.0, 0.0, ANALYSIS_RTOL, ANALYSIS_ATOL
    if kind == "openmm":
        return 0.0, OPENMM_ATOL, ANALYSIS_RTOL, ANALYSIS_ATOL
    if kind == "fft":
        largest = float(np.abs(frozen["frames/positions"]).max())
        return 0.0, FFT_ULPS * float(np.spacing(largest)), ANALYSIS_RTOL, ANALYSIS_ATOL
    if kind == "lbfgs":
        atol = lbfgs_tolerance(frozen["frames/reference"], CASES[case])
        return 0.0, atol, max(ANALYSIS_RTOL, 20 * atol), max(ANALYSIS_ATOL, 20 * atol * 1e-3)
    if kind == "float32":
        return FLOAT32_RTOL, FLOAT32_RTOL * 1e-3, FLOAT32_RTOL, FLOAT32_RTOL * 1e-3
    raise ValueError(f"{case}: unknown kind {kind!r}")


def compare(case: str, got: dict[str, np.ndarray], frozen: dict[str, np.ndarray]) -> None:
    """Assert that ``got`` reproduces every array of ``frozen`` to :func:`tolerances`: frames
    (steps, times, positions, angles, vertices, reference sites, box) bit for bit where only
    our Numba kernels made them, else to the rounding bound of what they went through; analysis
    arrays to :data:`ANALYSIS_RTOL` or the bound the frames' tolerance carries into them."""
    frames_rtol, frames_atol, rtol, atol = tolerances(case, frozen)
    for key, want in frozen.items():
        assert key in got, f"{case}: output {key} is gone"
        have = got[key]
        assert have.shape == want.shape, key
        if key.startswith("frames/") and frames_rtol == frames_atol == 0.0:
            np.testing.assert_array_equal(have, want, err_msg=f"{case}: {key}")
        elif key.startswith("frames/"):
            np.testing.assert_allclose(have, want, rtol=frames_rtol, atol=frames_atol,
                                       err_msg=f"{case}: {key} ({KIND[case]})")
        else:
            np.testing.assert_allclose(have, want, rtol=rtol, atol=atol,
                                       err_msg=f"{case}: {key} ({KIND[case]})")


def main(names: list[str]) -> None:
    import openactive

    extend = "--extend" in names
    names = [n for n in names if n != "--extend"]
    with tempfile.TemporaryDirectory() as tmp:
        for name in names or list(CASES):
            arrays = run_case(name, Path(tmp))
            path = HERE / f"{name}.npz"
            if extend:
                with np.load(path) as data:
                    frozen = {k: data[k] for k in data.files}
                compare(name, arrays, {k: v for k, v in frozen.items() if k != "__meta__"})
                new = sorted(set(arrays) - set(frozen))
                np.savez_compressed(path, **frozen, **{k: arrays[k] for k in new})
                print(f"{name}: {len(new)} arrays added: {', '.join(new) or 'none'}")
                continue
            meta = {"case": name, "scene": CASES[name],
                    "openactive_version": openactive.__version__}
            np.savez_compressed(path, __meta__=json.dumps(meta), **arrays)
            print(f"{name}: {len(arrays)} arrays")


if __name__ == "__main__":
    main(sys.argv[1:])
