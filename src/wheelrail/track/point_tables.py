"""Point tables: the Green's functions of the loads at fixed points of the track.

The loads at fixed points (:mod:`wheelrail.track.loads`) are convolutions of the contact
force with Green's functions from the moving contact point to each point.  They are the
fixed-point readouts (:meth:`wheelrail.track.fe.TrackModel.readout`) of the same
finite-element integration that gives the moving Green's functions
(:func:`wheelrail.track.greens.compute_tables`): for an impulse at each of the ``n_positions``
excitation positions of the middle bay (and its end), the load at the sleepers and rail
sections up to :data:`REACH` bays either side.  By the periodicity of the track that
tabulates the load at a point over the force's position relative to it, over 2 REACH + 1
bays.  The model is linear in the load vector, so the tables over positions become tables of
the responses to unit impulses on the nodes' deflection and rotation (:func:`nodal_tables`):
a force anywhere in an element then loads the point exactly as in the finite-element model.
Over the last :data:`TAPER_BAYS` bays of the reach the tables fade out (:func:`reach_taper`).
A run whose time step differs from the integration's (the steady start) reads them
resampled by a cubic spline in time.  The tables are cached on disk beside the moving
Green's functions (``points-*.npz``, float32: the loads to 1e-7), and the last few of a
process are kept in memory (:func:`prepare_tables`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import scipy.fft
import scipy.sparse

from ..memo import BoundedCache
from ..core.trackloads import resample_rows
from ..model.parameters import Model
from ..model.track import Track
from .fe import TrackModel, shape_functions
from .coupling import pair_offsets
from .greens import SCHEMA, MovingGreens, compute_tables, greens_key, moving_greens, read_npz, write_npz
from .storage import cache_dir, key_hash, load_checked, save_checked

__all__ = ["REACH", "TAPER_BAYS", "SLEEPER_QUANTITIES", "RAIL_QUANTITIES", "PointTables",
           "table_kinds", "readout_matrices", "points_key", "nodal_tables", "reach_taper", "TABLES_KEPT",
           "prepare_tables"]

#: bays either side of a fixed point within which the contact force counts
REACH = 8
#: the last bays of the reach, over which the tables fade out (cos^2): a force entering the
#: reach would otherwise be switched on at once, and its step would make the point ring
TAPER_BAYS = 2
#: loads at a sleeper
SLEEPER_QUANTITIES = ("pad_force", "ballast_force", "sleeper_displacement")
#: loads of the rail at a section
RAIL_QUANTITIES = ("bending_moment", "shear_force")
#: version of the point tables' computation (with the moving Green's functions' SCHEMA)
POINTS_SCHEMA = 3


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


#: point tables a process keeps at once (one per time step)
TABLES_KEPT = 4
_TABLES = BoundedCache(TABLES_KEPT)
#: nodal tables (before resampling) per raw table: shared by the speeds of a study
_NODAL = BoundedCache(2)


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
    offsets = [float(d) for d in pair_offsets(model.vehicle.offsets)[0]]
    gkey = greens_key(tr, r.speed, dt_run, r.greens_duration, r.n_positions, r.time_step,
                      offsets)
    gpath = None if folder is None else Path(folder) / f"greens-{key_hash(gkey)}.npz"
    if greens is None and gpath is not None:
        greens = read_npz(gpath, gkey)
    tables = _TABLES.get(memo_key)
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
            sample_dts=[dt_run], readout=readout_matrices(tr, kinds), offsets=offsets)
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
                               cache=cache, progress=progress, sample_dts=[dt_run],
                               offsets=offsets)[0]
    if tables is None:
        n_k = len(kinds)
        n_off = 2 * REACH + 1
        if H is None:
            raw = raw.reshape(n_k, n_off, r.n_positions + 1, raw.shape[-1])
            H = nodal_tables(raw, tr, r.n_positions)
            H *= reach_taper(tr)[None, :, :, None, None]
            H = H.reshape(n_k, n_off * (tr.elements_per_bay + 1), 2, H.shape[-1])
            _NODAL.put(memo_key[0], H)
        n_g, n_fft, S = _spectra(H, r.time_step, dt_run, r.greens_duration)
        le = tr.sleeper_spacing / tr.elements_per_bay
        tables = PointTables(dt=float(dt_run), kinds=list(kinds), reach=REACH,
                             nodes_per_bay=tr.elements_per_bay, element_length=le,
                             shear_parameter=12.0 * tr.bending_stiffness
                             / (tr.shear_stiffness * le * le),
                             sleeper_spacing=tr.sleeper_spacing, n_g=n_g, n_fft=n_fft, S=S,
                             key=pkey)
        _TABLES.put(memo_key, tables)
    return greens, tables
