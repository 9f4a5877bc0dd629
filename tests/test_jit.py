"""``openactive.jit.serial_and_threaded``: both compilations are cached, and the threaded one,
loaded from the cache in a fresh process, still runs on Numba's threads (two dispatchers of
one function would share cache files, and the threaded one would load the serial code).
(``numba.get_thread_id`` would say so directly, but crashes when loaded from a cache.)"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

MODULE = textwrap.dedent('''
    import numba
    import numpy as np

    from openactive.jit import serial_and_threaded


    def body(n):
        out = np.zeros(n)
        for i in numba.prange(n):
            s = 0.0
            for k in range(20000):
                s += np.sin(i + k * 1e-3)
            out[i] = s
        return out


    kernels = serial_and_threaded(body)
''')

RUN = textwrap.dedent('''
    import json
    import time
    import kernels_module as k

    share = {}
    for p in (False, True):
        k.kernels[p](2)  # compile or load
        t, c = time.thread_time(), time.process_time()
        k.kernels[p](2000)
        share[str(p)] = (time.thread_time() - t) / (time.process_time() - c)
    hits = {str(p): sum(k.kernels[p].stats.cache_hits.values()) for p in (False, True)}
    print(json.dumps({"share": share, "hits": hits}))
''')


def _run(tmp: Path) -> dict:
    env = {**os.environ, "NUMBA_NUM_THREADS": "2", "NUMBA_CACHE_DIR": str(tmp / "cache"),
           "PYTHONPATH": str(tmp) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    out = subprocess.run([sys.executable, "-c", RUN], env=env, capture_output=True, text=True,
                         timeout=300, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_the_threaded_twin_is_cached_and_runs_threaded_from_the_cache(tmp_path: Path) -> None:
    (tmp_path / "kernels_module.py").write_text(MODULE)
    first = _run(tmp_path)  # compiles and writes both caches
    second = _run(tmp_path)  # loads both
    assert first["hits"] == {"False": 0, "True": 0}
    assert second["hits"] == {"False": 1, "True": 1}
    # the main thread's share of the process's CPU time: all of it on one thread, about half
    # on two (static chunks; CPU time, so a loaded machine does not change it)
    for run in (first, second):
        assert run["share"]["False"] > 0.9, run
        assert run["share"]["True"] < 0.7, run
