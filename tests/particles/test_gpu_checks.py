"""The kernel-route checks of ``benchmarks/gpu_throughput.py`` (what ``benchmarks/gpu_check.sh``
runs on a GPU) on every GPU-kind OpenMM platform present: forces and one Euler step against the
direct pair sum in single, mixed and double precision, and pABP's <u^2> against the exact
discrete theory, in the script's quick mode. With PoCL installed (``.ci/run`` does) this runs
OpenMM's common GPU kernel source on the CPU, so the GPU route is tested where no GPU is."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import openmm
import pytest

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"
GPU_KINDS = ("CUDA", "OpenCL", "HIP")
PRESENT = [openmm.Platform.getPlatform(i).getName()
           for i in range(openmm.Platform.getNumPlatforms())]


@pytest.fixture(scope="module")
def gpu_throughput():
    sys.path.insert(0, str(BENCHMARKS))
    try:
        spec = importlib.util.spec_from_file_location("gpu_throughput",
                                                      BENCHMARKS / "gpu_throughput.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        yield module
    finally:
        sys.path.remove(str(BENCHMARKS))


@pytest.mark.parametrize("platform", GPU_KINDS)
def test_force_and_step_checks_pass_in_every_precision(gpu_throughput, platform):
    if platform not in PRESENT:
        pytest.skip(f"OpenMM platform {platform} is not available")
    rows = gpu_throughput.precision_checks(platform, gpu_throughput.PRECISIONS)
    assert {(r["precision"], r["model"]) for r in rows} == {
        (p, m) for p in gpu_throughput.PRECISIONS for m in ("abp", "pabp")}
    bad = [r for r in rows if not r["ok"]]
    assert not bad, bad


@pytest.mark.parametrize("platform", GPU_KINDS)
def test_pabp_u2_matches_the_discrete_theory(gpu_throughput, platform):
    if platform not in PRESENT:
        pytest.skip(f"OpenMM platform {platform} is not available")
    result = gpu_throughput.u2_check(platform, "mixed", quick=True)
    assert result["ok"], result
    assert result["sigma"] < 0.05
