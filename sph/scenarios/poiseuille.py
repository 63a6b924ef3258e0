"""Body-force-driven flow between two plates (plane Poiseuille), periodic along the plates.

The laminar-viscosity check of the engine: water at rest between no-slip plates a distance
L apart is driven by a body force F along x; the transient velocity profile has the series
solution (Morris, Fox & Zhu 1997, J. Comput. Phys. 136:214-226, their eq. 21)

    u(y, t) = F/(2 nu) y (L - y)
              - sum_n 4 F L^2 / (nu pi^3 (2n+1)^3) sin((2n+1) pi y / L)
                      exp(-(2n+1)^2 pi^2 nu t / L^2)

with the steady centre-line speed u_max = F L^2 / (8 nu). The case is Morris et al.'s:
L = 1 mm, nu = 1e-6 m^2/s, F = 1e-4 m/s^2 (u_max = 1.25e-5 m/s, Re = u_max L / nu = 0.0125).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from reference.errors import InputError
from sph.engine.particles import Particles, fluid_block
from sph.engine.physics import BOUNDARY, FLUID
from sph.engine.simulation import Domain, Scheme, Simulation


def poiseuille_profile(y: np.ndarray, t: float, width: float, nu: float, force: float,
                       terms: int = 200) -> np.ndarray:
    """Transient plane-Poiseuille velocity u(y, t) [m/s] (series solution, ``terms`` modes)."""
    y = np.asarray(y, dtype=float)
    u = force / (2.0 * nu) * y * (width - y)
    for k in range(terms):
        m = 2 * k + 1
        u -= (4.0 * force * width**2 / (nu * math.pi**3 * m**3) * np.sin(m * math.pi * y / width)
              * math.exp(-(m * math.pi) ** 2 * nu * t / width**2))
    return u


@dataclass(frozen=True)
class Poiseuille:
    """Scene of the laminar check: plate gap ``width`` [m], periodic ``length`` [m]."""

    width: float = 1.0e-3
    length: float = 0.6e-3
    nu: float = 1.0e-6
    force: float = 1.0e-4
    dx: float = 5.0e-5
    layers: int = 3
    sps: bool = False
    wall_viscosity: float = 1.0  # 0: free-slip plates (the flume's bed; Scheme.wall_viscosity)

    def __post_init__(self) -> None:
        for name in ("width", "length", "nu", "force", "dx"):
            val = getattr(self, name)
            if not (math.isfinite(val) and val > 0):
                raise InputError(f"{name} must be positive, got {val}")

    @property
    def u_max(self) -> float:
        """Steady centre-line speed F L^2 / (8 nu) [m/s]."""
        return self.force * self.width**2 / (8.0 * self.nu)

    def build(self) -> tuple[Particles, Scheme, Domain]:
        """Fluid between two plates of dynamic boundary particles; x periodic."""
        s = Scheme(dx=self.dx, c0=10.0 * self.u_max, alpha=0.0, delta=0.0, eps_xsph=0.0,
                   nu0=self.nu, sps=self.sps, gravity=(self.force, 0.0),
                   wall_viscosity=self.wall_viscosity)
        water = fluid_block(0.0, 0.0, self.length, self.width, self.dx, s.rho0, s.c0, 0.0)
        nx = int(round(self.length / self.dx))
        xs = (np.arange(nx) + 0.5) * self.dx
        below = -(np.arange(self.layers) + 0.5) * self.dx
        above = self.width + (np.arange(self.layers) + 0.5) * self.dx
        wx, wy = np.meshgrid(xs, np.concatenate([below, above]), indexing="xy")
        n = wx.size
        plates = Particles(wx.ravel(), wy.ravel(), np.zeros(n), np.zeros(n),
                           np.full(n, s.rho0), np.full(n, BOUNDARY, np.int8),
                           np.arange(n, dtype=np.int64))
        dom = Domain(0.0, nx * self.dx, -0.5 * self.dx, self.width + 0.5 * self.dx,
                     bottom=-0.5 * self.dx, period_x=nx * self.dx)
        return Particles.concat(water, plates), s, dom


def run_poiseuille(scene: Poiseuille, times: tuple[float, ...] = (0.1, 0.3, 1.0),
                   threads: int | None = None) -> list[dict[str, Any]]:
    """Run the channel and compare the fluid's u(y) with the series solution at ``times``.

    Returns per time the profile (layer means over x), the analytic one, and the largest
    error relative to u_max.
    """
    particles, scheme, domain = scene.build()
    sim = Simulation(particles, scheme, domain, threads=threads)
    out = []
    for t in times:
        sim.run(t)
        f = sim.p.kind == FLUID
        y, u = sim.p.y[f], sim.p.u[f]
        rows = np.round(y / scene.dx - 0.5).astype(int)
        ny = int(round(scene.width / scene.dx))
        yc = (np.arange(ny) + 0.5) * scene.dx
        um = np.array([u[rows == k].mean() for k in range(ny)])
        exact = poiseuille_profile(yc, sim.t, scene.width, scene.nu, scene.force)
        out.append({"t": sim.t, "y": yc.tolist(), "u": um.tolist(), "u_exact": exact.tolist(),
                    "max_error_over_umax": float(np.max(np.abs(um - exact)) / scene.u_max),
                    "n_steps": sim.stats.n_steps, "wall_time_s": sim.stats.wall_time_s})
    return out
