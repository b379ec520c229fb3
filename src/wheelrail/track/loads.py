"""Loads on the track at fixed points: rail-seat (pad) and ballast forces, sleeper
displacements, rail bending moments and shear forces, from the same run as the contact force.

The track is linear, so every load at a fixed point is the convolution of the contact force
history with a Green's function from the moving contact point to that point.  The Green's
functions are the fixed-point readouts (:meth:`wheelrail.track.fe.TrackModel.readout`) of the
same finite-element integration that gives the moving Green's functions
(:func:`wheelrail.track.greens.compute_tables`): for an impulse at each of the ``n_positions``
excitation positions of the middle bay (and its end), the load at the sleepers and rail
sections up to :data:`REACH` bays either side.  By the periodicity of the track that
tabulates the load at a point over the force's position relative to it, over 2 REACH + 1
bays.  The model is linear in the load vector, so the tables over positions become tables of
the responses to unit impulses on the nodes' deflection and rotation (:func:`nodal_tables`):
a force anywhere in an element then loads the point exactly as in the finite-element model.
A force farther away than the reach contributes nothing; over the last :data:`TAPER_BAYS`
bays of the reach the tables fade out (:func:`reach_taper`), so a point more than
REACH - TAPER_BAYS = 6 bays (3.9 m) from the wheel sees only part of its (small) load.  The
loads do not
depend on the speed; a run whose time step differs from the integration's (the steady start)
reads them resampled by a cubic spline in time.  The tables are cached on disk beside the
moving Green's functions (``points-*.npz``, float32: the loads to 1e-7).

A run's loads (:func:`fast_track_loads`):

* static start: the convolution of the whole force history, the constant preload before
  t = 0 included (as the contact point's in :mod:`wheelrail.core.stepping`);
* steady start: the loads of the periodic steady state, an influence line over rho that is
  computed once per steady state, plus the convolution of the deviation F - F_ss over the
  stepped part of the run (zero elsewhere), so that the cost is that of the stepped part.

The direct solver reads the same quantities from its finite-element state at every step
(:mod:`wheelrail.solvers.direct`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import scipy.fft
import scipy.linalg
import scipy.sparse

from ..core.trackloads import accumulate_spectra, resample_rows
from ..errors import ParameterError
from ..model.parameters import Model
from ..model.track import Track
from .fe import TrackModel, shape_functions
from .greens import SCHEMA, MovingGreens, compute_tables, greens_key, moving_greens, read_npz, write_npz
from .storage import cache_dir, key_hash, load_checked, save_checked

__all__ = ["TrackLoads", "PointTables", "REACH", "SLEEPER_QUANTITIES", "RAIL_QUANTITIES",
           "QUANTITY_UNITS", "QUANTITY_NAMES", "default_points", "table_kinds",
           "readout_matrices", "points_key", "prepare_tables", "fast_track_loads", "convolve",
           "nodal_tables", "reach_taper", "TAPER_BAYS",
           "static_loads", "direct_readout", "split_direct", "channels", "points_memory"]

#: bays either side of a fixed point within which the contact force counts
REACH = 8
#: the last bays of the reach, over which the tables fade out (cos^2): a force entering the
#: reach would otherwise be switched on at once, and its step would make the point ring
TAPER_BAYS = 2
#: loads at a sleeper
SLEEPER_QUANTITIES = ("pad_force", "ballast_force", "sleeper_displacement")
#: loads of the rail at a section
RAIL_QUANTITIES = ("bending_moment", "shear_force")
QUANTITY_UNITS = dict(pad_force="N", ballast_force="N", sleeper_displacement="m",
                      bending_moment="N m", shear_force="N")
QUANTITY_NAMES = dict(pad_force="rail-seat (pad) force, compression positive",
                      ballast_force="ballast force under the sleeper, compression positive",
                      sleeper_displacement="sleeper displacement, downward positive",
                      bending_moment="rail bending moment, sagging positive",
                      shear_force="rail shear force, dM/dx")
#: version of the point tables' computation (with the moving Green's functions' SCHEMA)
POINTS_SCHEMA = 3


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


def table_kinds(rail_points, sleeper_spacing: float) -> list[tuple[str, float]]:
    """The tables a choice of rail points needs: (quantity, fraction of the bay).

    Sleeper quantities at fraction 0, the rail quantities at the bay fraction of each
    distinct rail point (rounded to 1e-9).

    Parameters
    ----------
    rail_points : sequence of float, m
    sleeper_spacing : float, m
    """
    frac = sorted({round(float(x / sleeper_spacing) % 1.0, 9) % 1.0 for x in rail_points})
    kinds = [(q, 0.0) for q in SLEEPER_QUANTITIES]
    kinds += [(q, f) for f in frac for q in RAIL_QUANTITIES]
    return kinds


def readout_matrices(track: Track, kinds, reach: int = REACH):
    """The readout (D, V) of all tables: rows q (2 reach + 1) + (reach - k) for the point of
    kind q at offset k bays from the middle bay's first sleeper (k = reach .. -reach).

    Parameters
    ----------
    track : Track
    kinds : list of (str, float)
        From :func:`table_kinds`.
    reach : int
    """
    tm = TrackModel(track)
    L = track.sleeper_spacing
    Ds, Vs = [], []
    for q, f in kinds:
        x = tm.origin + (np.arange(reach, -reach - 1, -1) + f) * L
        D, V = tm.readout(q, x)
        Ds.append(D)
        Vs.append(V)
    return scipy.sparse.vstack(Ds).tocsr(), scipy.sparse.vstack(Vs).tocsr()


def points_key(track: Track, dt: float, duration: float, n_positions: int, kinds,
               reach: int = REACH) -> dict:
    """What a point table depends on (its cache key).

    Parameters
    ----------
    track : Track
    dt : float, s
        Step of the Newmark integration.
    duration : float, s
    n_positions : int
    kinds : list of (str, float)
    reach : int
    """
    return dict(schema=POINTS_SCHEMA, greens_schema=SCHEMA, track=greens_key(
        track, 0.0, dt, duration, n_positions)["track"], dt=float(dt),
        duration=float(duration), n_positions=int(n_positions),
        kinds=[[q, float(f)] for q, f in kinds], reach=int(reach))


@dataclass(frozen=True, eq=False)
class PointTables:
    """Spectra of the nodal Green's functions of the loads at fixed points, for one time step.

    Row b (E + 1) + l of a table is node l = 0 .. E of the bay b - reach from the point's
    (E elements per bay; every bay has its own end nodes); its two columns d are the
    responses to a unit impulse on the node's deflection and rotation.  A force F at a position inside element m, local coordinate xi, loads the
    nodes m and m + 1 with F N(xi) (the element shape functions), so that the load at the
    point is exactly the finite-element model's for any force position.

    Attributes
    ----------
    dt : float, s
        Sampling interval (the run's time step).
    kinds : list of (str, float)
        Quantity and bay fraction of each table.
    reach : int
    nodes_per_bay : int
    element_length : float, m
    shear_parameter : float, -
        12 EI / (kGA l_e^2) of the elements (for their shape functions).
    sleeper_spacing : float, m
    n_g : int
        Lags of each Green's function.
    n_fft : int
        Length of the transforms (a power of 2, at least 2 n_g).
    S : ndarray (n_kinds, (2 reach + 1) (E + 1), 2, n_fft // 2 + 1), complex64
        rfft of the first-order-hold weights [unit per N] of lags 0 .. n_g - 1.
    key : dict
        The raw table's key (:func:`points_key`).
    """

    dt: float
    kinds: list
    reach: int
    nodes_per_bay: int
    element_length: float
    shear_parameter: float
    sleeper_spacing: float
    n_g: int
    n_fft: int
    S: np.ndarray
    key: dict

    @cached_property
    def S_re(self) -> np.ndarray:
        """Real part of :attr:`S` (float32, contiguous)."""
        return np.ascontiguousarray(self.S.real)

    @cached_property
    def S_im(self) -> np.ndarray:
        """Imaginary part of :attr:`S` (float32, contiguous)."""
        return np.ascontiguousarray(self.S.imag)

    def kind_index(self, quantity: str, fraction: float) -> int:
        """Index of the table of ``quantity`` at bay ``fraction``."""
        f = round(float(fraction), 9) % 1.0
        for i, (q, ff) in enumerate(self.kinds):
            if q == quantity and abs(ff - f) < 1e-9:
                return i
        raise KeyError((quantity, fraction))


def nodal_tables(raw: np.ndarray, track: Track, n_positions: int) -> np.ndarray:
    """Nodal Green's functions from the tables over excitation positions.

    An impulse at local coordinate xi of an element is the impulse N(xi) on its four nodal
    DOFs (w1, theta1, w2, theta2), so the response to it is N(xi) . H with H the responses
    to unit impulses on those DOFs.  Per bay offset, H_w of the E + 1 nodes of the bay is
    the table at the node's position; H_theta of both nodes of each element follows by least
    squares from the positions inside the element, each inner node's the mean of its two
    elements'.  Every bay keeps its own end nodes (the track model is periodic over a bay
    only up to the reflections from its ends).

    Parameters
    ----------
    raw : ndarray (n_kinds, n_bays, n_positions + 1, n_t)
        Tables over the positions k L_S / n_positions, k = 0 .. n_positions, of each bay
        offset.
    track : Track
    n_positions : int
        A multiple of Track.elements_per_bay with at least 3 positions per element.

    Returns
    -------
    ndarray (n_kinds, n_bays, E + 1, 2, n_t)
    """
    E = track.elements_per_bay
    p = n_positions // E
    le = track.sleeper_spacing / E
    phi = 12.0 * track.bending_stiffness / (track.shear_stiffness * le * le)
    n_k, n_b, _, n_t = raw.shape
    Nw = shape_functions(np.arange(1, p) / p, le, phi)[0]          # (p - 1, 4)
    pinv = np.linalg.pinv(Nw[:, [1, 3]])                            # (2, p - 1)
    H = np.zeros((n_k, n_b, E + 1, 2, n_t))
    H[:, :, :, 0] = raw[:, :, ::p]
    count = np.zeros(E + 1)
    for e in range(E):
        inner = raw[:, :, e * p + 1:(e + 1) * p]                    # (n_k, n_b, p - 1, n_t)
        rhs = (inner - Nw[:, 0, None] * H[:, :, e, 0][:, :, None]
               - Nw[:, 2, None] * H[:, :, e + 1, 0][:, :, None])
        th = np.einsum("ij,kbjt->kbit", pinv, rhs)
        H[:, :, e, 1] += th[:, :, 0]
        H[:, :, e + 1, 1] += th[:, :, 1]
        count[e] += 1
        count[e + 1] += 1
    H[:, :, :, 1] /= count[None, None, :, None]
    return H


def reach_taper(track: Track, reach: int = REACH, taper: int = TAPER_BAYS) -> np.ndarray:
    """Weight of the nodal tables over the node's position s relative to the point's
    sleeper: 1 for -(reach - taper) L <= s <= (reach + 1 - taper) L, falling as cos^2 to 0
    at -reach L and (reach + 1) L, the ends of the tables.

    Parameters
    ----------
    track : Track
    reach, taper : int
        Bays of the tables either side, and of the fade at their ends.

    Returns
    -------
    ndarray (2 reach + 1, E + 1)
    """
    E, L = track.elements_per_bay, track.sleeper_spacing
    s = ((np.arange(2 * reach + 1)[:, None] - reach) + np.arange(E + 1)[None, :] / E) * L
    lo = np.clip((s + reach * L) / (taper * L), 0.0, 1.0)
    hi = np.clip(((reach + 1) * L - s) / (taper * L), 0.0, 1.0)
    return np.sin(0.5 * np.pi * np.minimum(lo, hi)) ** 2


def _resample(H: np.ndarray, dt_raw: float, t: np.ndarray) -> np.ndarray:
    """``H`` [..., n] sampled at k dt_raw, read at the times ``t`` [s] by cubic (4-point
    Lagrange) interpolation: error O((w dt)^4), 1e-6 at 1 kHz and dt = 20 us."""
    n = H.shape[-1]
    s = t / dt_raw
    k0 = np.clip(np.floor(s).astype(np.int64) - 1, 0, n - 4)
    nodes = k0[:, None] + np.arange(4)[None, :]                      # (n_t, 4)
    w = np.ones((len(t), 4))
    for i in range(4):
        for j in range(4):
            if i != j:
                w[:, i] *= (s - nodes[:, j]) / (i - j)
    flat = np.ascontiguousarray(H.reshape(-1, n))
    out = np.empty((flat.shape[0], len(t)))
    resample_rows(flat, k0, w, out)
    return out.reshape(H.shape[:-1] + (len(t),))


def _spectra(H: np.ndarray, dt_raw: float, dt: float, duration: float):
    """First-order-hold weights at ``dt`` of nodal tables sampled at ``dt_raw``, as rfft
    spectra: (n_g, n_fft, S)."""
    if dt != dt_raw:
        t_raw = np.arange(H.shape[-1]) * dt_raw
        t = np.arange(int(round(duration / dt)) + 1) * dt
        t = t[t <= t_raw[-1] + 1e-12 * dt_raw]
        H = _resample(H, dt_raw, t)
    n_g = H.shape[-1]
    gp = np.zeros(H.shape[:-1] + (n_g + 1,))
    gp[..., :n_g] = H
    W = np.empty(H.shape[:-1] + (n_g,))
    W[..., 1:] = dt * (gp[..., :n_g - 1] + 4 * gp[..., 1:n_g] + gp[..., 2:n_g + 1]) / 6.0
    W[..., 0] = dt * (2 * gp[..., 0] + gp[..., 1]) / 6.0
    n_fft = 1 << int(math.ceil(math.log2(2 * n_g)))
    S = scipy.fft.rfft(W.astype(np.float32), n_fft, axis=-1).astype(np.complex64, copy=False)
    return n_g, n_fft, S


_MEMO: dict = {}
_MEMO_SIZE = 4
#: nodal tables (before resampling) per raw table: shared by the speeds of a study
_NODAL: dict = {}
_NODAL_SIZE = 2


def prepare_tables(model: Model, kinds, dt: float, cache=True, progress=None,
                   greens: MovingGreens | None = None) -> tuple[MovingGreens, PointTables]:
    """The moving Green's functions and the point tables of ``model``, from one integration.

    Both are read from the disk cache where they are; a missing point table is computed in
    one integration with the moving Green's functions, which are cached too.

    Parameters
    ----------
    model : Model
    kinds : list of (str, float)
        From :func:`table_kinds`.
    dt : float, s
        The run's time step (:func:`wheelrail.plan.timeline.run_time_step`): the tables are
        resampled onto it.
    cache : bool or path
        See :func:`wheelrail.track.greens.moving_greens`.
    progress : callable, optional
        ``progress(done, total)`` while computing.
    greens : MovingGreens, optional
        Precomputed moving Green's functions (then only the point tables are looked up).

    Returns
    -------
    (MovingGreens, PointTables)
    """
    r, tr = model.run, model.track
    dt_run = float(dt)
    pkey = points_key(tr, r.time_step, r.greens_duration, r.n_positions, kinds)
    memo_key = (key_hash(pkey), float(dt_run))
    folder = None
    if cache:
        folder = cache_dir() if cache is True else cache
    gkey = greens_key(tr, r.speed, dt_run, r.greens_duration, r.n_positions, r.time_step)
    gpath = None if folder is None else Path(folder) / f"greens-{key_hash(gkey)}.npz"
    if greens is None and gpath is not None:
        greens = read_npz(gpath, gkey)
    tables = _MEMO.get(memo_key)
    H = _NODAL.get(memo_key[0])          # the nodal tables do not depend on the speed
    raw = None
    ppath = None if folder is None else Path(folder) / f"points-{key_hash(pkey)}.npz"
    if tables is None and H is None and ppath is not None:
        loaded = load_checked(ppath, ("points",), pkey)
        want = (len(kinds) * (2 * REACH + 1), r.n_positions + 1,
                int(round(r.greens_duration / r.time_step)) + 1)
        if (loaded is not None and loaded[1]["points"].dtype == np.float32
                and loaded[1]["points"].shape == want
                and np.all(np.isfinite(loaded[1]["points"]))):
            raw = loaded[1]["points"].astype(float)
    if tables is None and H is None and raw is None:
        # one integration for both; each is cached
        computed, raw = compute_tables(
            tr, [r.speed], r.time_step, r.greens_duration, r.n_positions, progress=progress,
            sample_dts=[dt_run], readout=readout_matrices(tr, kinds))
        raw = raw.astype(np.float32).astype(float)   # as the cache holds it
        if ppath is not None:
            try:
                save_checked(ppath, pkey, {"points": raw.astype(np.float32)})
            except OSError:
                pass
        if greens is None:
            greens = computed[0]
            if gpath is not None:
                try:
                    write_npz(greens, gpath)
                except OSError:
                    pass
    if greens is None:
        greens = moving_greens(tr, [r.speed], r.time_step, r.greens_duration, r.n_positions,
                               cache=cache, progress=progress, sample_dts=[dt_run])[0]
    if tables is None:
        n_k = len(kinds)
        n_off = 2 * REACH + 1
        if H is None:
            raw = raw.reshape(n_k, n_off, r.n_positions + 1, raw.shape[-1])
            H = nodal_tables(raw, tr, r.n_positions)
            H *= reach_taper(tr)[None, :, :, None, None]
            H = H.reshape(n_k, n_off * (tr.elements_per_bay + 1), 2, H.shape[-1])
            if len(_NODAL) >= _NODAL_SIZE:
                _NODAL.pop(next(iter(_NODAL)))
            _NODAL[memo_key[0]] = H
        n_g, n_fft, S = _spectra(H, r.time_step, dt_run, r.greens_duration)
        le = tr.sleeper_spacing / tr.elements_per_bay
        tables = PointTables(dt=float(dt_run), kinds=list(kinds), reach=REACH,
                             nodes_per_bay=tr.elements_per_bay, element_length=le,
                             shear_parameter=12.0 * tr.bending_stiffness
                             / (tr.shear_stiffness * le * le),
                             sleeper_spacing=tr.sleeper_spacing, n_g=n_g, n_fft=n_fft, S=S,
                             key=pkey)
        if len(_MEMO) >= _MEMO_SIZE:
            _MEMO.pop(next(iter(_MEMO)))
        _MEMO[memo_key] = tables
    return greens, tables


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
_INFLUENCE: dict = {}
_INFLUENCE_SIZE = 8


def _influence(steady, tables: PointTables):
    """Loads of the steady state at a point of each kind over the wheel position (the
    influence lines of the periodic steady state).

    Returns (k_lo, I): I[q, k - k_lo] is the load of kind q at a point whose sleeper is at
    x = 0 when the wheel is at x = k h, h = L_S / N.
    """
    memo = (key_hash(steady.key), key_hash(tables.key), float(tables.dt))
    hit = _INFLUENCE.get(memo)
    if hit is not None:
        return hit
    L, N = tables.sleeper_spacing, steady.steps_per_bay
    h = L / N
    n_g, K = tables.n_g, tables.reach
    k_lo = -K * N - 1
    k_hi = (K + 1) * N + n_g + 1
    k_src = np.arange(k_lo - n_g + 1, k_hi + 1)
    force = steady.force[np.mod(k_src, N)]
    n_k = len(tables.kinds)
    out = convolve(tables, force, k_src * h, np.arange(n_k, dtype=np.int64), np.zeros(n_k),
                   n_g - 1, len(k_src))
    if len(_INFLUENCE) >= _INFLUENCE_SIZE:
        _INFLUENCE.pop(next(iter(_INFLUENCE)))
    _INFLUENCE[memo] = (k_lo, np.ascontiguousarray(out.T))
    return _INFLUENCE[memo]


def fast_track_loads(model: Model, x: np.ndarray, force: np.ndarray, tables: PointTables,
                     spec: TrackLoads, steady=None, first: int = 0, n_done: int = 0) -> dict:
    """The loads at the chosen points over a fast run.

    Parameters
    ----------
    model : Model
    x : ndarray (n,), m
        Wheel-centre positions of the run (equally spaced by v dt).
    force : ndarray (n,), N
        Its contact force.
    tables : PointTables
        At the run's time step.
    spec : TrackLoads
    steady : SteadyState, optional
        The steady state the run started from (None: the static start).
    first, n_done : int
        With ``steady``: the run's steps first .. first + n_done - 1 were stepped.

    Returns
    -------
    dict
        ``sleeper_x``, ``rail_point_x`` [m] and, over (time, point), the quantities of
        :data:`SLEEPER_QUANTITIES` and :data:`RAIL_QUANTITIES`.
    """
    s, r, kind, base = channels(model, spec, tables)
    n = len(x)
    L = tables.sleeper_spacing
    n_g = tables.n_g
    step = (x[-1] - x[0]) / (n - 1) if n > 1 else model.run.speed * tables.dt
    if steady is None:
        F = np.concatenate([np.full(n_g, model.wheel.preload), force])
        xs = x[0] + (np.arange(len(F)) - n_g) * step
        values = convolve(tables, F, xs, kind, base, n_g, len(F))
    else:
        N = steady.steps_per_bay
        k_lo, infl = _influence(steady, tables)
        k0 = int(np.rint(x[0] * (N / L)))               # x is the grid k h, k = k0, k0 + 1, ..
        values = np.zeros((n, len(kind)))
        n_i = infl.shape[1]
        for c in range(len(kind)):
            i0 = k0 - int(np.rint(base[c] / L)) * N - k_lo     # influence index of step 0
            a, b = max(0, -i0), min(n, n_i - i0)
            if b > a:
                values[a:b, c] = infl[kind[c], i0 + a:i0 + b]
        if n_done > 0:
            sl = slice(first, first + n_done)
            dF = force[sl] - steady.force[steady.phases(x[sl])]
            end = min(n, first + n_done + n_g)
            values[first:end] += convolve(tables, dF, x[sl], kind, base, 0, end - first)
    out = _split(values, len(s), len(r))
    out.update(sleeper_x=s, rail_point_x=r)
    return out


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
    """The static loads of the chosen points under the preload standing right above each.

    Parameters
    ----------
    model : Model
    spec : TrackLoads

    Returns
    -------
    dict
        For each quantity, an array over its points [its unit]: the pad force, ballast
        force and displacement of each sleeper with the wheel above that sleeper, the
        bending moment and shear force of each rail point with the wheel at that point (the
        peak of the static influence line; the shear force there is the mean of both sides).
    """
    s, r = spec.resolve(model)
    memo = (model.track, float(model.wheel.preload), tuple(s), tuple(r))
    if memo in _STATIC:
        return {k: v.copy() for k, v in _STATIC[memo].items()}
    tm = TrackModel(model.track)
    P = model.wheel.preload
    cb = tm.static_factor()
    out = {}
    for q, pts in [(q, s) for q in SLEEPER_QUANTITIES] + [(q, r) for q in RAIL_QUANTITIES]:
        xs = tm.origin + pts
        u = scipy.linalg.cho_solve_banded((cb, False), tm.load_vector(xs) * P)
        D, _ = tm.readout(q, xs)
        out[q] = np.asarray((D @ u).diagonal()).ravel()
    if len(_STATIC) >= 16:
        _STATIC.pop(next(iter(_STATIC)))
    _STATIC[memo] = out
    return {k: v.copy() for k, v in out.items()}


_STATIC: dict = {}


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
