"""Reading run directories: ``Trajectory.open(DIR)`` (npz frames, or GSD alone)."""
