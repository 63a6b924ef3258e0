"""Numba kernels of the 1D TVD-MacCormack shallow-water scheme.

Three layers (see DEVELOPERS.md): pointwise ``@njit`` functions of scalars, loop kernels over
plain arrays that write into preallocated outputs, and :func:`advance`, the compiled time loop
that the Python wrapper in :mod:`reference.swe1d.solver` calls in chunks.

State arrays have ``n = cells + 4`` entries: two ghost cells on each side (the TVD term has a
five-point stencil), interior cells at ``2 .. n - 3``. Units are SI: depth h [m], unit discharge
q [m^2/s], bed level z [m].

Scheme (Garcia-Navarro, Alcrudo & Saviron 1992; Davis 1984 TVD term; see docs/swe1d.md):
predictor with one-sided differences, corrector with the opposite one on the predicted values,
``U^{n+1} = (U^p + U^c)/2 + T(U^n)``, sweep direction alternating each step. The bed-slope
source uses the same one-sided difference and the mean depth of the two cells, which cancels the
hydrostatic flux difference exactly for a lake at rest; the TVD term acts on the free surface
eta = h + z for the same reason.

Performance notes (measured, numba 0.68): LLVM vectorises a loop here only if it writes one
array, or two with compile-time offsets, and its counter starts at 0 or 1: ``for i in
range(2, m)`` stays scalar, hence the ``for j in range(n - 4): i = j + 2`` loops (5x faster
predictor). Divisions and square roots dominate the rest, so sqrt(h) and q/h are computed
once per step (:func:`max_speed`) and reused.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# Boundary kinds (ints so that the compiled loop can branch on them).
TRANSMISSIVE = 0
WALL = 1
INFLOW_HQ = 2  # impose h and q (supercritical inflow)
DEPTH = 3  # impose h; q from the outgoing characteristic (subcritical)
DISCHARGE = 4  # impose q; h from the outgoing characteristic (subcritical)
WEIR = 5  # sharp-crested weir rating q = Cd 2/3 sqrt(2g) (eta - crest)^1.5
GATE = 6  # underflow tailgate rating q = Cd a sqrt(2 g h)

# Forms of the TVD term.
TVD_NONE = 0
TVD_COMPONENTWISE = 1
TVD_CHARACTERISTIC = 2

# Status codes returned by :func:`advance`.
OK_TIME = 0  # reached t_stop
OK_STEADY = 1  # steady state detected
OK_STEPS = 2  # used up max_steps (a chunk ended)
FAIL_DEPTH = -1  # non-positive depth
FAIL_NAN = -2  # NaN or inf
FAIL_DT = -3  # dt collapsed below dt_min
FAIL_COURANT = -4  # a fixed dt gave a Courant number dt max(|u| + c) / dx above 1

# Relative slack on the Courant limit of 1: the round-off of dt max(|u| + c) / dx (~1e-16) with
# the adaptive dt at courant = 1, far below any real excess (the stability map's 1.003).
COURANT_SLACK = 1.0e-12

# LLVM fast-math without the no-NaN/no-inf assumptions: the health check must still see NaN.
FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}

H_DRY = 1.0e-10  # m; depths at or below this count as a failure (the scheme is wet-only)


# --- pointwise ---------------------------------------------------------------------------------


@njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def tvd_c(courant: float) -> float:
    """Dissipation coefficient C(Cr) of the TVD term.

    Davis (1984) / Garcia-Navarro et al. (1992): C = Cr (1 - Cr) for Cr <= 0.5, else 0.25.
    Where the limiter switches fully on (phi = 0, a sawtooth), MacCormack plus this term has
    the von Neumann amplification 1 - 2 (Cr^2 + 2 C) at the grid frequency, so C = 0.25 is
    unstable for Cr > 1/sqrt(2) (seen: blow-up at Cr = 0.9 on a jump). Above that Courant
    number C is capped at (1 - Cr^2)/2, the largest stable value (docs/swe1d.md).
    """
    if courant <= 0.5:
        return courant * (1.0 - courant)
    # an interface's two-cell mean speed can exceed the global Courant target: C >= 0 there
    return max(0.0, min(0.25, 0.5 * (1.0 - courant * courant)))


@njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def davis_g(r: float, c: float) -> float:
    """Davis' limiter function G(r) = C/2 (1 - phi(r)), phi(r) = max(0, min(2r, 1))."""
    phi = min(2.0 * r, 1.0)
    if phi < 0.0:
        phi = 0.0
    return 0.5 * c * (1.0 - phi)


@njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def safe_inverse(x: float) -> float:
    """1/x, or 0 where x vanishes (a ratio with it then multiplies a vanishing jump)."""
    xs = x if abs(x) > 1.0e-300 else 1.0
    return 1.0 / xs if abs(x) > 1.0e-300 else 0.0


@njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def friction_factor(h: float, q: float, manning: float, g: float, dt: float) -> float:
    """Point-implicit Manning factor: q_new = q / factor, factor = 1 + dt g n^2 |q| / h^(7/3)."""
    return 1.0 + dt * g * manning * manning * abs(q) / h ** (7.0 / 3.0)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def rating_discharge(kind: int, h: float, z: float, p0: float, p1: float, g: float) -> float:
    """Discharge [m^2/s] of a downstream control at depth h over bed z.

    WEIR: crest level p0 [m], coefficient p1; GATE: opening p0 [m], coefficient p1.
    """
    if kind == WEIR:
        head = h + z - p0
        if head <= 0.0:
            return 0.0
        return p1 * (2.0 / 3.0) * math.sqrt(2.0 * g) * head**1.5
    return p1 * p0 * math.sqrt(2.0 * g * h)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def rating_depth(kind: int, riemann: float, z: float, p0: float, p1: float, g: float) -> float:
    """Depth at a right-hand rating boundary: solve h (R - 2 sqrt(g h)) = Q(h) by bisection.

    R = u + 2 sqrt(g h) is the outgoing characteristic from the interior. The discharge the
    characteristic allows, h (R - 2 sqrt(g h)), peaks at critical depth R^2/(9g) and vanishes at
    R^2/(4g); the subcritical root lies between. If the control passes more than the peak, the
    flow is critical at the boundary and the critical depth is returned.
    """
    lo = riemann * riemann / (9.0 * g)
    hi = riemann * riemann / (4.0 * g)
    if lo * (riemann - 2.0 * math.sqrt(g * lo)) <= rating_discharge(kind, lo, z, p0, p1, g):
        return lo
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        f = mid * (riemann - 2.0 * math.sqrt(g * mid)) - rating_discharge(kind, mid, z, p0, p1, g)
        if f > 0.0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


# --- loop kernels ------------------------------------------------------------------------------


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def apply_boundary(h: np.ndarray, q: np.ndarray, z: np.ndarray, side: int, kind: int,
                   par: np.ndarray, g: float) -> None:
    """Fill the two ghost cells of one side (0 = left, 1 = right) in place.

    ``par`` holds (h_bc, q_bc, p0, p1): the imposed depth and discharge, and the rating
    parameters of WEIR/GATE.
    """
    n = h.shape[0]
    if side == 0:
        b, g1, g2, s = 2, 1, 0, -1.0  # boundary cell, ghosts, outward direction
    else:
        b, g1, g2, s = n - 3, n - 2, n - 1, 1.0
    hb = h[b]
    qb = q[b]
    if kind == TRANSMISSIVE:
        hg, qg = hb, qb
    elif kind == WALL:
        # mirror: ghost k takes cell b -/+ (k-1); handled below per ghost
        h[g1] = h[b]
        q[g1] = -q[b]
        h[g2] = h[b - 1 if side == 1 else b + 1]
        q[g2] = -q[b - 1 if side == 1 else b + 1]
        return
    elif kind == INFLOW_HQ:
        hg, qg = par[0], par[1]
    elif kind == DEPTH:
        hg = par[0]
        # outgoing characteristic u + s 2c is carried from the interior to the boundary
        ub = qb / hb + s * 2.0 * (math.sqrt(g * hb) - math.sqrt(g * hg))
        qg = hg * ub
    elif kind == DISCHARGE:
        qg = par[1]
        # solve qg/h + s 2 sqrt(g h) = u_b + s 2 c_b for h by Newton from the interior depth
        target = qb / hb + s * 2.0 * math.sqrt(g * hb)
        hg = hb
        for _ in range(30):
            c = math.sqrt(g * hg)
            f = qg / hg + s * 2.0 * c - target
            df = -qg / (hg * hg) + s * g / c
            step = f / df
            hg_new = hg - step
            if hg_new <= 0.5 * hg:
                hg_new = 0.5 * hg
            hg = hg_new
            if abs(step) < 1.0e-14 * hg:
                break
    else:  # WEIR or GATE, right side
        riemann = qb / hb + 2.0 * math.sqrt(g * hb)
        hg = rating_depth(kind, riemann, z[b], par[2], par[3], g)
        # the discharge the invariant allows at hg: the rating's on the subcritical root, the
        # critical discharge where the control passes more than the characteristic can bring
        qg = hg * (riemann - 2.0 * math.sqrt(g * hg))
    h[g1] = hg
    q[g1] = qg
    h[g2] = hg
    q[g2] = qg


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def max_speed(h: np.ndarray, q: np.ndarray, g: float, sh: np.ndarray,
              u: np.ndarray) -> tuple[float, int]:
    """Largest |u| + c over all cells and a health code (0, or -(index+1) of the first bad cell).

    Also writes sqrt(h) into ``sh`` and u = q/h into ``u`` (shape (n,)): the step's other
    kernels reuse them instead of dividing again (divisions and square roots dominate the
    cost of a step). A cell is bad if its depth is not above H_DRY or its depth or discharge
    is not finite. The all-healthy case runs branch-free; only a failed check rescans.
    Comparisons, not ``math.isfinite``, do the checking: fast-math's reassociation folds
    ``isfinite`` of a computed value to True, while a comparison with NaN stays False (the
    fast-math flags exclude no-NaN/no-inf).
    """
    n = h.shape[0]
    sg = math.sqrt(g)
    smax = 0.0
    n_ok = 0
    for i in range(n):
        hi = h[i]
        qi = q[i]
        good = hi > H_DRY and hi < math.inf and abs(qi) < math.inf
        n_ok += good
        hs = hi if good else 1.0  # keeps the arithmetic defined (also without JIT)
        r = math.sqrt(hs)
        ui = qi / hs
        sh[i] = r
        u[i] = ui
        smax = max(smax, abs(ui) + sg * r)
    if n_ok == n:
        return smax, 0
    smax = 0.0
    for i in range(n):
        hi = h[i]
        qi = q[i]
        if not (hi > H_DRY and hi < math.inf and abs(qi) < math.inf):
            return smax, -(i + 1)
        smax = max(smax, abs(qi / hi) + math.sqrt(g * hi))
    return smax, 0


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def predictor(h: np.ndarray, q: np.ndarray, z: np.ndarray, u: np.ndarray, hp: np.ndarray,
              qp: np.ndarray, dtdx: float, g: float, forward: bool) -> None:
    """Predictor stage into (hp, qp) over interior cells; one-sided differences.

    ``u`` holds q/h per cell (from :func:`max_speed`).
    """
    n = h.shape[0]
    hg = 0.5 * g
    # two loops with compile-time neighbour offsets rather than one with a runtime offset
    if forward:
        for j in range(n - 4):
            i = j + 2
            df = (q[i + 1] * u[i + 1] + hg * h[i + 1] * h[i + 1]) - (q[i] * u[i] + hg * h[i] * h[i])
            src = hg * (h[i] + h[i + 1]) * (z[i + 1] - z[i])
            hp[i] = h[i] - dtdx * (q[i + 1] - q[i])
            qp[i] = q[i] - dtdx * (df + src)
    else:
        for j in range(n - 4):
            i = j + 2
            df = (q[i] * u[i] + hg * h[i] * h[i]) - (q[i - 1] * u[i - 1] + hg * h[i - 1] * h[i - 1])
            src = hg * (h[i] + h[i - 1]) * (z[i] - z[i - 1])
            hp[i] = h[i] - dtdx * (q[i] - q[i - 1])
            qp[i] = q[i] - dtdx * (df + src)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def corrector(h: np.ndarray, q: np.ndarray, z: np.ndarray, hp: np.ndarray, qp: np.ndarray,
              fp: np.ndarray, dh: np.ndarray, dq: np.ndarray, dtdx: float, g: float,
              forward: bool) -> None:
    """Corrector stage and TVD term, in place: U^{n+1} = (U^p + U^c)/2 + D_{i+1/2} - D_{i-1/2}.

    (h, q) hold U^n on entry and U^{n+1} (interior cells) on return; this is safe in place
    because U^n enters only at the cell itself. ``forward`` names the predictor's direction;
    the corrector differences the other way. ``dh``/``dq`` hold the TVD interface terms of
    U^n (zeros for plain MacCormack); ``fp`` (shape (n,), scratch) receives the momentum flux
    of the predicted state.
    """
    n = h.shape[0]
    hg = 0.5 * g
    for i in range(1, n - 1):
        fp[i] = qp[i] * qp[i] / hp[i] + hg * hp[i] * hp[i]
    if forward:
        for j in range(n - 4):
            i = j + 2
            h[i] = 0.5 * (hp[i] + h[i] - dtdx * (qp[i] - qp[i - 1])) + (dh[i] - dh[i - 1])
        for j in range(n - 4):
            i = j + 2
            src = hg * (hp[i] + hp[i - 1]) * (z[i] - z[i - 1])
            q[i] = (0.5 * (qp[i] + q[i] - dtdx * (fp[i] - fp[i - 1] + src))
                    + (dq[i] - dq[i - 1]))
    else:
        for j in range(n - 4):
            i = j + 2
            h[i] = 0.5 * (hp[i] + h[i] - dtdx * (qp[i + 1] - qp[i])) + (dh[i] - dh[i - 1])
        for j in range(n - 4):
            i = j + 2
            src = hg * (hp[i] + hp[i + 1]) * (z[i + 1] - z[i])
            q[i] = (0.5 * (qp[i] + q[i] - dtdx * (fp[i + 1] - fp[i] + src))
                    + (dq[i] - dq[i - 1]))


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def tvd_fluxes(h: np.ndarray, q: np.ndarray, z: np.ndarray, sh: np.ndarray, u: np.ndarray,
               dh: np.ndarray, dq: np.ndarray, dtdx: float, g: float) -> None:
    """Davis TVD dissipation D_{i+1/2} = [G(r+_i) + G(r-_{i+1})] dU_{i+1/2} into (dh, dq).

    ``dh[i]``/``dq[i]`` hold the interface i+1/2 for i = 1 .. n-3; dU uses eta = h + z.
    r+_i = <dU_{i-1/2}, dU_{i+1/2}>/<dU_{i+1/2}, dU_{i+1/2}>,
    r-_i = <dU_{i-1/2}, dU_{i+1/2}>/<dU_{i-1/2}, dU_{i-1/2}>.
    ``sh``, ``u``: sqrt(h) and q/h per cell (from :func:`max_speed`); the interface Courant
    number is (|mean u| + sqrt(g mean h)) dt/dx.
    """
    n = h.shape[0]
    for i in range(1, n - 2):
        # jumps at i-1/2, i+1/2, i+3/2
        em = (h[i] + z[i]) - (h[i - 1] + z[i - 1])
        qm = q[i] - q[i - 1]
        e0 = (h[i + 1] + z[i + 1]) - (h[i] + z[i])
        q0 = q[i + 1] - q[i]
        ep = (h[i + 2] + z[i + 2]) - (h[i + 1] + z[i + 1])
        qpp = q[i + 2] - q[i + 1]
        inv0 = safe_inverse(e0 * e0 + q0 * q0)
        r_plus = (em * e0 + qm * q0) * inv0  # r+_i
        r_minus = (e0 * ep + q0 * qpp) * inv0  # r-_{i+1}
        hf = 0.5 * (h[i] + h[i + 1])
        uf = 0.5 * (u[i] + u[i + 1])
        cr = (abs(uf) + math.sqrt(g * hf)) * dtdx
        c = tvd_c(cr)
        gsum = davis_g(r_plus, c) + davis_g(r_minus, c)
        dh[i] = gsum * e0
        dq[i] = gsum * q0


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def roe_waves(h: np.ndarray, q: np.ndarray, z: np.ndarray, sh: np.ndarray, u: np.ndarray,
              waves: np.ndarray, g: float) -> None:
    """Roe decomposition of dU = (d eta, dq) at every interface i+1/2, i = 0 .. n-2.

    Writes rows of ``waves`` (shape (6, n)): alpha1, alpha2 (wave strengths on the
    eigenvectors (1, u~ - c~) and (1, u~ + c~)), lambda1 = u~ - c~, lambda2 = u~ + c~
    (eigenvalues of the Roe-averaged Jacobian), and 1/alpha1, 1/alpha2 (0 where alpha
    vanishes). u~ = (sqrt(h_l) u_l + sqrt(h_r) u_r)/(sqrt(h_l) + sqrt(h_r)),
    c~ = sqrt(g (h_l + h_r)/2).
    """
    n = h.shape[0]
    for i in range(n - 1):
        sl = sh[i]
        sr = sh[i + 1]
        ut = (sl * u[i] + sr * u[i + 1]) / (sl + sr)
        ct = math.sqrt(0.5 * g * (h[i] + h[i + 1]))
        de = (h[i + 1] + z[i + 1]) - (h[i] + z[i])
        dqq = q[i + 1] - q[i]
        half_inv_c = 0.5 / ct
        a1 = ((ut + ct) * de - dqq) * half_inv_c
        a2 = (dqq - (ut - ct) * de) * half_inv_c
        waves[0, i] = a1
        waves[1, i] = a2
        waves[2, i] = ut - ct
        waves[3, i] = ut + ct
        waves[4, i] = safe_inverse(a1)
        waves[5, i] = safe_inverse(a2)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def tvd_fluxes_characteristic(h: np.ndarray, q: np.ndarray, z: np.ndarray, sh: np.ndarray,
                              u: np.ndarray, dh: np.ndarray, dq: np.ndarray, waves: np.ndarray,
                              dtdx: float, g: float, nu_floor: float) -> None:
    """Characteristic TVD dissipation at interfaces i+1/2, i = 1 .. n-3, into (dh, dq).

    Per wave k of the Roe decomposition (:func:`roe_waves`, into the scratch ``waves`` of
    shape (6, n)), D = sum_k [G(r+_k) + G(r-_k)] alpha_k e_k with
    r+_k = alpha_k(i-1/2)/alpha_k(i+1/2), r-_k = alpha_k(i+3/2)/alpha_k(i+1/2) and C evaluated
    at the wave's own Courant number max(|lambda_k| dt/dx, nu_floor) (Garcia-Navarro et al.
    1992; the floor is an entropy fix, see docs/swe1d.md).
    """
    roe_waves(h, q, z, sh, u, waves, g)
    n = h.shape[0]
    for i in range(1, n - 2):
        a1 = waves[0, i]
        a2 = waves[1, i]
        l1 = waves[2, i]
        l2 = waves[3, i]
        c1 = tvd_c(max(abs(l1) * dtdx, nu_floor))
        c2 = tvd_c(max(abs(l2) * dtdx, nu_floor))
        g1 = davis_g(waves[0, i - 1] * waves[4, i], c1) + davis_g(waves[0, i + 1] * waves[4, i],
                                                                  c1)
        g2 = davis_g(waves[1, i - 1] * waves[5, i], c2) + davis_g(waves[1, i + 1] * waves[5, i],
                                                                  c2)
        w1 = g1 * a1
        w2 = g2 * a2
        dh[i] = w1 + w2
        dq[i] = w1 * l1 + w2 * l2


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def apply_friction(h: np.ndarray, q: np.ndarray, manning: np.ndarray, g: float,
                   dt: float) -> None:
    """Point-implicit Manning friction on interior cells, in place."""
    n = h.shape[0]
    for j in range(n - 4):
        i = j + 2
        if manning[i] > 0.0:
            q[i] /= friction_factor(h[i], q[i], manning[i], g, dt)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def steady_residual(h: np.ndarray, q: np.ndarray, h_old: np.ndarray, q_old: np.ndarray,
                    span: float, h_floor: float, g: float) -> float:
    """Largest change rate of a cell relative to its own scales [1/s].

    max over interior cells of ``|h_i - h_old_i| / (span H_i)`` and ``|q_i - q_old_i| /
    (span Q_i)``, with ``H_i = max(h_old_i, h_floor)`` and ``Q_i = max(|q_old_i|, H_i
    sqrt(g H_i))`` (a cell's discharge, or its depth's critical discharge where it flows
    slower): a thin flow beside a deep pool is judged at its own depth. ``span`` [s] is the
    time between the two states, ``h_floor`` [m] the depth below which a cell counts as dry.
    """
    m = 0.0
    for i in range(2, h.shape[0] - 2):
        hs = max(h_old[i], h_floor)
        qs = max(abs(q_old[i]), hs * math.sqrt(g * hs))
        r = max(abs(h[i] - h_old[i]) / hs, abs(q[i] - q_old[i]) / qs)
        if r > m:
            m = r
    return m / span


# --- the compiled time loop ------------------------------------------------------------------


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def advance(h: np.ndarray, q: np.ndarray, z: np.ndarray, manning: np.ndarray,
            kinds: np.ndarray, left_par: np.ndarray, right_par: np.ndarray,
            work: np.ndarray, dx: float, g: float, courant: float, tvd: bool,
            t: float, t_stop: float, step0: int, max_steps: int, dt_fixed: float,
            dt_min: float, check_every: int, steady_tol: float, nu_floor: float,
            h_floor: float, out: np.ndarray) -> int:
    """Advance (h, q) in place until t_stop, a steady state, max_steps steps or a failure.

    Parameters
    ----------
    h, q : ndarray, shape (n,)
        Depth [m] and unit discharge [m^2/s] with ghosts; updated in place.
    z, manning : ndarray, shape (n,)
        Bed level [m] and Manning coefficient [s/m^(1/3)] per cell.
    kinds : ndarray of int, shape (2,)
        Boundary kinds of the left and right side.
    left_par, right_par : ndarray, shape (4,)
        Boundary parameters (h_bc, q_bc, p0, p1).
    work : ndarray, shape (15, n)
        Scratch: predicted state, TVD interface terms, steady-check copies, sqrt(h), u,
        predicted flux and Roe waves.
    dx, g, courant : float
        Cell size [m], gravity [m/s^2], target Courant number.
    tvd : int
        TVD_NONE (plain MacCormack), TVD_COMPONENTWISE or TVD_CHARACTERISTIC.
    t, t_stop : float
        Current and stop time [s].
    step0, max_steps : int
        Steps taken so far (sets the sweep parity) and the most to take in this call.
    dt_fixed : float
        Fixed dt [s] if > 0, else adaptive dt = courant dx / max(|u| + c).
    dt_min : float
        Smallest admissible dt [s] before the run is declared failed.
    check_every : int
        Steps between steady-state checks (compares step n with n - 2, so the two-step flicker
        of the alternating sweeps at a shock does not count as change).
    steady_tol : float
        Steady when every cell's change rate relative to its own depth and discharge
        (:func:`steady_residual`) is below this [1/s].
    h_floor : float
        Depth [m] below which a cell counts as dry in the steady residual.
    out : ndarray, shape (7,)
        Written: t, steps taken in this call, last dt, last residual, bad cell index, max speed,
        Courant number dt max(|u| + c) / dx of the last step taken (of the refused step after
        FAIL_COURANT; 0 if no step was taken in this call).

    Returns
    -------
    int
        A status code (OK_TIME, OK_STEADY, OK_STEPS, FAIL_DEPTH, FAIL_NAN, FAIL_DT,
        FAIL_COURANT: a fixed dt above the Courant limit, checked every step).
    """
    hp, qp, dh, dq, h_old, q_old, sh, u, fp = (work[0], work[1], work[2], work[3], work[4],
                                               work[5], work[6], work[7], work[8])
    waves = work[9:15]
    dh[:] = 0.0  # stays zero for plain MacCormack
    dq[:] = 0.0
    has_friction = np.any(manning > 0.0)
    t_old = t
    residual = np.inf
    dt = 0.0
    smax = 0.0
    cr_last = 0.0
    status = OK_STEPS
    k = 0
    while k < max_steps:
        if t >= t_stop:
            status = OK_TIME
            break
        apply_boundary(h, q, z, 0, kinds[0], left_par, g)
        apply_boundary(h, q, z, 1, kinds[1], right_par, g)
        smax, bad = max_speed(h, q, g, sh, u)
        if bad < 0:
            ib = -bad - 1
            out[4] = ib
            finite = math.isfinite(h[ib]) and math.isfinite(q[ib])
            status = FAIL_DEPTH if finite else FAIL_NAN
            break
        dt = dt_fixed if dt_fixed > 0.0 else courant * dx / smax
        if dt < dt_min:
            status = FAIL_DT
            break
        if t + dt > t_stop:
            dt = t_stop - t
        dtdx = dt / dx
        if dtdx * smax > 1.0 + COURANT_SLACK:  # only a fixed dt gets here: explicit, unstable
            cr_last = dtdx * smax
            sg = math.sqrt(g)
            ib = 0
            for i in range(h.shape[0]):  # the fastest cell, for the message
                if abs(u[i]) + sg * sh[i] > abs(u[ib]) + sg * sh[ib]:
                    ib = i
            out[4] = ib
            status = FAIL_COURANT
            break
        cr_last = dtdx * smax
        forward = (step0 + k) % 2 == 0
        predictor(h, q, z, u, hp, qp, dtdx, g, forward)
        apply_boundary(hp, qp, z, 0, kinds[0], left_par, g)
        apply_boundary(hp, qp, z, 1, kinds[1], right_par, g)
        if tvd == TVD_COMPONENTWISE:
            tvd_fluxes(h, q, z, sh, u, dh, dq, dtdx, g)
        elif tvd == TVD_CHARACTERISTIC:
            tvd_fluxes_characteristic(h, q, z, sh, u, dh, dq, waves, dtdx, g, nu_floor)
        corrector(h, q, z, hp, qp, fp, dh, dq, dtdx, g, forward)
        if has_friction:
            apply_friction(h, q, manning, g, dt)
        t += dt
        k += 1
        step = step0 + k
        if check_every > 0:
            phase = step % check_every
            if phase == check_every - 2:
                h_old[:] = h
                q_old[:] = q
                t_old = t
            elif phase == 0 and t > t_old:
                span = t - t_old
                residual = steady_residual(h, q, h_old, q_old, span, h_floor, g)
                if residual < steady_tol:
                    status = OK_STEADY
                    break
    if status == OK_STEPS and t >= t_stop:
        status = OK_TIME
    out[0] = t
    out[1] = k
    out[2] = dt
    out[3] = residual
    out[5] = smax
    out[6] = cr_last
    return status
