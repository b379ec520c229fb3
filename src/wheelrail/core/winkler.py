"""Numba kernels: the Winkler bedding of the paper (eq. 19), one of the contact models.

Spring j at x'_j has the deflection  dzeta_j = delta - s_j  with the gap function
s_j = z_W(x'_j) - r(x + x'_j) (wheel profile on the reduced wheel minus combined
roughness).  A spring carries k dx' dzeta_j when dzeta_j >= 0 and nothing in tension:

    F_n = sum_j k dx' max(0, delta - s_j),   k = E / (2 (1 - nu^2)).

Its record is :class:`~wheelrail.core.records.ContactRecord` (spring positions, spring
stiffness), its scratch :class:`WinklerWorkspace`; the model's functions are registered with
the interface of :mod:`wheelrail.core.contact`.
"""

import math
from collections import namedtuple

import numpy as np
from numba import njit

from .contact import register_model
from .profile import gap_is_round, round_profile, window_gap
from .records import ContactRecord

__all__ = ["WinklerWorkspace", "bedding_force", "solve_contact", "approach_for_force",
           "winkler_workspace", "winkler_geometry", "winkler_force", "winkler_solve",
           "winkler_approach", "winkler_record"]

WinklerWorkspace = namedtuple("WinklerWorkspace", [
    "base",           # ndarray (n_springs,), m: round profile of the reduced wheel at x'
    "s",              # ndarray (n_springs,), m: gap function at the springs
    "z",              # ndarray (n_springs,), m: buffer of the wheel profile
    "zx",             # ndarray (n_springs,): buffer of its slope
    "work",           # ndarray (n_springs,), m: candidate springs of the contact equation
    "rbuf",           # ndarray (n_springs,), m: roughness under the springs
    "ints",           # ndarray (3,), int64: [gap is the round profile (1/0), first spring,
                      # one past the last spring that can touch]
])
WinklerWorkspace.__doc__ = "The Winkler bedding's scratch of one kernel call (arrays, written)."


@njit(cache=True, fastmath=True)
def bedding_force(delta, s, kdx):
    """Normal force [N] and number of springs in contact for approach ``delta`` [m].

    Parameters
    ----------
    delta : float, m
    s : ndarray (n,), m
        Gap function z_W - r at the springs.
    kdx : float, N/m
        Stiffness of one spring, k dx'.
    """
    f = 0.0
    n = 0
    for j in range(s.shape[0]):
        d = delta - s[j]
        f += max(d, 0.0)
        n += 1 if d >= 0.0 else 0
    return kdx * f, n


@njit(cache=True)
def solve_contact(delta_hist, c, s, kdx, work):
    """Solve the implicit contact equation  delta = delta_hist - c F(delta).

    ``c`` [m/N] is the compliance with which the current force moves wheel and rail apart
    (the current-step weight of the convolutions plus the element-interior compliance).
    The residual g(delta) = delta - delta_hist + c F(delta) is convex, increasing and
    piecewise linear; Newton's method started at delta_hist (where g >= 0) decreases
    monotonically to the root and is exact once the set of springs in contact repeats.
    Since delta <= delta_hist, only springs with s_j < delta_hist can carry force; they are
    gathered into ``work`` (length >= len(s)) first.

    Each Newton step that does not end the iteration takes at least one spring out of
    contact, so at most (number of candidates + 1) steps are needed; ``n_contact = -1``
    reports that this bound was reached (only non-finite inputs can do that).

    Parameters
    ----------
    delta_hist : float, m
        Approach the past forces leave.
    c : float, m/N
        Compliance of the current force (>= 0).
    s : ndarray (n,), m
        Gap function at the springs.
    kdx : float, N/m
        Stiffness of one spring, k dx'.
    work : ndarray (>= n,)
        Scratch for the candidate springs.

    Returns
    -------
    force : float, N
    delta : float, m
    n_contact : int
        Springs in contact; -1 if the iteration did not converge.
    """
    m = 0
    for j in range(s.shape[0]):
        if s[j] < delta_hist:
            work[m] = s[j]
            m += 1
    if m == 0:
        return 0.0, delta_hist, 0
    cand = work[:m]
    delta = delta_hist
    F, n = bedding_force(delta, cand, kdx)
    if c == 0.0:
        return F, delta, n
    for _ in range(m + 2):
        g = delta - delta_hist + c * F
        delta = delta - g / (1.0 + c * kdx * n)
        F_new, n_new = bedding_force(delta, cand, kdx)
        if n_new == n:
            return F_new, delta, n_new
        F, n = F_new, n_new
    return F, delta, -1


@njit(cache=True)
def approach_for_force(P, s, kdx):
    """Approach delta [m] at which the bedding carries the force ``P`` [N] (P > 0).

    Brackets the root from above by doubling (at most 200 times) and then follows Newton's
    method down, which is exact once the set of springs in contact repeats (at most
    len(s) + 2 steps).  Returns NaN when either bound is reached (non-finite or absurd
    inputs) instead of looping.

    Parameters
    ----------
    P : float, N
        Load to carry.
    s : ndarray (n,), m
        Gap function at the springs.
    kdx : float, N/m
        Stiffness of one spring, k dx'.
    """
    lo = np.min(s)
    if not (math.isfinite(lo) and P > 0.0 and kdx > 0.0):
        return math.nan
    step = max(1.0, 8.0 * 2.220446049250313e-16 * abs(lo))   # at least a few ulps of lo
    hi = lo + step
    bracketed = False
    for _ in range(200):
        if bedding_force(hi, s, kdx)[0] >= P:
            bracketed = True
            break
        step *= 2.0
        hi = lo + step
    if not bracketed:
        return math.nan
    for _ in range(s.shape[0] + 2):
        # exact in the linear piece: Newton from the upper side (F convex increasing)
        F, n = bedding_force(hi, s, kdx)
        new = hi - (F - P) / (kdx * n)
        if abs(new - hi) <= 1e-16 + 1e-13 * abs(hi):
            return new
        hi = new
    return math.nan


@njit(cache=True)
def winkler_workspace(rec, prof):
    """The bedding's scratch: round profile of the reduced wheel ``base``, the gap ``s``,
    buffers, and ``ints`` = (gap is the round profile, first, one past the last spring that
    can touch).

    Parameters
    ----------
    rec : ContactRecord
        The bedding (spring positions, spring stiffness).
    prof : ProfileRecord
        Wheel profile (its radius).
    """
    ns = rec.xp.shape[0]
    base = np.empty(ns)
    round_profile(rec.xp, prof.radius, base)
    ints = np.zeros(3, dtype=np.int64)
    ints[2] = ns
    return WinklerWorkspace(base, np.empty(ns), np.empty(ns), np.empty(ns), np.empty(ns),
                            np.zeros(ns), ints)


@njit(cache=True)
def _below(base, bound):
    """One past the last index j >= centre with base[j] < bound (base symmetric, increasing
    away from the centre)."""
    c = base.shape[0] // 2
    if not base[c] < bound:
        return c
    lo, hi = c, base.shape[0]          # base[lo] < bound; base[hi] >= bound (or the end)
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if base[mid] < bound:
            lo = mid
        else:
            hi = mid
    return hi


@njit(cache=True, inline="always")
def winkler_geometry(rec, ws, phi, x, bound, prof, rough):
    """The gap function s_j over the window (:func:`wheelrail.core.profile.window_gap`),
    skipped while it stays the round profile, and the springs that can touch below
    ``bound`` [m]: a central range without roughness (a flat only removes material), all
    of them with it.

    Parameters
    ----------
    rec : ContactRecord
        The bedding.
    ws : WinklerWorkspace
        Its scratch (:func:`winkler_workspace`), written.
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
    base, s, z, zx, rbuf, ints = ws.base, ws.s, ws.z, ws.zx, ws.rbuf, ws.ints
    xp = rec.xp
    ns = xp.shape[0]
    n_rough = rough.values.shape[0]
    s_is_base = ints[0] == 1
    if not (s_is_base and gap_is_round(phi, prof.kind, prof.half_angle, prof.scale, prof.radius,
                                       prof.extra_kind.shape[0], n_rough, xp[ns - 1])):
        s_is_base = window_gap(phi, x, xp, prof, rough, base, bound, rbuf, z, zx, s, s_is_base)
    ints[0] = 1 if s_is_base else 0
    j0, j1 = 0, ns
    if n_rough == 0:
        j1 = _below(base, bound)
        j0 = ns - j1
    ints[1] = j0
    ints[2] = j1


@njit(cache=True, inline="always")
def winkler_force(rec, ws, delta):
    """The bedding's force [N], slope [N/m] and springs in contact at ``delta`` [m].

    Parameters
    ----------
    rec : ContactRecord
        The bedding.
    ws : WinklerWorkspace
        Its scratch, geometry set (:func:`winkler_geometry`).
    delta : float, m
        Approach.
    """
    s, ints = ws.s, ws.ints
    F, n = bedding_force(delta, s[ints[1]:ints[2]], rec.kdx)
    return F, rec.kdx * n, n


@njit(cache=True, inline="always")
def winkler_solve(rec, ws, delta_hist, c):
    """:func:`solve_contact` on the springs that can touch.

    Parameters
    ----------
    rec : ContactRecord
        The bedding.
    ws : WinklerWorkspace
        Its scratch, geometry set (:func:`winkler_geometry`).
    delta_hist : float, m
        Approach the past forces leave.
    c : float, m/N
        Compliance of the current force.
    """
    s, work, ints = ws.s, ws.work, ws.ints
    return solve_contact(delta_hist, c, s[ints[1]:ints[2]], rec.kdx, work)


@njit(cache=True, inline="always")
def winkler_approach(rec, ws, P):
    """:func:`approach_for_force` on the springs that can touch.

    Parameters
    ----------
    rec : ContactRecord
        The bedding.
    ws : WinklerWorkspace
        Its scratch, geometry set (:func:`winkler_geometry`).
    P : float, N
        Load to carry.
    """
    s, ints = ws.s, ws.ints
    return approach_for_force(P, s[ints[1]:ints[2]], rec.kdx)


@njit(cache=True, inline="always")
def winkler_record(rec, ws, n, delta, n_c, out, store_springs, col):
    """Contact length [m] (and the spring forces [N]) of step ``n``; True when a spring at
    either edge of the window is in contact.

    Parameters
    ----------
    rec : ContactRecord
        The bedding.
    ws : WinklerWorkspace
        Its scratch, geometry set (:func:`winkler_geometry`).
    n : int
        Step.
    delta : float, m
        Approach of the step.
    n_c : int
        Springs in contact.
    out : OutputRecord
        Output arrays, written at step ``n`` in column ``col``.
    store_springs : bool
        Whether to write the spring forces (``out.springs``).
    col : int
        The wheel: the column of the per-wheel outputs.
    """
    s = ws.s
    xp = rec.xp
    kdx = rec.kdx
    ns = s.shape[0]
    out.contact_length[n, col] = n_c * (xp[1] - xp[0])
    if store_springs:
        for j in range(ns):
            d = delta - s[j]
            out.springs[n, j] = kdx * d if d > 0.0 else 0.0
    return n_c > 0 and (delta - s[0] > 0.0 or delta - s[ns - 1] > 0.0)


register_model(ContactRecord, workspace=winkler_workspace, geometry=winkler_geometry,
               force=winkler_force, solve=winkler_solve, approach=winkler_approach,
               record=winkler_record)
