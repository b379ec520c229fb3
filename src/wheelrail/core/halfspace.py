"""Numba kernels: non-Hertzian normal contact of wheel and rail on an elastic half-space.

Plain floats and arrays in SI units only.  The potential contact area, x' along the rail
(the contact window) by y across it, is divided into n_x x n_y equal rectangular elements
of sides h_x, h_y centred at (x'_i, y_j); element e carries the force f_e >= 0, a uniform
pressure f_e / (h_x h_y) over it.  Both bodies are elastic half-spaces of the same
material; the approach of their surfaces at the centre of element e is (Boussinesq; Love
1929; Johnson, Contact Mechanics, eq. 3.25)

    u_e = sum_k C_ek f_k,
    C_ek = I(x'_e - x'_k, y_e - y_k) / (pi E* h_x h_y),   1/E* = 2 (1 - nu^2) / E,
    I(x, y) = integral over the element of dx' dy' / sqrt((x - x')^2 + (y - y')^2)
            = F(x + a, y + b) - F(x + a, y - b) - F(x - a, y + b) + F(x - a, y - b),
    F(X, Y) = X ln(Y + sqrt(X^2 + Y^2)) + Y ln(X + sqrt(X^2 + Y^2)),

a = h_x / 2, b = h_y / 2.  C depends on the index offsets only (one table, n_x x n_y:
:func:`wheelrail.core.influence.influence_table`).
The gap between the undeformed surfaces at element e is

    h_e = s(x'_i) + z_y(y_j),

s the gap function along the rail from the wheel's real profile with all its flats on the
true wheel (rolling radius R) minus the combined roughness
(:func:`wheelrail.core.profile.window_gap`), z_y the transverse gap of the rail head and the
wheel tread (their transverse radii; the flat is taken as a cut across the whole tread that
keeps the tread's transverse shape, exact for the default flat tread).  Contact conditions
(Kalker's variational form): with the approach delta at the nominal contact point,

    g_e = h_e + u_e - delta >= 0,   f_e >= 0,   g_e f_e = 0   for every element,

so contact can be lost anywhere in the area.  In a time step the approach itself follows
from the force, delta = delta_hist - c F with F = sum_e f_e: substituting it gives one
linear complementarity problem

    g = (C + c 1 1^T) f + (h - delta_hist) >= 0,  f >= 0,  f^T g = 0,

whose matrix is symmetric positive definite: the minimum of a strictly convex quadratic
over f >= 0.  :func:`halfspace_solve` solves it exactly (to rounding) by a primal active-set
method (Lawson and Hanson, Solving Least Squares Problems, 1974, ch. 23, for this
quadratic): the force on the elements in contact S is the solution of the equality problem
on S, C_SS f_S = (delta 1 - h_S) with delta = delta_hist - c 1^T f_S (Sherman-Morrison on the
Cholesky factor of C_SS); an element whose force turns negative leaves S (with the step
back that keeps f >= 0), the elements with a negative gap g join it, until both conditions
hold.  Only elements with h_e < delta_hist can touch (u_e > 0).  The set and its
Cholesky factor carry over from step to step and change by row appends (an element joins)
and rank-one updates (an element leaves), O(n_S^2) each, so a step whose contact set repeats
costs two triangular solves.
"""

import math
from collections import namedtuple

import numpy as np
from numba import njit

from .contact import register_model
from .profile import gap_is_round, round_profile, window_gap

__all__ = ["HalfspaceRecord", "HalfspaceWorkspace", "halfspace_workspace",
           "halfspace_geometry", "halfspace_solve", "halfspace_force", "halfspace_approach",
           "halfspace_record", "HS_N", "HS_W_VALID", "HS_S_IS_BASE", "HS_SUM_Y"]

HalfspaceRecord = namedtuple("HalfspaceRecord", [
    "xp",             # ndarray (n_x,), m: element centres along the rail (the window x')
    "yp",             # ndarray (n_y,), m: element centres across the rail (symmetric, n_y odd)
    "zy",             # ndarray (n_y,), m: transverse gap of rail head and wheel tread at yp
    "influence",      # ndarray (n_x, n_y), m/N: C for the index offsets (|di|, |dj|)
    "element_area",   # float, m2: h_x h_y
])
HalfspaceRecord.__doc__ = "The half-space contact: element grid, transverse gap, influence table."

HalfspaceWorkspace = namedtuple("HalfspaceWorkspace", [
    "base",           # ndarray (n_x,), m: round profile of the true wheel at x'
    "s",              # ndarray (n_x,), m: gap along the rail at x'
    "rbuf",           # ndarray (n_x,), m: roughness under the elements
    "z",              # ndarray (n_x,), m: buffer of the wheel profile
    "zx",             # ndarray (n_x,): buffer of its slope
    "elements",       # ndarray (n_e,), int64: the contact set S, element ids e = i n_y + j
                      # in factor order
    "forces",         # ndarray (n_e,), N: the forces f of S
    "in_set",         # ndarray (n_e,), bool: whether element e is in S
    "factor",         # ndarray (n_e, n_e), m/N: Cholesky factor L of C_SS (lower)
    "w",              # ndarray (n_e,): L^-1 1
    "v",              # ndarray (n_e,): L^-1 h_S
    "solution",       # ndarray (n_e,), N: forces of the equality problem on S
    "tmp",            # ndarray (n_e,): scratch (a new row of the factor, a deleted column)
    "ints",           # ndarray (3,), int64: the HS_N, HS_W_VALID, HS_S_IS_BASE slots
    "floats",         # ndarray (1,): the HS_SUM_Y slot
    "si", "sj",       # ndarray (n_e,), int64: indices i (along) and j (across) of S
    "added",          # ndarray (n_e,), int64: elements to add to S
    "u",              # ndarray (n_y,), m: approach u of a row's candidates
])
HalfspaceWorkspace.__doc__ = "The half-space's scratch of one kernel call (arrays, written)."

#: slots of the workspace's integer array
HS_N = 0            # elements in the contact set S
HS_W_VALID = 1      # leading entries of w = L^-1 1 that are up to date
HS_S_IS_BASE = 2    # the gap along the rail is the round profile
#: slot of the workspace's float array
HS_SUM_Y = 0        # 1^T C_SS^-1 1 [N/m]: the contact stiffness dF/d delta of the set


@njit(cache=True)
def halfspace_workspace(rec, prof):
    """Scratch of one kernel call (:class:`HalfspaceWorkspace`): the gap along the rail, the
    contact set S with its forces and the Cholesky factor of C_SS, the HS_* slots.

    Parameters
    ----------
    rec : HalfspaceRecord
        The elastic half-space.
    prof : ProfileRecord
        Wheel profile (its radius).
    """
    nx = rec.xp.shape[0]
    ny = rec.yp.shape[0]
    ne = nx * ny
    base = np.empty(nx)
    round_profile(rec.xp, prof.radius, base)
    return HalfspaceWorkspace(
        base, np.empty(nx), np.zeros(nx), np.empty(nx), np.empty(nx),   # base s rbuf z zx
        np.zeros(ne, dtype=np.int64),         # elements
        np.zeros(ne),                         # forces
        np.zeros(ne, dtype=np.bool_),         # in_set
        np.empty((ne, ne)),                   # factor
        np.empty(ne), np.empty(ne), np.empty(ne), np.empty(ne),   # w, v, solution, tmp
        np.zeros(3, dtype=np.int64), np.zeros(1),                 # ints, floats
        np.zeros(ne, dtype=np.int64), np.zeros(ne, dtype=np.int64),   # si, sj
        np.zeros(ne, dtype=np.int64),         # added
        np.zeros(ny))                         # u


@njit(cache=True)
def halfspace_geometry(rec, ws, phi, x, bound, prof, rough):
    """The gap along the rail at the element centres (the transverse part is fixed).

    Parameters
    ----------
    rec : HalfspaceRecord
        The elastic half-space.
    ws : HalfspaceWorkspace
        Its scratch (:func:`halfspace_workspace`), written.
    phi : float, rad
        Wheel angle.
    x : float, m
        Wheel-centre position.
    bound : float, m
        Approaches up to which the gap must be exact (``math.inf``: everywhere).
    prof : ProfileRecord
        Wheel profile.
    rough : RoughnessRecord
        Combined roughness of rail and wheel.
    """
    base, s, rbuf, z, zx = ws.base, ws.s, ws.rbuf, ws.z, ws.zx
    ints = ws.ints
    xp = rec.xp
    nx = xp.shape[0]
    s_is_base = ints[HS_S_IS_BASE] == 1
    if not (s_is_base and gap_is_round(phi, prof.kind, prof.half_angle, prof.scale, prof.radius,
                                       prof.extra_kind.shape[0], rough.values.shape[0],
                                       xp[nx - 1])):
        s_is_base = window_gap(phi, x, xp, prof, rough, base, bound, rbuf, z, zx, s, s_is_base)
    ints[HS_S_IS_BASE] = 1 if s_is_base else 0


@njit(cache=True, fastmath=True)
def _dot(a, b, n):
    """sum_k a[k] b[k] over k < n (vectorised)."""
    acc = 0.0
    for k in range(n):
        acc += a[k] * b[k]
    return acc


@njit(cache=True)
def _forward(L, n, b, out):
    """Solve L out = b (L lower triangular, n x n)."""
    for i in range(n):
        out[i] = (b[i] - _dot(L[i], out, i)) / L[i, i]


@njit(cache=True)
def _backward(L, n, b):
    """Solve L^T x = b in place (b becomes x)."""
    for k in range(n - 1, -1, -1):
        b[k] /= L[k, k]
        xk = b[k]
        row = L[k]
        for i in range(k):
            b[i] -= row[i] * xk


@njit(cache=True)
def _append(rec, ws, e):
    """Add element e at the end of S (force 0): one new row of the factor.  False when the
    factor would lose positive definiteness (rounding)."""
    S, f, inS, L, tmp = ws.elements, ws.forces, ws.in_set, ws.factor, ws.tmp
    ints, si, sj = ws.ints, ws.si, ws.sj
    C = rec.influence
    ny = rec.yp.shape[0]
    n = ints[HS_N]
    ie, je = e // ny, e % ny
    for p in range(n):
        tmp[p] = C[abs(ie - si[p]), abs(je - sj[p])]
    row = L[n]
    _forward(L, n, tmp, row)
    d2 = C[0, 0]
    for p in range(n):
        d2 -= row[p] * row[p]
    if not d2 > 1e-12 * C[0, 0]:
        return False
    row[n] = math.sqrt(d2)
    S[n] = e
    si[n] = ie
    sj[n] = je
    f[n] = 0.0
    inS[e] = True
    ints[HS_N] = n + 1
    if ints[HS_W_VALID] == n:                 # w = L^-1 1 gains one entry
        w = ws.w
        w[n] = (1.0 - _dot(row, w, n)) / row[n]
        ints[HS_W_VALID] = n + 1
    return True


@njit(cache=True)
def _delete(ws, m):
    """Remove position m of S: delete row and column m of the factor and restore the
    trailing block by a rank-one update (L33' L33'^T = L33 L33^T + l l^T)."""
    S, f, inS, L, x = ws.elements, ws.forces, ws.in_set, ws.factor, ws.tmp
    ints, si, sj = ws.ints, ws.si, ws.sj
    n = ints[HS_N]
    inS[S[m]] = False
    for i in range(m + 1, n):
        ri = L[i]
        ro = L[i - 1]
        for j in range(m):
            ro[j] = ri[j]
        x[i - m - 1] = ri[m]
        for j in range(m + 1, i + 1):
            ro[j - 1] = ri[j]
        S[i - 1] = S[i]
        si[i - 1] = si[i]
        sj[i - 1] = sj[i]
        f[i - 1] = f[i]
    p = n - m - 1
    for k in range(p):
        kk = m + k
        lkk = L[kk, kk]
        r = math.sqrt(lkk * lkk + x[k] * x[k])
        cs = r / lkk
        sn = x[k] / lkk
        L[kk, kk] = r
        for i in range(k + 1, p):
            ii = m + i
            v = (L[ii, kk] + sn * x[i]) / cs
            L[ii, kk] = v
            x[i] = cs * x[i] - sn * v
    ints[HS_N] = n - 1
    ints[HS_W_VALID] = min(ints[HS_W_VALID], m)   # rows from m on changed


@njit(cache=True)
def _equality(rec, ws, delta_hist, c):
    """The equality problem on S: writes its forces z = C_SS^-1 (delta 1 - h_S) [N] and
    returns F [N] and delta [m] (delta = delta_hist - c F).

    With C_SS = L L^T, w = L^-1 1 and v = L^-1 h_S: 1^T C_SS^-1 1 = w.w, 1^T C_SS^-1 h_S =
    w.v, so F = (delta_hist w.w - w.v) / (1 + c w.w) and z = L^-T (delta w - v): one
    forward and one backward substitution (w is kept up to date as the set changes)."""
    s, L, w, v, z = ws.s, ws.factor, ws.w, ws.v, ws.solution
    ints, fl, si, sj = ws.ints, ws.floats, ws.si, ws.sj
    n = ints[HS_N]
    if n == 0:
        return 0.0, delta_hist
    for i in range(ints[HS_W_VALID], n):
        w[i] = (1.0 - _dot(L[i], w, i)) / L[i, i]
    ints[HS_W_VALID] = n
    zy = rec.zy
    for p in range(n):
        z[p] = s[si[p]] + zy[sj[p]]
    _forward(L, n, z, v)
    sy = _dot(w, w, n)
    fl[HS_SUM_Y] = sy
    szh = _dot(w, v, n)
    F = (delta_hist * sy - szh) / (1.0 + c * sy)
    delta = delta_hist - c * F
    for p in range(n):
        z[p] = delta * w[p] - v[p]
    _backward(L, n, z)
    return F, delta


@njit(cache=True)
def _step_back(ws):
    """Move the forces f of S towards the equality solution z as far as f >= 0 allows and
    drop the elements whose force reaches zero there.  False when z > 0 already (f = z)."""
    f, z, ints = ws.forces, ws.solution, ws.ints
    n = ints[HS_N]
    alpha = 1.0
    m_out = -1
    for p in range(n):
        if not z[p] > 0.0:
            d = f[p] - z[p]                       # f >= 0 >= z
            a = f[p] / d if d > 0.0 else 0.0
            if m_out < 0 or a < alpha:
                alpha = a
                m_out = p
    if m_out < 0:
        for p in range(n):
            f[p] = z[p]
        return False
    for p in range(n):
        f[p] += alpha * (z[p] - f[p])
    f[m_out] = 0.0
    # drop the elements at zero force that move out (z <= 0); one that joined at zero force
    # and whose force grows (z > 0) stays
    for p in range(n - 1, -1, -1):
        if not f[p] > 0.0 and (p == m_out or not z[p] > 0.0):
            _delete(ws, p)
        elif not f[p] > 0.0:
            f[p] = 0.0
    return True


@njit(cache=True)
def _add_violators(rec, ws, delta, tol, single):
    """Add to S the elements outside it whose gap g = h + u - delta is below -tol (with the
    forces of S as they are), or only the most negative one (``single``).  Only elements
    with h < delta can have one (u > 0).  Returns the number added, -1 when the factor
    failed.

    The approach u of a row's candidates is accumulated element of S by element of S over
    the row's contiguous range of columns (the influence table read forwards and backwards
    from the element's column), which vectorises."""
    s, f, inS, ints, si, sj = ws.s, ws.forces, ws.in_set, ws.ints, ws.si, ws.sj
    g_buf, u = ws.added, ws.u
    C = rec.influence
    zy = rec.zy
    nx = rec.xp.shape[0]
    ny = rec.yp.shape[0]
    jc = ny // 2
    n = ints[HS_N]
    worst = -tol
    e_worst = -1
    n_found = 0
    for i in range(nx):
        lim = delta - s[i]
        if not lim > zy[jc]:
            continue
        j = jc
        while j < ny and zy[j] < lim:
            j += 1
        lo, hi = ny - j, j
        for jj in range(lo, hi):
            u[jj] = 0.0
        for p in range(n):
            crow = C[abs(i - si[p])]
            fp = f[p]
            c0 = sj[p]
            top = min(c0, hi)
            for jj in range(lo, top):          # columns left of the element: C[., c0 - jj]
                u[jj] += crow[c0 - jj] * fp
            for jj in range(max(c0, lo), hi):  # at and right of it: C[., jj - c0]
                u[jj] += crow[jj - c0] * fp
        for jj in range(lo, hi):
            e = i * ny + jj
            if inS[e]:
                continue
            g = s[i] + zy[jj] - delta + u[jj]
            if g < -tol:
                g_buf[n_found] = e
                n_found += 1
                if g < worst:
                    worst = g
                    e_worst = e
    if n_found == 0:
        return 0
    if single:
        return 1 if _append(rec, ws, e_worst) else -1
    for k in range(n_found):
        if not _append(rec, ws, g_buf[k]):
            return -1
    return n_found


@njit(cache=True)
def _cold_start(rec, ws, delta):
    """An empty set starts from the elements whose rigid overlap exceeds half the deepest
    one, h < (delta + h_min) / 2: for a smooth (Hertzian) contact exactly the contact area,
    a^2 = R delta against the overlap's 2 R delta."""
    s, zy = ws.s, rec.zy
    nx = rec.xp.shape[0]
    ny = rec.yp.shape[0]
    hmin = math.inf
    for i in range(nx):
        hmin = min(hmin, s[i])
    hmin += zy[ny // 2]
    lim_all = 0.5 * (delta + hmin)
    for i in range(nx):
        for j in range(ny):
            if s[i] + zy[j] < lim_all:
                if not _append(rec, ws, i * ny + j):
                    return False
    return True


@njit(cache=True)
def halfspace_solve(rec, ws, delta_hist, c):
    """Solve the contact problem of a step with delta = delta_hist - c F (module docstring).

    The set of the last solve is the first guess (an empty one starts from
    :func:`_cold_start`); each round solves the equality problem on the set, stepping back
    while a force would turn negative, and then adds every element that penetrates; after
    20 rounds only the most penetrating one per round (Lawson and Hanson's rule, which
    terminates).

    Parameters
    ----------
    rec : HalfspaceRecord
        The elastic half-space.
    ws : HalfspaceWorkspace
        Its scratch, geometry set (:func:`halfspace_geometry`); keeps the contact set.
    delta_hist : float, m
        Approach the past forces leave.
    c : float, m/N
        Compliance of the current force.

    Returns
    -------
    force : float, N
    delta : float, m
    n_contact : int
        Elements in contact; -1 when the active-set iteration did not converge (or c < 0).
    """
    s, S, ints = ws.s, ws.elements, ws.ints
    zy = rec.zy
    ny = rec.yp.shape[0]
    if not (c >= 0.0 and math.isfinite(delta_hist)):
        return 0.0, delta_hist, -1
    # elements of the set that cannot touch leave it (their gap exceeds delta_hist)
    for m in range(ints[HS_N] - 1, -1, -1):
        if not s[S[m] // ny] + zy[S[m] % ny] < delta_hist:
            _delete(ws, m)
    hmin = math.inf
    for i in range(s.shape[0]):
        hmin = min(hmin, s[i])
    hmin += zy[ny // 2]
    if not hmin < delta_hist:
        return 0.0, delta_hist, 0
    if ints[HS_N] == 0 and not _cold_start(rec, ws, delta_hist):
        return 0.0, delta_hist, -1
    tol = 1e-11 * (delta_hist - hmin)
    n_el = rec.xp.shape[0] * ny
    F = 0.0
    delta = delta_hist
    for it in range(4 * n_el + 100):
        ok = False
        for _inner in range(n_el + 2):
            F, delta = _equality(rec, ws, delta_hist, c)
            if ints[HS_N] == 0 or not _step_back(ws):
                ok = True
                break
        if not ok:
            return F, delta, -1
        added = _add_violators(rec, ws, delta, tol, it >= 20)
        if added == 0:
            return F, delta, ints[HS_N]
        if added < 0:
            return F, delta, -1
    return F, delta, -1


@njit(cache=True)
def halfspace_force(rec, ws, delta):
    """Force [N] at the approach ``delta`` [m] (no compliance), the contact stiffness
    dF/d delta = 1^T C_SS^-1 1 of its contact set [N/m] and the elements in contact.

    Parameters
    ----------
    rec : HalfspaceRecord
        The elastic half-space.
    ws : HalfspaceWorkspace
        Its scratch, geometry set (:func:`halfspace_geometry`).
    delta : float, m
        Approach.
    """
    F, d, n = halfspace_solve(rec, ws, delta, 0.0)
    k = ws.floats[HS_SUM_Y] if n > 0 else 0.0
    return F, k, n


@njit(cache=True)
def halfspace_approach(rec, ws, P):
    """Approach [m] under the load ``P`` [N]: Newton's method on F(delta) = P from above,
    exact once the contact set repeats (F is affine in delta for a fixed set), bisection
    where a step leaves the bracket.  NaN for P <= 0 or non-finite inputs.

    Parameters
    ----------
    rec : HalfspaceRecord
        The elastic half-space.
    ws : HalfspaceWorkspace
        Its scratch, geometry set (:func:`halfspace_geometry`).
    P : float, N
        Load to carry.
    """
    s = ws.s
    hmin = math.inf
    for i in range(s.shape[0]):
        hmin = min(hmin, s[i])
    hmin += rec.zy[rec.yp.shape[0] // 2]
    if not (P > 0.0 and math.isfinite(hmin)):
        return math.nan
    lo = hmin
    step = 1e-6
    hi = lo + step
    bracketed = False
    for _ in range(200):
        F, k, n = halfspace_force(rec, ws, hi)
        if n < 0:
            return math.nan
        if F >= P:
            bracketed = True
            break
        lo = hi
        step *= 2.0
        hi = hmin + step
    if not bracketed:
        return math.nan
    delta = hi
    for _ in range(200):
        F, k, n = halfspace_force(rec, ws, delta)
        if n < 0:
            return math.nan
        if F > P:
            hi = delta
        elif F < P:
            lo = delta
        else:
            return delta
        new = delta - (F - P) / k if k > 0.0 else 0.5 * (lo + hi)
        if not (lo <= new <= hi):
            new = 0.5 * (lo + hi)
        if abs(new - delta) <= 1e-15 * abs(new) + 1e-300:
            return new
        delta = new
    return math.nan


@njit(cache=True)
def halfspace_record(rec, ws, n, delta, n_c, out, store_springs, col):
    """Contact length along the rail [m], contact area [m2] and peak pressure [Pa] of step
    ``n`` (the latter two if ``out`` holds them); True when an element at the edge of the
    area is in contact.

    Parameters
    ----------
    rec : HalfspaceRecord
        The elastic half-space.
    ws : HalfspaceWorkspace
        Its scratch, contact set of the step (:func:`halfspace_solve`).
    n : int
        Step.
    delta : float, m
        Approach of the step (unused: the contact set is in ``ws``).
    n_c : int
        Elements in contact (unused).
    out : OutputRecord
        Output arrays, written at step ``n`` in column ``col``.
    store_springs : bool
        Whether to store spring forces (unused: the half-space has no springs).
    col : int
        The wheel: the column of the per-wheel outputs.
    """
    f, ints, si, sj = ws.forces, ws.ints, ws.si, ws.sj
    nx = rec.xp.shape[0]
    ny = rec.yp.shape[0]
    m = ints[HS_N]
    i_lo, i_hi = nx, -1
    fmax = 0.0
    edge = False
    for p in range(m):
        i = si[p]
        j = sj[p]
        i_lo = min(i_lo, i)
        i_hi = max(i_hi, i)
        fmax = max(fmax, f[p])
        if i == 0 or i == nx - 1 or j == 0 or j == ny - 1:
            edge = True
    out.contact_length[n, col] = (i_hi - i_lo + 1) * (rec.xp[1] - rec.xp[0]) if m > 0 else 0.0
    if out.contact_area.shape[0] > n:
        out.contact_area[n, col] = m * rec.element_area
        out.peak_pressure[n, col] = fmax / rec.element_area
    return edge


register_model(HalfspaceRecord, workspace=halfspace_workspace, geometry=halfspace_geometry,
               force=halfspace_force, solve=halfspace_solve, approach=halfspace_approach,
               record=halfspace_record)
