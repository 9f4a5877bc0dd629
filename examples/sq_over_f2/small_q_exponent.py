"""Issue 8 §4: does pABP's S(q) go as q^2 at the smallest q (SPEC), or as q^4 like the linear
theory below q ~ 1/xi? Runs the pABP solid (the study's f = 0.1, tau = 25) on 64 x 64 disks for
2 seeds, long enough for the slowest mode to relax many times, and compares the measured S(q)
shell by shell with the fit-free linear response (``theory.DiskLinearResponse``, no fitted
constant) on the same modes.

    python examples/sq_over_f2/small_q_exponent.py [--duration 20000] [-o DIR]

Writes ``examples/sq_over_f2/small_q_exponent.json`` and ``small_q_exponent.png``. Errors:
blocks of the steady window (5 per seed, each several times the slowest relaxation time).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
import _scene_runner as sr  # noqa: E402

import openactive  # noqa: E402
from openactive import theory  # noqa: E402
from openactive.analysis import radial_average, structure_factor  # noqa: E402

SIDE, F_STUDY, PREFACTOR, TAU, DT = 64, 0.1, 0.5, 25.0, 0.1
SEEDS, BLOCKS, Q_MAX, DQ, SHELLS = (1, 2), 5, 0.75, 0.01, 10


def sweep_file(path: Path, duration: float) -> Path:
    path.write_text(f"""[scene]
model = "pabp"
n_x = {SIDE}
n_y = {SIDE}
f = {F_STUDY}
force_prefactor = {PREFACTOR}
tau = {TAU}
dt = {DT}
duration = {duration}
output_every = 500
checkpoint_every = 10000
threads = 1
formats = ["npz"]
[grid]
seed = {list(SEEDS)}
[analysis]
what = ["structure"]
figures = false
""")
    return path


def shells(q: np.ndarray, S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    size = np.linalg.norm(q, axis=-1)
    keep = (size > 0) & (size <= Q_MAX)
    return radial_average(q[keep], S[keep], DQ)


def fit(q: np.ndarray, S: np.ndarray, n: int) -> dict:
    from openactive.summary import small_q_slope

    return small_q_slope(q, S, n)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--duration", type=float, default=20000.0)
    p.add_argument("--burn-in", type=float, default=4000.0)
    p.add_argument("-o", "--output", default="runs/examples/small_q_exponent")
    args = p.parse_args()
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    openactive.Sweep(str(sweep_file(out / "sweep.toml", args.duration)), str(out / "runs")).run()
    walls = []

    blocks = []
    for run in sorted((out / "runs").glob("seed=*")):
        traj = openactive.Trajectory.open(run)
        walls.append(float(traj.metadata["wall_time_s"]))
        late = np.flatnonzero(traj.times >= args.burn_in)
        if late.size < BLOCKS:
            raise SystemExit(f"{run}: only {late.size} frames after the burn-in; run longer")
        for chunk in np.array_split(late, BLOCKS):
            q, S = structure_factor(traj.positions[chunk], traj.box, q_max=Q_MAX + DQ)
            qs, Ss = shells(q, S)
            blocks.append(Ss)
    blocks = np.array(blocks)
    S_mean = blocks.mean(axis=0)
    S_err = blocks.std(axis=0, ddof=1) / np.sqrt(len(blocks))

    lr = theory.DiskLinearResponse(SIDE, SIDE, F_STUDY, TAU, "pabp", prefactor=PREFACTOR)
    qt, St = shells(lr.q.reshape(-1, 2), lr.structure_factor.reshape(-1))
    n = min(len(qs), len(qt))
    assert np.allclose(qt[:n], qs[:n]), "the theory's shells must be the run's"
    measured, predicted = fit(qs[:n], S_mean[:n], SHELLS), fit(qt[:n], St[:n], SHELLS)
    xi = [float(x) for x in theory.correlation_lengths(TAU, 1.0, *lr.elastic_moduli())] \
        if hasattr(theory, "correlation_lengths") else None
    ratio = S_mean[:n] / St[:n]
    summary = {
        "model": "pabp", "N": SIDE * SIDE, "f": F_STUDY, "applied_f": F_STUDY * PREFACTOR,
        "tau": TAU, "dt": DT, "duration": args.duration, "burn_in": args.burn_in,
        "seeds": list(SEEDS), "blocks_per_seed": BLOCKS, "convention": "study (prefactor 0.5)",
        "wall_s": walls, "q_shells": qs[:n].tolist(), "S": S_mean[:n].tolist(),
        "S_err": S_err[:n].tolist(), "S_linear_response": St[:n].tolist(),
        "ratio_to_linear_response": ratio.tolist(),
        "slope_measured": measured, "slope_linear_response": predicted,
        "xi_par_perp": xi,
    }
    (HERE / "small_q_exponent.json").write_text(json.dumps(summary, indent=2) + "\n")

    plt = sr.pyplot()
    fig, ax = plt.subplots(figsize=(5.2, 4))
    ax.errorbar(qs[:n], S_mean[:n], S_err[:n], fmt="o", ms=3, label="pABP, measured")
    ax.loglog(qt[:n], St[:n], "k-", lw=1, label="linear response (no fit)")
    qq = qs[: SHELLS + 5]
    for power, style in ((2, ":"), (4, "--")):
        ax.loglog(qq, S_mean[0] * (qq / qs[0]) ** power, "k" + style, lw=0.8,
                  label=f"$q^{power}$")
    from matplotlib.ticker import NullFormatter

    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("q")
    ax.set_ylabel("S(q)")
    ax.set_title(f"N = {SIDE * SIDE}, f = {F_STUDY} (study), t = {args.duration:g}")
    ax.legend(frameon=False, fontsize="small")
    fig.tight_layout()
    fig.savefig(HERE / "small_q_exponent.png", dpi=110)
    print(json.dumps({k: summary[k] for k in ("slope_measured", "slope_linear_response",
                                              "wall_s", "xi_par_perp")}, indent=1))
    print("ratio measured / linear response per shell:", np.round(ratio, 3).tolist())


if __name__ == "__main__":
    main()
