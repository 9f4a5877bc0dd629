"""Property tests beyond the scene keys (``tests/test_scene.py``): arbitrary sweep files and
command lines are refused with a clean, named error (or accepted), never a raw exception."""

from __future__ import annotations

import contextlib
import io
import math

from hypothesis import given, settings
from hypothesis import strategies as st

from openactive import SceneError, Sweep, registry
from openactive.cli import main
from openactive.sweep.spec import SweepError

KEYS = sorted(registry.all_keys()) + ["nonsense", "F", "n x", ""]
VALUES = st.one_of(
    st.integers(-5, 10**13), st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=6), st.booleans(), st.none(),
    st.lists(st.one_of(st.integers(-3, 50), st.floats(-1, 1), st.text(max_size=3)),
             max_size=4),
    st.dictionaries(st.sampled_from(["start", "stop", "step", "x"]),
                    st.one_of(st.integers(-3, 5), st.floats(-1, 1)), max_size=3))
TABLES = st.dictionaries(st.sampled_from(KEYS), VALUES, max_size=4)


@settings(max_examples=150, deadline=None)
@given(scene=TABLES, grid=TABLES, extra=st.dictionaries(
    st.sampled_from(["zip", "analysis", "runs", "Grid"]), TABLES, max_size=2))
def test_any_sweep_file_is_accepted_or_refused_by_name(tmp_path_factory, scene, grid,
                                                       extra) -> None:
    out = tmp_path_factory.mktemp("sweep")
    spec = {"scene": {"model": "abp", "n_x": 4, "n_y": 4, "steps": 10, **scene}, "grid": grid,
            **extra}
    try:
        sweep = Sweep(spec, out / "s", progress=False)
    except (SweepError, SceneError, ValueError) as exc:
        message = str(exc)
        assert message and "Traceback" not in message
        assert len(message) < 2000  # one line, not a dump
        return
    sweep.dry_run()  # an accepted sweep can at least be priced
    assert not (out / "s").exists()  # constructing and pricing write nothing


WORDS = st.sampled_from(["run", "resume", "analyze", "sweep", "-o", "--output", "-q",
                         "--what", "structure", "movie", "--q-max", "--steady-fraction",
                         "--workers", "--scheduler", "--dry-run", "--no-snapshot", "0", "-1",
                         "1e400", "nan", "tcp://", "", "x.toml", "--version", "-h"])


@settings(max_examples=120, deadline=None)
@given(argv=st.lists(WORDS, min_size=1, max_size=6))
def test_any_command_line_exits_cleanly(tmp_path_factory, argv) -> None:
    where = tmp_path_factory.mktemp("cli")
    argv = [str(where / a) if a.endswith(".toml") else a for a in argv]
    if argv[0] == "run" and not any(a.endswith(".toml") for a in argv):
        return  # the default scene would run: tested elsewhere (tests/test_main_job.py)
    err_stream, out_stream = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stderr(err_stream), contextlib.redirect_stdout(out_stream):
            code = main(argv)
    except SystemExit as exc:  # argparse: a usage error (2), or -h / --version (0)
        assert exc.code in ((0, 2) if {"-h", "--version"} & set(argv) else (2,)), argv
        assert "Traceback" not in err_stream.getvalue()
        return
    err = err_stream.getvalue()
    assert code in (0, 1, 2, 130) and "Traceback" not in err, (argv, err)
    if code == 2:
        assert err.startswith("openactive: error:") and not math.isnan(len(err))
