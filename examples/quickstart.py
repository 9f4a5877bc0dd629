"""The README's Python example: a small pABP crystal, its forces and its trajectory."""

import numpy as np

import openactive

scene = openactive.Scene(model="pabp", n_x=32, n_y=32, f=0.1, force_prefactor=0.5,  # study's f
                         tau=25.0, dt=0.02, steps=5000, seed=1)
sim = openactive.Simulation(scene, output="runs/quickstart", progress=True)
sim.run()
state = sim.state()
print("N =", state.positions.shape[0], " t =", state.time)
print("sum of active forces (exactly zero for pABP):", np.abs(sim.active_forces().sum(0)).max())
traj = openactive.Trajectory.open("runs/quickstart")
u2 = ((traj.positions[-1] - traj.reference) ** 2).sum(axis=1).mean()
print("frames:", len(traj), " mean |u|^2:", u2)
