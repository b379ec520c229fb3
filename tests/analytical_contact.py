"""Analytic references of the contact models (not used by the library).

Each function derives its result from contact theory or the flat's geometry alone, never
from wheelrail's own numerics.
"""

import math

import numpy as np
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk


def hertz_ellipse(Rx, Ry, e_star, force):
    """Hertz's elliptic contact of two bodies with the gap x^2/(2 Rx) + y^2/(2 Ry).

    Johnson, Contact Mechanics (1985), section 4.2: with A = 1/(2 R_long), B = 1/(2 R_short)
    (A < B), e^2 = 1 - (b/a)^2 of the semi-axes a (along the less curved direction) > b and
    the complete elliptic integrals K(e), E(e),

        B / A = (E / (1 - e^2) - K) / (K - E),
        A = p0 b / (E* a^2 e^2) (K - E),   F = (2/3) pi a b p0,   delta = p0 b K / E*.

    A circle (Rx = Ry = R) gives a^3 = 3 F R / (4 E*), delta = a^2 / R.

    Returns
    -------
    ax, ay : float, m
        Semi-axes along x and y.
    p0 : float, Pa
        Peak pressure.
    delta : float, m
        Approach.
    """
    A, B = 1.0 / (2 * Rx), 1.0 / (2 * Ry)
    if abs(A - B) <= 1e-14 * A:
        a = (3 * force * Rx / (4 * e_star)) ** (1 / 3)
        return a, a, 3 * force / (2 * math.pi * a * a), a * a / Rx
    lo, hi = min(A, B), max(A, B)

    def ratio(e2):
        K, E = ellipk(e2), ellipe(e2)
        return (E / (1 - e2) - K) / (K - E)

    e2 = brentq(lambda e2: ratio(e2) - hi / lo, 1e-12, 1 - 1e-12, xtol=1e-15)
    K, E = ellipk(e2), ellipe(e2)
    a = (3 * force * (K - E) / (2 * math.pi * e_star * e2 * lo)) ** (1 / 3)
    b = a * math.sqrt(1 - e2)
    p0 = 3 * force / (2 * math.pi * a * b)
    delta = p0 * b * K / e_star
    return (a, b, p0, delta) if A < B else (b, a, p0, delta)


def new_flat_trajectory(phi, R, depth):
    """Drop [m] of the centre of a rigid wheel with a new flat on a rigid flat rail.

    The flat is a chord; while it is at the bottom (|phi| < Phi0/2, cos(Phi0/2) = 1 - d/R)
    the wheel stands on the corner behind or ahead of the bottom and pivots about it: the
    corner is at the angle Phi0/2 - |phi| from the vertical, so the centre stands at
    R cos(Phi0/2 - |phi|) and drops by R (1 - cos(Phi0/2 - |phi|)); elsewhere it rolls on
    its round part.
    """
    half = math.acos(1 - depth / R)
    p = np.abs((np.asarray(phi, dtype=float) + np.pi) % (2 * np.pi) - np.pi)
    return np.where(p < half, R * (1 - np.cos(half - p)), 0.0)


def support_drop(r_func, phi, R, half_angle, n=400001):
    """Drop [m] of a rigid wheel's centre by its definition: R - max over material points of
    r(psi) cos(psi - phi), the contour r densely sampled over the flat and around it."""
    psi = np.linspace(-half_angle - 0.05, half_angle + 0.05, n)
    r = r_func(psi)
    return np.array([R - np.max(r * np.cos(psi - p)) for p in np.atleast_1d(phi)])
