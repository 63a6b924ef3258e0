"""Dynamic boundary particles along an arbitrary open polyline (SI units, per unit depth).

:func:`sph.engine.particles.box_walls` continues the fluid lattice into straight walls; a
corrugated bed (the source paper's 45-degree triangles) needs walls along any polyline.
:func:`polyline_walls` lays ``layers`` rows of dynamic boundary particles (Crespo et al. 2007)
behind the wall face, parallel to it:

- the face is the polyline itself; the fluid lies on side ``side`` (+1: left of the
  direction of travel, i.e. the normal into the fluid is the direction rotated by +90 deg);
- layer k (k = 0 .. layers-1) is the offset curve at distance d_k = (k + 1/2) dx behind the
  face; each of its pieces (a straight offset segment, or a corner arc) is sampled on its
  own at the cell-centre positions (m + 1/2) L / n, n = ceil(L / dx), so the spacing is
  L/n <= dx and a straight face whose length is a multiple of dx continues the fluid
  lattice exactly, as ``box_walls`` does (sampling the whole curve at one spacing instead,
  ends included, left the rows half a spacing off the lattice and doubled the still-water
  noise: 2.1 % against 1 % of sqrt(gH) on a flat floor, 5.1 % over a 45-degree bump);
- at a vertex where the face turns *towards* the fluid (a concave corner seen from the
  fluid, e.g. floor meeting a side wall, or the foot of a bump) the offset segments of the
  two sides leave a wedge behind the corner; it is filled with the arc of radius d_k around
  the vertex;
- at a vertex where the face turns *away from* the fluid (a convex corner seen from the
  fluid, e.g. the crest of a bump) the offset segments overlap; both are trimmed at their
  intersection (d_k tan(phi/2) from the vertex, phi the turning angle);
- afterwards any point closer than d_k to the face (an overlap the local trimming cannot
  remove, e.g. behind a segment shorter than its trim) is dropped, and of any two particles
  closer than dx/2 only the first (the one of the lower layer) is kept.

Note on wording: the wedge appears on the non-fluid side, so it is behind the corners that
are concave *seen from the fluid* (convex seen from the wall material); the overlap is behind
the corners that are convex seen from the fluid.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from reference.errors import InputError
from sph.engine.particles import Particles, hydrostatic_density
from sph.engine.physics import BOUNDARY

_EPS_TURN = 1e-12  # |sin(turning angle)| below which a vertex counts as straight


def _check_points(points: np.ndarray, dx: float) -> np.ndarray:
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise InputError(f"points must be an (m, 2) array of vertices in m, got shape "
                         f"{pts.shape}")
    if pts.shape[0] < 2:
        raise InputError(f"points must hold at least 2 vertices of the wall polyline, "
                         f"got {pts.shape[0]}")
    if not np.all(np.isfinite(pts)):
        raise InputError("points (wall polyline vertices in m) contain NaN or inf")
    seg = np.hypot(*np.diff(pts, axis=0).T)
    bad = np.flatnonzero(seg <= 1e-9 * dx)
    if bad.size:
        raise InputError(f"wall polyline segment {bad[0]} has zero length (vertices "
                         f"{bad[0]} and {bad[0] + 1} coincide); remove duplicates")
    return pts


def distance_to_polyline(x: np.ndarray, y: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Euclidean distance [m] of points to an open polyline.

    Parameters
    ----------
    x, y : ndarray, shape (n,)
        Point coordinates [m].
    points : ndarray, shape (m, 2)
        Polyline vertices [m].

    Returns
    -------
    ndarray, shape (n,)
        Distance to the nearest point of the polyline [m].
    """
    x = np.asarray(x, dtype=float)[:, None]
    y = np.asarray(y, dtype=float)[:, None]
    pts = np.asarray(points, dtype=float)
    ax, ay = pts[:-1, 0][None, :], pts[:-1, 1][None, :]
    ex, ey = np.diff(pts[:, 0])[None, :], np.diff(pts[:, 1])[None, :]
    t = np.clip(((x - ax) * ex + (y - ay) * ey) / (ex * ex + ey * ey), 0.0, 1.0)
    return np.min(np.hypot(x - ax - t * ex, y - ay - t * ey), axis=1)


def _offset_curve(pts: np.ndarray, tang: np.ndarray, nrm: np.ndarray, lengths: np.ndarray,
                  turn: np.ndarray, d: float, dx: float) -> tuple[np.ndarray, ...]:
    """Sample the offset curve at distance d behind the face: x, y, nx, ny (shape (k,))."""
    nseg = lengths.shape[0]
    trim = np.zeros(nseg + 1)  # trim at vertex j (interior vertices only)
    # pieces: ("line", a, b, normal) or ("arc", centre, angle0, dangle)
    pieces: list[tuple] = []
    for j in range(1, nseg):
        if turn[j] < -_EPS_TURN:  # convex seen from the fluid: offset segments overlap
            cos_t = float(tang[j - 1] @ tang[j])
            trim[j] = d * abs(turn[j]) / (1.0 + cos_t)  # d tan(phi / 2)
    for i in range(nseg):
        s0, s1 = trim[i], lengths[i] - trim[i + 1]
        if s1 > s0:
            a = pts[i] + s0 * tang[i] - d * nrm[i]
            b = pts[i] + s1 * tang[i] - d * nrm[i]
            pieces.append(("line", a, b, nrm[i], s1 - s0))
        j = i + 1
        if j < nseg and turn[j] > _EPS_TURN:  # concave seen from the fluid: fill the wedge
            a0 = math.atan2(-nrm[i][1], -nrm[i][0])
            a1 = math.atan2(-nrm[j][1], -nrm[j][0])
            da = (a1 - a0 + math.pi) % (2.0 * math.pi) - math.pi
            pieces.append(("arc", pts[j], a0, da, abs(da) * d))
    # each piece sampled on its own at cell-centre positions (m + 1/2) L/n, n = ceil(L/dx):
    # a straight piece whose length is a multiple of dx continues the fluid lattice exactly
    # (like box_walls), which keeps still water quieter than one spacing over the whole curve
    rows: list[tuple[float, float, float, float]] = []
    for p in pieces:
        length = p[-1]
        if length <= 0.0:
            continue
        n = max(int(math.ceil(length / dx - 1e-9)), 1)
        for m in range(n):
            f = (m + 0.5) / n
            if p[0] == "line":
                pos = p[1] + f * (p[2] - p[1])
                rows.append((pos[0], pos[1], p[3][0], p[3][1]))
            else:
                ang = p[2] + f * p[3]
                c, sn = math.cos(ang), math.sin(ang)
                rows.append((p[1][0] + d * c, p[1][1] + d * sn, -c, -sn))
    out = np.array(rows).reshape(-1, 4)
    return out[:, 0], out[:, 1], out[:, 2], out[:, 3]


def _drop_close(x: np.ndarray, y: np.ndarray, rmin: float) -> np.ndarray:
    """Indices of the points kept when, of any two closer than rmin, the first is kept."""
    cells: dict[tuple[int, int], list[int]] = {}
    keep: list[int] = []
    r2 = rmin * rmin
    for i in range(x.shape[0]):
        ci, cj = int(math.floor(x[i] / rmin)), int(math.floor(y[i] / rmin))
        close = False
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                for k in cells.get((ci + di, cj + dj), ()):
                    if (x[k] - x[i]) ** 2 + (y[k] - y[i]) ** 2 < r2:
                        close = True
                        break
                if close:
                    break
            if close:
                break
        if not close:
            keep.append(i)
            cells.setdefault((ci, cj), []).append(i)
    return np.array(keep, dtype=np.int64)


def polyline_walls(points: np.ndarray, dx: float, rho0: float, layers: int = 3,
                   side: int = +1, surface: Callable[[np.ndarray], np.ndarray] | None = None,
                   c0: float = 0.0, g: float = 9.81) -> Particles:
    """Dynamic boundary particles behind the wall face given by an open polyline.

    The layout rules (offset layers, wedge arcs, trimmed overlaps, dx/2 de-duplication) are
    those of the module docstring.

    Parameters
    ----------
    points : ndarray, shape (m, 2)
        Vertices [m] of the wall face, m >= 2, no zero-length segments.
    dx : float
        Particle spacing [m] of the scene.
    rho0 : float
        Reference density [kg/m^3].
    layers : int
        Number of particle layers behind the face (3 covers the support 2h = 2.6 dx).
    side : int
        +1: fluid on the left of the direction of travel; -1: on the right.
    surface : callable, optional
        ``surface(x)`` [m] -> free-surface level over each particle, shape (n,) -> (n,), for a
        hydrostatic initial density; default: every particle at rho0.
    c0 : float
        Speed of sound [m/s] (needed with ``surface``).
    g : float
        Gravitational acceleration [m/s^2].

    Returns
    -------
    Particles
        kind BOUNDARY, u = v = 0, ids 0..n-1, (nx, ny) the unit wall normal into the fluid
        (radial on the corner arcs).
    """
    if not (np.isfinite(dx) and dx > 0):
        raise InputError(f"dx must be a positive finite spacing in m, got {dx}")
    dx = float(dx)
    if int(layers) != layers or layers < 1:
        raise InputError(f"layers must be an integer >= 1, got {layers}")
    if side not in (1, -1):
        raise InputError(f"side must be +1 or -1, got {side}")
    if not (np.isfinite(rho0) and rho0 > 0):
        raise InputError(f"rho0 must be a positive density in kg/m^3, got {rho0}")
    if surface is not None and not (np.isfinite(c0) and c0 > 0):
        raise InputError(f"c0 must be a positive speed of sound in m/s for a "
                         f"hydrostatic density, got {c0}")
    pts = _check_points(points, dx)
    seg = np.diff(pts, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    tang = seg / lengths[:, None]
    nrm = side * np.column_stack([-tang[:, 1], tang[:, 0]])
    # turn[j] > 0: the face turns towards the fluid at vertex j (sin of the turning angle)
    turn = np.zeros(pts.shape[0])
    cross = tang[:-1, 0] * tang[1:, 1] - tang[:-1, 1] * tang[1:, 0]
    dot = np.sum(tang[:-1] * tang[1:], axis=1)
    turn[1:-1] = side * cross
    rev = np.flatnonzero((dot < 0) & (np.abs(cross) < 1e-9))
    if rev.size:
        raise InputError(f"wall polyline reverses direction at vertex {rev[0] + 1}; "
                         f"a zero-thickness spike has no inside")
    xs, ys, nxs, nys = [], [], [], []
    for k in range(int(layers)):
        d = (k + 0.5) * dx
        x, y, nx, ny = _offset_curve(pts, tang, nrm, lengths, turn, d, dx)
        ok = distance_to_polyline(x, y, pts) >= d - 1e-6 * dx
        xs.append(x[ok])
        ys.append(y[ok])
        nxs.append(nx[ok])
        nys.append(ny[ok])
    x, y, nx, ny = (np.concatenate(a) for a in (xs, ys, nxs, nys))
    keep = _drop_close(x, y, 0.5 * dx)
    x, y, nx, ny = x[keep], y[keep], nx[keep], ny[keep]
    n = x.shape[0]
    if surface is None:
        rho = np.full(n, float(rho0))
    else:
        rho = hydrostatic_density(np.asarray(surface(x), dtype=float) - y, rho0, c0, g)
    return Particles(x, y, np.zeros(n), np.zeros(n), rho, np.full(n, BOUNDARY, np.int8),
                     np.arange(n, dtype=np.int64), nx, ny)
