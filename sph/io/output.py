"""Output writers: particle snapshots for ParaView (VTU via meshio, grouped by a .pvd file),
and the last state of a failed run."""

from __future__ import annotations

import json
from pathlib import Path

import meshio
import numpy as np

from reference.atomic import atomic_path, atomic_write_text
from sph.engine.particles import Particles
from sph.engine.simulation import Simulation, SimulationError


def particle_mesh(p: Particles, pressure: np.ndarray | None = None) -> meshio.Mesh:
    """The particles as a meshio vertex mesh: points (x, y, 0) [m]; point data velocity
    (u, v, 0) [m/s], density [kg/m^3], pressure [Pa] (when given), kind and id."""
    data = {"velocity": np.column_stack([p.u, p.v, np.zeros(p.n)]), "density": p.rho.copy(),
            "kind": p.kind.astype(np.int32), "id": p.ids.astype(np.int64)}
    if pressure is not None:
        data["pressure"] = pressure
    # a NaN position (a blown-up run) would make the file unreadable in ParaView: such a
    # point goes to 0 and point data "finite" = 0 marks it
    finite = np.isfinite(p.x) & np.isfinite(p.y)
    data["finite"] = finite.astype(np.int8)
    pts = np.column_stack([np.where(finite, p.x, 0.0), np.where(finite, p.y, 0.0),
                           np.zeros(p.n)])
    return meshio.Mesh(pts, [("vertex", np.arange(p.n).reshape(-1, 1))], point_data=data)


def write_vtu(path: str | Path, mesh: meshio.Mesh) -> Path:
    """Write `mesh` as VTU atomically; returns the path."""
    with atomic_path(path) as tmp:  # the suffix (.vtu) picks meshio's format
        mesh.write(tmp)
    return Path(path)


def write_failed_state(err: SimulationError, folder: str | Path) -> Path:
    """A failed run's last state (``err.state``) as ``folder/failed_state.vtu`` (ParaView,
    :func:`particle_mesh`) and ``folder/failed_state.json`` (t [s], the health check's
    message, particle count); returns the VTU's path."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    p = err.state
    path = write_vtu(folder / "failed_state.vtu", particle_mesh(p))
    t = err.t if np.isfinite(err.t) else None
    atomic_write_text(folder / "failed_state.json",
                      json.dumps({"t": t, "message": str(err), "n_particles": p.n,
                                  "vtu": path.name}, indent=1) + "\n")
    return path


class SnapshotWriter:
    """Writes ``<prefix>_NNNN.vtu`` files and a ``<prefix>.pvd`` time-series index.

    Use as the ``fn`` of a :class:`sph.engine.simulation.Callback`. Point data: velocity (3
    components, w = 0), density, pressure, kind and id; points are (x, y, 0).
    """

    def __init__(self, out_dir: str | Path, prefix: str = "particles") -> None:
        self.dir = Path(out_dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.prefix = prefix
        self.entries: list[tuple[float, str]] = []

    def __call__(self, sim: Simulation) -> None:
        p = sim.p
        name = f"{self.prefix}_{len(self.entries):04d}.vtu"
        write_vtu(self.dir / name, particle_mesh(p, sim.pressure()))
        self.entries.append((sim.t, name))
        self._write_index()

    def _write_index(self) -> None:
        rows = "\n".join(f'    <DataSet timestep="{t:.6g}" file="{f}"/>' for t, f in self.entries)
        atomic_write_text(
            self.dir / f"{self.prefix}.pvd",
            '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
            f"{rows}\n  </Collection>\n</VTKFile>\n")
