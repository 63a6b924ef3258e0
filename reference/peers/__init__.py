"""Other projects' solvers of the same 1D jump, optional extras: PyClaw (Clawpack) as a speed
and accuracy peer, FiPy as an implicit cross-check. They are compared with, never relied on."""
