"""Regenerate the frozen regression data (issue 11: "freeze behaviour first").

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

#: cases whose engine is not bit-reproducible run to run (OpenMM CPU kernels, float32,
#: multithreaded summation order): compared with this relative tolerance instead of exactly.
TOLERANT = {"pabp_kernel_cpu": 1e-4}

#: analysis results: finufft's threaded sums and Qhull differ at ~1e-16 from run to run.
ANALYSIS_RTOL, ANALYSIS_ATOL = 1e-9, 1e-12

#: analysis options held fixed so the data does not depend on pipeline defaults.
ANALYSIS = dict(q_max=5.0, steady_fraction=0.5, max_frames=50, correlation_frames=5)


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


def compare(case: str, got: dict[str, np.ndarray], frozen: dict[str, np.ndarray]) -> None:
    """Assert that ``got`` reproduces every array of ``frozen``: frames bit for bit (to
    :data:`TOLERANT` for the cases listed there), analysis arrays to :data:`ANALYSIS_RTOL`."""
    tolerant = TOLERANT.get(case)
    for key, want in frozen.items():
        assert key in got, f"{case}: output {key} is gone"
        have = got[key]
        assert have.shape == want.shape, key
        if key.startswith("frames/") and tolerant is None:
            np.testing.assert_array_equal(have, want, err_msg=key)
        else:
            rtol = tolerant if tolerant is not None else ANALYSIS_RTOL
            np.testing.assert_allclose(have, want, rtol=rtol, atol=ANALYSIS_ATOL * 1e3
                                       if tolerant else ANALYSIS_ATOL, err_msg=key)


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
