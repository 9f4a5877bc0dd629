"""``examples/results/paper_queue.sh``: its queue is every paper part of the scenes that own
runs, each swept into the directory the scene scripts read (``study.default_output``), and a bad
PART stops it before any run starts. The sweep command is replaced by a recorder."""

from __future__ import annotations

import importlib
import os
import subprocess
import sys
from pathlib import Path

from openactive import study

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
QUEUE = EXAMPLES / "results" / "paper_queue.sh"
sys.path.insert(0, str(EXAMPLES))


def queue(tmp_path: Path, *parts: str) -> tuple[subprocess.CompletedProcess, list[list[str]]]:
    record = tmp_path / "calls.txt"
    fake = tmp_path / "fake_openactive"
    fake.write_text(f'#!/bin/bash\necho "$@" >> {record}\n')
    fake.chmod(0o755)
    env = {**os.environ, "OPENACTIVE": str(fake), "OUT": str(tmp_path / "out")}
    done = subprocess.run(["bash", str(QUEUE), *parts], env=env, capture_output=True, text=True,
                          timeout=60)
    calls = [line.split() for line in record.read_text().splitlines()] if record.exists() else []
    return done, calls


def owners() -> dict[str, object]:
    scenes = {}
    for run in sorted(EXAMPLES.glob("*/run.py")):
        scene = importlib.import_module(f"{run.parent.name}.run").SCENE
        if scene.parts and scene.shares is None:
            scenes[scene.name] = scene
    return scenes


def test_the_queue_sweeps_every_paper_part_where_the_scenes_look(tmp_path):
    done, calls = queue(tmp_path)
    assert done.returncode == 0, done.stderr
    scenes = owners()
    # a part whose start the scene script makes first (its prepare hook) is run by the script
    want = {f"{name}/{part}" for name, s in scenes.items() for part in s.parts
            if not (s.prepare and s.prepare(part, "paper", tmp_path / "none", False))}
    assert "melting/jtvm_liquid" not in want and "melting/jtvm" in want
    got = []
    for argv in calls:
        assert argv[0] == "sweep" and argv[2] == "-o", argv
        sweep, out = Path(argv[1]), Path(argv[3])
        scene, part = sweep.parent.name, sweep.name.removesuffix("_paper.toml")
        assert (EXAMPLES.parent / sweep).is_file()
        # the run directory the scene script reads for this part at the paper preset
        default = study.default_output(scenes[scene], "paper") / part
        assert out == tmp_path / "out" / default.relative_to("runs/examples"), (out, default)
        got.append(f"{scene}/{part}")
    assert sorted(got) == sorted(want) and len(got) == len(set(got))
    log = (tmp_path / "out" / "logs" / "queue.log").read_text().splitlines()
    assert len(log) == 2 * len(got) and all(" rc=0" in x for x in log if " end " in x)


def test_a_bad_part_stops_the_queue_before_any_run(tmp_path):
    done, calls = queue(tmp_path, "u2_vs_N/jtvm", "u2_vs_N/nosuch")
    assert done.returncode == 2
    assert "PART u2_vs_N/nosuch: no sweep file examples/u2_vs_N/nosuch_paper.toml" in done.stderr
    assert calls == []
    done, calls = queue(tmp_path, "u2_vs_N/jtvm")
    assert done.returncode == 0 and len(calls) == 1
