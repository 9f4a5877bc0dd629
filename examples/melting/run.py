"""Melting located from both sides, as the study located its transitions: pABP, ABP and jtVM at
each f from the ordered start (the perfect lattice, the regular tiling) and from a disordered
one (disks: random positions, relaxed; jtVM: the last frame of a run at f = 0.08, a melted
tiling, made first), judged by whether the two starts meet (science §5 "order vs f",
"psi_6(t)").

    python examples/melting/run.py --preset small|paper [--paper PART ...] [-o DIR] [--publish]

Per model and f: Psi_6, Psi_q0 and the defect fraction (z_i != 6) over the steady window from
each start (mean and error over seeds), whether the starts meet
(:func:`openactive.study.transitions.both_starts`), and |psi_6|(t) of every run; per model the
melting interval the two starts support (the headline), the one-sided interval of the lattice
start alone (Psi_6 crossing 1/2, as before), and the crystal's slowest relaxation time against
the run (the finite-time linear response: how long a solid needs to settle).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from openactive import study
from openactive.study.transitions import both_starts, liquid_start

HERE = Path(__file__).resolve().parent

MODELS = ("pabp", "abp", "jtvm")
#: each model's (ordered, disordered) start: the part and ``initial`` of its runs
STARTS = {"pabp": (("pabp", "lattice"), ("pabp", "disordered")),
          "abp": (("abp", "lattice"), ("abp", "disordered")),
          "jtvm": (("jtvm", "tiling"), ("jtvm_liquid", "file"))}
SIDES = ("ordered", "disordered")
#: jtVM's liquid: the part's scene at this f and length (melted: Psi_6 = 0.13 at 0.08)
LIQUID = {"f": 0.08, "duration": 2000.0, "seed": 0}
THRESHOLD = 0.5
#: Where a defect fraction of 0 is drawn on the log axis.
DEFECT_FLOOR = 1e-4


def _point(runs: list) -> dict:
    """Psi_6, Psi_q0, defect fraction of one f and start, over its seeds."""
    order = [r.analysis("order") for r in runs]
    out = {"seeds": len(runs)}
    for key in ("Psi_6", "Psi_q0"):
        s = study.over_seeds([o[key].mean() for o in order], order[0][key])
        out[key], out[f"{key}_err"] = s["mean"], s["err"]
    out["defect_fraction"] = float(np.mean([r.summary["defect_fraction"] for r in runs]))
    return out


def analyze(parts: dict[str, study.Part], preset: str) -> dict:
    """Both starts at every f of each model; the interval they support."""
    out: dict = {"threshold": THRESHOLD, "models": {}}
    curves: dict = {}
    for model in MODELS:
        f = parts[STARTS[model][0][0]].values("f")
        points = []
        curves[model] = []
        for x in f:
            point = {"f": x}
            for start, (name, initial) in zip(SIDES, STARTS[model], strict=True):
                runs = [r for r in parts[name].select(f=x) if r.scene["initial"] == initial]
                point[start] = _point(runs)
                for r in runs:
                    ts = r.analysis("timeseries")
                    curves[model].append((x, start, ts["t"], ts["psi6"], ts["defect_fraction"]))
            points.append(point)
        sides = both_starts(f, [(p["ordered"]["Psi_6"], p["ordered"]["Psi_6_err"])
                                for p in points],
                            [(p["disordered"]["Psi_6"], p["disordered"]["Psi_6_err"])
                             for p in points], THRESHOLD)
        first = parts[STARTS[model][0][0]].select(f=f[0])[0]
        tau_slow = study.linear_response(first).slowest_relaxation_time()
        duration = float(first.metadata["time"])
        out["models"][model] = {
            "starts": {side: start[1] for side, start in zip(SIDES, STARTS[model],
                                                            strict=True)},
            "points": points,
            "state": sides["state"],
            "split": sides["split"],
            "melting_interval": sides["melting_interval"],
            "how": sides["how"],
            "melting_interval_one_sided": study.melting_interval(
                f, [p["ordered"]["Psi_6"] for p in points], THRESHOLD),
            "tau_slow": tau_slow,
            "duration_over_tau_slow": duration / tau_slow,
        }
    out["_arrays"] = {"curves": curves}
    return out


def draw(summary: dict, arrays: dict, out: Path) -> list[Path]:
    """Per model (columns): Psi_6, Psi_q0 and the defect fraction against f from the ordered
    (filled) and the disordered start (open), the supported interval shaded, the f where the
    starts split hatched; and |psi_6|(t) of every run, one colour per f."""
    plt = study.pyplot()
    fig, axes = plt.subplots(3, len(MODELS), figsize=(4.6 * len(MODELS), 8), sharex="col",
                             squeeze=False)
    for col, model in enumerate(MODELS):
        m = summary["models"][model]
        f = [p["f"] for p in m["points"]]
        for row, key in enumerate(("Psi_6", "Psi_q0", "defect_fraction")):
            ax = axes[row, col]
            for start, style in (("ordered", {"mfc": "C0"}), ("disordered", {"mfc": "none"})):
                y = [p[start][key] for p in m["points"]]
                if key == "defect_fraction":  # none on a log axis: drawn at the floor
                    y = [max(v, DEFECT_FLOOR) for v in y]
                err = [p[start].get(f"{key}_err") or 0 for p in m["points"]]
                ax.errorbar(f, y, err, marker="o" if start == "ordered" else "s", ms=5,
                            color="C0" if start == "ordered" else "C3", capsize=2,
                            label=f"from the {start} start ({m['starts'][start]})", **style)
            if m["melting_interval"]:
                ax.axvspan(*m["melting_interval"], color="0.88", zorder=0)
            for s in m["split"]:
                ax.axvline(s["f"], color="C3", ls=":", lw=1)
            if key == "defect_fraction":
                ax.set_yscale("log")
        N = summary["parts"][model]["N"][0]
        axes[0, col].set_title(f"{model} N = {N} (f: {'study' if model == 'pabp' else 'science §1'}"
                               f" convention)", fontsize=10)
        axes[-1, col].set_xlabel("f")
    axes[0, 0].set_ylabel(r"$\Psi_6$")
    axes[1, 0].set_ylabel(r"$\Psi_{q_0}$")
    axes[2, 0].set_ylabel(f"defect fraction (z != 6)\n(floor {DEFECT_FLOOR:g} = none)")
    axes[0, 0].legend(frameon=False, fontsize=8)
    fig.suptitle(f"melting from both sides ({study.preset_label(summary)}): shaded the "
                 "interval both starts support, dotted where they split", fontsize=10)
    paths = study.save_figure(fig, out, "melting.png")

    fig, axes = plt.subplots(1, len(MODELS), figsize=(4.6 * len(MODELS), 3.6), squeeze=False)
    for col, model in enumerate(MODELS):
        ax = axes[0, col]
        fs = sorted({c[0] for c in arrays["curves"][model]})
        for f, start, t, psi6, _ in arrays["curves"][model]:
            ax.plot(t, psi6, color=f"C{fs.index(f)}", lw=1,
                    ls="-" if start == "ordered" else "--")
        for k, f in enumerate(fs):
            ax.plot([], [], color=f"C{k}", label=f"f = {f:g}")
        ax.plot([], [], color="k", ls="--", label="from the disordered start")
        ax.set_xlabel("t [time]")
        ax.set_title(f"{model} N = {summary['parts'][model]['N'][0]}", fontsize=10)
        ax.legend(frameon=False, fontsize=7)
    axes[0, 0].set_ylabel(r"$|\langle\psi_6\rangle|(t)$")
    return paths + study.save_figure(fig, out, "melting_psi6_t.png")


def prepare(part: str, preset: str, root: Path, run: bool) -> dict:
    """jtVM's disordered side starts from the last frame of a liquid run (``LIQUID``, the
    part's own scene otherwise), made first under ``root``."""
    if part != "jtvm_liquid":
        return {}
    tables = study.sweep_tables(study.sweep_file(HERE, part, "small" if preset == "smoke"
                                                 else preset),
                                study.smoke_override(HERE, part) if preset == "smoke" else None)
    scene = {k: v for k, v in tables["scene"].items() if k not in ("initial", "duration")}
    liquid = liquid_start({**scene, **LIQUID}, root / "jtvm_liquid_start", run)
    return {"scene": {"initial": "file", "initial_file": str(liquid)}}


SCENE = study.SceneDef(name="melting", parts={p: HERE for p in (*MODELS, "jtvm_liquid")},
                       analyze=analyze, draw=draw, prepare=prepare)

if __name__ == "__main__":
    study.main(SCENE)
