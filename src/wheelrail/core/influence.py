"""Numba kernels: the influence coefficients of the half-space contact's element grid.

The approach of two elastic half-spaces of the same material at the centre of an element
per unit force spread uniformly over a rectangular element (Boussinesq; Love 1929; Johnson,
Contact Mechanics, eq. 3.25), C = I(x, y) / (pi E* h_x h_y) with

    I(x, y) = F(x + a, y + b) - F(x + a, y - b) - F(x - a, y + b) + F(x - a, y - b),
    F(X, Y) = X ln(Y + sqrt(X^2 + Y^2)) + Y ln(X + sqrt(X^2 + Y^2)),

a = h_x / 2, b = h_y / 2 (:mod:`wheelrail.core.halfspace` solves the contact on that grid).
"""

import math

from numba import njit

__all__ = ["rectangle_integral", "influence_table"]

@njit(cache=True)
def _F(X, Y):
    """X ln(Y + r) + Y ln(X + r), r = sqrt(X^2 + Y^2), without cancellation (0 ln 0 = 0)."""
    r = math.sqrt(X * X + Y * Y)
    if r == 0.0:
        return 0.0
    t = 0.0
    if X != 0.0:
        yr = Y + r if Y >= 0.0 else X * X / (r - Y)
        t += X * math.log(yr)
    if Y != 0.0:
        xr = X + r if X >= 0.0 else Y * Y / (r - X)
        t += Y * math.log(xr)
    return t


@njit(cache=True)
def rectangle_integral(x, y, a, b):
    """I(x, y) [m]: the integral of 1 / distance over the rectangle |x'| <= a, |y'| <= b
    seen from the point (x, y) on the surface (module docstring; Love 1929).

    Parameters
    ----------
    x, y : float, m
        Position of the point.
    a, b : float, m
        Half-sides of the rectangle.
    """
    x = abs(x)
    y = abs(y)
    return _F(x + a, y + b) - _F(x + a, y - b) - _F(x - a, y + b) + _F(x - a, y - b)


@njit(cache=True)
def influence_table(nx, ny, hx, hy, e_star, out):
    """The influence coefficients C [m/N] of the element grid, per index offset.

    out[di, dj] = I(di h_x, dj h_y) / (pi E* h_x h_y): the approach of the two surfaces at
    an element's centre per unit force spread uniformly over an element di, dj away.

    Parameters
    ----------
    nx, ny : int
        Elements along and across the rail.
    hx, hy : float, m
        Element sides.
    e_star : float, Pa
        Contact modulus E* = E / (2 (1 - nu^2)) of two equal bodies.
    out : ndarray (nx, ny), m/N
    """
    scale = 1.0 / (math.pi * e_star * hx * hy)
    for i in range(nx):
        for j in range(ny):
            out[i, j] = rectangle_integral(i * hx, j * hy, 0.5 * hx, 0.5 * hy) * scale
