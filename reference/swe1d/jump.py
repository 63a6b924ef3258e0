"""A steady hydraulic jump in a rectangular channel with the 1D model, measured.

The scene: supercritical inflow (y1, v1) at the upstream end, a tailwater depth at the
downstream end, an optional Manning friction and bed profile. The run starts from a Belanger
step (the jump already in place) and stops at a steady state; the answer is the position of the
captured shock and the sequent depths read beside it.

On a frictionless horizontal bed a jump is only neutrally stable: it stays where it is put
only if the tailwater is exactly Belanger's y2; otherwise it travels to one end. Friction makes
the position unique (the tailwater then selects it), as in a laboratory flume.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from reference.errors import HydraulicInputError, SolverError
from reference.hydraulics import (
    GRAVITY,
    conjugate_depth_downstream,
    critical_depth,
    froude_number,
    specific_energy,
)
from reference.measurement import locate_shock, momentum_mismatch
from reference.swe1d.solver import Boundary, Grid, Numerics, belanger_step, run

# Default channel length in units of the Belanger depth y2: a jump is about 6 y2 long
# (Peterka 1958), so 20 y2 holds the toe at 5 y2 and three jump lengths downstream of it.
LENGTH_OVER_Y2 = 20.0
TOE_FRACTION = 0.25


@dataclass(frozen=True)
class JumpScene:
    """Physical description of a jump in a horizontal rectangular channel (per unit width).

    Attributes
    ----------
    y1 : float
        Inflow depth [m].
    v1 : float
        Inflow velocity [m/s].
    tailwater : float or None
        Downstream depth [m]; None selects Belanger's conjugate depth of the inflow.
    manning : float
        Manning coefficient of the bed [s/m^(1/3)].
    length : float or None
        Channel length [m]; None selects 20 Belanger depths.
    x_toe : float or None
        Initial toe position [m]; None selects a quarter of the length.
    g : float
        Gravity [m/s^2].
    """

    y1: float
    v1: float
    tailwater: float | None = None
    manning: float = 0.0
    length: float | None = None
    x_toe: float | None = None
    g: float = GRAVITY

    def __post_init__(self) -> None:
        for name in ("y1", "v1", "g"):
            val = getattr(self, name)
            if not (math.isfinite(val) and val > 0):
                raise HydraulicInputError(f"{name} must be a positive finite number, got {val}")
        f1 = self.froude
        if f1 <= 1.0:
            raise HydraulicInputError(
                f"no jump: inflow is subcritical (F1 = {f1:.3g} <= 1); increase v1 or decrease y1"
            )
        if not (math.isfinite(self.manning) and self.manning >= 0):
            raise HydraulicInputError(f"manning must be >= 0, got {self.manning}")
        for name in ("tailwater", "length", "x_toe"):
            val = getattr(self, name)
            if val is not None and not (math.isfinite(val) and val > 0):
                raise HydraulicInputError(f"{name} must be a positive finite number, got {val}")
        y2 = self.y2_belanger
        if self.tailwater is not None:
            yc = float(critical_depth(self.q, self.g))
            if self.tailwater > y2 * (1.0 + 1.0e-9):
                raise HydraulicInputError(
                    f"tailwater {self.tailwater:.4g} m drowns the inflow: it exceeds the conjugate "
                    f"depth y2 = {y2:.4g} m of the inflow, so the jump would be pushed upstream "
                    f"to the gate (submerged jump); use a tailwater <= {y2:.4g} m"
                )
            if self.tailwater <= yc:
                raise HydraulicInputError(
                    f"tailwater {self.tailwater:.4g} m is not above the critical depth "
                    f"{yc:.4g} m: the outflow would be supercritical and no jump forms; "
                    f"raise the tailwater"
                )
        if self.length is not None and self.x_toe is not None and self.x_toe >= self.length:
            raise HydraulicInputError(
                f"x_toe = {self.x_toe} m must lie inside the channel (length {self.length} m)"
            )

    @property
    def q(self) -> float:
        """Unit discharge y1 v1 [m^2/s]."""
        return self.y1 * self.v1

    @property
    def froude(self) -> float:
        """Inflow Froude number F1."""
        return float(froude_number(self.v1, self.y1, self.g))

    @property
    def y2_belanger(self) -> float:
        """Belanger's conjugate depth of the inflow [m]."""
        return float(conjugate_depth_downstream(self.y1, self.froude))

    @property
    def channel_length(self) -> float:
        """Channel length used [m]."""
        return self.length if self.length is not None else LENGTH_OVER_Y2 * self.y2_belanger

    @property
    def tailwater_depth(self) -> float:
        """Tailwater used [m]."""
        return self.tailwater if self.tailwater is not None else self.y2_belanger


@dataclass(frozen=True)
class JumpSolution:
    """A steady jump computed by the 1D model (SI units).

    ``y2`` is the sequent depth just downstream of the captured shock, ``x_toe`` the shock
    position; E1, E2 are specific energies at the inflow and at y2, EL_over_E1 = 1 - E2/E1.
    """

    method: str
    y1: float
    v1: float
    F1: float
    q: float
    y2: float
    y2_belanger: float
    x_toe: float
    E1: float
    E2: float
    EL_over_E1: float
    wall_time_s: float
    tailwater: float
    manning: float
    length: float
    cells: int
    n_steps: int
    t_end: float
    steady: bool
    residual: float
    y1_at_toe: float
    momentum_mismatch: float
    cell_updates_per_s: float
    profile: dict[str, list[float]] = field(repr=False, default_factory=dict)

    def to_dict(self, profile: bool = False) -> dict[str, Any]:
        """JSON-ready dict; the profile only if asked."""
        out = {k: getattr(self, k) for k in self.__dataclass_fields__ if k != "profile"}
        if profile:
            out["profile"] = self.profile
        return out


def solve_jump_swe1d(scene: JumpScene, cells: int = 400, numerics: Numerics | None = None,
                     t_max: float | None = None,
                     progress: Callable[[float, float, int, float], None] | None = None
                     ) -> JumpSolution:
    """Compute the steady jump of a scene with the 1D TVD-MacCormack model.

    Parameters
    ----------
    scene : JumpScene
        Inflow, tailwater, friction and channel.
    cells : int
        Number of cells.
    numerics : Numerics, optional
        Scheme settings.
    t_max : float, optional
        Largest simulated time [s]; default 100 subcritical wave transits of the channel.
    progress : callable, optional
        progress(t, t_max, n_steps, residual), called between chunks.

    Returns
    -------
    JumpSolution

    Raises
    ------
    SolverError
        If the jump leaves the channel (drowned at the inflow or swept out), no steady state is
        reached by t_max, or the scheme fails.
    """
    t_start = time.perf_counter()
    g = scene.g
    length = scene.channel_length
    grid = Grid(length, cells)
    x_toe0 = scene.x_toe if scene.x_toe is not None else TOE_FRACTION * length
    yt = scene.tailwater_depth
    y2b = scene.y2_belanger
    state = belanger_step(grid, x_toe0, scene.y1, scene.q, y2b, manning=scene.manning)
    if t_max is None:
        t_max = 100.0 * length / math.sqrt(g * yt)
    x = grid.x
    edge = 3 * grid.dx
    escaped: list[str] = []

    def watch(arrays: tuple[np.ndarray, np.ndarray], t: float, t_end: float, steps: int,
              residual: float) -> bool:
        if progress is not None:
            progress(t, t_end, steps, residual)
        jump = locate_shock(x, arrays[0])
        if jump is None or jump.x_toe > length - edge:
            escaped.append("swept out of the channel downstream (tailwater too low)")
        elif jump.x_toe < edge:
            escaped.append("pushed upstream to the inflow (tailwater too high: drowned jump)")
        return bool(escaped)

    res = run(state, Boundary.inflow(scene.y1, scene.q), Boundary.depth(yt), t_end=t_max,
              numerics=numerics, g=g, progress=watch)
    if escaped:
        hint = ("with a frictionless bed only Belanger's tailwater "
                f"{y2b:.4g} m holds a jump" if scene.manning == 0 else
                "adjust --tailwater or --length")
        raise SolverError(f"swe1d: the jump was {escaped[0]} at t = {res.state.t:.3g} s; {hint}")
    if not res.steady:
        raise SolverError(
            f"swe1d: no steady state by t = {t_max:.3g} s (residual {res.residual:.2g} 1/s); "
            "raise t_max (--t-max) or lower the Courant number"
        )
    st = res.state
    jump = locate_shock(x, st.h)
    assert jump is not None  # the watch above stops runs without a jump
    e1 = float(specific_energy(scene.y1, scene.q, g))
    e2 = float(specific_energy(jump.y_down, scene.q, g))
    return JumpSolution(
        method="swe1d", y1=scene.y1, v1=scene.v1, F1=scene.froude, q=scene.q, y2=jump.y_down,
        y2_belanger=y2b, x_toe=jump.x_toe, E1=e1, E2=e2, EL_over_E1=(e1 - e2) / e1,
        wall_time_s=time.perf_counter() - t_start, tailwater=yt, manning=scene.manning,
        length=length,
        cells=cells, n_steps=res.n_steps, t_end=st.t, steady=res.steady, residual=res.residual,
        y1_at_toe=jump.y_up, momentum_mismatch=momentum_mismatch(jump.y_up, jump.y_down, scene.q,
                                                                 g),
        cell_updates_per_s=res.cell_updates_per_s,
        profile={"x": x.tolist(), "h": st.h.tolist(), "z": st.z.tolist(), "q": st.q.tolist()},
    )

