"""The former entry point of this scene: ``python examples/theory/u2_vs_N.py`` is
``python examples/theory/run.py --preset paper --publish`` (see run.py)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run import SCENE, sr  # noqa: E402

if __name__ == "__main__":
    sr.main(SCENE, ["--preset", "paper", "--publish", *sys.argv[1:]])
