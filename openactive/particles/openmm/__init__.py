"""The OpenMM routes of the disk models: the System builder, the forces, and one engine per
route (``fused``: the float64 Numba pass behind ``PythonForce``; ``kernel``: OpenMM's own
kernels, on any platform). Nothing outside this package imports OpenMM for disks."""
