"""Loads on the track at fixed points: rail-seat (pad) and ballast forces, sleeper
displacements, rail bending moments and shear forces, from the same run as the contact force.

The track is linear, so every load at a fixed point is the convolution of the contact force
history with a Green's function from the moving contact point to that point: the point
tables of :mod:`wheelrail.track.point_tables`, tabulated over the force's position relative
to the point over 2 REACH + 1 bays.  A force farther away than the reach contributes nothing;
a point more than REACH - TAPER_BAYS = 6 bays (3.9 m) from the wheel sees only part of its
(small) load.  The loads do not depend on the speed.

A run's loads (:func:`fast_track_loads`):

* static start: the convolution of the whole force history, the constant preload before
  t = 0 included (as the contact point's in :mod:`wheelrail.core.stepping`);
* steady start: the loads of the periodic steady state, an influence line over rho that is
  computed once per steady state, plus the convolution of the deviation F - F_ss over the
  stepped part of the run (zero elsewhere), so that the cost is that of the stepped part.

A vehicle of several wheels (:class:`~wheelrail.model.vehicle.Vehicle`) loads every point
with the sum of its wheels' contributions, each its own force history convolved at its own
positions x + rel_j (``relative_offsets``; x is the wheel with the main flat), its steady
state's part the influence line of its column of the steady state over (phase, wheel).
The same tables serve every wheel, since they are functions of the force's position
relative to the point: a neighbour 2.56 m from a point (a bogie) is read at 3.9 bays, well
inside the reach.  A wheel farther than the reach from a point (a bogie 19 m away)
contributes nothing there, which leaves out its far field: the static influence line
beyond 8 bays is below 7.7e-4 of the peak for the pad force (1.8e-4 for the bending
moment), and the tables' sums over their duration match the static influence line within
1.1e-4 of the peak at every distance up to 6 bays, so the duration holds the neighbour's
influence as well as the wheel's own (measured, Run.greens_duration = 40 ms).  The default
points stay those near the main flat's impact; they see the neighbours' loads.

The direct solver reads the same quantities from its finite-element state at every step
(:mod:`wheelrail.solvers.direct`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.fft
import scipy.linalg
import scipy.sparse

from ..memo import BoundedCache
from ..core.trackloads import accumulate_spectra
from ..errors import ParameterError
from ..model.parameters import Model
from .fe import TrackModel, shape_functions
from .point_tables import RAIL_QUANTITIES, REACH, SLEEPER_QUANTITIES, PointTables, table_kinds
from .storage import key_hash

__all__ = ["TrackLoads", "QUANTITY_UNITS", "QUANTITY_NAMES", "default_points",
           "fast_track_loads", "convolve", "static_loads", "direct_readout", "split_direct",
           "channels", "points_memory"]

QUANTITY_UNITS = dict(pad_force="N", ballast_force="N", sleeper_displacement="m",
                      bending_moment="N m", shear_force="N")
QUANTITY_NAMES = dict(pad_force="rail-seat (pad) force, compression positive",
                      ballast_force="ballast force under the sleeper, compression positive",
                      sleeper_displacement="sleeper displacement, downward positive",
                      bending_moment="rail bending moment, sagging positive",
                      shear_force="rail shear force, dM/dx")


@dataclass(frozen=True)
class TrackLoads:
    """Which fixed points of the track a run reports loads at.

    Attributes
    ----------
    sleepers : tuple of float, m, optional
        Sleeper positions (x = 0 at a sleeper, whole multiples of L_S); default the four
        nearest the impact position, two before it and two after.
    rail_points : tuple of float, m, optional
        Rail sections for the bending moment and the shear force; default above those
        sleepers and at the midspans between them.
    """

    sleepers: tuple | None = None
    rail_points: tuple | None = None

    def resolve(self, model: Model) -> tuple[np.ndarray, np.ndarray]:
        """The sleeper positions and rail points [m] of this choice for ``model``."""
        L = model.track.sleeper_spacing
        s_def, r_def = default_points(model)
        s = s_def if self.sleepers is None else _positions(self.sleepers, "sleepers")
        r = r_def if self.rail_points is None else _positions(self.rail_points, "rail_points")
        off = np.abs(s / L - np.rint(s / L)) > 1e-9
        if np.any(off):
            raise ParameterError(
                f"TrackLoads.sleepers: {float(s[np.argmax(off)])!r} m is not a sleeper "
                f"position; sleepers lie at whole multiples of Track.sleeper_spacing = {L!r} m "
                f"(x = 0 at a sleeper)", field="TrackLoads.sleepers")
        return np.rint(s / L) * L, r


def _positions(values, name: str) -> np.ndarray:
    try:
        a = np.atleast_1d(np.asarray(values, dtype=float))
    except (TypeError, ValueError):
        raise ParameterError(f"TrackLoads.{name} = {values!r}: positions in m, a sequence of "
                             f"numbers", field=f"TrackLoads.{name}") from None
    if a.ndim != 1 or a.size == 0 or not np.all(np.isfinite(a)):
        raise ParameterError(f"TrackLoads.{name} = {values!r}: one or more finite positions "
                             f"in m", field=f"TrackLoads.{name}")
    return a


def default_points(model: Model) -> tuple[np.ndarray, np.ndarray]:
    """The four sleepers nearest the impact position (two before, two after) and the rail
    points above them and at the three midspans between them [m].

    Parameters
    ----------
    model : Model
    """
    L = model.track.sleeper_spacing
    j = math.floor(model.run.impact_position + 1e-12)
    s = (j + np.arange(-1, 3)) * L
    r = (j - 1 + np.arange(7) / 2.0) * L
    return s, r


def channels(model: Model, spec: TrackLoads, tables: PointTables):
    """The channels of a run: for each, its table and the sleeper at or before its point.

    Parameters
    ----------
    model : Model
    spec : TrackLoads
    tables : PointTables

    Returns
    -------
    sleeper_x, rail_x : ndarray, m
    kind : ndarray (n_ch,), int64
        Sleeper channels first (pad, ballast, displacement of each sleeper), then the rail
        channels (moment, shear of each point).
    x_base : ndarray (n_ch,), m
    """
    L = model.track.sleeper_spacing
    s, r = spec.resolve(model)
    kind, base = [], []
    for q in SLEEPER_QUANTITIES:
        for x in s:
            kind.append(tables.kind_index(q, 0.0))
            base.append(x)
    for q in RAIL_QUANTITIES:
        for x in r:
            f = round(float(x / L) % 1.0, 9) % 1.0
            kind.append(tables.kind_index(q, f))
            base.append(float(np.floor(x / L + 1e-9)) * L)
    return s, r, np.array(kind, dtype=np.int64), np.array(base, dtype=float)


def _split(values: np.ndarray, n_s: int, n_r: int) -> dict:
    """The channel columns as the Dataset's variables."""
    out = {}
    for i, q in enumerate(SLEEPER_QUANTITIES):
        out[q] = values[:, i * n_s:(i + 1) * n_s]
    o = len(SLEEPER_QUANTITIES) * n_s
    for i, q in enumerate(RAIL_QUANTITIES):
        out[q] = values[:, o + i * n_r:o + (i + 1) * n_r]
    return out


def convolve(tables: PointTables, force: np.ndarray, x_src: np.ndarray, kind: np.ndarray,
             base: np.ndarray, n_lo: int, n_hi: int) -> np.ndarray:
    """Loads at points from a force history, by blocks of FFT convolution.

    Parameters
    ----------
    tables : PointTables
    force : ndarray (n,), N
        Force of steps k = 0 .. n-1 (first-order hold between them).
    x_src : ndarray (n,), m
        Where each acts (wheel-centre position, x = 0 at a sleeper).
    kind : ndarray (n_ch,), int64
        Table of each point.
    base : ndarray (n_ch,), m
        The sleeper at or before each point.
    n_lo, n_hi : int
        Output steps n_lo .. n_hi - 1 (in the numbering of ``force``).

    Returns
    -------
    ndarray (n_hi - n_lo, n_ch)
    """
    le, E, K = tables.element_length, tables.nodes_per_bay, tables.reach
    n_g, n_fft = tables.n_g, tables.n_fft
    B = n_fft - n_g + 1
    n = len(force)
    m = np.floor(x_src / le + 1e-9).astype(np.int64)             # element of each force
    Nw = shape_functions(np.clip(x_src / le - m, 0.0, 1.0), le, tables.shear_parameter)[0]
    Fw = force[:, None] * Nw                                    # (n, 4)
    bay = np.floor_divide(m, E)
    g = bay * (E + 1) + (m - bay * E)                           # (bay, node) of the left node
    j_bay = np.rint(base / tables.sleeper_spacing).astype(np.int64)
    y = np.zeros((n_hi - n_lo, len(kind)))
    Y_re = np.empty((len(kind), n_fft // 2 + 1))
    Y_im = np.empty_like(Y_re)
    for b0 in range(0, n, B):
        b1 = min(n, b0 + B)
        if b0 >= n_hi:
            break
        if b1 + n_g - 1 <= n_lo or not np.any(Fw[b0:b1]):
            continue
        gg = g[b0:b1]
        bay_lo = int(bay[b0:b1].min())
        g_lo = bay_lo * (E + 1)
        n_rows = int(gg.max()) - g_lo + 2
        a = np.zeros((n_rows, 2, n_fft))
        k = np.arange(b1 - b0)
        i0 = gg - g_lo
        a[i0, 0, k] = Fw[b0:b1, 0]              # each (row, step) once per statement
        a[i0, 1, k] = Fw[b0:b1, 1]
        a[i0 + 1, 0, k] += Fw[b0:b1, 2]
        a[i0 + 1, 1, k] += Fw[b0:b1, 3]
        A = scipy.fft.rfft(a, axis=-1)
        accumulate_spectra(np.ascontiguousarray(A.real), np.ascontiguousarray(A.imag),
                           tables.S_re, tables.S_im, kind, (bay_lo - j_bay + K) * (E + 1),
                           Y_re, Y_im)
        yb = scipy.fft.irfft(Y_re + 1j * Y_im, n_fft, axis=-1)  # steps b0 .. b0 + n_fft - 1
        t0, t1 = max(b0, n_lo), min(b0 + n_fft, n_hi)
        if t1 > t0:
            y[t0 - n_lo:t1 - n_lo] += yb[:, t0 - b0:t1 - b0].T
    return y


#: influence lines of the steady states, per steady state and table (a few kept)
_INFLUENCE = BoundedCache(8)


def _influence(steady, tables: PointTables, wheel: int = 0, rel: float = 0.0):
    """Loads of the steady state's wheel ``wheel`` (at ``rel`` [m] from the wheel with the
    main flat) at a point of each kind over the main wheel's position (the influence lines
    of the periodic steady state).

    Returns (k_lo, I): I[q, k - k_lo] is the load of kind q at a point whose sleeper is at
    x = 0 when the wheel with the main flat is at x = k h, h = L_S / N (so that the wheel
    is at k h + rel).
    """
    memo = (key_hash(steady.key), key_hash(tables.key), float(tables.dt), int(wheel),
            float(rel))
    hit = _INFLUENCE.get(memo)
    if hit is not None:
        return hit
    L, N = tables.sleeper_spacing, steady.steps_per_bay
    h = L / N
    n_g, K = tables.n_g, tables.reach
    k_lo = -K * N - 1 - int(math.ceil(rel / h))
    k_hi = (K + 1) * N + n_g + 1 - int(math.floor(rel / h))
    k_src = np.arange(k_lo - n_g + 1, k_hi + 1)
    force = steady.force[np.mod(k_src, N), wheel]
    n_k = len(tables.kinds)
    out = convolve(tables, force, k_src * h + rel, np.arange(n_k, dtype=np.int64),
                   np.zeros(n_k), n_g - 1, len(k_src))
    return _INFLUENCE.put(memo, (k_lo, np.ascontiguousarray(out.T)))


def _in_reach(tables: PointTables, x_src: np.ndarray, base: np.ndarray) -> bool:
    """Whether a force at the positions ``x_src`` [m] comes within some point's tables."""
    L, K = tables.sleeper_spacing, tables.reach
    return bool(x_src.size and x_src.min() < base.max() + (K + 1) * L
                and x_src.max() > base.min() - K * L)


def fast_track_loads(model: Model, x: np.ndarray, force: np.ndarray, tables: PointTables,
                     spec: TrackLoads, steady=None, first: int = 0, n_done: int = 0) -> dict:
    """The loads at the chosen points over a fast run: the sum of every wheel's.

    Parameters
    ----------
    model : Model
        Its vehicle places the wheels (``Vehicle.relative_offsets``).
    x : ndarray (n,), m
        Positions of the wheel with the main flat over the run (equally spaced by v dt).
    force : ndarray (n, n_wheels), N
        Its contact force per wheel (the kernel's output, :class:`~wheelrail.core.records.
        OutputRecord`), in the order of the vehicle's wheels.
    tables : PointTables
        At the run's time step.
    spec : TrackLoads
    steady : SteadyState, optional
        The steady state the run started from (None: the static start), over (phase,
        wheel).
    first, n_done : int
        With ``steady``: the run's steps first .. first + n_done - 1 were stepped.

    Returns
    -------
    dict
        ``sleeper_x``, ``rail_point_x`` [m] and, over (time, point), the quantities of
        :data:`SLEEPER_QUANTITIES` and :data:`RAIL_QUANTITIES`.
    """
    rel = np.asarray(model.vehicle.relative_offsets, dtype=float)
    if force.ndim != 2 or force.shape[1] != len(rel):
        raise ValueError(f"fast_track_loads: the force must be (n, {len(rel)}), one column "
                         f"per wheel of the vehicle; got the shape {force.shape}")
    s, r, kind, base = channels(model, spec, tables)
    if steady is None:
        values = _static_start(model, x, force, rel, tables, kind, base)
    else:
        values = _steady_start(x, force, rel, tables, kind, base, steady, first, n_done)
    out = _split(values, len(s), len(r))
    out.update(sleeper_x=s, rail_point_x=r)
    return out


def _static_start(model: Model, x, force, rel, tables: PointTables, kind, base) -> np.ndarray:
    """Every wheel's whole force history, the preload before t = 0 included, convolved at
    its positions and summed (n, n_ch)."""
    n, n_g = len(x), tables.n_g
    step = (x[-1] - x[0]) / (n - 1) if n > 1 else model.run.speed * tables.dt
    values = None
    for j, d in enumerate(rel):
        xs = x[0] + d + (np.arange(n + n_g) - n_g) * step
        if values is not None and not _in_reach(tables, xs, base):
            continue                   # beyond every point's reach: nothing (module)
        F = np.concatenate([np.full(n_g, model.wheel.preload), force[:, j]])
        y = convolve(tables, F, xs, kind, base, n_g, len(F))
        values = y if values is None else values + y
    return values


def _steady_start(x, force, rel, tables: PointTables, kind, base, steady, first: int,
                  n_done: int) -> np.ndarray:
    """Every wheel's steady-state influence line and the convolution of its deviation from
    the steady state over the stepped part, summed (n, n_ch)."""
    n, n_g = len(x), tables.n_g
    L, N = tables.sleeper_spacing, steady.steps_per_bay
    k0 = int(np.rint(x[0] * (N / L)))               # x is the grid k h, k = k0, k0 + 1, ..
    j_bay = np.rint(base / L).astype(np.int64)
    values = np.zeros((n, len(kind)))
    for j, d in enumerate(rel):
        k_lo, infl = _influence(steady, tables, j, float(d))
        n_i = infl.shape[1]
        for c in range(len(kind)):
            i0 = k0 - int(j_bay[c]) * N - k_lo     # influence index of step 0
            a, b = max(0, -i0), min(n, n_i - i0)
            if b > a:
                if j == 0:
                    values[a:b, c] = infl[kind[c], i0 + a:i0 + b]
                else:
                    values[a:b, c] += infl[kind[c], i0 + a:i0 + b]
    if n_done > 0:
        sl = slice(first, first + n_done)
        phase = steady.phases(x[sl])
        end = min(n, first + n_done + n_g)
        for j, d in enumerate(rel):
            xs = x[sl] + d
            if j and not _in_reach(tables, xs, base):
                continue
            dF = force[sl, j] - steady.force[phase, j]
            values[first:end] += convolve(tables, dF, xs, kind, base, 0, end - first)
    return values


def direct_readout(model: Model, spec: TrackLoads):
    """The direct solver's readout (D, V) of the chosen points, channels as in
    :func:`channels`, and the points (sleeper_x, rail_x) [m].

    Parameters
    ----------
    model : Model
    spec : TrackLoads
    """
    s, r = spec.resolve(model)
    tm = TrackModel(model.track)
    Ds, Vs = [], []
    for q in SLEEPER_QUANTITIES:
        D, V = tm.readout(q, tm.origin + s)
        Ds.append(D)
        Vs.append(V)
    for q in RAIL_QUANTITIES:
        D, V = tm.readout(q, tm.origin + r)
        Ds.append(D)
        Vs.append(V)
    return (scipy.sparse.vstack(Ds).tocsr(), scipy.sparse.vstack(Vs).tocsr()), s, r


def split_direct(values: np.ndarray, s: np.ndarray, r: np.ndarray) -> dict:
    """The direct kernel's ``track_loads`` columns as the Dataset's variables.

    Parameters
    ----------
    values : ndarray (n, n_ch)
        Loads [their units], channels as in :func:`channels`.
    s, r : ndarray, m
        Sleeper positions and rail points.
    """
    out = _split(values, len(s), len(r))
    out.update(sleeper_x=s, rail_point_x=r)
    return out


def static_loads(model: Model, spec: TrackLoads) -> dict:
    """The static loads of the chosen points under the vehicle standing still, the wheel
    with the main flat right above each point and every other wheel at its offset from it
    (one wheel: the preload right above the point).

    Parameters
    ----------
    model : Model
    spec : TrackLoads

    Returns
    -------
    dict
        For each quantity, an array over its points [its unit]: the pad force, ballast
        force and displacement of each sleeper with the main wheel above that sleeper, the
        bending moment and shear force of each rail point with it at that point (one wheel:
        the peak of the static influence line; the shear force there is the mean of both
        sides).  With several wheels the track is taken as periodic (as the tables take
        it): each point is placed in the bay at x = 0 at its own bay fraction, the wheels
        about it (the track model holds every offset, :func:`wheelrail.track.ends.
        check_reach`).
    """
    s, r = spec.resolve(model)
    rel = tuple(float(d) for d in model.vehicle.relative_offsets)
    memo = (model.track, float(model.wheel.preload), tuple(s), tuple(r), rel)
    if memo in _STATIC:
        return {k: v.copy() for k, v in _STATIC[memo].items()}
    tm = TrackModel(model.track)
    P = model.wheel.preload
    L = model.track.sleeper_spacing
    cb = tm.static_factor()
    out = {}
    for q, pts in [(q, s) for q in SLEEPER_QUANTITIES] + [(q, r) for q in RAIL_QUANTITIES]:
        if len(rel) == 1:
            xs = tm.origin + pts
            f = tm.load_vector(xs) * P
        else:
            xs = tm.origin + pts - np.floor(pts / L + 1e-9) * L
            f = sum(tm.load_vector(xs + d) for d in rel) * P
        u = scipy.linalg.cho_solve_banded((cb, False), f)
        D, _ = tm.readout(q, xs)
        out[q] = np.asarray((D @ u).diagonal()).ravel()
    _STATIC.put(memo, out)
    return {k: v.copy() for k, v in out.items()}


#: the static loads of the last few tracks, preloads and points
_STATIC = BoundedCache(16)


def points_memory(model: Model, spec: TrackLoads, kept: int = 1) -> float:
    """Memory [bytes] of the track loads' point tables in one process: the tables it keeps
    (complex64 spectra and their float32 real and imaginary parts, of every table kind,
    (2 REACH + 1) (E + 1) nodes, 2 DOFs) and the raw tables (float64 and float32,
    (2 REACH + 1) (n_positions + 1) rows) and nodal tables (float64) it builds one from.

    Parameters
    ----------
    model : Model
    spec : TrackLoads
    kept : int
        Point tables the process keeps at once (one per time step).
    """
    r, tr = model.run, model.track
    kinds = len(table_kinds(spec.resolve(model)[1], tr.sleeper_spacing))
    n_g = int(round(r.greens_duration / r.time_step)) + 1
    n_fft = 1 << int(math.ceil(math.log2(2 * n_g)))
    bays = 2 * REACH + 1
    spectra = kinds * bays * (tr.elements_per_bay + 1) * 2 * (n_fft // 2 + 1) * 16.0
    raw = kinds * bays * (r.n_positions + 1) * n_g * 12.0
    nodal = kinds * bays * (tr.elements_per_bay + 1) * 2 * n_g * 8.0 * 2
    return kept * spectra + raw + nodal
