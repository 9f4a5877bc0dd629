"""Command line: openactive run [SCENE] [-o DIR], openactive resume DIR, openactive analyze
DIR [--what ...], openactive sweep SWEEP.toml -o DIR."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from openactive.errors import SceneError, SimulationError


def _run(args: argparse.Namespace) -> int:
    from openactive.scene import Scene
    from openactive.scenes import default_scene_path
    from openactive.simulation import Simulation

    path = Path(args.scene) if args.scene else default_scene_path()
    if args.output is not None and not args.output.strip():
        raise ValueError("-o/--output is empty: give a run directory (or leave -o out for "
                         f"./{path.stem if args.scene else 'openactive-run'})")
    scene = Scene.load(path)
    out = Path(args.output) if args.output else Path(path.stem if args.scene else "openactive-run")
    print(f"openactive: running {path} -> {out}/ ({scene.model}, N = {scene.n}, "
          f"{scene.total_steps} steps of dt = {scene.dt})", file=sys.stderr)
    sim = Simulation(scene, output=out, progress=not args.quiet)
    return _finish(sim, out, args)


def _resume(args: argparse.Namespace) -> int:
    from openactive.run_directory import CHECKPOINT, RunDirectory
    from openactive.simulation import Simulation

    target = Path(args.directory)
    if target.is_file() and target.name == CHECKPOINT and RunDirectory(target.parent).is_run:
        raise ValueError(f"{str(target)!r} is the checkpoint of the run directory "
                         f"{str(target.parent)!r}: resume the directory (openactive resume "
                         f"{target.parent}), so that its outputs continue")
    if target.is_file():
        raise ValueError(f"{str(target)!r} is a file: openactive resume continues a run "
                         "directory (Simulation.resume reads a bare checkpoint file)")
    sim = Simulation.resume(args.directory, progress=not args.quiet, steps=args.steps,
                            duration=args.duration)
    left = sim.scene.total_steps - sim.engine.step_count
    print(f"openactive: resuming {args.directory} at step {sim.engine.step_count} "
          f"({left} steps left)", file=sys.stderr)
    return _finish(sim, Path(args.directory), args)


def _finish(sim, out: Path, args: argparse.Namespace) -> int:
    try:
        sim.run()
    except KeyboardInterrupt:
        print(f"\nopenactive: interrupted at step {sim.engine.step_count}; a checkpoint was "
              f"written. Continue with: openactive resume {out}", file=sys.stderr)
        return 130
    finally:
        sim.close()
    print(f"openactive: done, {sim.engine.step_count} steps; outputs in {out}/", file=sys.stderr)
    if not args.no_snapshot:
        from openactive.summary import format_summary, run_summary

        print(format_summary(run_summary(out)))
    return 0


def _analyze(args: argparse.Namespace) -> int:
    from openactive.pipeline import analyze_run
    from openactive.run_directory import RunDirectory

    directory = RunDirectory(args.directory)
    if directory.is_run:
        directory.lock()  # analysis writes DIR/analysis/: not while a run writes the directory
    try:
        summary = analyze_run(args.directory, what=args.what, progress=not args.quiet,
                              q_max=args.q_max, steady_fraction=args.steady_fraction)
    finally:
        directory.unlock()
    status = summary.get("run_status")
    if status is not None and status != "completed":
        print(f"openactive: note: the run is not finished (status: {status}); these numbers "
              "describe the frames it wrote", file=sys.stderr)
    for name, why in summary.get("skipped", {}).items():
        print(f"openactive: skipped {name}: {why}", file=sys.stderr)
    for key, value in summary.items():
        if key not in ("skipped", "files", "options", "static_frames"):
            print(f"{key}: {value}")
    return 0


def _export(args: argparse.Namespace) -> int:
    from openactive.pipeline.vtk import export_vtk

    series = export_vtk(args.directory, args.output)
    print(f"openactive: wrote {series} and its frames (open the .pvd in ParaView)",
          file=sys.stderr)
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from openactive.sweep import Sweep

    sweep = Sweep(args.sweep_file, args.output, workers=args.workers, scheduler=args.scheduler,
                  progress=not args.quiet)
    if args.dry_run:
        print(sweep.dry_run())
        return 0
    try:
        result = sweep.run()
    except KeyboardInterrupt:
        print(f"\nopenactive: sweep interrupted; run the same command again to resume "
              f"(finished runs are skipped): openactive sweep {args.sweep_file} -o "
              f"{args.output}", file=sys.stderr)
        return 130
    for row in result.failed:
        print(f"openactive: failed {row['name']}: {row.get('message')}", file=sys.stderr)
    print(f"openactive: sweep done, {len(result.rows) - len(result.failed)} of "
          f"{len(result.rows)} runs completed ({len(result.skipped)} already done); "
          f"{args.output}/results.csv", file=sys.stderr)
    return 0 if result.ok else 1


def parser() -> argparse.ArgumentParser:
    from openactive._version import __version__

    p = argparse.ArgumentParser(prog="openactive", description=__doc__)
    p.add_argument("--version", action="version", version=f"openactive {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a scene (default: the embedded small pABP scene)")
    run.add_argument("scene", nargs="?", help="scene TOML file")
    run.add_argument("-o", "--output", help="run directory (default: ./openactive-run or "
                     "./<scene name>)")
    resume = sub.add_parser("resume", help="continue an interrupted run directory, or extend "
                            "a run (--steps, --duration)")
    resume.add_argument("directory")
    length = resume.add_mutually_exclusive_group()
    length.add_argument("--steps", type=int, default=None, metavar="N", help="new run length "
                        "in steps (a total, as the scene key; at least the steps run)")
    length.add_argument("--duration", type=float, default=None, metavar="T",
                        help="new run length [time] (a total, as the scene key)")
    for s in (run, resume):
        s.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
        s.add_argument("--no-snapshot", action="store_true", help="skip the closing summary "
                       "and its figures (snapshot.png, structure_factor.png)")
    analyze = sub.add_parser("analyze", help="measure S(q), order, correlations, MSD of a run")
    analyze.add_argument("directory")
    # openactive.pipeline.WHAT and DEFAULT_WHAT, named here without importing the analysis
    # stack (pyfftw, finufft, Numba's kernels) into every command
    from openactive.run_directory import ANALYSES

    analyze.add_argument("--what", nargs="+", default=None, metavar="WHAT",
                         help=f"measurements, any of: {', '.join((*ANALYSES, 'movie'))} "
                         f"(default: {', '.join(ANALYSES)}; the movie only when asked for)")
    analyze.add_argument("--q-max", type=float, default=None, metavar="Q",
                         help="largest |q| of S(q) [1/length] (default: 1.25 times the first "
                         "Bragg peak 4 pi / (sqrt(3) a) of the run's reference lattice)")
    analyze.add_argument("--steady-fraction", type=float, default=0.5, metavar="F",
                         help="the steady window starts at this fraction of the frames "
                         "(default 0.5)")
    analyze.add_argument("-q", "--quiet", action="store_true")
    export = sub.add_parser("export", help="write a tissue run's frames as VTK polygons for "
                            "ParaView (.vtu per frame, a .pvd series)")
    export.add_argument("directory")
    export.add_argument("--format", choices=("vtk",), default="vtk", help="the format "
                        "(vtk: cells as polygons with area, perimeter, shape index, psi_6, "
                        "sides)")
    export.add_argument("-o", "--output", default=None, help="folder (default: DIR/vtk)")
    sweep = sub.add_parser("sweep", help="run a grid of scenes on Dask (this machine's cores "
                           "or an existing cluster)")
    sweep.add_argument("sweep_file", metavar="SWEEP.toml")
    sweep.add_argument("-o", "--output", required=True, help="sweep directory (run "
                       "directories, results.csv, means.csv, failed.json, figures)")
    where = sweep.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None, help="worker processes of the "
                       "local cluster (default: one per core)")
    where.add_argument("--scheduler", default=None, metavar="ADDRESS", help="address of an "
                       "existing Dask scheduler (run directories on a path its workers share)")
    sweep.add_argument("--dry-run", action="store_true", help="list the points and their "
                       "estimated cost; run nothing")
    sweep.add_argument("-q", "--quiet", action="store_true", help="no progress display")
    return p


def main(argv: list[str] | None = None) -> int:
    """The ``openactive`` command: exit 0 on success, 1 if some sweep point failed, 2 on an
    error (one line naming its cause), 130 on Ctrl-C at any moment (start-up included)."""
    try:
        args = parser().parse_args(argv)
        handlers = {"run": _run, "resume": _resume, "analyze": _analyze, "export": _export,
                    "sweep": _sweep}
        return handlers[args.command](args)
    except (SceneError, SimulationError, ValueError) as exc:
        print(f"openactive: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a read-only directory, a full disk, a path that is a file ...
        where = f" {exc.filename!r}" if exc.filename else ""
        print(f"openactive: error: cannot access{where}: {exc.strerror or exc}",
              file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\nopenactive: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
