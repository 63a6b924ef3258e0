"""Files of a run: VTU snapshots, checkpoints and resume (written through reference.atomic)."""
