"""One thread setting reaches every pool: Numba, OpenMM's CPU platform, pyfftw, finufft."""

from __future__ import annotations

import doctest
import json
import os
import subprocess
import sys
import threading
import time

import numba
import numpy as np
import openmm
import pytest

import openactive
from openactive import threads
from openactive.analysis import _fft, structure_factor


@pytest.fixture(autouse=True)
def _restore():
    yield
    threads.configure(None)


@numba.njit(parallel=True)
def _thread_ids(n):
    out = np.empty(n, dtype=np.int64)
    for i in numba.prange(n):
        out[i] = numba.get_thread_id()
    return out


def test_configure_sets_numba_and_returns_the_number_in_force():
    assert threads.configure(1) == 1
    assert numba.get_num_threads() == 1 and threads.current() == 1
    # with one thread, every iteration of a parallel loop runs on thread 0
    assert set(_thread_ids(1000).tolist()) == {0}
    everything = min(threads.available(), numba.config.NUMBA_NUM_THREADS)
    assert threads.configure(None) == everything == numba.get_num_threads()
    # more than Numba's pool is capped there
    assert threads.configure(10_000) == numba.config.NUMBA_NUM_THREADS


@pytest.mark.parametrize("bad", [0, -2, 1.5, "2", True])
def test_bad_thread_counts_are_refused(bad):
    with pytest.raises(ValueError, match="threads"):
        threads.configure(bad)


def test_current_reapplies_numba_in_another_thread():
    threads.configure(1)
    seen = {}

    def worker():
        seen["before"] = numba.get_num_threads()  # Numba's setting is per thread
        seen["current"] = threads.current()
        seen["after"] = numba.get_num_threads()

    t = threading.Thread(target=worker)
    t.start()
    t.join()
    assert seen["current"] == 1 and seen["after"] == 1


def test_openmm_cpu_context_gets_the_setting():
    system = openmm.System()
    system.addParticle(1.0)
    cpu = openmm.Platform.getPlatformByName("CPU")
    for n in (1, threads.available()):
        threads.configure(n)
        context = openmm.Context(system, openmm.VerletIntegrator(0.001), cpu)
        assert cpu.getPropertyValue(context, "Threads") == str(n)
        del context


def test_fft_backends_receive_the_setting(monkeypatch):
    threads.configure(1)
    got = {}
    plan = _fft.finufft.Plan

    def spy_plan(*args, **kwargs):
        got["finufft"] = kwargs["nthreads"]
        return plan(*args, **kwargs)

    fft = _fft._pyfftw_fft.fft

    def spy_fft(*args, **kwargs):
        got["pyfftw"] = kwargs["threads"]
        return fft(*args, **kwargs)

    monkeypatch.setattr(_fft.finufft, "Plan", spy_plan)
    monkeypatch.setattr(_fft._pyfftw_fft, "fft", spy_fft)
    rng = np.random.default_rng(0)
    pos = rng.uniform(0, 10, size=(50, 2))
    structure_factor(pos, (10.0, 10.0), 2.0)
    a = rng.normal(size=(4, 16)) + 0j
    np.testing.assert_allclose(_fft.fft(a), np.fft.fft(a), atol=1e-12)
    assert got == {"finufft": 1, "pyfftw": 1}


def test_docstring_example():
    result = doctest.testmod(threads, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0
    assert threads.current() == min(threads.available(), numba.config.NUMBA_NUM_THREADS)


_POLICY = ("import json, os, openactive\n"
           "from openactive import threads\n"
           "print(json.dumps([threads.wait_policy, os.environ.get('OMP_WAIT_POLICY')]))")


def _policy_in_fresh_interpreter(**env: str) -> tuple[dict, str | None]:
    clean = {k: v for k, v in os.environ.items()
             if k not in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT", "OPENACTIVE_WAIT_POLICY")}
    out = subprocess.run([sys.executable, "-c", _POLICY], env={**clean, **env},
                         capture_output=True, text=True, check=True)
    policy, exported = json.loads(out.stdout.strip().splitlines()[-1])
    return policy, exported


@pytest.mark.skipif(not os.path.exists("/proc/loadavg"), reason="reads /proc/loadavg (Linux)")
def test_busy_cores_at_import_choose_the_passive_wait_policy():
    """Jobs started a moment ago count (the load average would lag by a minute): with as many
    busy processes as cores, importing openactive exports OMP_WAIT_POLICY=PASSIVE before any
    OpenMP runtime loads; a policy the user exported is kept."""
    n = threads.available()
    load = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(n)]
    try:
        time.sleep(0.3)
        assert threads.busy_elsewhere() >= n
        assert threads.free_cores() == 1
        policy, exported = _policy_in_fresh_interpreter()
        assert policy["chosen_by"] == "openactive" and int(policy["busy_elsewhere"]) >= 1
        assert policy["OMP_WAIT_POLICY"] == exported == "PASSIVE"
        policy, exported = _policy_in_fresh_interpreter(OMP_WAIT_POLICY="ACTIVE")
        assert policy == {"OMP_WAIT_POLICY": "ACTIVE", "chosen_by": "user"}
        assert exported == "ACTIVE"
        policy, exported = _policy_in_fresh_interpreter(OPENACTIVE_WAIT_POLICY="default")
        assert policy["OMP_WAIT_POLICY"] == "default" and exported is None
    finally:
        for p in load:
            p.kill()
            p.wait()


def test_the_run_records_its_wait_policy(tmp_path):
    scene = openactive.Scene(model="pabp", n_x=8, n_y=8, steps=20, output_every=10,
                             checkpoint_every=10, formats=["npz"])
    with openactive.Simulation(scene, output=tmp_path / "run") as sim:
        sim.run()
    meta = json.loads((tmp_path / "run" / "metadata.json").read_text())
    assert meta["omp_wait_policy"]["chosen_by"] in ("openactive", "user",
                                                     "runtime already loaded")
