"""Reading run directories: ``Trajectory.open(DIR)`` (npz frames, or GSD alone), and
``load_mdtraj(DIR)``, the DCD segments joined for mdtraj with the run's times."""

from openactive.trajectory.mdtraj_join import load_mdtraj

__all__ = ["load_mdtraj"]
