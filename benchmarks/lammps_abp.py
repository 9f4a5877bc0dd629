"""LAMMPS's ABP (science §1) on the same scene as openactive: the peer engine of the benchmarks.

LAMMPS comes from PyPI (``pip install 'openactive[peers]'``, i.e. ``lammps[mpi]``, which brings
its own MPICH). The run goes through LAMMPS's own executable in a subprocess (``mpiexec -n R``
or one rank with R OpenMP threads), so it never shares a process with OpenMM:

* ``atom_style hybrid sphere dipole``, ``dimension 2``, ``fix enforce2d``;
* ``pair_style harmonic/cut`` with k_LAMMPS = c k (its energy is k_LAMMPS (D - r)^2, ours
  c k (D - r)^2, c = 1/2), cutoff D;
* ``fix propel/self dipole f`` with |mu| = 1: lambda = f u(theta);
* ``fix brownian/sphere`` with gamma_t = zeta, gamma_r = 1, ``rotation_temp`` = D_r and a
  translational temperature of 1e-30 (noise ~1e-15 per step: none, to rounding).

What LAMMPS's Brownian fix does differently from openactive's Euler–Maruyama (``integrators/``):
its noise is *uniform* by default (``rng uniform``: (U - 1/2) sqrt(24 D_r / dt), the right
variance, not Gaussian), and the angle is not advanced additively but by rotating the dipole,
mu <- (mu + w dt z x mu)/|...| (the "projection" scheme of LAMMPS 22Jul2025), so the angle
increment is atan(w dt) instead of w dt: its variance is 2 D_r dt (1 - O(D_r dt)), 4e-4
relative at D_r dt = 2e-4. Positions: r += dt/zeta (F + f u) with F and u of the same step, as
ours.
"""

from __future__ import annotations

import dataclasses
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

#: the translational temperature that makes LAMMPS's position noise vanish (must be > 0).
T_TRANSLATION = 1e-30


def _package_dir() -> Path | None:
    try:
        import importlib.util

        spec = importlib.util.find_spec("lammps")
    except (ImportError, ValueError):
        return None
    if spec is None or spec.origin is None:
        return None
    return Path(spec.origin).parent


def available() -> bool:
    """Whether LAMMPS's executable (PyPI package ``lammps``) and ``mpiexec`` are here."""
    d = _package_dir()
    return d is not None and (d / "lmp").exists() and _mpiexec() is not None


def _mpiexec() -> str | None:
    here = Path(os.sys.executable).parent / "mpiexec"
    return str(here) if here.exists() else shutil.which("mpiexec")


def _env(threads: int) -> dict[str, str]:
    env = dict(os.environ)
    lib = Path(os.sys.prefix) / "lib"  # where the PyPI ``mpich`` wheel puts libmpi.so.12
    env["LD_LIBRARY_PATH"] = f"{lib}:{env['LD_LIBRARY_PATH']}" if env.get("LD_LIBRARY_PATH") \
        else str(lib)
    env["OMP_NUM_THREADS"] = str(threads)
    env["OMP_WAIT_POLICY"] = "PASSIVE"
    return env


def version() -> str:
    """LAMMPS's version string (e.g. ``22 Jul 2025 - Update 4``)."""
    out = subprocess.run([str(_package_dir() / "lmp"), "-h"], capture_output=True, text=True,
                         env=_env(1), timeout=60).stdout
    m = re.search(r"Large-scale Atomic/Molecular Massively Parallel Simulator - (.*)", out)
    return m.group(1).strip() if m else "unknown"


@dataclasses.dataclass
class LammpsRun:
    """One LAMMPS run: its loop time and, if dumped, frames.

    Attributes:
        loop_time: LAMMPS's ``Loop time`` [s] (the steps only, as openactive's timings).
        steps: steps run. n: particles.
        positions: (T, N, 2) unwrapped positions of the dumped frames (step 0 first), or None.
        angles: (T, N) orientations, or None. dump_steps: (T,) step numbers, or None.
    """

    loop_time: float
    steps: int
    n: int
    positions: np.ndarray | None = None
    angles: np.ndarray | None = None
    dump_steps: np.ndarray | None = None

    @property
    def rate(self) -> float:
        """Particle-steps per wall second."""
        return self.n * self.steps / self.loop_time


def write_data(path: Path, positions: np.ndarray, angles: np.ndarray,
               box: tuple[float, float], D: float) -> None:
    """A LAMMPS data file (``atom_style hybrid sphere dipole``) of disks at ``positions``,
    dipoles u(theta), in the box [0, Lx) x [0, Ly)."""
    Lx, Ly = float(box[0]), float(box[1])
    ix = np.floor_divide(positions[:, 0], Lx).astype(int).tolist()
    iy = np.floor_divide(positions[:, 1], Ly).astype(int).tolist()
    x = np.mod(positions[:, 0], Lx).tolist()
    y = np.mod(positions[:, 1], Ly).tolist()
    lines = ["openactive ABP scene", "", f"{len(x)} atoms", "1 atom types", "",
             f"0 {Lx!r} xlo xhi", f"0 {Ly!r} ylo yhi", "-0.5 0.5 zlo zhi", "",
             "Atoms # hybrid", ""]
    # hybrid sphere dipole: id type x y z diameter density q mux muy muz ix iy iz
    c, s = np.cos(angles).tolist(), np.sin(angles).tolist()
    D = float(D)
    lines += [f"{i + 1} 1 {x[i]!r} {y[i]!r} 0.0 {D!r} 1.0 0.0 {c[i]!r} {s[i]!r} 0.0 "
              f"{ix[i]} {iy[i]} 0" for i in range(len(x))]
    path.write_text("\n".join(lines) + "\n")


def input_script(data: Path, f: float, D_r: float, dt: float, steps: int, seed: int, D: float,
                 k: float, pair_energy: float, zeta: float, dump: Path | None = None,
                 dump_every: int = 0, skin: float = 0.3) -> str:
    """The LAMMPS input of the ABP run (see the module docstring for the mapping)."""
    lines = [
        "units lj", "dimension 2", "atom_style hybrid sphere dipole", "boundary p p p",
        "atom_modify map array sort 1000 0.0", f"read_data {data}", "mass 1 1.0",
        "pair_style harmonic/cut", f"pair_coeff 1 1 {pair_energy * k!r} {D!r}",
        f"neighbor {skin!r} bin", "neigh_modify every 1 delay 0 check yes",
        f"fix bd all brownian/sphere {T_TRANSLATION!r} {seed} gamma_t {zeta!r} gamma_r 1.0 "
        f"rotation_temp {max(D_r, T_TRANSLATION)!r}",  # LAMMPS needs > 0
        f"fix act all propel/self dipole {f!r}", "fix 2d all enforce2d",
        f"timestep {dt!r}", "thermo 0",
    ]
    if dump is not None and dump_every > 0:
        lines += [f"dump traj all custom {dump_every} {dump} id xu yu mux muy",
                  "dump_modify traj sort id format float %.17g"]
    lines += [f"run {steps}"]
    return "\n".join(lines) + "\n"


def read_dump(path: Path, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(steps, (T, N, 2) positions, (T, N) angles) of a ``dump custom id xu yu mux muy``."""
    text = path.read_text().split("ITEM: TIMESTEP\n")[1:]
    steps, pos, ang = [], [], []
    for block in text:
        head, atoms = block.split("ITEM: ATOMS id xu yu mux muy\n")
        steps.append(int(head.split("\n", 1)[0]))
        a = np.array(atoms.split(), dtype=np.float64).reshape(n, 5)
        pos.append(a[:, 1:3])
        ang.append(np.arctan2(a[:, 4], a[:, 3]))
    return np.array(steps), np.array(pos), np.array(ang)


def run(positions: np.ndarray, angles: np.ndarray, box: tuple[float, float], *, f: float,
        D_r: float, dt: float, steps: int, seed: int, ranks: int = 2, threads: int = 1,
        D: float = 2.0, k: float = 1.0, pair_energy: float = 0.5, zeta: float = 1.0,
        dump_every: int = 0, skin: float = 0.3, timeout: float = 3600.0) -> LammpsRun:
    """Run LAMMPS's ABP from ``positions`` / ``angles`` for ``steps`` steps.

    Args:
        ranks: MPI ranks (``mpiexec -n``). threads: OpenMP threads per rank (``-sf omp``
            when > 1). dump_every: dump positions and angles every this many steps (0: none).
        The other arguments are the scene's, in openactive's convention.
    """
    lmp = _package_dir() / "lmp"
    with tempfile.TemporaryDirectory(prefix="openactive-lammps-") as tmp:
        tmp = Path(tmp)
        write_data(tmp / "scene.data", positions, angles, box, D)
        dump = tmp / "traj.txt" if dump_every > 0 else None
        (tmp / "in.abp").write_text(input_script(tmp / "scene.data", f, D_r, dt, steps, seed,
                                                 D, k, pair_energy, zeta, dump, dump_every,
                                                 skin))
        cmd = [str(lmp), "-in", "in.abp", "-log", "none", "-nocite"]
        if threads > 1:
            cmd += ["-sf", "omp", "-pk", "omp", str(threads)]
        if ranks > 1:
            cmd = [_mpiexec(), "-n", str(ranks)] + cmd
        proc = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True, env=_env(threads),
                              timeout=timeout)
        m = re.search(r"Loop time of (\S+) on \d+ procs for (\d+) steps with (\d+) atoms",
                      proc.stdout)
        if proc.returncode != 0 or m is None:
            raise RuntimeError(f"LAMMPS failed ({proc.returncode}):\n{proc.stdout[-2000:]}\n"
                               f"{proc.stderr[-2000:]}")
        result = LammpsRun(float(m.group(1)), int(m.group(2)), int(m.group(3)))
        if dump is not None:
            result.dump_steps, result.positions, result.angles = read_dump(dump, len(positions))
        return result
