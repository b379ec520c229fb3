"""The track between wheels: the cross terms of the moving Green's functions.

A wheel i feels the rail displacement that the loads of every wheel j cause at its own
contact.  With the wheels at fixed offsets x_i along the rail and one speed, the response of
wheel i's contact to an impulse under wheel j is the moving Green's function observed a
distance d = x_i - x_j from the load (:attr:`wheelrail.track.greens.MovingGreens.offsets`,
positive ahead): one table per track and speed, with one offset per distinct difference,
serves every wheel group with those differences (:func:`pair_offsets`).

A cross term differs from the wheel's own term in what it must cover.  At the load point
the response is there at once and has decayed after some tens of milliseconds; at an
offset d nothing arrives before the fastest wave of the rail (``|d| / sqrt(EI / rho I)``),
the response peaks with the shear wave (``|d| / sqrt(kGA / m')``, about 1.2 ms at 2.5 m),
and its time integral is the quasi-static deflection basin (on the paper's track the rail
lifts beyond 1.68 m from a load, by up to 5.8 % of the deflection under it at 2.24 m).  :func:`moving_load_compliance` reads a table as
the solvers do, for a constant load moving over the bay (its time integral), and
:func:`cut_time` gives the time after which the rest of a table changes that compliance by
less than a tolerance, i.e. where a cross term may be cut.  ``docs/accuracy.md`` shows how
the cross terms converge with the tables' duration and the track's length
(``benchmarks/bench_cross_greens.py``).
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from .greens import MovingGreens

__all__ = ["pair_offsets", "moving_load_compliance", "cumulative_compliance", "cut_time"]


def pair_offsets(wheel_offsets) -> tuple[np.ndarray, np.ndarray]:
    """The table offsets a wheel group needs and which one each pair of wheels reads.

    Parameters
    ----------
    wheel_offsets : sequence of float, m
        Positions of the wheels along the rail relative to the first (negative behind it),
        distinct.

    Returns
    -------
    offsets : ndarray, m
        The distinct differences d = x_i - x_j, 0 first (the wheel on itself), then the
        others in increasing order: the ``offsets`` of the table.
    pair : ndarray of int, shape (n_wheels, n_wheels)
        ``pair[i, j]``: the index into ``offsets`` of the rail at wheel i under a load at
        wheel j.
    """
    x = np.asarray(wheel_offsets, dtype=float).reshape(-1)
    if x.size == 0 or not np.all(np.isfinite(x)):
        raise ParameterError(f"wheel offsets = {list(x)!r}: give at least one finite offset [m]",
                             field="wheel_offsets")
    if len(np.unique(x)) != x.size:
        raise ParameterError(f"wheel offsets = {list(x)!r}: two wheels at the same place; the "
                             "offsets [m] must be distinct", field="wheel_offsets")
    # rounded to 1e-9 m: -19 - (-16.44) and 0 - 2.56 are one distance, not two floats
    d = np.round(x[:, None] - x[None, :], 9)
    others = np.unique(d[d != 0.0])
    offsets = np.concatenate([[0.0], others])
    pair = np.searchsorted(others, d) + 1
    pair[d == 0.0] = 0
    return offsets, pair


def _along(tab: np.ndarray, mg: MovingGreens, x: float, t: np.ndarray) -> np.ndarray:
    """``tab`` (positions, samples) at the excitation positions x - v t, interpolated."""
    npos = tab.shape[0]
    s = ((x - mg.speed * t) / mg.sleeper_spacing) % 1.0 * npos
    i = np.floor(s).astype(int) % npos
    a = s - np.floor(s)
    j = np.arange(len(t))
    return (1 - a) * tab[i, j] + a * tab[(i + 1) % npos, j]


def cumulative_compliance(mg: MovingGreens, x: float, offset_index: int = 0) -> np.ndarray:
    """The compliance of a constant moving load as the table's duration grows.

    The rail displacement [m/N] a distance ``offsets[offset_index]`` from a unit force that
    moves at the table's speed and is now at ``x``, summed over the impulses of its past
    positions x - v t up to each lag, linear in the excitation position, as the solvers read
    them: at the load point the near-field table for the first samples and the main one
    after, at a neighbour (offset not 0) the main table throughout
    (:mod:`wheelrail.core.group`).  The element
    interior compliance is not included (it belongs to the load point).

    Parameters
    ----------
    mg : MovingGreens
    x : float, m
        Load position, measured from a sleeper.
    offset_index : int
        Index into ``mg.offsets``.

    Returns
    -------
    ndarray, shape (n_samples,), m/N
        Entry m: the sum over lags 0 .. m.
    """
    t = mg.t
    if mg.offsets[offset_index] != 0.0:           # a neighbour: the main table throughout
        return np.cumsum(_along(mg.g[offset_index], mg, x, t)) * mg.dt
    nn = mg.g_near.shape[-1]
    g = np.concatenate([_along(mg.g_near[offset_index], mg, x, t[:nn]),
                        _along(mg.g[offset_index], mg, x, t)[nn:]])
    return np.cumsum(g) * mg.dt


def moving_load_compliance(mg: MovingGreens, x: float, offset_index: int = 0) -> float:
    """Rail displacement [m/N] at ``offsets[offset_index]`` from a unit constant load moving
    at the table's speed, now at ``x``: the whole table's :func:`cumulative_compliance`, and
    at the load point (offset 0) the element-interior compliance the solvers add there.

    Parameters
    ----------
    mg : MovingGreens
    x : float, m
        Load position, measured from a sleeper.
    offset_index : int
        Index into ``mg.offsets``.
    """
    w = float(cumulative_compliance(mg, x, offset_index)[-1])
    if mg.offsets[offset_index] == 0.0:
        n_int = len(mg.interior)
        w += float(mg.interior[int(round((x % mg.element_length) / mg.element_length * n_int))
                               % n_int])
    return w


def cut_time(mg: MovingGreens, offset_index: int, rtol: float, positions: int = 8) -> float:
    """The time [s] after which the rest of the table changes the moving-load compliance at
    an offset by less than ``rtol`` of the load point's, at every load position tried.

    Parameters
    ----------
    mg : MovingGreens
    offset_index : int
        Index into ``mg.offsets``.
    rtol : float, -
        Tolerance [-], relative to the compliance at the load point (offset 0).
    positions : int
        Load positions over the bay at which it is evaluated [-].

    Returns
    -------
    float, s
        The cut; the table's duration when even its last samples matter (then the table is
        too short for ``rtol``: compare with a longer one).
    """
    t = mg.t
    last = 0
    for x in np.arange(positions) * mg.sleeper_spacing / positions:
        ref = abs(moving_load_compliance(mg, x, 0))
        c = cumulative_compliance(mg, x, offset_index)
        rest = np.abs(c[-1] - c)                # what the samples after each lag add
        over = np.nonzero(rest > rtol * ref)[0]
        if over.size:
            last = max(last, int(over[-1]) + 1)
    return float(t[min(last, len(t) - 1)])
