"""Speed against accuracy: the relative error of <u^2> and of <|u_q|^2> (smallest
and a middle q) against an exact reference, versus wall seconds per (N x unit simulated time),
for every model, integrator, route/platform and time step that runs on the CPU.

References with no statistical error of their own: the fit-free linear response
(``theory.disk_u2`` / ``theory.vertex_u2``) in the linear regime (disks f = 0.01 and 0.005,
tissues f = 2e-5) and the exact spectrum of the harmonic lattice (``theory.lattice_spectrum``).

Discretisation error and statistical error are kept apart:

* the error a long run converges to at a given dt is *predicted* exactly at O(f^2) by
  :func:`openactive.stability.discrete_u2` (the stationary state of the discretised linear
  dynamics, with the active force sampled at the step times); these are the lines of the chart;
* the *measured* points come from R independent replicas per setting (seeds 1..R, each from the
  lattice with stationary angles/tensions, burn-in 5 / Gamma_min of the slowest mode, then
  sampled every time unit); their error bar is the standard error over the replicas, and they
  test the prediction (chi^2 printed per model).
* the kernel route's z-shift eps is swept on the forces themselves (a deterministic error
  against the float64 fused kernel, CPU platform = mixed precision, Reference = double),
  converted to the <u^2> error it causes (2 x the rms relative error of lambda, a bound at
  linear order), and one kernel-route run is measured.

Cost: seconds per (N x unit time) = seconds per step / (N dt), timed in the same process
(threads = 1, warm contexts/JIT, median of 5 interleaved rounds, in process CPU seconds, which
equal the wall seconds on an idle core). The machine is shared (2 cores, other jobs).

    nice -n 10 python benchmarks/accuracy.py [--quick]

Writes the ``accuracy`` section of RESULTS.md and ``docs/speed_accuracy.png``.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import machine, write_section  # noqa: E402

import openactive  # noqa: E402
from openactive import stability, theory  # noqa: E402
from openactive.analysis.spectrum import lattice_modes  # noqa: E402
from openactive.theory import DISK_MODELS, VERTEX_MODELS  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
FIGURE = ROOT / "docs" / "speed_accuracy.png"
RAW = Path(__file__).with_name("accuracy.json")

#: model -> (n, f, tau, measured (scheme, dt) points, replicas, time per replica)
SETTINGS = {
    "pabp": dict(n=16, f=0.01, tau=25.0, R=8, T=3000.0,
                 points=[("euler", 0.03), ("euler", 0.1), ("euler", 0.3), ("heun", 0.1),
                         ("heun", 0.3)]),
    "abp": dict(n=8, f=0.005, tau=25.0, R=8, T=3000.0,
                points=[("euler", 0.1), ("euler", 0.3), ("heun", 0.3)]),
    "jtvm": dict(n=6, f=2e-5, tau=5.0, R=6, T=6000.0,
                 points=[("euler", 0.02), ("euler", 0.05), ("euler", 0.15), ("heun", 0.15)]),
    "spvm": dict(n=6, f=2e-5, tau=5.0, R=6, T=6000.0,
                 points=[("euler", 0.02), ("euler", 0.05), ("euler", 0.15), ("heun", 0.15)]),
}
EPS_SWEEP = (1e-5, 1e-4, 1e-3, 1e-2, 3e-2, 1e-1)


def response(model: str, n: int, f: float, tau: float):
    """The exact (dt -> 0) linear-response object of a setting."""
    if model in DISK_MODELS:
        return theory.DiskLinearResponse(n, n, f, tau, model)
    return theory.VertexLinearResponse(n, n, f, tau, model)


def q_shells(resp) -> dict[str, np.ndarray]:
    """Boolean (n_y, n_x) masks of the smallest-|q| shell and of the shell nearest |q| = pi/a."""
    qn = np.hypot(*np.moveaxis(resp.q, -1, 0))
    qn[0, 0] = np.inf
    small = np.isclose(qn, qn.min(), rtol=1e-9)
    target = math.pi / resp.a
    middle = np.isclose(qn, qn.flat[np.argmin(np.abs(qn - target))], rtol=1e-9)
    return {"q_min": small, "q_mid": middle}


def scene(model: str, n: int, f: float, tau: float, dt: float, scheme: str, seed: int,
          every: int, **extra) -> openactive.Scene:
    if model in DISK_MODELS:
        extra.setdefault("route", "fused")  # the measured points are the fused route's
    return openactive.Scene(model=model, n_x=n, n_y=n, f=f, tau=tau, dt=dt, integrator=scheme,
                            seed=seed, threads=1, output_every=every,
                            checkpoint_every=every * 1000, **extra)


def run_replica(sc: openactive.Scene, burn: float, T: float) -> dict:
    """One independent run: burn-in, then <u^2> and |u_q|^2/N sampled every time unit."""
    sim = openactive.Simulation(sc)
    ref = sim.state().positions
    every = sc.output_every
    n = sc.n
    sim.run(int(round(burn / sc.dt / every)) * every)
    samples = int(round(T / (every * sc.dt)))
    u2 = np.empty(samples)
    power = np.zeros((sc.n_y, sc.n_x))
    frames = []
    t0 = time.perf_counter()
    for s in range(samples):
        sim.run(every)
        u = sim.state().positions - ref
        u -= u.mean(axis=0)
        u2[s] = np.mean(np.sum(u * u, axis=1))
        frames.append(u)
        if len(frames) == 500 or s == samples - 1:
            uq = lattice_modes(np.asarray(frames), sc.n_x, sc.n_y)  # (F, m, n, 2)
            power += np.sum(np.abs(uq) ** 2, axis=(0, -1)).T / n
            frames = []
    wall = time.perf_counter() - t0
    return {"u2": float(u2.mean()), "power": power / samples, "wall": wall,
            "cost": wall / (n * samples * every * sc.dt)}


def burn_in(resp, scale: float = 5.0, cap: float = 5000.0) -> float:
    """``scale / Gamma_min``: the slowest mode's relaxation time from the lattice start."""
    q = resp.wavevectors.reshape(-1, 2)[1:]
    gamma = np.linalg.eigvalsh(resp.dynamical_matrix(q)).min() / resp.zeta
    return float(min(cap, max(20.0, scale / gamma)))


def measure_model(model: str, cfg: dict, quick: bool) -> dict:
    n, f, tau = cfg["n"], cfg["f"], cfg["tau"]
    R, T = (2, cfg["T"] / 10) if quick else (cfg["R"], cfg["T"])
    resp = response(model, n, f, tau)
    exact_u2, exact_q = resp.u2, resp.u_q2
    shells = q_shells(resp)
    burn = burn_in(resp) if not quick else burn_in(resp) / 10
    out = {"model": model, "n": n * n, "f": f, "tau": tau, "exact_u2": exact_u2, "burn": burn,
           "dt_max": stability.max_stable_dt(model, n_x=n, n_y=n), "points": []}
    for scheme, dt in cfg["points"]:
        every = max(1, int(round(1.0 / dt)))
        reps = [run_replica(scene(model, n, f, tau, dt, scheme, seed, every), burn, T)
                for seed in range(1, R + 1)]
        rel = np.array([r["u2"] / exact_u2 - 1 for r in reps])
        point = {"scheme": scheme, "dt": dt, "platform": "CPU",
                 "route": "fused" if model in DISK_MODELS else "numba",
                 "err": float(rel.mean()), "sigma": float(rel.std(ddof=1) / math.sqrt(R)),
                 "pred": stability.discrete_u2(resp, dt, scheme) / exact_u2 - 1,
                 "cost": float(np.median([r["cost"] for r in reps])),
                 "replicas": rel.tolist()}
        pred_q = stability.discrete_u_q2(resp, dt, scheme)
        for name, mask in shells.items():
            relq = np.array([r["power"][mask].mean() / exact_q[mask].mean() - 1 for r in reps])
            point[f"err_{name}"] = float(relq.mean())
            point[f"sigma_{name}"] = float(relq.std(ddof=1) / math.sqrt(R))
            point[f"pred_{name}"] = float(pred_q[mask].mean() / exact_q[mask].mean() - 1)
        out["points"].append(point)
        print(f"{model:5s} {scheme:5s} dt={dt:<6g} err {100 * point['err']:+.3f}% +- "
              f"{100 * point['sigma']:.3f}%  (predicted {100 * point['pred']:+.3f}%)  "
              f"q_min {100 * point['err_q_min']:+.2f}+-{100 * point['sigma_q_min']:.2f}%  "
              f"q_mid {100 * point['err_q_mid']:+.2f}+-{100 * point['sigma_q_mid']:.2f}%  "
              f"cost {point['cost']:.3e} s/(N t)", flush=True)
    return out


def prediction_curves(model: str, cfg: dict) -> dict:
    """Predicted errors on a dt grid from 1e-3 to 0.97 dt_max, both schemes."""
    n = cfg["n"]
    resp = response(model, n, cfg["f"], cfg["tau"])
    shells = q_shells(resp)
    dt_max = stability.max_stable_dt(model, n_x=n, n_y=n)
    grid = np.geomspace(1e-3, 0.97 * dt_max, 24)
    curves = {}
    for scheme in stability.SCHEMES:
        rows = []
        for dt in grid:
            uq = stability.discrete_u_q2(resp, dt, scheme)
            rows.append([dt, float(uq.mean() / resp.u2 - 1)]
                        + [float(uq[m].mean() / resp.u_q2[m].mean() - 1)
                           for m in shells.values()])
        curves[scheme] = rows
    return curves


def route_costs(quick: bool, repeats: int = 5) -> list[dict]:
    """Seconds per step of every disk route/platform/precision available on the CPU and of the
    vertex engine, each at its chart N. All simulations are built and warmed first, then
    timed in ``repeats`` interleaved rounds (one timing of each per round), so that load
    drifts on a shared machine hit them alike; the median per setting is kept. Timed in
    process CPU seconds: every setting runs on one thread, so that is the wall time it takes
    on an idle core, and it is far less disturbed by other jobs than the wall clock."""
    steps = 200 if quick else 1000
    settings = []
    for model in ("pabp", "abp"):
        cfg = SETTINGS[model]
        for route, platform in (("numba", "CPU"), ("fused", "CPU"), ("kernel", "CPU"),
                                ("fused", "Reference"), ("kernel", "Reference")):
            for scheme in stability.SCHEMES:
                sc = scene(model, cfg["n"], cfg["f"], cfg["tau"], 0.1, scheme, 1, 10,
                           route=route, platform=platform)
                if platform == "Reference":
                    sc = sc.replace(threads=None)
                n_steps = steps if platform == "CPU" else steps // 5
                settings.append(({"model": model, "route": route, "platform": platform,
                                  "precision": "double" if platform == "Reference"
                                  or route in ("fused", "numba") else "mixed", "scheme": scheme,
                                  "N": sc.n}, sc, n_steps))
    for model in ("jtvm", "spvm"):
        cfg = SETTINGS[model]
        for scheme in stability.SCHEMES:
            sc = scene(model, cfg["n"], cfg["f"], cfg["tau"], 0.05, scheme, 1, 20)
            settings.append(({"model": model, "route": "numba", "platform": "CPU",
                              "precision": "double", "scheme": scheme, "N": sc.n}, sc,
                             steps * 10))
    sims = []
    for row, sc, n_steps in settings:
        sim = openactive.Simulation(sc.replace(output_every=n_steps, checkpoint_every=n_steps))
        sim.run(n_steps)  # warm up: JIT, contexts
        sims.append((row, sim, n_steps, []))
    for _ in range(repeats):
        for _row, sim, n_steps, times in sims:
            t0 = time.process_time()
            sim.run(n_steps)
            times.append((time.process_time() - t0) / n_steps)
    rows = []
    for row, _sim, _n, times in sims:
        rows.append({**row, "s_per_step": statistics.median(times)})
        print(f"cost {row['model']} {row['route']} {row['platform']} {row['scheme']}: "
              f"{rows[-1]['s_per_step'] * 1e6:.1f} us/step", flush=True)
    return rows


def eps_sweep(eps_values: tuple[float, ...] = EPS_SWEEP) -> list[dict]:
    """Kernel-route pABP active force vs the fused float64 kernel, as a function of eps, on a
    thermalised-like configuration (lattice + 0.05 random displacements)."""
    from integrators.pair_active_brownian import PairActiveBrownianIntegrator  # noqa: F401

    rows = []
    n = SETTINGS["pabp"]["n"]
    rng = np.random.default_rng(3)
    base = scene("pabp", n, 1.0, 25.0, 0.01, "euler", 1, 10)
    ref_sim = openactive.Simulation(base)
    pos = ref_sim.state().positions + 0.05 * rng.standard_normal((base.n, 2))
    ang = rng.uniform(0, 2 * np.pi, base.n)
    ref_sim.set_positions(pos)
    ref_sim.set_angles(ang)
    exact = ref_sim.active_forces()
    scale = np.sqrt(np.mean(np.sum(exact**2, axis=1)))
    for platform in ("CPU", "Reference"):
        for eps in eps_values:
            sim = openactive.Simulation(base.replace(route="kernel", platform=platform,
                                                     threads=1 if platform == "CPU" else None))
            sim.engine.integrator.setGlobalVariableByName("eps_shift", eps)
            sim.engine.integrator.eps = eps
            sim.engine.context.setParameter("eps_z", eps)
            sim.set_positions(pos)
            sim.set_angles(ang)
            lam = sim.active_forces()
            err = float(np.sqrt(np.mean(np.sum((lam - exact) ** 2, axis=1))) / scale)
            rows.append({"platform": platform, "eps": eps, "rel_force_error": err,
                         "u2_error_bound": 2 * err})
            print(f"eps {platform} {eps:g}: rms relative force error {err:.2e}", flush=True)
    return rows


def kernel_point(quick: bool) -> dict:
    """One measured kernel-route (CPU, mixed) pABP point, eps = 1e-3, Euler dt = 0.1."""
    cfg = SETTINGS["pabp"]
    n, f, tau = cfg["n"], cfg["f"], cfg["tau"]
    R, T = (2, 500.0) if quick else (4, 2000.0)
    resp = response("pabp", n, f, tau)
    burn = burn_in(resp) / (10 if quick else 1)
    reps = [run_replica(scene("pabp", n, f, tau, 0.1, "euler", seed, 10, route="kernel"), burn, T)
            for seed in range(1, R + 1)]
    rel = np.array([r["u2"] / resp.u2 - 1 for r in reps])
    point = {"scheme": "euler", "dt": 0.1, "route": "kernel", "platform": "CPU", "eps": 1e-3,
             "err": float(rel.mean()), "sigma": float(rel.std(ddof=1) / math.sqrt(R)),
             "pred": stability.discrete_u2(resp, 0.1, "euler") / resp.u2 - 1,
             "cost": float(np.median([r["cost"] for r in reps]))}
    print(f"pabp kernel euler dt=0.1: err {100 * point['err']:+.3f}% +- "
          f"{100 * point['sigma']:.3f}%", flush=True)
    return point


def lattice_point(quick: bool) -> dict:
    """The exact harmonic-lattice engine (force noise): pure statistical error."""
    n, tau, R = 16, 25.0, (2 if quick else 8)
    T = 500.0 if quick else 5000.0
    q = theory.lattice_wavevectors(n, n, 1.0)
    spec = np.zeros((n, n))
    spec.flat[1:] = theory.lattice_spectrum(q.reshape(-1, 2)[1:], 1.0, "force", f=0.01,
                                            tau=tau)
    exact = spec.mean()
    reps = [run_replica(scene("lattice", n, 0.01, tau, 1.0, "euler", seed, 1, noise="force"),
                        250.0, T) for seed in range(1, R + 1)]
    rel = np.array([r["u2"] / exact - 1 for r in reps])
    return {"model": "lattice", "N": n * n, "err": float(rel.mean()),
            "sigma": float(rel.std(ddof=1) / math.sqrt(R)),
            "cost": float(np.median([r["cost"] for r in reps]))}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="tiny runs (a smoke test, minutes)")
    p.add_argument("--models", nargs="*", default=list(SETTINGS))
    p.add_argument("--report", action="store_true",
                   help="only rewrite the table and chart from benchmarks/accuracy.json")
    p.add_argument("--costs", action="store_true",
                   help="only re-time the routes (median of 5) and merge into accuracy.json")
    args = p.parse_args()
    if args.report:
        report(json.loads(RAW.read_text()))
        return
    if args.costs:
        data = json.loads(RAW.read_text())
        data["costs"] = route_costs(args.quick, repeats=5)
        RAW.write_text(json.dumps(data, indent=1, default=float))
        report(data)
        return
    t_start = time.perf_counter()
    data = {"machine": machine(), "quick": args.quick, "models": {}, "curves": {}}
    data["costs"] = route_costs(args.quick)
    data["eps"] = eps_sweep()
    for model in args.models:
        data["curves"][model] = prediction_curves(model, SETTINGS[model])
        data["models"][model] = measure_model(model, SETTINGS[model], args.quick)
    data["kernel"] = kernel_point(args.quick)
    data["lattice"] = lattice_point(args.quick)
    data["wall_s"] = time.perf_counter() - t_start
    RAW.write_text(json.dumps(data, indent=1, default=float))
    report(data)


def cost_of(data: dict, model: str, scheme: str, route: str = "fused",
            platform: str = "CPU") -> float:
    """Seconds per step of a route (from :func:`route_costs`)."""
    for r in data["costs"]:
        if (r["model"], r["scheme"], r["route"], r["platform"]) == (model, scheme, route,
                                                                    platform):
            return r["s_per_step"] / r["N"]
    for r in data["costs"]:  # the vertex engine has one route, labelled numba
        if r["model"] == model and r["scheme"] == scheme and route == "fused" and \
                r["route"] == "numba" and model in VERTEX_MODELS:
            return r["s_per_step"] / r["N"]
    raise KeyError((model, scheme, route, platform))


def recommended(data: dict, model: str, margin: float = 0.5) -> tuple[str, float, float, float]:
    """The cheapest (scheme, dt) whose predicted |error| of <u^2> and of both u_q shells is
    < 1 %, among dt <= ``margin`` x dt_max (a stability margin for larger f and disorder,
    see docs/stability.md). Cost is counted in force evaluations per unit time (Euler 1/dt,
    Heun 2/dt): on a shared machine the measured Heun/Euler ratio is too noisy to choose by.
    Returns (scheme, dt, force evaluations per unit time, predicted error)."""
    best = None
    dt_max = data["models"][model]["dt_max"] if model in data["models"] else \
        stability.max_stable_dt(model)
    for scheme, rows in data["curves"][model].items():
        evaluations = 1.0 if scheme == "euler" else 2.0
        for dt, e, eq1, eq2 in rows:
            if dt <= margin * dt_max and max(abs(e), abs(eq1), abs(eq2)) < 0.01:
                cost = evaluations / dt
                if best is None or cost < best[2]:
                    best = (scheme, float(dt), cost, e)
    return best


def report(data: dict) -> None:
    lines = [
        "## Speed against accuracy (`benchmarks/accuracy.py`)",
        "",
        f"{data['machine']}; shared machine (other jobs on the 2 cores), threads = 1, "
        f"`nice -n 10`; whole script {data['wall_s'] / 60:.1f} min"
        + (" (--quick: smoke-test sizes, not results)" if data["quick"] else "") + ".",
        "Error = measured / exact - 1 with the standard error over R independent replicas; "
        "'predicted' = the discretisation error the scheme converges to at O(f^2) "
        "(`stability.discrete_u2`); cost = seconds on one idle core per (N x unit simulated "
        "time) of the stepping alone (timed separately, below; the measured runs also pay for "
        "sampling). "
        "q_min = the smallest-|q| shell, q_mid = the shell nearest |q| = pi/a. The disks' "
        "points were measured on the fused route; the numba route (the CPU default) runs the "
        "same schemes in the same float64 arithmetic, so its errors are these, at the cost "
        "in the route table below.",
        "",
        "| model | N | f | scheme | route | dt | cost [s/(N t)] | <u^2> error | predicted | "
        "q_min error | predicted | q_mid error | predicted |",
        "|---|---:|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for model, m in data["models"].items():
        for pt in m["points"]:
            route = pt.get("route", "fused")
            cost = cost_of(data, model, pt["scheme"], route) / pt["dt"]
            lines.append(
                f"| {model} | {m['n']} | {m['f']:g} | {pt['scheme']} | {route} | {pt['dt']:g} | "
                f"{cost:.2e} | {100 * pt['err']:+.2f} +- {100 * pt['sigma']:.2f} % | "
                f"{100 * pt['pred']:+.3f} % | {100 * pt['err_q_min']:+.1f} +- "
                f"{100 * pt['sigma_q_min']:.1f} % | {100 * pt['pred_q_min']:+.3f} % | "
                f"{100 * pt['err_q_mid']:+.1f} +- {100 * pt['sigma_q_mid']:.1f} % | "
                f"{100 * pt['pred_q_mid']:+.3f} % |")
    k = data["kernel"]
    lines.append(f"| pabp | {SETTINGS['pabp']['n'] ** 2} | {SETTINGS['pabp']['f']:g} | euler | "
                 f"kernel (CPU mixed, eps 1e-3) | 0.1 | "
                 f"{cost_of(data, 'pabp', 'euler', 'kernel') / 0.1:.2e} | "
                 f"{100 * k['err']:+.2f} +- {100 * k['sigma']:.2f} % | {100 * k['pred']:+.3f} % "
                 "| | | | |")
    la = data["lattice"]
    lines.append(f"| lattice (exact engine) | {la['N']} | 0.01 | exact | Fourier | 1 | "
                 f"{la['cost']:.2e} | {100 * la['err']:+.2f} +- {100 * la['sigma']:.2f} % | "
                 "0 | | | | |")
    # consistency of measurement and prediction
    lines += ["", "Measured vs predicted <u^2> error, chi^2 over the points of each model "
              "(dof = number of points): "
              + "; ".join(f"{m}: {_chi2(d['points']):.1f}/{len(d['points'])}"
                          for m, d in data["models"].items()) + "."]
    lines += ["", "Cost of each route/platform/precision on the CPU (same process, threads = 1 "
              "on the CPU platform; process CPU seconds = wall seconds on an idle core; "
              "median of 5 interleaved rounds on a shared machine):", "",
              "| model | N | route | platform | precision | scheme | us/step | "
              "s/(N t) at dt = 0.1 |", "|---|---:|---|---|---|---|---:|---:|"]
    for r in data["costs"]:
        lines.append(f"| {r['model']} | {r['N']} | {r['route']} | {r['platform']} | "
                     f"{r['precision']} | {r['scheme']} | {1e6 * r['s_per_step']:.1f} | "
                     f"{r['s_per_step'] / (r['N'] * 0.1):.2e} |")
    lines += ["", "Kernel route z-shift: rms relative error of the pABP active force against "
              "the float64 fused kernel (N = 256, lattice + 0.05 random displacements), and the "
              "<u^2> error it can cause at linear order (2x):", "",
              "| eps | CPU (mixed) | Reference (double) |", "|---:|---:|---:|"]
    for eps in EPS_SWEEP:
        cells = [f"{r['rel_force_error']:.1e}" for r in data["eps"] if r["eps"] == eps]
        lines.append(f"| {eps:g} | {' | '.join(cells)} |")
    lines += ["", "Shipping defaults (cheapest setting with predicted |error| < 1 % in <u^2> "
              "and both u_q shells, within half the linear stability bound):", "",
              "| model | scheme | dt (grid) | dt_max (linear) | force evaluations per unit "
              "time | predicted error |", "|---|---|---:|---:|---:|---:|"]
    for model in data["models"]:
        rec = recommended(data, model)
        if rec:
            lines.append(f"| {model} | {rec[0]} | {rec[1]:.3g} | "
                         f"{data['models'][model]['dt_max']:.3f} | {rec[2]:.1f} | "
                         f"{100 * rec[3]:+.3f} % |")
    write_section("accuracy", "\n".join(lines))
    chart(data, FIGURE)
    print("\n".join(lines))


def _chi2(points: list[dict]) -> float:
    return float(sum(((p["err"] - p["pred"]) / p["sigma"]) ** 2 for p in points))


def chart(data: dict, path: Path) -> None:
    from openactive.figures._common import new_figure, save

    fig, axes = new_figure(3, figsize=(14.0, 4.6))
    colours = {"pabp": "C0", "abp": "C1", "jtvm": "C2", "spvm": "C3"}
    titles = (r"$\langle u^2\rangle$", r"$\langle|u_q|^2\rangle$, smallest $q$",
              r"$\langle|u_q|^2\rangle$, middle $q$")
    keys = ("", "_q_min", "_q_mid")
    for ax, title, key, col in zip(axes, titles, keys, (1, 2, 3), strict=True):
        for model, curves in data["curves"].items():
            for scheme, ls in (("euler", "-"), ("heun", "--")):
                rows = np.array(curves[scheme])
                per_step = cost_of(data, model, scheme)
                ax.plot(per_step / rows[:, 0], np.maximum(np.abs(rows[:, col]), 1e-7), ls,
                        color=colours[model], lw=1.2,
                        label=f"{model} {scheme} (predicted)" if key == "" else None)
            for pt in data["models"][model]["points"]:
                e, s = abs(pt["err" + key]), pt["sigma" + key]
                marker = "o" if pt["scheme"] == "euler" else "s"
                x = cost_of(data, model, pt["scheme"]) / pt["dt"]
                ax.errorbar(x, max(e, 1e-7), yerr=[[min(s, max(e, 1e-7) * 0.999)], [s]],
                            fmt=marker, color=colours[model], ms=4, capsize=2)
        if key == "":
            k = data["kernel"]
            x = cost_of(data, "pabp", "euler", "kernel") / k["dt"]
            ax.errorbar(x, abs(k["err"]), yerr=k["sigma"], fmt="^", color="k", ms=5,
                        label="pabp kernel route (CPU mixed)")
            la = data["lattice"]
            ax.errorbar(la["cost"], abs(la["err"]), yerr=la["sigma"], fmt="*", color="C4",
                        ms=7, label="exact lattice engine")
        ax.axhline(0.01, color="grey", lw=0.8, ls=":")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(1e-6, 1.0)
        ax.set_xlabel("seconds on one idle core per (N x unit simulated time)")
        ax.set_ylabel("|relative error|")
        ax.set_title(title, fontsize=10)
    axes[0].legend(fontsize=6, ncol=2, loc="upper right")
    fig.suptitle("lines: predicted discretisation error (exact at O(f$^2$)); markers: measured "
                 "(o Euler, s Heun), error bars = standard error over replicas", fontsize=9)
    save(fig, path)


if __name__ == "__main__":
    main()
