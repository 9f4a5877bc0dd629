"""The former entry point of this scene: ``python examples/theory/u2_vs_N.py`` is
``python examples/theory/run.py --preset paper --publish`` (see run.py), which it runs."""

import runpy
import sys
from pathlib import Path

if __name__ == "__main__":
    sys.argv = [sys.argv[0], "--preset", "paper", "--publish", *sys.argv[1:]]
    runpy.run_path(str(Path(__file__).with_name("run.py")), run_name="__main__")
