"""Files: atomic writes, VTU snapshots, checkpoints and resume."""
