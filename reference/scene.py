"""The case file: a TOML scene description loaded into typed, frozen, validated dataclasses.

A *scene* is the physical set-up (channel, bed, inflow or reservoir, gate, downstream control,
fluid); the *numerics* of each method are kept apart from it (:class:`SphNumerics`,
:class:`Swe1dNumerics`), and a :class:`Case` is the two together. Everything is SI, per unit
width; ``x`` runs downstream from 0 at the inflow section / gate to the channel end. The file
layout, every key with its unit, default and validation, and the choices made for the source
paper's loose ends are in ``docs/scenes.md``; ``data/scenes/*.toml`` are examples.

Every bad value raises :class:`reference.errors.HydraulicInputError` whose message names the
file, the table and the key, e.g. ``scene.toml: [bed] amplitude = -1 must be > 0 (m)``. The
dataclasses validate themselves (messages name the TOML table and key they come from), so a
scene built in Python is checked the same way as one read from a file.
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from reference.bed import (
    ANGLED_SHAPES,
    PROFILE,
    SHAPES,
    SMOOTH,
    Bed,
    ProfileBed,
    validated_real,
)
from reference.errors import HydraulicInputError, InputError
from reference.hydraulics import (
    GRAVITY,
    belanger,
    critical_depth,
    froude_number,
    velocity_from_froude,
)

__all__ = [
    "CONTROL_KINDS",
    "GATE_CONTRACTION_MIN",
    "MIN_PARTICLES_PER_WAVELENGTH",
    "SPH_BOUNDARIES",
    "SPH_STOPS",
    "SPH_VISCOSITIES",
    "WALL_DISTANCES",
    "Case",
    "Channel",
    "Control",
    "Fluid",
    "Gate",
    "Inflow",
    "Reservoir",
    "Scene",
    "SphNumerics",
    "Swe1dNumerics",
    "case_from_dict",
    "load_case",
]

CONTROL_KINDS: tuple[str, ...] = ("depth", "tailgate", "weir")
SPH_VISCOSITIES: tuple[str, ...] = ("artificial", "sps", "eddy", "mixing_length")
SPH_BOUNDARIES: tuple[str, ...] = ("dynamic", "repulsive")
SPH_STOPS: tuple[str, ...] = ("steady", "fixed")
# what the mixing length measures its wall distance d to (sph.engine.closures.MixingLength)
WALL_DISTANCES: tuple[str, ...] = ("crest_envelope", "bed")
DEFAULT_PARTICLES_PER_Y1 = 10.0
# Bed ends may exceed the channel end by this relative round-off (start + n s, scale-free input).
_END_TOL = 1e-12
# Smallest contraction coefficient y1 / opening of the stream under a sluice gate: a
# sharp-edged vertical gate contracts it to about 0.61 of the opening (Henderson 1966, Open
# Channel Flow, sec. 6.5: 0.598-0.611), the least of the usual gates; an opening wider than
# y1 / 0.6 leaves the lip above the stream (the gate does not touch the water).
GATE_CONTRACTION_MIN = 0.6
# Particles per corrugation wavelength the SPH spacing must give: a wave sampled by fewer
# than 3 (crest, flank, trough) is no longer the shape (Nyquist: 2 alias it); the beds_f4
# sweep at 5 particles per y1 has 3.6 on the triangular bed.
MIN_PARTICLES_PER_WAVELENGTH = 3.0


def _set(obj: Any, name: str, value: Any) -> None:
    """Assign to a frozen dataclass field from ``__post_init__`` (normalising ints to floats)."""
    object.__setattr__(obj, name, value)


def _real_fields(obj: Any, where: str, specs: tuple[tuple[str, str, dict[str, float]], ...],
                 optional: bool = False) -> None:
    """Validate and float-normalise the fields ``(name, unit, bounds)`` of a dataclass."""
    for name, unit, bounds in specs:
        value = getattr(obj, name)
        if optional and value is None:
            continue
        _set(obj, name, validated_real(where, name, value, unit, **bounds))


def _choice(where: str, key: str, value: Any, choices: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in choices:
        raise HydraulicInputError(
            f"{where} {key} = {value!r} is not one of {', '.join(repr(c) for c in choices)}"
        )
    return value


def _int(where: str, key: str, value: Any, ge: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise HydraulicInputError(f"{where} {key} = {value!r} must be an integer >= {ge}")
    if value < ge:
        raise HydraulicInputError(f"{where} {key} = {value} must be an integer >= {ge}")
    return value


def _g(value: float) -> str:
    return f"{value:.6g}"


# --------------------------------------------------------------------------------------------
# the physical scene
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Channel:
    """The rectangular channel downstream of the inflow section (TOML ``[channel]``).

    Attributes
    ----------
    length : float
        Channel length [m], > 0; x runs from 0 (inflow section / gate) to ``length``.
    bed_level : float
        Absolute elevation of the upstream bed [m] (the datum of :meth:`Bed.elevation`);
        default 0.
    """

    length: float
    bed_level: float = 0.0

    def __post_init__(self) -> None:
        _real_fields(self, "[channel]", (("length", "m", {"gt": 0.0}), ("bed_level", "m", {})))


@dataclass(frozen=True)
class Inflow:
    """A steady supercritical stream entering at x = 0 (TOML ``[inflow]``).

    Attributes
    ----------
    y1 : float
        Inflow depth [m], > 0.
    v1 : float
        Inflow velocity [m/s], > 0 (downstream); ``v1 / sqrt(g y1)`` must exceed 1.
    g : float
        Gravity [m/s^2] used for the Froude number; the loader sets it from ``[fluid] g``, and
        :class:`Scene` requires the two to agree. Not a TOML key of ``[inflow]``.
    """

    y1: float
    v1: float
    g: float = GRAVITY

    def __post_init__(self) -> None:
        _real_fields(self, "[inflow]", (("y1", "m", {"gt": 0.0}), ("v1", "m/s", {"gt": 0.0}),
                                        ("g", "m/s^2", {"gt": 0.0})))
        # the jump relations square q, v1 and F1: each must stay a finite, non-zero double
        gy = self.g * self.y1
        q, f1 = self.y1 * self.v1, (self.v1 / math.sqrt(gy) if 0.0 < gy < math.inf
                                    else math.inf)
        if not all(math.isfinite(x) and x > 0.0 for x in (q * q, 8.0 * f1 * f1,
                                                           self.v1 * self.v1)):
            raise HydraulicInputError(
                f"[inflow] y1 = {_g(self.y1)} m and v1 = {_g(self.v1)} m/s overflow or "
                "underflow double precision in q = y1 v1, v1^2 or F1^2; use depths and "
                "velocities of real flows (e.g. 1e-3 < y1 < 1e3 m)"
            )
        if not self.froude > 1.0:
            raise HydraulicInputError(
                f"[inflow] F1 = v1 / sqrt(g y1) = {_g(self.froude)} must be > 1: a jump needs a "
                "supercritical inflow; raise v1 or lower y1"
            )
        try:  # y2, the energies and the loss (cubes of depths) must stay finite too
            belanger(self.y1, self.v1, self.g)
        except HydraulicInputError as exc:
            raise HydraulicInputError(
                f"[inflow] y1 = {_g(self.y1)} m and v1 = {_g(self.v1)} m/s overflow double "
                "precision in Belanger's y2, the energies or the loss; use depths and "
                "velocities of real flows (e.g. 1e-3 < y1 < 1e3 m)"
            ) from exc

    @property
    def froude(self) -> float:
        """Inflow Froude number ``F1 = v1 / sqrt(g y1)`` (dimensionless)."""
        return float(froude_number(self.v1, self.y1, self.g))

    @property
    def q(self) -> float:
        """Discharge per unit width ``y1 v1`` [m^2/s]."""
        return self.y1 * self.v1


@dataclass(frozen=True)
class Reservoir:
    """Still water behind a closed gate at x = 0, filling ``-length <= x <= 0`` (``[reservoir]``).

    The basin downstream of the gate starts dry, or holds still water ``basin_depth`` deep (at
    most the weir's height: the level the weir holds); the run opens the gate at t = 0.

    Attributes
    ----------
    length : float
        Reservoir length upstream of the gate [m], > 0.
    depth : float
        Still-water depth [m], > 0 (above the gate opening).
    basin_depth : float
        Still water in the basin at t = 0 [m], >= 0 (0: dry).
    """

    length: float
    depth: float
    basin_depth: float = 0.0

    def __post_init__(self) -> None:
        _real_fields(self, "[reservoir]", (("length", "m", {"gt": 0.0}),
                                           ("depth", "m", {"gt": 0.0}),
                                           ("basin_depth", "m", {"ge": 0.0})))


@dataclass(frozen=True)
class Gate:
    """A sluice gate (TOML ``[gate]``).

    Attributes
    ----------
    position : float
        x of the gate [m], ``0 <= position < channel length``; 0 with a reservoir (its
        downstream wall). TOML default 0.
    opening : float
        Height of the opening above the bed [m], > 0; at least ``y1`` (the stream under a gate
        is no thicker than the opening; a sharp-edged gate contracts it to about 0.61 opening,
        a streamlined lip hardly at all).
    """

    position: float
    opening: float

    def __post_init__(self) -> None:
        _real_fields(self, "[gate]", (("position", "m", {"ge": 0.0}),
                                      ("opening", "m", {"gt": 0.0})))


@dataclass(frozen=True)
class Control:
    """The downstream control at the channel end (TOML ``[control]``).

    Attributes
    ----------
    kind : {"depth", "tailgate", "weir"}
        ``"depth"``: a fixed tailwater depth; ``"tailgate"``: a tailwater depth adjusted
        during the run by a controller that holds the jump toe at ``target_toe``;
        ``"weir"``: a sharp-crested weir of ``height`` at the channel end.
    depth : float or None
        Tailwater depth [m] ("depth"), or its initial value ("tailgate"), > 0; None selects
        Belanger's conjugate depth y2 of the inflow (needs an ``[inflow]``). Not with "weir".
    height : float or None
        Weir crest height above the upstream bed level [m], > 0; required for and only
        allowed with "weir".
    target_toe : float or None
        x of the toe the tailgate holds [m], > 0 and inside the channel; required for and only
        allowed with "tailgate".
    """

    kind: str = "depth"
    depth: float | None = None
    height: float | None = None
    target_toe: float | None = None

    def __post_init__(self) -> None:
        _choice("[control]", "kind", self.kind, CONTROL_KINDS)
        _real_fields(self, "[control]", (("depth", "m", {"gt": 0.0}),
                                         ("height", "m", {"gt": 0.0}),
                                         ("target_toe", "m", {"gt": 0.0})), optional=True)
        allowed = {"depth": {"depth"}, "tailgate": {"depth", "target_toe"}, "weir": {"height"}}
        for key in ("depth", "height", "target_toe"):
            if getattr(self, key) is not None and key not in allowed[self.kind]:
                raise HydraulicInputError(
                    f"[control] {key} does not apply to kind = {self.kind!r} (allowed there: "
                    f"{', '.join(sorted(allowed[self.kind]))}); remove it"
                )
        if self.kind == "weir" and self.height is None:
            raise HydraulicInputError("[control] kind = 'weir' needs height (m), the crest height")
        if self.kind == "tailgate" and self.target_toe is None:
            raise HydraulicInputError(
                "[control] kind = 'tailgate' needs target_toe (m), the toe position it holds"
            )


@dataclass(frozen=True)
class Fluid:
    """Fluid properties and gravity (TOML ``[fluid]``).

    Attributes
    ----------
    rho : float
        Density [kg/m^3], > 0; default 1000 (water).
    nu : float
        Kinematic viscosity [m^2/s], > 0; default 1e-6 (water at 20 C).
    g : float
        Gravitational acceleration [m/s^2], > 0; default 9.81.
    """

    rho: float = 1000.0
    nu: float = 1.0e-6
    g: float = GRAVITY

    def __post_init__(self) -> None:
        _real_fields(self, "[fluid]", (("rho", "kg/m^3", {"gt": 0.0}),
                                       ("nu", "m^2/s", {"gt": 0.0}),
                                       ("g", "m/s^2", {"gt": 0.0})))


def _bed_dict(bed: Bed | ProfileBed) -> dict[str, Any]:
    if isinstance(bed, ProfileBed):
        # the points themselves, not the file: the case (and its key) is the geometry
        out_p: dict[str, Any] = {"shape": PROFILE, "points": [list(p) for p in bed.points]}
        if bed.curved:
            out_p["curved"] = list(bed.curved)
        return out_p
    if bed.is_smooth:
        return {"shape": "smooth"}
    out: dict[str, Any] = {"shape": bed.shape, "wavelength": bed.wavelength,
                           "amplitude": bed.amplitude}
    if bed.shape in ANGLED_SHAPES:
        out["side_angle_deg"] = bed.side_angle_deg
    out.update(start=bed.start, end=bed.end)
    return out


def _no_none(d: dict[str, Any]) -> dict[str, Any]:
    """TOML has no null: omitted keys are how a file says "default"."""
    return {k: v for k, v in d.items() if v is not None}


@dataclass(frozen=True)
class Scene:
    """The physical set-up of a hydraulic-jump case (SI, per unit width).

    Exactly one of ``inflow`` (a steady supercritical stream) and ``reservoir`` (still water
    behind a gate that opens at t = 0) is given.

    Attributes
    ----------
    name : str
        Case name (non-empty), e.g. for output folders and reports.
    channel : Channel
        Channel length and bed level.
    bed : Bed or ProfileBed
        Bed shape relative to the upstream bed; default smooth. Its segment must lie inside
        ``[0, channel.length]``; a profile (structure) bed downstream of the gate.
    fluid : Fluid
        Density, viscosity, gravity.
    control : Control
        Downstream control; default a fixed tailwater at Belanger's y2 (inflow scenes only).
    inflow : Inflow or None
        Supercritical inflow at x = 0.
    reservoir : Reservoir or None
        Still water upstream of the gate (needs ``gate``, at x = 0, opening below the
        still-water depth).
    gate : Gate or None
        Sluice gate; with an inflow its opening must be at least ``y1``.

    Raises
    ------
    HydraulicInputError
        For any inconsistent combination (see ``docs/scenes.md``, "Cross-checks").
    """

    name: str
    channel: Channel
    bed: Bed | ProfileBed = field(default_factory=Bed.smooth)
    fluid: Fluid = field(default_factory=Fluid)
    control: Control = field(default_factory=Control)
    inflow: Inflow | None = None
    reservoir: Reservoir | None = None
    gate: Gate | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise HydraulicInputError(f"name = {self.name!r} must be a non-empty string")
        checks: tuple[tuple[str, tuple[type, ...], bool], ...] = (
            ("channel", (Channel,), False), ("bed", (Bed, ProfileBed), False),
            ("fluid", (Fluid,), False), ("control", (Control,), False),
            ("inflow", (Inflow,), True), ("reservoir", (Reservoir,), True),
            ("gate", (Gate,), True))
        for attr, classes, optional in checks:
            value = getattr(self, attr)
            if not (isinstance(value, classes) or (optional and value is None)):
                others = "".join(f" (or a {c.__name__})" for c in classes[1:])
                raise HydraulicInputError(
                    f"Scene.{attr} must be a {classes[0].__name__}"
                    f"{' or None' if optional else ''}, got {type(value).__name__}{others}"
                )
        if (self.inflow is None) == (self.reservoir is None):
            raise HydraulicInputError(
                "give exactly one of [inflow] (a steady supercritical stream) and [reservoir] "
                f"(still water behind a gate), got {'both' if self.inflow else 'neither'}"
            )
        length = self.channel.length
        self._check_gate(length)
        if isinstance(self.bed, ProfileBed):
            self._check_profile(length)
        elif not self.bed.is_smooth:
            if self.bed.start < 0.0:
                raise HydraulicInputError(
                    f"[bed] start = {_g(self.bed.start)} m must be >= 0: the corrugations lie "
                    "in the channel, which starts at x = 0"
                )
            if self.bed.end > length * (1.0 + _END_TOL):
                raise HydraulicInputError(
                    f"[bed] end = {_g(self.bed.end)} m must be <= [channel] length = "
                    f"{_g(length)} m"
                )
            if self.inflow is not None and self.bed.amplitude > self.inflow.y1:
                raise HydraulicInputError(
                    f"[bed] amplitude = {_g(self.bed.amplitude)} m is deeper than the flow, "
                    f"[inflow] y1 = {_g(self.inflow.y1)} m: use 0 < amplitude <= y1 "
                    "(tc_over_y1 <= 1; the corrugated-bed experiments have 0.25-0.5)"
                )
        self._check_control(length)

    def _check_profile(self, length: float) -> None:
        """A profile bed lies between the gate (or x = 0) and the channel end."""
        bed = self.bed
        lo = self.gate.position if self.gate is not None else 0.0
        if bed.start < lo:
            where = f"the gate at x = {_g(lo)} m" if self.gate is not None else "x = 0"
            raise HydraulicInputError(
                f"[bed] the profile starts at x = {_g(bed.start)} m, upstream of {where}: it "
                "must lie in the channel downstream of the inflow section (move it with "
                "[bed] offset)"
            )
        if bed.end > length * (1.0 + _END_TOL):
            raise HydraulicInputError(
                f"[bed] the profile ends at x = {_g(bed.end)} m, beyond [channel] length = "
                f"{_g(length)} m (move it with [bed] offset or lengthen the channel)"
            )

    def _check_gate(self, length: float) -> None:
        gate = self.gate
        if self.inflow is not None:
            if self.inflow.g != self.fluid.g:
                raise HydraulicInputError(
                    f"Inflow.g = {_g(self.inflow.g)} m/s^2 differs from [fluid] g = "
                    f"{_g(self.fluid.g)} m/s^2; build the Inflow with g=fluid.g"
                )
            if gate is not None and gate.opening < self.inflow.y1:
                raise HydraulicInputError(
                    f"[gate] opening = {_g(gate.opening)} m is smaller than [inflow] y1 = "
                    f"{_g(self.inflow.y1)} m: the stream under a gate is at most as thick as "
                    "the opening (about 0.61 opening behind a sharp-edged gate)"
                )
            widest = self.inflow.y1 / GATE_CONTRACTION_MIN
            if gate is not None and gate.opening > widest * (1.0 + _END_TOL):
                raise HydraulicInputError(
                    f"[gate] opening = {_g(gate.opening)} m is above the water: the stream "
                    f"under a gate is at least {GATE_CONTRACTION_MIN:g} opening thick, so "
                    f"[inflow] y1 = {_g(self.inflow.y1)} m needs y1 <= opening <= "
                    f"{_g(widest)} m"
                )
        if self.reservoir is not None:
            if gate is None:
                raise HydraulicInputError(
                    "[reservoir] needs a [gate] (opening, m) that holds the still water at x = 0"
                )
            if gate.position != 0.0:
                raise HydraulicInputError(
                    f"[gate] position = {_g(gate.position)} m must be 0 with a [reservoir]: the "
                    "gate is the reservoir's downstream wall, at x = 0"
                )
            if gate.opening >= self.reservoir.depth:
                raise HydraulicInputError(
                    f"[gate] opening = {_g(gate.opening)} m must be < [reservoir] depth = "
                    f"{_g(self.reservoir.depth)} m, or the gate holds no water back"
                )
        if gate is not None and gate.position >= length:
            raise HydraulicInputError(
                f"[gate] position = {_g(gate.position)} m must be < [channel] length = "
                f"{_g(length)} m"
            )

    def _check_control(self, length: float) -> None:
        c = self.control
        if c.kind in ("depth", "tailgate"):
            if c.depth is None and self.inflow is None:
                raise HydraulicInputError(
                    f"[control] kind = {c.kind!r} needs depth (m) with a [reservoir]: the "
                    "default, Belanger's y2, needs an [inflow]"
                )
            if c.depth is not None and self.inflow is not None:
                yc = float(critical_depth(self.inflow.q, self.fluid.g))
                if c.depth <= yc:
                    raise HydraulicInputError(
                        f"[control] depth = {_g(c.depth)} m is not above the critical depth "
                        f"{_g(yc)} m of the inflow: the outflow would be supercritical and no "
                        "jump forms; raise it (Belanger's y2 is "
                        f"{_g(self.y2_belanger)} m)"
                    )
        self._check_drowning()
        if c.target_toe is not None:
            lo = self.gate.position if self.gate is not None else 0.0
            if not lo < c.target_toe < length:
                raise HydraulicInputError(
                    f"[control] target_toe = {_g(c.target_toe)} m must lie between the "
                    f"{'gate' if self.gate is not None else 'inflow section'} (x = {_g(lo)} m) "
                    f"and the channel end (x = {_g(length)} m)"
                )

    def _check_drowning(self) -> None:
        """A tailwater that drowns the gate: no free jump forms downstream of it."""
        c, gate = self.control, self.gate
        if self.reservoir is not None:
            # the still water drives the flow: a tailwater or weir as high stops it
            for key, value in (("depth", c.depth), ("height", c.height)):
                if value is not None and value >= self.reservoir.depth:
                    raise HydraulicInputError(
                        f"[control] {key} = {_g(value)} m must be < [reservoir] depth = "
                        f"{_g(self.reservoir.depth)} m: the tailwater would drown the gate "
                        "and no water would flow"
                    )
            hb = self.reservoir.basin_depth
            if hb > 0.0 and (c.kind != "weir" or c.height is None or hb > c.height):
                raise HydraulicInputError(
                    f"[reservoir] basin_depth = {_g(hb)} m needs a [control] weir at least as "
                    f"high (kind = {c.kind!r}, height = {c.height}): the weir holds the basin's "
                    "still water"
                )
            return
        if gate is None or self.inflow is None:
            return  # an open inflow section: a submerged jump there is accepted
        # The stream leaves the gate at y1; the jump can stand downstream of it only while
        # the tailwater is at most y1's conjugate depth (Belanger's y2; friction and
        # corrugations lower the depth needed). Above it, the jump is pushed against the
        # gate and drowns it (a submerged jump), and the given inflow no longer holds.
        y2 = self.y2_belanger
        if c.kind in ("depth", "tailgate") and c.depth is not None and \
                c.depth > y2 * (1.0 + _END_TOL):
            raise HydraulicInputError(
                f"[control] depth = {_g(c.depth)} m drowns the gate: above Belanger's "
                f"conjugate depth y2 = {_g(y2)} m of the stream under it the jump is pushed "
                f"against the gate; use {_g(float(critical_depth(self.inflow.q, self.fluid.g)))}"
                f" m < depth <= {_g(y2)} m"
            )
        if c.kind == "weir" and c.height is not None and c.height >= y2:
            raise HydraulicInputError(
                f"[control] height = {_g(c.height)} m drowns the gate: the water over the weir "
                f"stands above its crest, and a crest at or above Belanger's y2 = {_g(y2)} m "
                f"pushes the jump against the gate; use height < {_g(y2)} m"
            )

    # ----------------------------------------------------------------------------------------

    def _need_inflow(self, what: str) -> Inflow:
        if self.inflow is None:
            raise HydraulicInputError(
                f"scene {self.name!r} has a [reservoir], not a prescribed [inflow]: {what} is a "
                "result of the run, not an input"
            )
        return self.inflow

    @property
    def y1(self) -> float:
        """Inflow depth [m] (inflow scenes; a reservoir scene raises HydraulicInputError)."""
        return self._need_inflow("y1").y1

    @property
    def v1(self) -> float:
        """Inflow velocity [m/s] (inflow scenes only)."""
        return self._need_inflow("v1").v1

    @property
    def froude(self) -> float:
        """Inflow Froude number F1 (inflow scenes only)."""
        return self._need_inflow("F1").froude

    @property
    def q(self) -> float:
        """Discharge per unit width [m^2/s] (inflow scenes only)."""
        return self._need_inflow("q").q

    @property
    def y2_belanger(self) -> float:
        """Belanger's conjugate depth of the inflow [m] (smooth-bed theory; inflow scenes)."""
        inflow = self._need_inflow("y2")
        return belanger(inflow.y1, inflow.v1, self.fluid.g).y2

    @property
    def tailwater_depth(self) -> float:
        """Downstream depth [m]: ``control.depth`` if given, else Belanger's y2.

        For a weir this is Belanger's y2, the depth the weir should produce for a jump near the
        toe on a smooth bed; the weir itself sets the depth during the run.
        """
        if self.control.depth is not None:
            return self.control.depth
        return self.y2_belanger

    def jump_scene(self, manning: float = 0.0) -> Any:
        """The 1D model's :class:`reference.swe1d.jump.JumpScene` of this scene.

        Maps ``y1, v1, g``, the channel length, the tailwater (``control.depth``; None stays
        None = Belanger's y2) and, for a tailgate, ``target_toe`` as the initial toe.

        Parameters
        ----------
        manning : float
            Manning coefficient [s/m^(1/3)], not part of the scene (it lives in
            ``[numerics.swe1d] manning_n``; :meth:`Case.jump_scene` passes it).

        Returns
        -------
        reference.swe1d.jump.JumpScene

        Raises
        ------
        HydraulicInputError
            For what JumpScene cannot represent: a reservoir, a corrugated bed (it is
            horizontal and flat) or a weir (it has only a fixed tailwater depth); and for
            whatever JumpScene itself rejects (e.g. a tailwater above y2).
        """
        from reference.swe1d.jump import JumpScene  # the 1D package pulls in numba: load late

        inflow = self._need_inflow("the inflow of the 1D model")
        if isinstance(self.bed, ProfileBed):
            raise HydraulicInputError(
                f"scene {self.name!r}: the 1D JumpScene has a flat bed, not shape = 'profile' "
                "(a structure read from a file is modelled by SPH only)"
            )
        if not self.bed.is_smooth:
            raise HydraulicInputError(
                f"scene {self.name!r}: the 1D JumpScene has a flat bed, not shape = "
                f"{self.bed.shape!r}"
            )
        if self.control.kind == "weir":
            raise HydraulicInputError(
                f"scene {self.name!r}: the 1D JumpScene has a fixed tailwater depth, not a weir"
            )
        return JumpScene(y1=inflow.y1, v1=inflow.v1, tailwater=self.control.depth,
                         manning=manning, length=self.channel.length,
                         x_toe=self.control.target_toe, g=self.fluid.g)

    def to_dict(self) -> dict[str, Any]:
        """The scene as a TOML-shaped dict (defaults filled in, no None values).

        ``case_from_dict({**scene.to_dict(), ...})`` rebuilds an equal scene; the inflow is
        given as ``y1, v1`` and a smooth bed as ``{"shape": "smooth"}``.

        Returns
        -------
        dict
            ``{"name", "channel", "bed", "fluid", "control", "inflow" | "reservoir"[, "gate"]}``.
        """
        out: dict[str, Any] = {
            "name": self.name,
            "channel": {"length": self.channel.length, "bed_level": self.channel.bed_level},
            "bed": _bed_dict(self.bed),
            "fluid": {"rho": self.fluid.rho, "nu": self.fluid.nu, "g": self.fluid.g},
            "control": _no_none({"kind": self.control.kind, "depth": self.control.depth,
                                 "height": self.control.height,
                                 "target_toe": self.control.target_toe}),
        }
        if self.inflow is not None:
            out["inflow"] = {"y1": self.inflow.y1, "v1": self.inflow.v1}
        if self.reservoir is not None:
            out["reservoir"] = {"length": self.reservoir.length, "depth": self.reservoir.depth}
            if self.reservoir.basin_depth > 0.0:  # a dry basin's key stays what it was
                out["reservoir"]["basin_depth"] = self.reservoir.basin_depth
        if self.gate is not None:
            out["gate"] = {"position": self.gate.position, "opening": self.gate.opening}
        return out


# --------------------------------------------------------------------------------------------
# numerics
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SphNumerics:
    """Settings of the 2D SPH run (TOML ``[numerics.sph]``).

    Attributes
    ----------
    dx : float or None
        Particle spacing [m], > 0. Exactly one of ``dx`` and ``particles_per_y1`` is set;
        with neither, ``particles_per_y1 = 10``. A reservoir scene needs ``dx``.
    particles_per_y1 : float or None
        Particles across the inflow depth, ``y1 / dx``, >= 1 (scale-free resolution).
    viscosity : {"artificial", "sps", "eddy", "mixing_length"}
        Artificial viscosity alone; laminar viscosity with the SPS (Smagorinsky) closure; or
        the artificial viscosity with a uniform eddy viscosity ``eddy_coefficient * q`` (the
        flume only: the closure that mixes the wall jet under the roller, docs/flume.md); or
        the artificial viscosity with the mixing-length eddy viscosity nu_t = l_m^2 |S|
        (``"mixing_length"``, the flume only; :mod:`sph.engine.closures`).
    boundary : {"dynamic", "repulsive"}
        Dynamic boundary particles (Crespo et al. 2007) or repulsive ones (Monaghan & Kos
        1999, the paper's eq. 20): the bed and the gate of the flume (the reservoir
        release runs dynamic ones only).
    alpha : float
        Artificial-viscosity coefficient, >= 0; default 0.01.
    cfl : float
        CFL factor of the time step, in (0, 1]; default 0.2.
    t_end : float or None
        Simulated time [s], > 0 (with ``stop = "steady"``: the most); None lets the solver
        choose.
    average : float or None
        Length of the time-averaging window at the end of the run [s], > 0, <= t_end (with
        ``stop = "steady"``: the shortest window).
    stop : {"steady", "fixed"}
        When a flume run ends: once the jump has settled and the averaged y2 has converged
        (``"steady"``, :mod:`sph.measurement.stopping`, with ``t_end`` as the cap), or at ``t_end``
        (``"fixed"``). A reservoir release always runs to ``t_end``.
    output_every : float or None
        Interval between snapshots [s], > 0; None writes none.
    threads : int or None
        Numba threads, >= 1; None uses the Numba default.
    eddy_coefficient : float
        Eddy viscosity over the inflow's unit discharge q = y1 V1 (dimensionless, > 0;
        default 0.05, i.e. 0.0198 m^2/s at y1 = 0.1 m, F1 = 4); used by ``viscosity =
        "eddy"``.
    mls_every : int
        MLS density filter (the source paper's eqs. 13-18) every this many steps, >= 0;
        default 0 (off).
    wall_distance : {"crest_envelope", "bed"}
        What ``viscosity = "mixing_length"`` measures its wall distance d to on a corrugated
        bed: the nearer of the bed and its crest envelope (the default) or the bed alone
        (Prandtl's; docs/flume.md, "With resolution the corrugated effect shrinks"). Another
        closure refuses ``"bed"``.
    """

    dx: float | None = None
    particles_per_y1: float | None = None
    viscosity: str = "artificial"
    boundary: str = "dynamic"
    alpha: float = 0.01
    cfl: float = 0.2
    t_end: float | None = None
    average: float | None = None
    stop: str = "steady"
    output_every: float | None = None
    threads: int | None = None
    eddy_coefficient: float = 0.05
    mls_every: int = 0
    wall_distance: str = "crest_envelope"

    def __post_init__(self) -> None:
        where = "[numerics.sph]"
        if self.dx is not None and self.particles_per_y1 is not None:
            raise HydraulicInputError(f"{where} give dx or particles_per_y1, not both")
        if self.dx is None and self.particles_per_y1 is None:
            _set(self, "particles_per_y1", DEFAULT_PARTICLES_PER_Y1)
        _real_fields(self, where, (("dx", "m", {"gt": 0.0}),
                                   ("particles_per_y1", "", {"ge": 1.0}),
                                   ("t_end", "s", {"gt": 0.0}),
                                   ("average", "s", {"gt": 0.0}),
                                   ("output_every", "s", {"gt": 0.0})), optional=True)
        _real_fields(self, where, (("alpha", "", {"ge": 0.0}),
                                   ("eddy_coefficient", "", {"gt": 0.0}),
                                   ("cfl", "", {"gt": 0.0, "le": 1.0})))
        _choice(where, "viscosity", self.viscosity, SPH_VISCOSITIES)
        _choice(where, "boundary", self.boundary, SPH_BOUNDARIES)
        _choice(where, "stop", self.stop, SPH_STOPS)
        _choice(where, "wall_distance", self.wall_distance, WALL_DISTANCES)
        if self.wall_distance != WALL_DISTANCES[0] and self.viscosity != "mixing_length":
            raise HydraulicInputError(
                f"{where} wall_distance = {self.wall_distance!r} is the mixing length's "
                f"(viscosity = 'mixing_length'), not viscosity = {self.viscosity!r}'s")
        if self.threads is not None:
            _int(where, "threads", self.threads, 1)
        _int(where, "mls_every", self.mls_every, 0)
        if self.average is not None and self.t_end is not None and self.average > self.t_end:
            raise HydraulicInputError(
                f"{where} average = {_g(self.average)} s must be <= t_end = {_g(self.t_end)} s"
            )

    def resolve_dx(self, y1: float) -> float:
        """Particle spacing [m]: ``dx``, or ``y1 / particles_per_y1``.

        Parameters
        ----------
        y1 : float
            Inflow depth [m], > 0 (unused when ``dx`` is set).

        Returns
        -------
        float
            Spacing [m].
        """
        if self.dx is not None:
            return self.dx
        assert self.particles_per_y1 is not None  # set in __post_init__
        return validated_real("resolve_dx:", "y1", y1, "m", gt=0.0) / self.particles_per_y1

    def to_dict(self) -> dict[str, Any]:
        """TOML-shaped dict of the set fields (None omitted)."""
        return _no_none({k: getattr(self, k) for k in self.__dataclass_fields__})


@dataclass(frozen=True)
class Swe1dNumerics:
    """Settings of the 1D shallow-water run (TOML ``[numerics.swe1d]``).

    Attributes
    ----------
    cells : int
        Number of cells, >= 10; default 400.
    courant : float
        Courant number, in (0, 1]; default 0.5.
    manning_n : float
        Manning coefficient of the bed [s/m^(1/3)], >= 0; default 0 (frictionless). Kept here
        because only the 1D model parametrises friction this way; SPH resolves it.
    """

    cells: int = 400
    courant: float = 0.5
    manning_n: float = 0.0

    def __post_init__(self) -> None:
        where = "[numerics.swe1d]"
        _int(where, "cells", self.cells, 10)
        _real_fields(self, where, (("courant", "", {"gt": 0.0, "le": 1.0}),
                                   ("manning_n", "s/m^(1/3)", {"ge": 0.0})))

    def to_dict(self) -> dict[str, Any]:
        """TOML-shaped dict of the fields."""
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


# --------------------------------------------------------------------------------------------
# the case
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Case:
    """A scene with the numerics of each method.

    Attributes
    ----------
    scene : Scene
        The physical set-up.
    sph : SphNumerics
        SPH settings; a reservoir scene needs ``dx``; the spacing must resolve ``y1`` and
        the corrugation depth (``dx <= y1``, ``dx <= t_c``).
    swe1d : Swe1dNumerics
        1D settings.
    """

    scene: Scene
    sph: SphNumerics = field(default_factory=SphNumerics)
    swe1d: Swe1dNumerics = field(default_factory=Swe1dNumerics)

    def __post_init__(self) -> None:
        for attr, cls in (("scene", Scene), ("sph", SphNumerics), ("swe1d", Swe1dNumerics)):
            value = getattr(self, attr)
            if not isinstance(value, cls):
                raise HydraulicInputError(
                    f"Case.{attr} must be a {cls.__name__}, got {type(value).__name__}"
                )
        if self.scene.reservoir is not None and self.sph.dx is None:
            raise HydraulicInputError(
                "[numerics.sph] dx (m) is required with a [reservoir]: particles_per_y1 needs "
                "the inflow depth y1 of an [inflow]"
            )
        dx = self.dx
        if self.scene.inflow is not None and dx > self.scene.y1:
            raise HydraulicInputError(
                f"[numerics.sph] dx = {_g(dx)} m exceeds [inflow] y1 = {_g(self.scene.y1)} m: "
                "less than one particle across the inflow; use dx <= y1 (default y1 / 10)"
            )
        bed = self.scene.bed
        if isinstance(bed, ProfileBed):
            if dx > bed.relief:
                raise HydraulicInputError(
                    f"[numerics.sph] dx = {_g(dx)} m exceeds the height of the [bed] profile "
                    f"({_g(bed.relief)} m from its lowest to its highest point, z = 0 "
                    "included): the structure would be less than one particle high; use dx <= "
                    f"{_g(bed.relief)} m"
                )
        elif not bed.is_smooth and dx > bed.amplitude:
            raise HydraulicInputError(
                f"[numerics.sph] dx = {_g(dx)} m exceeds [bed] amplitude = "
                f"{_g(bed.amplitude)} m: the corrugations would be less than one particle "
                f"deep; use dx <= {_g(bed.amplitude)} m"
            )
        elif not bed.is_smooth and dx * MIN_PARTICLES_PER_WAVELENGTH > bed.wavelength * (
                1.0 + _END_TOL):
            raise HydraulicInputError(
                f"[numerics.sph] dx = {_g(dx)} m is too coarse for [bed] wavelength = "
                f"{_g(bed.wavelength)} m: use dx <= wavelength / "
                f"{MIN_PARTICLES_PER_WAVELENGTH:g} = "
                f"{_g(bed.wavelength / MIN_PARTICLES_PER_WAVELENGTH)} m (at least "
                f"{MIN_PARTICLES_PER_WAVELENGTH:g} particles per wavelength)"
            )

    @property
    def dx(self) -> float:
        """SPH particle spacing [m] (``sph.dx`` or ``y1 / sph.particles_per_y1``)."""
        if self.sph.dx is not None:
            return self.sph.dx
        return self.sph.resolve_dx(self.scene.y1)

    def jump_scene(self) -> Any:
        """:meth:`Scene.jump_scene` with ``[numerics.swe1d] manning_n``."""
        return self.scene.jump_scene(manning=self.swe1d.manning_n)

    def to_dict(self) -> dict[str, Any]:
        """The whole case as a TOML-shaped dict; ``case_from_dict(case.to_dict()) == case``.

        Returns
        -------
        dict
            :meth:`Scene.to_dict` plus ``"numerics": {"sph": {...}, "swe1d": {...}}``.
        """
        return {**self.scene.to_dict(),
                "numerics": {"sph": self.sph.to_dict(), "swe1d": self.swe1d.to_dict()}}

    def key(self) -> str:
        """Stable cache key: sha256 hex digest of the canonical JSON of :meth:`to_dict`.

        Canonical: sorted keys, no whitespace, ASCII, floats in Python's shortest round-trip
        form (the same on every platform), ints only for integer fields (the loader turns
        TOML ``6`` into ``6.0`` for a float field, so both spellings give one key).

        Returns
        -------
        str
            64 hexadecimal characters.
        """
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"),
                          ensure_ascii=True, allow_nan=False)
        return hashlib.sha256(text.encode("ascii")).hexdigest()


# --------------------------------------------------------------------------------------------
# the loader
# --------------------------------------------------------------------------------------------

_MISSING = object()

_KEYS: dict[str, tuple[str, ...]] = {
    "": ("name", "channel", "inflow", "reservoir", "bed", "gate", "control", "fluid",
         "numerics"),
    "channel": ("length", "length_over_y1", "bed_level"),
    "inflow": ("y1", "v1", "F1", "q"),
    "reservoir": ("length", "depth", "basin_depth"),
    "bed": ("shape", "wavelength", "s_over_tc", "amplitude", "tc_over_y1", "side_angle_deg",
            "start", "end", "file", "points", "curved", "offset", "group"),
    "gate": ("position", "opening"),
    "control": ("kind", "depth", "height", "target_toe"),
    "fluid": ("rho", "nu", "g"),
    "numerics": ("sph", "swe1d"),
    "numerics.sph": tuple(SphNumerics.__dataclass_fields__),
    "numerics.swe1d": tuple(Swe1dNumerics.__dataclass_fields__),
}


class _Table:
    """One TOML table: unknown keys rejected on construction, typed getters."""

    def __init__(self, name: str, raw: Any) -> None:
        self.name = name
        self.where = f"[{name}] " if name else ""  # message prefix; top-level keys have none
        if not isinstance(raw, dict):
            what = f"[{name}]" if name else "the case"
            raise HydraulicInputError(f"{what} must be a table, got {type(raw).__name__}")
        allowed = _KEYS[name]
        unknown = [k for k in raw if k not in allowed]
        if unknown:
            where = f" in [{name}]" if name else " at the top level"
            raise HydraulicInputError(
                f"unknown key{'s' if len(unknown) > 1 else ''} "
                f"{', '.join(repr(k) for k in unknown)}{where}; allowed keys: {', '.join(allowed)}"
            )
        self.raw: dict[str, Any] = raw

    def __contains__(self, key: str) -> bool:
        return key in self.raw

    def real(self, key: str, unit: str = "", default: Any = _MISSING, **bounds: float) -> Any:
        """A finite real (as float) within ``bounds``; ``default`` if absent, else required."""
        if key not in self.raw:
            if default is _MISSING:
                raise HydraulicInputError(f"{self.where}{key} ({unit or '-'}) is required")
            return default
        return validated_real(self.where.strip(), key, self.raw[key], unit, **bounds)

    def string(self, key: str, default: Any = _MISSING) -> Any:
        if key not in self.raw:
            if default is _MISSING:
                raise HydraulicInputError(f"{self.where}{key} is required")
            return default
        value = self.raw[key]
        if not isinstance(value, str):
            raise HydraulicInputError(f"{self.where}{key} = {value!r} must be a string")
        return value

    def one_of(self, keys: tuple[str, ...], required: bool = True) -> str | None:
        """The one key of ``keys`` that is present (error if several, or none when required)."""
        given = [k for k in keys if k in self.raw]
        if len(given) > 1 or (required and not given):
            raise HydraulicInputError(
                f"{self.where}give exactly one of {', '.join(keys)}, got "
                f"{', '.join(given) if given else 'none'}"
            )
        return given[0] if given else None

    def sub(self, key: str) -> _Table:
        """A nested table; an empty one if absent."""
        name = f"{self.name}.{key}" if self.name else key
        return _Table(name, self.raw.get(key, {}))


def load_case(path: str | Path) -> Case:
    """Read a case file (TOML) into a validated :class:`Case`.

    Parameters
    ----------
    path : str or Path
        The ``.toml`` file.

    Returns
    -------
    Case

    Raises
    ------
    HydraulicInputError
        If the file cannot be read or parsed, has unknown keys, or any value is invalid; the
        message starts with the path and names the table and key.
    """
    source = str(path)
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as exc:
        raise HydraulicInputError(f"{source}: cannot read the case file ({exc.strerror})") from exc
    except tomllib.TOMLDecodeError as exc:
        raise HydraulicInputError(f"{source}: not valid TOML: {exc}") from exc
    except UnicodeDecodeError as exc:  # TOML is UTF-8 text
        raise HydraulicInputError(f"{source}: not valid TOML: not UTF-8 text (byte "
                                  f"{exc.start})") from exc
    return case_from_dict(data, source=source, base_dir=Path(path).parent)


def case_from_dict(d: dict[str, Any], source: str = "<dict>",
                   base_dir: str | Path | None = None) -> Case:
    """Build a validated :class:`Case` from a TOML-shaped dict.

    Parameters
    ----------
    d : dict
        Top-level keys ``name`` and the tables ``channel``, ``inflow`` | ``reservoir``,
        ``bed``, ``gate``, ``control``, ``fluid``, ``numerics`` (``sph``, ``swe1d``); see
        ``docs/scenes.md``.
    source : str
        Where ``d`` came from, the prefix of every error message (a file name).
    base_dir : str or Path, optional
        Folder against which a relative ``[bed] file`` is resolved (:func:`load_case` passes
        the case file's folder); default the current directory.

    Returns
    -------
    Case

    Raises
    ------
    HydraulicInputError
        ``"<source>: [table] key ..."`` for an unknown key (listing the allowed ones), a
        missing required key, a wrong type, a non-finite or out-of-range value, or an
        inconsistent combination.
    """
    try:
        return _build(d, Path(base_dir) if base_dir is not None else Path())
    except InputError as exc:  # a bed file's error keeps its class, the source prefixed
        raise type(exc)(f"{source}: {exc}") from exc


def _build(d: dict[str, Any], base_dir: Path) -> Case:
    top = _Table("", d)
    name = top.string("name")
    fl = top.sub("fluid")
    fluid = Fluid(rho=fl.real("rho", "kg/m^3", Fluid.rho), nu=fl.real("nu", "m^2/s", Fluid.nu),
                  g=fl.real("g", "m/s^2", Fluid.g))

    if ("inflow" in top) == ("reservoir" in top):
        raise HydraulicInputError(
            "give exactly one of [inflow] (a steady supercritical stream) and [reservoir] "
            f"(still water behind a gate), got {'both' if 'inflow' in top else 'neither'}"
        )
    inflow = _inflow(top.sub("inflow"), fluid.g) if "inflow" in top else None
    reservoir = None
    if "reservoir" in top:
        rs = top.sub("reservoir")
        reservoir = Reservoir(length=rs.real("length", "m"), depth=rs.real("depth", "m"),
                              basin_depth=rs.real("basin_depth", "m", 0.0, ge=0.0))
    y1 = inflow.y1 if inflow is not None else None

    ch = top.sub("channel") if "channel" in top else None
    if ch is None:
        raise HydraulicInputError("[channel] is required (length or length_over_y1)")
    if ch.one_of(("length", "length_over_y1")) == "length":
        length = ch.real("length", "m")
    else:
        length = _scaled(ch, "length_over_y1", y1)
    channel = Channel(length=length, bed_level=ch.real("bed_level", "m", 0.0))

    gate = None
    if "gate" in top:
        gt = top.sub("gate")
        gate = Gate(position=gt.real("position", "m", 0.0), opening=gt.real("opening", "m"))

    bed = _bed(top.sub("bed"), y1, gate, channel, base_dir) if "bed" in top else SMOOTH

    ct = top.sub("control")
    control = Control(kind=ct.string("kind", "depth"), depth=ct.real("depth", "m", None),
                      height=ct.real("height", "m", None),
                      target_toe=ct.real("target_toe", "m", None))

    scene = Scene(name=name, channel=channel, bed=bed, fluid=fluid, control=control,
                  inflow=inflow, reservoir=reservoir, gate=gate)

    nm = top.sub("numerics")
    sp, sw = nm.sub("sph"), nm.sub("swe1d")
    if "threads" in sp:  # a given key is an integer (None, "default", is not a TOML value)
        _int("[numerics.sph]", "threads", sp.raw["threads"], 1)
    sph = SphNumerics(**{k: (sp.raw[k] if k in ("viscosity", "boundary", "stop", "threads",
                                                "mls_every", "wall_distance")
                             else sp.real(k))
                         for k in sp.raw})
    swe1d = Swe1dNumerics(**{k: (sw.raw[k] if k == "cells" else sw.real(k)) for k in sw.raw})
    return Case(scene=scene, sph=sph, swe1d=swe1d)


def _scaled(tbl: _Table, key: str, y1: float | None) -> float:
    """A length given in units of y1 (Froude similarity); needs an inflow."""
    if y1 is None:
        raise HydraulicInputError(
            f"{tbl.where}{key} needs an [inflow] (a reservoir scene has no y1); give the "
            "dimensional key instead"
        )
    return tbl.real(key, "", gt=0.0) * y1


def _inflow(tbl: _Table, g: float) -> Inflow:
    y1 = tbl.real("y1", "m", gt=0.0)
    given = tbl.one_of(("v1", "F1", "q"))
    if given == "v1":
        v1 = tbl.real("v1", "m/s", gt=0.0)
    elif given == "F1":
        v1 = float(velocity_from_froude(tbl.real("F1", "", gt=1.0), y1, g))
    else:
        v1 = tbl.real("q", "m^2/s", gt=0.0) / y1
    return Inflow(y1=y1, v1=v1, g=g)


_PROFILE_KEYS = ("file", "points", "curved", "offset", "group")


def _bed(tbl: _Table, y1: float | None, gate: Gate | None, channel: Channel,
         base_dir: Path) -> Bed | ProfileBed:
    shape = tbl.string("shape")
    if shape == PROFILE:
        return _profile_bed(tbl, base_dir)
    if shape not in SHAPES:
        raise HydraulicInputError(
            f"[bed] shape = {shape!r} is not a bed shape; use one of "
            f"{', '.join((*SHAPES, PROFILE))}"
        )
    profile_keys = [k for k in _PROFILE_KEYS if k in tbl]
    if profile_keys:
        raise HydraulicInputError(
            f"[bed] {', '.join(profile_keys)} applies only to shape = 'profile', not to "
            f"shape = {shape!r}; remove {'it' if len(profile_keys) == 1 else 'them'}"
        )
    if shape == "smooth":
        extra = [k for k in tbl.raw if k != "shape"]
        if extra:
            raise HydraulicInputError(
                f"[bed] shape = 'smooth' takes no other keys, got {', '.join(extra)}"
            )
        return SMOOTH
    if "side_angle_deg" in tbl and shape not in ANGLED_SHAPES:
        raise HydraulicInputError(
            f"[bed] side_angle_deg applies only to {' and '.join(ANGLED_SHAPES)} beds, not to "
            f"shape = {shape!r}; remove it"
        )
    if tbl.one_of(("amplitude", "tc_over_y1")) == "amplitude":
        amplitude = tbl.real("amplitude", "m", gt=0.0)
    else:
        amplitude = _scaled(tbl, "tc_over_y1", y1)
    if tbl.one_of(("wavelength", "s_over_tc")) == "wavelength":
        wavelength = tbl.real("wavelength", "m", gt=0.0)
    else:
        wavelength = tbl.real("s_over_tc", "", gt=0.0) * amplitude
    start = tbl.real("start", "m", gate.position if gate is not None else 0.0)
    end = tbl.real("end", "m", channel.length)
    if end > channel.length:
        # checked before Bed shortens end, so a too-long segment is reported as typed
        raise HydraulicInputError(
            f"[bed] end = {_g(end)} m must be <= [channel] length = {_g(channel.length)} m"
        )
    return Bed(shape=shape, wavelength=wavelength, amplitude=amplitude,
               side_angle_deg=tbl.real("side_angle_deg", "degrees", 45.0), start=start, end=end)



def _profile_bed(tbl: _Table, base_dir: Path) -> ProfileBed:
    """``[bed] shape = "profile"``: a polyline from ``file`` or ``points``, moved by ``offset``."""
    extra = [k for k in tbl.raw if k not in ("shape", *_PROFILE_KEYS)]
    if extra:
        raise HydraulicInputError(
            f"[bed] shape = 'profile' takes no {', '.join(extra)} (its keys: "
            f"{', '.join(_PROFILE_KEYS)}); remove {'it' if len(extra) == 1 else 'them'}"
        )
    offset = tbl.real("offset", "m", 0.0)
    if tbl.one_of(("file", "points")) == "file":
        if "curved" in tbl:
            raise HydraulicInputError(
                "[bed] curved goes with points, not with file (a file's curves are read from it)")
        file = tbl.string("file")
        group = tbl.string("group", None)
        path = Path(file)
        if not path.is_absolute():
            path = base_dir / path
        return ProfileBed.from_file(path, offset=offset, group=group, name=f"[bed] file = {file!r}")
    if "group" in tbl:
        raise HydraulicInputError("[bed] group goes with file (a gmsh physical group), not points")
    points = tbl.raw["points"]
    curved = tbl.raw.get("curved", ())
    if not isinstance(points, list) or not all(
            isinstance(p, list) and len(p) == 2 for p in points):
        raise HydraulicInputError(
            f"[bed] points = {points!r} must be a list of [x, z] pairs (m)")
    for p in points:
        for v in p:
            validated_real("[bed]", "points", v, "m")
    if not isinstance(curved, list | tuple) or not all(isinstance(c, bool) for c in curved):
        raise HydraulicInputError(f"[bed] curved = {curved!r} must be a list of booleans")
    try:
        bed = ProfileBed(points=tuple(tuple(p) for p in points), curved=tuple(curved))
    except InputError as exc:
        msg = str(exc)
        raise type(exc)(msg if msg.startswith("[bed]") else f"[bed] points: {msg}") from exc
    if offset == 0.0:
        return bed
    assert bed.start is not None and bed.end is not None  # set in __post_init__
    return replace(bed, start=bed.start + offset, end=bed.end + offset)
