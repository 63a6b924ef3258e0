"""Bed and structure profiles from files: CSV, or gmsh's .geo / .msh / .step (optional extra).

A profile is the 2D bed surface of a channel section, a polyline ``(x, z)`` in metres with x
downstream and z up, relative to the upstream bed (:class:`reference.bed.ProfileBed` places it
in the channel). Formats:

``.csv``
    Two columns x, z [m], one vertex per row in order along the surface; a header row, blank
    lines and ``#`` comment lines are allowed. A vertical face is two rows with equal x. A file
    written from downstream to upstream is reversed. No gmsh needed.
``.geo``, ``.msh``, ``.step`` / ``.stp``
    Read with the gmsh Python API (``pip install -e '.[gmsh]'``; imported only here, so the
    built-in bed shapes and CSV profiles never need it). The drawing is 2D: in gmsh's plane
    z = 0 (x along the channel, y up) or in the plane y = 0 (x along, z up). .geo and .msh
    coordinates are metres; a STEP file carries its unit, which OpenCASCADE converts to
    metres. Straight edges (gmsh type ``Line``) give their two end vertices exactly; curved
    edges (circles, splines, ...) are sampled along gmsh's parametrisation with chords of at
    most ``max_chord`` (and at least 64 chords per edge), their end vertices exact. A .msh has
    no CAD curves: its 1D elements (line elements on the curves) are the polyline.

Which curve is the bed. If the file has a physical group named ``group`` (default ``"bed"``),
only its curves are used (a group of surfaces contributes their boundary curves); otherwise
every curve of the model. The bed is the *upper envelope* of those curves over x: at every x the
highest curve, i.e. the wetted top surface of structures drawn as closed shapes (an end sill as
a rectangle, baffle blocks, a drop), with the flat bed ``z = 0`` outside the drawing and in gaps
between shapes. Where the envelope steps (a sill's upstream face), the face must be drawn: a
vertical edge covering the whole step. A step that is not drawn means the surface passes over
open space, i.e. an overhang (a leaning face, a T-shaped block), a shape floating above the
floor, or a missing face, and is rejected with the x where it happens; so is a vertical edge
standing alone above the surface (a wall of zero thickness). An overhang in a CSV (x
decreasing along the surface) is rejected likewise.

Errors are :class:`reference.errors.InputError` with one-line messages that start
with the file, e.g. ``sill.geo: overhang at x = 0.1 m: ...``.
"""

from __future__ import annotations

import contextlib
import csv
import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from reference.bed import checked_profile
from reference.errors import InputError

__all__ = ["DEFAULT_GROUP", "GMSH_SUFFIXES", "SUFFIXES", "load_profile", "read_profile",
           "upper_envelope"]

GMSH_SUFFIXES: tuple[str, ...] = (".geo", ".msh", ".step", ".stp")
SUFFIXES: tuple[str, ...] = (".csv", *GMSH_SUFFIXES)
DEFAULT_GROUP = "bed"
GMSH_HINT = "install the optional extra: pip install -e '.[gmsh]' (or give the profile as a .csv)"

FLOOR = 0.0  # the flat bed outside the drawing and between its shapes [m]
# Coordinates within this fraction of the drawing's size are equal (one vertex, one x, one
# vertical face): far below any drawn feature, far above the round-off of CAD coordinates and
# of a unit conversion (~1e-16 relative).
_TOL = 1e-9
# Default largest chord of a sampled curved edge, a fraction of the drawing's size: 1e-3 keeps
# the chord's sagitta on a circle of radius r at (1e-3 size)^2 / (8 r), below 1e-6 of the size
# for any radius > size / 8; at least _MIN_CHORDS and at most _MAX_CHORDS per edge.
_CHORD_FRACTION = 1e-3
_MIN_CHORDS = 64
_MAX_CHORDS = 20_000
_LENGTH_SAMPLES = 256  # chords of the first pass that estimates a curved edge's length


# --------------------------------------------------------------------------------------------
# the public readers
# --------------------------------------------------------------------------------------------


def load_profile(path: str | Path, *, group: str | None = None, max_chord: float | None = None,
                 name: str | None = None) -> NDArray[np.float64]:
    """Read a 2D bed/structure profile from a .csv, .geo, .msh or .step/.stp file.

    Parameters
    ----------
    path : str or Path
        The file; the format follows its suffix (module docstring).
    group : str, optional
        Physical group of the bed curves (gmsh formats). None: ``"bed"`` if the file has a
        group of that name, else all curves; a name given here must exist.
    max_chord : float, optional
        Largest chord [m] of a sampled curved edge (gmsh formats, > 0); default 1e-3 of the
        drawing's size.
    name : str, optional
        How the file is named at the start of error messages (default: ``path``).

    Returns
    -------
    ndarray, shape (n, 2)
        Vertices ``(x, z)`` [m] in order along the surface: x non-decreasing, a vertical face is
        two consecutive vertices with equal x, corners exact, collinear straight vertices
        dropped. For gmsh formats the polyline starts and ends on the floor ``z = 0``.

    Raises
    ------
    InputError
        If the file is missing or unreadable, has an unsupported suffix, holds no profile, has
        an overhang or a zero-thickness wall, or needs gmsh and gmsh is not installed.
    """
    return read_profile(path, group=group, max_chord=max_chord, name=name)[0]


def read_profile(path: str | Path, *, group: str | None = None, max_chord: float | None = None,
                 name: str | None = None) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """:func:`load_profile` with, per segment, whether it is a chord of a curved edge.

    Parameters
    ----------
    path, group, max_chord, name
        As :func:`load_profile`.

    Returns
    -------
    points : ndarray, shape (n, 2)
        As :func:`load_profile`.
    curved : ndarray of bool, shape (n - 1,)
        True for a chord of a sampled curved edge (gmsh formats), which
        :meth:`reference.bed.ProfileBed.profile` resamples to the particle spacing; False for
        a straight segment (all of a CSV or a .msh).
    """
    where = str(path) if name is None else name
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in SUFFIXES:
        raise InputError(
            f"{where}: unsupported file type {p.suffix or '(no suffix)'!r}; a profile is a "
            f"{', '.join(SUFFIXES[:-1])} or {SUFFIXES[-1]} file")
    if not p.is_file():
        raise InputError(f"{where}: no such file ({p.resolve()})")
    try:
        with open(p, "rb"):
            pass
    except OSError as exc:
        raise InputError(f"{where}: cannot read the file ({exc.strerror})") from exc
    if max_chord is not None and not (
            isinstance(max_chord, int | float) and math.isfinite(max_chord) and max_chord > 0):
        raise InputError(f"{where}: max_chord = {max_chord!r} must be > 0 (m)")
    if suffix == ".csv":
        pts = _read_csv(p, where)
        return checked_profile(pts, where=where)
    segments, curved = _gmsh_segments(p, suffix, group, max_chord, where)
    pts, flags = upper_envelope(segments, curved, where=where)
    return checked_profile(pts, flags, where=where)


# --------------------------------------------------------------------------------------------
# CSV
# --------------------------------------------------------------------------------------------


def _read_csv(path: Path, where: str) -> NDArray[np.float64]:
    """Rows ``x, z`` of a CSV profile (header, blank and ``#`` lines skipped), shape (n, 2)."""
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{where}: cannot read the CSV file ({exc})") from exc
    pts: list[tuple[float, float]] = []
    header_allowed = True
    for line, row in enumerate(rows, start=1):
        cells = [c.strip() for c in row]
        if not any(cells) or cells[0].startswith("#"):
            continue
        if len(cells) != 2:
            raise InputError(
                f"{where}: line {line} has {len(cells)} columns; a profile CSV has two, x and z "
                "(m)")
        try:
            x, z = float(cells[0]), float(cells[1])
        except ValueError as exc:
            if header_allowed:  # the first row may name the columns
                header_allowed = False
                continue
            raise InputError(
                f"{where}: line {line}: {','.join(cells)!r} is not two numbers x, z (m)") from exc
        header_allowed = False
        if not (math.isfinite(x) and math.isfinite(z)):
            raise InputError(f"{where}: line {line}: x, z must be finite, got {x}, {z}")
        pts.append((x, z))
    if not pts:
        raise InputError(f"{where}: the file holds no profile points (rows x, z in m)")
    return np.array(pts, dtype=np.float64)


# --------------------------------------------------------------------------------------------
# gmsh
# --------------------------------------------------------------------------------------------


@contextlib.contextmanager
def _gmsh_model(where: str, suffix: str) -> Iterator[Any]:
    """gmsh, initialised if needed, with a fresh current model; everything restored after."""
    try:
        import gmsh
    except (ImportError, OSError) as exc:  # OSError: the package is there, its library is not
        raise InputError(f"{where}: reading a {suffix} file needs gmsh; "
                         f"{GMSH_HINT}") from exc
    own = not gmsh.isInitialized()
    if own:
        gmsh.initialize(readConfigFiles=False, interruptible=False)
    previous = gmsh.model.getCurrent() if gmsh.model.list() else None
    terminal = gmsh.option.getNumber("General.Terminal")
    unit = gmsh.option.getString("Geometry.OCCTargetUnit")
    gmsh.option.setNumber("General.Terminal", 0)
    # STEP files carry a unit (CAD writes mm); have OpenCASCADE convert to metres
    gmsh.option.setString("Geometry.OCCTargetUnit", "M")
    try:
        yield gmsh
    finally:
        with contextlib.suppress(Exception):
            if gmsh.model.list():
                gmsh.model.remove()
        if own:
            gmsh.finalize()
        else:
            gmsh.option.setNumber("General.Terminal", terminal)
            gmsh.option.setString("Geometry.OCCTargetUnit", unit)
            if previous is not None and previous in gmsh.model.list():
                gmsh.model.setCurrent(previous)


def _gmsh_segments(path: Path, suffix: str, group: str | None, max_chord: float | None,
                   where: str) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """All curve segments of the file as (m, 4) ``[xa, za, xb, zb]`` and their curved flags."""
    with _gmsh_model(where, suffix) as gmsh:
        try:
            gmsh.open(str(path))
        except Exception as exc:  # gmsh raises a bare Exception with its last error
            raise InputError(f"{where}: gmsh cannot read it: {exc}") from exc
        curves = _bed_curves(gmsh, group, where)
        if not curves:
            raise InputError(f"{where}: the file has no curves (no 1D entities)")
        box = np.array(gmsh.model.getBoundingBox(-1, -1), dtype=np.float64)
        size = float(np.max(box[3:] - box[:3]))
        if not (math.isfinite(size) and size > 0.0):
            raise InputError(f"{where}: the geometry has no extent")
        chord = max_chord if max_chord is not None else _CHORD_FRACTION * size
        nodes: dict[int, NDArray[np.float64]] | None = None
        polys: list[NDArray[np.float64]] = []
        flags: list[bool] = []
        for tag in curves:
            kind = gmsh.model.getType(1, tag)
            if kind == "Discrete" or suffix == ".msh":
                if nodes is None:
                    tags, coords, _ = gmsh.model.mesh.getNodes()
                    nodes = dict(zip(tags.tolist(), coords.reshape(-1, 3), strict=True))
                for seg in _mesh_segments(gmsh, tag, nodes, where):
                    polys.append(seg)
                    flags.append(False)
            elif kind == "Line":
                polys.append(_curve_ends(gmsh, tag))
                flags.append(False)
            else:
                polys.append(_sample_curve(gmsh, tag, chord, size))
                flags.append(True)
    xyz = np.concatenate(polys)
    tol = _TOL * size
    if np.all(np.abs(xyz[:, 2]) <= tol):
        plane = (0, 1)  # drawn in gmsh's x-y plane: y is up
    elif np.all(np.abs(xyz[:, 1]) <= tol):
        plane = (0, 2)  # drawn in the x-z plane
    else:
        raise InputError(
            f"{where}: not a 2D drawing: the curves leave both the plane z = 0 and the plane "
            "y = 0 (draw the profile in x-y with y up, or in x-z)")
    segs: list[NDArray[np.float64]] = []
    seg_flags: list[NDArray[np.bool_]] = []
    for poly, curved in zip(polys, flags, strict=True):
        p2 = poly[:, plane]
        segs.append(np.hstack([p2[:-1], p2[1:]]))
        seg_flags.append(np.full(p2.shape[0] - 1, curved))
    return np.concatenate(segs), np.concatenate(seg_flags)


def _bed_curves(gmsh: Any, group: str | None, where: str) -> list[int]:
    """Tags of the curves that make the bed: those of the physical group, else all."""
    wanted = DEFAULT_GROUP if group is None else group
    groups = gmsh.model.getPhysicalGroups()
    named = [(d, t) for d, t in groups if gmsh.model.getPhysicalName(d, t) == wanted]
    if not named:
        if group is not None:
            names = sorted({gmsh.model.getPhysicalName(d, t) for d, t in groups} - {""})
            raise InputError(
                f"{where}: no physical group named {group!r} (groups: "
                f"{', '.join(repr(n) for n in names) if names else 'none'})")
        return [t for _, t in gmsh.model.getEntities(1)]
    tags: set[int] = set()
    for dim, tag in named:
        ents = gmsh.model.getEntitiesForPhysicalGroup(dim, tag)
        if dim == 1:
            tags.update(int(e) for e in ents)
        elif dim == 2:
            bnd = gmsh.model.getBoundary([(2, int(e)) for e in ents], combined=False,
                                         oriented=False, recursive=False)
            tags.update(abs(int(t)) for d, t in bnd if d == 1)
    if not tags:
        raise InputError(
            f"{where}: physical group {wanted!r} holds no curves or surfaces")
    return sorted(tags)


def _point(gmsh: Any, tag: int) -> NDArray[np.float64]:
    return np.asarray(gmsh.model.getValue(0, tag, []), dtype=np.float64)


def _curve_ends(gmsh: Any, tag: int) -> NDArray[np.float64]:
    """The two end vertices of a straight edge, shape (2, 3), exactly as drawn."""
    ends = gmsh.model.getBoundary([(1, tag)], combined=False, oriented=False)
    if len(ends) == 2:
        return np.vstack([_point(gmsh, abs(int(t))) for _, t in ends])
    lo, hi = gmsh.model.getParametrizationBounds(1, tag)
    return np.asarray(gmsh.model.getValue(1, tag, [lo[0], hi[0]]), dtype=np.float64).reshape(-1, 3)


def _sample_curve(gmsh: Any, tag: int, chord: float, size: float) -> NDArray[np.float64]:
    """A curved edge sampled along its parametrisation, chords <= chord, shape (k, 3)."""
    lo, hi = gmsh.model.getParametrizationBounds(1, tag)
    t = np.linspace(lo[0], hi[0], _LENGTH_SAMPLES + 1)
    pts = np.asarray(gmsh.model.getValue(1, tag, t.tolist()), dtype=np.float64).reshape(-1, 3)
    length = float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))
    n = min(_MAX_CHORDS, max(_MIN_CHORDS, math.ceil(length / chord)))
    t = np.linspace(lo[0], hi[0], n + 1)
    pts = np.asarray(gmsh.model.getValue(1, tag, t.tolist()), dtype=np.float64).reshape(-1, 3)
    # the end vertices exactly as drawn (the parametrisation reproduces them only to round-off)
    for _, v in gmsh.model.getBoundary([(1, tag)], combined=False, oriented=False):
        p = _point(gmsh, abs(int(v)))
        for k in (0, -1):
            if np.linalg.norm(pts[k] - p) <= 1e-6 * size:
                pts[k] = p
    return pts


def _mesh_segments(gmsh: Any, tag: int, nodes: dict[int, NDArray[np.float64]],
                   where: str) -> list[NDArray[np.float64]]:
    """The 1D elements of a meshed curve as (2, 3) node pairs (primary nodes of each line)."""
    types, _, node_tags = gmsh.model.mesh.getElements(1, tag)
    out: list[NDArray[np.float64]] = []
    for etype, tags in zip(types, node_tags, strict=True):
        n_nodes = gmsh.model.mesh.getElementProperties(int(etype))[3]
        for a, b in np.asarray(tags, dtype=np.int64).reshape(-1, n_nodes)[:, :2]:
            out.append(np.vstack([nodes[int(a)], nodes[int(b)]]))
    if not out:
        raise InputError(
            f"{where}: curve {tag} has no line elements; mesh the curves (gmsh -1) and save "
            "them (Mesh.SaveAll = 1, or put them in a physical group)")
    return out


# --------------------------------------------------------------------------------------------
# the upper envelope
# --------------------------------------------------------------------------------------------


def upper_envelope(segments: ArrayLike, curved: ArrayLike | None = None,
                   where: str = "profile") -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """The upper envelope over x of a set of 2D segments, with the floor z = 0 around it.

    Parameters
    ----------
    segments : array_like, shape (m, 4)
        Segments ``[xa, za, xb, zb]`` [m], in any order and orientation; vertical ones
        (``xa == xb``) are faces.
    curved : array_like of bool, shape (m,), optional
        Per segment, whether it is a chord of a curved edge (carried to the output).
    where : str
        Prefix of error messages.

    Returns
    -------
    points : ndarray, shape (n, 2)
        The envelope from the smallest to the largest x of the segments, starting and ending
        on the floor ``z = 0`` (through the faces there): at every x the highest segment, the
        floor ``z = 0`` where no segment spans x, and at each x where it jumps the drawn
        vertical face. x values within 1e-9 of the size are merged.
    curved : ndarray of bool, shape (n - 1,)
        Per output segment, the flag of the segment it lies on (False for faces and floor).

    Raises
    ------
    InputError
        Where the envelope steps and no vertical segment covers the step (an overhang, a
        floating shape or a missing face), or a vertical segment stands alone above the
        surface (a zero-thickness wall).
    """
    seg = np.array(segments, dtype=np.float64).reshape(-1, 4)
    flags = (np.zeros(seg.shape[0], dtype=bool) if curved is None
             else np.asarray(curved, dtype=bool).reshape(-1))
    if seg.shape[0] == 0 or flags.shape[0] != seg.shape[0]:
        raise InputError(f"{where}: no curves to take the bed from")
    if not np.all(np.isfinite(seg)):
        raise InputError(f"{where}: curve coordinates contain NaN or inf")
    flip = seg[:, 0] > seg[:, 2]
    seg[flip] = seg[flip][:, [2, 3, 0, 1]]
    xz = np.concatenate([seg[:, :2], seg[:, 2:]])
    size = max(float(np.ptp(xz[:, 0])), float(np.ptp(xz[:, 1])))
    if not size > 0.0:
        raise InputError(f"{where}: the curves have no extent")
    tol = _TOL * size
    # snap x: one breakpoint for all end points within tol (the first of each cluster)
    ends = np.concatenate([seg[:, 0], seg[:, 2]])
    order = np.argsort(ends, kind="stable")
    sx = ends[order]
    new_cluster = np.concatenate([[True], np.diff(sx) > tol])
    reps = sx[new_cluster]
    snapped = np.empty_like(ends)
    snapped[order] = reps[np.cumsum(new_cluster) - 1]
    m = seg.shape[0]
    seg[:, 0], seg[:, 2] = snapped[:m], snapped[m:]
    keep = (seg[:, 0] != seg[:, 2]) | (np.abs(seg[:, 3] - seg[:, 1]) > tol)
    seg, flags = seg[keep], flags[keep]
    if not seg.shape[0] or reps.size < 2:
        raise InputError(f"{where}: the curves have no length along x")
    vert = seg[:, 0] == seg[:, 2]
    lines = seg[~vert]
    line_flags = flags[~vert]
    slope = (lines[:, 3] - lines[:, 1]) / (lines[:, 2] - lines[:, 0])
    faces = seg[vert]

    # plain floats: the lines over one interval are few, and numpy's per-call cost dominates
    lx, lz, lsl = lines[:, 0].tolist(), lines[:, 1].tolist(), slope.tolist()
    lfl = line_flags.tolist()

    def at(i: int, x: float) -> float:
        return lz[i] + lsl[i] * (x - lx[i])

    def envelope(a: float, b: float, ids: list[int],
                 depth: int) -> list[tuple[float, float, float, float, bool]]:
        """Pieces of the highest of the lines ``ids`` over [a, b] (max of lines is convex)."""
        ia = max(ids, key=lambda i: (at(i, a), at(i, b)))  # highest at a; of equals, at b
        ib = max(ids, key=lambda i: (at(i, b), at(i, a)))
        fa, fb = (at(ia, a), at(ia, b)), (at(ib, a), at(ib, b))
        da, db = fa[0] - fb[0], fb[1] - fa[1]  # both >= 0
        if ia == ib or depth > len(ids) or da + db <= tol:
            return [(a, fa[0], b, fa[1], lfl[ia])]
        xm = a + (b - a) * da / (da + db)  # where the two leaders cross
        if xm <= a + tol:
            return [(a, fb[0], b, fb[1], lfl[ib])]
        if xm >= b - tol:
            return [(a, fa[0], b, fa[1], lfl[ia])]
        return envelope(a, xm, ids, depth + 1) + envelope(xm, b, ids, depth + 1)

    # sweep over the breakpoints: the lines spanning each interval (every line spans whole
    # intervals, its ends being breakpoints), and the faces standing at each breakpoint
    first = np.searchsorted(reps, lines[:, 0])
    last = np.searchsorted(reps, lines[:, 2])
    starting: dict[int, list[int]] = {}
    ending: dict[int, list[int]] = {}
    for i, (k0, k1) in enumerate(zip(first.tolist(), last.tolist(), strict=True)):
        starting.setdefault(k0, []).append(i)
        ending.setdefault(k1, []).append(i)
    face_at: dict[int, list[int]] = {}
    for i, k in enumerate(np.searchsorted(reps, faces[:, 0]).tolist()):
        face_at.setdefault(k, []).append(i)
    active: set[int] = set()
    spans: list[list[int]] = []
    for k in range(reps.size - 1):
        active.difference_update(ending.get(k, ()))
        active.update(starting.get(k, ()))
        spans.append(sorted(active))

    pieces: list[list[tuple[float, float, float, float, bool]]] = []
    for k in range(reps.size - 1):
        a, b = float(reps[k]), float(reps[k + 1])
        ids = spans[k]
        if not ids:  # a gap between shapes: the floor
            pieces.append([(a, FLOOR, b, FLOOR, False)])
        else:
            pieces.append(envelope(a, b, ids, 0))

    pts: list[tuple[float, float]] = []
    out_flags: list[bool] = []

    def add(x: float, z: float, flag: bool) -> None:
        if pts and abs(pts[-1][0] - x) <= tol and abs(pts[-1][1] - z) <= tol:
            return
        if pts:
            out_flags.append(flag)
        pts.append((x, z))

    for k, x in enumerate(reps):
        x = float(x)
        z_left = pieces[k - 1][-1][3] if k > 0 else FLOOR
        z_right = pieces[k][0][1] if k < len(pieces) else FLOOR
        on = set(spans[k - 1] if k > 0 else ()) | set(spans[k] if k < len(spans) else ())
        here = faces[face_at.get(k, [])]
        tops = [*(at(i, x) for i in on), *here[:, 1].tolist(), *here[:, 3].tolist()]
        z_point = max(tops) if tops else max(z_left, z_right)
        run = _dedupe([z_left, z_point, z_right], tol)
        if len(run) == 3 and (run[1] - run[0]) * (run[2] - run[1]) < 0.0:
            raise InputError(
                f"{where}: a wall of zero thickness at x = {x:.6g} m (the surface goes from "
                f"z = {run[0]:.6g} to {run[1]:.6g} and back to {run[2]:.6g} m); give it a "
                "thickness")
        lo, hi = min(run), max(run)
        if hi - lo > tol:
            gap = _uncovered(here, lo, hi, tol)
            if gap is not None:
                raise InputError(
                    f"{where}: overhang at x = {x:.6g} m: the surface steps from z = "
                    f"{z_left:.6g} to {z_right:.6g} m but nothing is drawn there between "
                    f"z = {gap[0]:.6g} and {gap[1]:.6g} m; the bed must be a function of x "
                    "with drawn vertical faces (a leaning or T-shaped structure, a shape "
                    "floating above the floor z = 0, or a missing face)")
        for z in run:
            add(x, z, False)
        if k < len(pieces):
            for _, _, xb, zb, flag in pieces[k]:
                add(xb, zb, flag)
    return np.array(pts, dtype=np.float64), np.array(out_flags, dtype=bool)


def _dedupe(values: list[float], tol: float) -> list[float]:
    out: list[float] = []
    for v in values:
        if not out or abs(v - out[-1]) > tol:
            out.append(v)
    return out


def _uncovered(faces: NDArray[np.float64], lo: float, hi: float,
               tol: float) -> tuple[float, float] | None:
    """The first part of [lo, hi] that no vertical face covers, or None if all is covered."""
    spans = sorted((min(f[1], f[3]), max(f[1], f[3])) for f in faces)
    reach = lo
    for a, b in spans:
        if a > reach + tol:
            break
        reach = max(reach, b)
        if reach >= hi - tol:
            return None
    if reach >= hi - tol:
        return None
    nxt = [a for a, _ in spans if a > reach + tol]
    return reach, min([hi, *nxt])
