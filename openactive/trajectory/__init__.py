"""Reading run directories: ``Trajectory.open(DIR)`` (npz frames, or GSD alone), and
``load_mdtraj(DIR)``, the DCD segments joined for mdtraj with the run's times, and
``read_state_log(DIR)``, the state log's columns."""

from openactive.trajectory.mdtraj_join import load_mdtraj
from openactive.trajectory.state_log import read_state_log

__all__ = ["load_mdtraj", "read_state_log"]
