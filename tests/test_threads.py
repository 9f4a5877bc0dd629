"""One thread setting reaches every pool: Numba, OpenMM's CPU platform, pyfftw, finufft."""

from __future__ import annotations

import doctest
import threading

import numba
import numpy as np
import openmm
import pytest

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
