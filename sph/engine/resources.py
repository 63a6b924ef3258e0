"""Up-front resource limits: refuse a run whose particles would not fit in memory.

An SPH run holds about :data:`BYTES_PER_PARTICLE` bytes per particle (the arrays of
:class:`sph.engine.simulation.Simulation`, :class:`sph.engine.particles.Particles` and the
neighbour search, counted: docs/sph.md, "memory"), parked pool particles of the open boundaries
included. A
scene whose count would need more than :data:`MEMORY_FRACTION` of the machine's available
memory is refused before any particle array is built, with the estimate and the spacing that
would fit, instead of letting the machine swap (or the kernel kill the run hours later).

The estimates are arithmetic on the geometry (areas over dx^2, wall lengths over dx), never
arrays; each builder (:meth:`sph.scenarios.flume.Flume.particle_estimate`,
:meth:`sph.scenarios.reservoir.ReservoirRelease.particle_estimate`,
:meth:`sph.scenarios.dambreak.DamBreak.particle_estimate`) states what it counts. The limit can be
set with the environment variable :data:`ENV_LIMIT` (bytes, or with a suffix K, M, G, T in powers
of 1024), e.g. for tests or for a machine whose other jobs are known to be small.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from reference.errors import InputError

__all__ = [
    "BYTES_PER_PARTICLE",
    "ENV_LIMIT",
    "MEMORY_FRACTION",
    "ParticleEstimate",
    "available_memory",
    "bed_extras",
    "check_memory",
    "memory_limit",
]

BYTES_PER_PARTICLE = 425  # measured at dx = a/125 in the dam break (docs/sph.md)
MEMORY_FRACTION = 0.5  # of the available memory: leaves room for the OS, output and plots
ENV_LIMIT = "HJUMP_MEMORY_LIMIT"
GIB = 1024.0**3
_SUFFIX = {"": 1.0, "K": 1024.0, "M": 1024.0**2, "G": GIB, "T": 1024.0**4}


@dataclass(frozen=True)
class ParticleEstimate:
    """Estimated particle counts of a scene, split by how they scale with the spacing.

    Attributes
    ----------
    area : float
        Particles that fill areas (water, buffers, the recycling pool): they scale as dx^-2.
    line : float
        Particles along walls (a fixed number of layers): they scale as dx^-1.
    dx : float
        The spacing [m] of the estimate.
    """

    area: float
    line: float
    dx: float

    @property
    def total(self) -> float:
        """All particles (float: an estimate, possibly beyond any integer a run could hold)."""
        return self.area + self.line

    @property
    def bytes(self) -> float:
        """Memory of a run with this many particles [bytes]."""
        return self.total * BYTES_PER_PARTICLE

    def spacing_for(self, n_max: float) -> float:
        """The smallest spacing [m] whose estimate is at most ``n_max`` particles.

        Solves ``area (dx/d)^2 + line (dx/d) = n_max`` for ``d`` (``d >= dx`` when the
        estimate exceeds ``n_max``).
        """
        if not n_max > 0:
            return math.inf
        # with k = d / dx: n_max k^2 - line k - area = 0, the positive root
        k = (self.line + math.sqrt(self.line**2 + 4.0 * n_max * self.area)) / (2.0 * n_max)
        return self.dx * k


def available_memory() -> float:
    """Memory available to a new process [bytes]: ``MemAvailable`` of ``/proc/meminfo``.

    Where that is missing (not Linux), the free physical pages (``SC_AVPHYS_PAGES``), else all
    physical pages (``SC_PHYS_PAGES``), times the page size; ``inf`` if none can be read.
    """
    try:
        for line in Path("/proc/meminfo").read_text(encoding="ascii").splitlines():
            if line.startswith("MemAvailable:"):
                return float(line.split()[1]) * 1024.0  # the file counts kB (KiB)
    except (OSError, ValueError, IndexError):
        pass
    for name in ("SC_AVPHYS_PAGES", "SC_PHYS_PAGES"):
        try:
            return float(os.sysconf(name)) * float(os.sysconf("SC_PAGE_SIZE"))
        except (ValueError, OSError, AttributeError):
            continue
    return math.inf


def memory_limit() -> tuple[float, str]:
    """The memory a run may use [bytes] and where that limit comes from (for messages).

    Returns
    -------
    limit : float
        ``$HJUMP_MEMORY_LIMIT`` if set, else :data:`MEMORY_FRACTION` of
        :func:`available_memory`.
    origin : str
        E.g. ``"50 % of the 23.1 GiB available"``.

    Raises
    ------
    InputError
        If ``$HJUMP_MEMORY_LIMIT`` is not a positive number of bytes.
    """
    raw = os.environ.get(ENV_LIMIT)
    if raw is not None and raw.strip():
        text = raw.strip().upper().removesuffix("B").removesuffix("I")
        suffix = text[-1] if text and text[-1] in _SUFFIX else ""
        try:
            value = float(text[:-1] if suffix else text) * _SUFFIX[suffix]
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and value > 0):
            raise InputError(
                f"{ENV_LIMIT} = {raw!r} must be a positive number of bytes (suffix K, M, G or "
                "T allowed, e.g. 8G)")
        return value, f"{ENV_LIMIT} = {raw.strip()}"
    avail = available_memory()
    return MEMORY_FRACTION * avail, (f"{100 * MEMORY_FRACTION:.0f} % of the "
                                     f"{avail / GIB:.1f} GiB available")


def _up2(value: float) -> float:
    """``value`` rounded up to two significant digits (a spacing that surely fits)."""
    if not (math.isfinite(value) and value > 0):
        return value
    scale = 10.0 ** (math.floor(math.log10(value)) - 1)
    return math.ceil(value / scale * (1 - 1e-12)) * scale


def check_memory(estimate: ParticleEstimate, what: str,
                 advice: Callable[[float], str] | None = None) -> None:
    """Refuse a run whose estimated memory exceeds :func:`memory_limit`.

    Parameters
    ----------
    estimate : ParticleEstimate
        The scene's particle estimate.
    what : str
        What is being built, the start of the message (``"SPH flume of 'smooth_f4'"``).
    advice : callable, optional
        ``advice(dx_fit) -> str``: how to get a spacing of at least ``dx_fit`` [m] (or a
        smaller domain) in the caller's terms; default ``"use dx >= <dx_fit> m or a
        shorter domain"``.

    Raises
    ------
    InputError
        With the estimate in particles and GiB, the limit and the suggestion, in one line.
    """
    limit, origin = memory_limit()
    if estimate.bytes <= limit:
        return
    dx_fit = _up2(estimate.spacing_for(limit / BYTES_PER_PARTICLE))
    hint = advice(dx_fit) if advice is not None else (
        f"use dx >= {dx_fit:.2g} m or a shorter domain")
    raise InputError(
        f"{what}: about {estimate.total:.3g} particles at dx = {estimate.dx:.3g} m would need "
        f"about {estimate.bytes / GIB:.3g} GiB ({BYTES_PER_PARTICLE} bytes per particle), more "
        f"than the limit of {limit / GIB:.3g} GiB ({origin}); {hint} (set {ENV_LIMIT} to change "
        "the limit)")


def bed_extras(bed: Any, x0: float, x1: float) -> tuple[float, float]:
    """Water area below crest level and extra wall length of a bed over ``[x0, x1]`` [m^2, m].

    Arithmetic on the bed's parameters: a corrugated :class:`reference.bed.Bed` holds
    ``mean_depression()`` per metre and adds at most ``2 t_c`` of wall per wavelength (down and
    up again); a :class:`reference.bed.ProfileBed` adds the summed rises and falls of its
    vertices and the faces to z = 0 at its ends (its structures displace water; not
    subtracted, so the estimate stays an upper bound). Other beds: nothing.
    """
    if bed is None:
        return 0.0, 0.0
    if hasattr(bed, "points"):  # a profile: wall over its vertical extent
        z = [float(p[1]) for p in bed.points]
        rise = abs(z[0]) + abs(z[-1]) + sum(abs(b - a) for a, b in zip(z, z[1:], strict=False))
        return 0.0, rise
    if getattr(bed, "is_smooth", True):
        return 0.0, 0.0
    lo, hi = max(x0, float(bed.start)), min(x1, float(bed.end))
    span = max(0.0, hi - lo)
    return (float(bed.mean_depression()) * span,
            2.0 * float(bed.amplitude) * span / float(bed.wavelength))
