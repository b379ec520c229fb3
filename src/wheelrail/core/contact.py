"""Numba kernels: the Winkler bedding of independent contact springs (paper eq. 19).

Spring j at x'_j has the deflection  dzeta_j = delta - s_j  with the approach
delta = xi_W - xi_R (wheel minus rail position at the nominal contact point, downward
positive) and the gap function s_j = z_W(x'_j) - r(x + x'_j) (wheel profile minus combined
roughness).  A spring carries k dx' dzeta_j when dzeta_j >= 0 and nothing in tension:

    F_n = sum_j k dx' max(0, delta - s_j),   k = E / (2 (1 - nu^2)).
"""

import math

import numpy as np
from numba import njit

__all__ = ["bedding_force", "solve_contact", "approach_for_force"]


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
