"""Moving Green's functions of the track, tabulated over a sleeper bay, and their cache.

For an impulse on the rail at x0 at t = 0, the moving Green's function g_R,v^x0(t) is the
rail displacement at the point x0 + v t that moves away from the excitation at train speed v
(paper section 3.1, eq. 18).  Because the rail is discretely supported it depends on where
x0 lies in a sleeper bay; it is tabulated at ``n_positions`` equally spaced x0 in the middle
bay of the model and interpolated linearly (periodically) in between.

Computation: the impulse is the initial velocity M^-1 N(x0) of the finite-element track
(:mod:`wheelrail.track.fe`), integrated in time with the Newmark average-acceleration scheme
(unconditionally stable, no numerical damping), all x0 at once as columns of one banded
solve (:func:`wheelrail.core.newmark.newmark_step`).  The nodal field does not depend on the speed, so any number of speeds are read out of
one integration, at x0 + v t with the element shape functions.

Each speed may be sampled at its own interval ``dt_s <= dt`` (``sample_dts``; the steady
start of :mod:`wheelrail.solvers.steady` needs a whole number of steps per sleeper bay, which makes
the step differ from speed to speed): a sample at t = j dt_s inside the Newmark step
[t_k, t_k + dt] is read from the displacement that the average-acceleration scheme implies
within the step, u(t_k + tau) = u_k + u'_k tau + (u''_k + u''_{k+1}) tau^2 / 4 (constant
acceleration (u''_k + u''_{k+1}) / 2 over the step; u(t_k + dt) = u_{k+1} exactly).  A speed
sampled at the integration step itself (``dt_s == dt``) is read exactly at its samples.

Near field: within about a millisecond of the impulse the response is local to the beam
element that carries the load and varies strongly with the load's position inside it; a
linear interpolation between 4 positions per element there leaves a force ripple at the
position-passing frequency (about 180 N for a round wheel at 50 km/h).  The first
``NEAR_DURATION`` of every function is therefore tabulated at ``NEAR_REFINEMENT`` times as
many positions (``g_near``), computed in the same integration; the coarse positions are a
subset of the fine ones.

Tables are cached on disk as ``.npz`` files (never unpickled), keyed by a hash of every
parameter that affects them; each file holds its own key and a checksum of its data, and a
file that does not match is recomputed.

Offsets: every table has a leading axis over the offset d of the observed point from the load
(``MovingGreens.offsets``, m): ``g[o]`` is the rail displacement at x0 + d_o + v t.  The first
offset is 0, the load point, which is all that one wheel reads; the response of one wheel's
contact to the load of another a distance d ahead or behind is the same table at that offset.
"""

from __future__ import annotations

import warnings
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import scipy.linalg
import scipy.sparse

from ..core.newmark import newmark_step
from ..errors import NumericalInstabilityError, ParameterError, WheelrailWarning, user_stacklevel
from ..model.track import Track
from .ends import check_reach
from .fe import TrackModel
from .sampling import moving_readout, newmark_system, read_within, sample_plan, step_samples
from .storage import cache_dir, key_hash, load_checked, save_checked

__all__ = ["MovingGreens", "compute_moving_greens", "compute_tables", "moving_greens", "SCHEMA",
           "NEAR_DURATION", "NEAR_REFINEMENT", "write_npz", "read_npz", "greens_key",
           "table_memory"]

#: bump when the computation or the stored layout changes, so that old cache files are not used
SCHEMA = 3
#: length [s] of the finely tabulated near field of each Green's function
NEAR_DURATION = 2e-3
#: excitation positions of the near-field table per position of the main table
NEAR_REFINEMENT = 4


@dataclass(frozen=True, eq=False)
class MovingGreens:
    """A table of moving Green's functions for one speed.

    Compared and hashed by identity (it holds arrays); :attr:`key` says what it was computed
    for, and :meth:`check_for` compares that with a model.

    Attributes
    ----------
    speed : float, m/s
    dt : float, s
        Sampling interval; g[o, :, m] is the value at t = m dt.
    x0 : ndarray, shape (n_positions,), m
        Excitation positions within the bay, measured from a sleeper.
    offsets : ndarray, shape (n_offsets,), m
        Offsets d of the observed point from the load (positive ahead, in the direction of
        travel); ``offsets[0]`` is 0, the load point.
    g : ndarray, shape (n_offsets, n_positions, n_samples), m/(N s)
        Rail displacement at x0 + d + v t per unit impulse at x0.
    sleeper_spacing : float, m
    interior : ndarray, shape (n_interior,), m/N
        Element-interior compliance sampled over one element (periodic with l_e), added to the
        rail displacement at the contact point under the current force.
    element_length : float, m
    g_near : ndarray, shape (n_offsets, n_positions * NEAR_REFINEMENT, n_near + 1), m/(N s)
        The first n_near + 1 samples of the same functions at the finer positions
        x0_near[k] = k L_S / (n_positions NEAR_REFINEMENT) (every NEAR_REFINEMENT-th of
        them is a position of ``x0``).
    key : dict
        What the table was computed for: the schema, the track's parameters, speed [m/s],
        dt [s], duration [s], n_positions, the offsets [m] and the near-field settings
        (:func:`greens_key`), and the Newmark step ``integration_dt`` [s] where it differs from ``dt``.
    """

    speed: float
    dt: float
    x0: np.ndarray
    offsets: np.ndarray
    g: np.ndarray
    sleeper_spacing: float
    interior: np.ndarray
    element_length: float
    g_near: np.ndarray
    key: dict

    def check_for(self, track: Track, speed: float, dt: float, duration: float,
                  n_positions: int, integration_dt: float | None = None,
                  offsets=None) -> None:
        """Raise ParameterError unless the table was computed for this track and settings.

        Parameters
        ----------
        track : Track
        speed : float, m/s
        dt : float, s
            Sampling interval of the table.
        duration : float, s
        n_positions : int
        integration_dt : float, s, optional
            Step of the Newmark integration (default ``dt``).
        offsets : sequence of float, m, optional
            Default ``[0.0]``.
        """
        want = greens_key(track, speed, dt, duration, n_positions, integration_dt, offsets)
        if self.key == want:
            return
        got_track = self.key.get("track") or {}
        diff = [f"track.{f} {got_track.get(f)!r} (the model's: {v!r})"
                for f, v in want["track"].items() if got_track.get(f) != v]
        diff += [f"{name} {self.key.get(name)!r} (the model's: {v!r})"
                 for name, v in want.items() if name != "track" and self.key.get(name) != v]
        diff += [f"{name} {v!r} (the model's: none)" for name, v in self.key.items()
                 if name not in want]
        raise ParameterError(
            f"the Green's functions passed in (greens=) were computed for another model: "
            f"{'; '.join(diff)}; compute them for this model "
            f"(wheelrail.solvers.fast.prepare_greens(model)) or leave greens= out")

    @property
    def t(self):
        """Sample times [s], shape (n_samples,)."""
        return np.arange(self.g.shape[-1]) * self.dt

    def at(self, x0: float, offset_index: int = 0) -> np.ndarray:
        """Interpolated g_R,v^x0(t) [m/(N s)] for an excitation at ``x0`` (any x0, periodic).

        Parameters
        ----------
        x0 : float, m
        offset_index : int
            Index into :attr:`offsets` (default 0: at the load point).
        """
        n = len(self.x0)
        s = (x0 / self.sleeper_spacing) % 1.0 * n
        i = int(np.floor(s)) % n
        a = s - np.floor(s)
        g = self.g[offset_index]
        return (1 - a) * g[i] + a * g[(i + 1) % n]


def greens_key(track: Track, speed: float, dt: float, duration: float, n_positions: int,
               integration_dt: float | None = None, offsets=None) -> dict:
    """What a table depends on (the cache key): schema, track, speed [m/s], dt [s],
    duration [s], n_positions, the offsets [m] and the near-field settings, and the Newmark
    step ``integration_dt`` [s] when it is not ``dt`` (a table sampled at its integration
    step has no such entry).

    Parameters
    ----------
    track : Track
    speed : float, m/s
    dt : float, s
        Sampling interval.
    duration : float, s
    n_positions : int
    integration_dt : float, s, optional
        Step of the Newmark integration (default ``dt``).
    offsets : sequence of float, m, optional
        Offsets of the observed point from the load (default ``[0.0]``).
    """
    key = dict(schema=SCHEMA, track=asdict(track), speed=float(speed), dt=float(dt),
               duration=float(duration), n_positions=int(n_positions),
               offsets=[float(d) for d in ([0.0] if offsets is None else offsets)],
               near_duration=NEAR_DURATION, near_refinement=NEAR_REFINEMENT)
    if integration_dt is not None and float(integration_dt) != float(dt):
        key["integration_dt"] = float(integration_dt)
    return key


def _n_samples(duration: float, dt: float) -> int:
    return int(round(duration / dt)) + 1


def _n_near(duration: float, dt: float) -> int:
    """Near-field lags n_near: the table holds samples 0 .. n_near (weights of lags < n_near)."""
    return max(1, min(int(round(NEAR_DURATION / dt)), _n_samples(duration, dt) - 1))


def table_memory(dt: float, duration: float, n_positions: int, n_offsets: int = 1) -> float:
    """Memory [bytes] of one table (:class:`MovingGreens`) of one speed: ``g`` and ``g_near``.

    Parameters
    ----------
    dt : float, s
    duration : float, s
    n_positions : int
    n_offsets : int
        Offsets of the observed point (default 1, the load point).
    """
    ns, n_near = _n_samples(duration, dt), _n_near(duration, dt)
    return 8.0 * (n_offsets * (n_positions * ns + n_positions * NEAR_REFINEMENT * (n_near + 1))
                  + 64 + n_positions)


def compute_moving_greens(track: Track, speeds, dt: float, duration: float, n_positions: int,
                          progress=None, sample_dts=None, offsets=None) -> list[MovingGreens]:
    """Compute moving Green's function tables for several speeds in one time integration.

    The tables of :func:`compute_tables` without fixed-point readouts.

    Parameters
    ----------
    track : Track
    speeds : sequence of float, m/s
    dt : float, s
        Time step of the Newmark integration.
    duration : float, s
    n_positions : int
    progress : callable, optional
    sample_dts : sequence of float, s, optional
        See :func:`compute_tables`.
    offsets : sequence of float, m, optional
        See :func:`compute_tables`.

    Returns
    -------
    list of MovingGreens, one per speed
    """
    return compute_tables(track, speeds, dt, duration, n_positions, progress=progress,
                          sample_dts=sample_dts, offsets=offsets)[0]


def compute_tables(track: Track, speeds, dt: float, duration: float, n_positions: int,
                   progress=None, sample_dts=None, readout=None, offsets=None):
    """Moving Green's function tables for several speeds, and fixed-point responses, in one
    time integration.

    Parameters
    ----------
    track : Track
    speeds : sequence of float, m/s
        Speeds to read out (0 gives the stationary impulse response).
    dt : float, s
        Time step of the Newmark integration (and the sampling interval of every speed
        without one of its own).
    duration : float, s
        Length of the Green's functions.
    n_positions : int
        Excitation positions per bay.
    progress : callable, optional
        Called as ``progress(done, total)`` during the integration.
    sample_dts : sequence of float, s, optional
        Sampling interval of each speed, ``0 < dt_s <= dt`` (default ``dt``); a table with
        ``dt_s < dt`` is read within the Newmark steps (see the module docstring).
    readout : (D, V), optional
        Fixed-point quantities to read at every Newmark step: sparse matrices of shape
        (n_read, n_dof), the value ``D @ u + V @ u_dot`` of the track state (e.g.
        :meth:`wheelrail.track.fe.TrackModel.readout`), for the impulses at the ``n_positions``
        excitation positions of the middle bay.  They do not depend on the speed.
    offsets : sequence of float, m, optional
        Offsets d of the observed point from the load, ``offsets[0] == 0`` (default
        ``[0.0]``, the load point only); see :class:`MovingGreens`.

    Returns
    -------
    tables : list of MovingGreens, one per speed
    points : ndarray (n_read, n_positions + 1, n_samples) or None
        The readouts [their unit per N s] at t = m dt, m = 0 .. n_samples - 1, for the
        impulses at x0 = k L_S / n_positions, k = 0 .. n_positions (the last at the end of
        the bay); None without ``readout``.
    """
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    sdts = [float(dt)] * len(speeds) if sample_dts is None else [float(d) for d in sample_dts]
    if len(sdts) != len(speeds) or not all(0.0 < d <= dt for d in sdts):
        raise ParameterError(f"sample_dts = {sample_dts!r}: one sampling interval per speed, "
                             f"each in (0, dt = {dt!r}] s")
    offsets = _checked_offsets(offsets)
    # an offset d moves the observed point |d| further than the load travels
    check_reach(track, float(np.max(speeds, initial=0.0)), duration, float(np.max(np.abs(offsets))))
    tm = TrackModel(track)
    tab = _Tabulation(tm, speeds, sdts, dt, duration, n_positions, offsets, readout)
    csr, cK, cM = newmark_system(tm, dt)
    vel = np.ascontiguousarray(scipy.linalg.cho_solve_banded((cM, False), tab.F))  # impulse -> velocity
    acc = np.ascontiguousarray(scipy.linalg.cho_solve_banded((cM, False), -(tm.C @ vel)))
    disp = np.zeros_like(vel)
    tab.start(disp, vel)
    nxt = _buffers(vel.shape)
    for m in range(1, tab.m_end + 1):
        if m == tab.fine_end + 1:                                # near field done: coarse only
            disp, vel, acc = (np.ascontiguousarray(a[:, tab.keep]) for a in (disp, vel, acc))
            nxt = _buffers(vel.shape)
        old = (disp, vel, acc)
        newmark_step(*csr, cK, dt, disp, vel, acc, *nxt)
        disp, vel, acc, nxt = nxt[0], nxt[1], nxt[2], (disp, vel, acc, nxt[3])
        tab.read(m, disp, vel, acc, old)
        if progress is not None and (m % 500 == 0 or m == tab.m_end):
            progress(m, tab.m_end)
    tables, points = tab.tables(), tab.points
    if not (all(np.all(np.isfinite(a)) and np.all(np.isfinite(b)) for a, b in tables.values())
            and (points is None or np.all(np.isfinite(points)))):
        raise NumericalInstabilityError(
            "non-finite values in the track Green's functions: the Newmark integration of the "
            "finite-element track diverged; check the track parameters (Track) and reduce the "
            "time step (Run.time_step, --dt)")
    xi_int = np.linspace(0.0, 1.0, 65)[:-1]
    interior = tm.interior_compliance(tm.origin + xi_int * tm.le)
    x0 = tab.x0_fine[tab.coarse]
    return [MovingGreens(speed=float(v), dt=sdts[i], x0=x0, offsets=offsets, g=tables[i][0],
                         sleeper_spacing=track.sleeper_spacing, interior=interior,
                         element_length=tm.le, g_near=tables[i][1],
                         key=greens_key(track, v, sdts[i], duration, n_positions, dt, offsets))
            for i, v in enumerate(speeds)], points


def _checked_offsets(offsets) -> np.ndarray:
    """The offsets [m] as a float array, the first 0 (the load point), all finite and distinct."""
    d = np.array([0.0] if offsets is None else offsets, dtype=float).reshape(-1)
    if not (d.size and d[0] == 0.0 and np.all(np.isfinite(d)) and len(np.unique(d)) == d.size):
        raise ParameterError(f"offsets = {offsets!r}: finite, distinct offsets [m] of the observed "
                             f"point from the load, the first 0 (the load point)")
    return d


def _buffers(shape):
    """The next displacement, velocity and acceleration, and the Newmark step's workspace."""
    return np.empty(shape), np.empty(shape), np.empty(shape), np.empty((2,) + shape)


class _Tabulation:
    """What one Newmark integration of the impulses reads at each step.

    The speeds sampled at the integration step (``exact``) are read at the steps; those with
    an interval of their own (``other``) within the steps (:func:`_read_within`); each at
    every offset, the near field (the first ``n_near`` steps) at the fine positions.  With a
    readout, the fixed-point responses too (``points``).
    """

    def __init__(self, tm: TrackModel, speeds, sdts, dt, duration, n_positions, offsets,
                 readout):
        L = tm.track.sleeper_spacing
        self.ns, self.n_near = ns, n_near = _n_samples(duration, dt), _n_near(duration, dt)
        n_fine, n_off = n_positions * NEAR_REFINEMENT, len(offsets)
        self.coarse = coarse = np.arange(0, n_fine, NEAR_REFINEMENT)   # coarse among the fine
        self.x0_fine = np.arange(n_fine) * (L / n_fine)
        X0 = tm.origin + self.x0_fine
        # with a readout, one more column: the impulse at the end of the bay (x0 = L_S), so that
        # the readout holds both nodes of every element of the bay (read with ``keep``)
        self.keep = coarse if readout is None else np.append(coarse, n_fine)
        self.F = tm.load_vector(X0 if readout is None else np.append(X0, tm.origin + L))
        self.points = None
        if readout is not None:
            self.RD, self.RV = (scipy.sparse.csr_matrix(a) for a in readout)
            self.points = np.zeros((self.RD.shape[0], n_positions + 1, ns))
        self.exact = [i for i, d in enumerate(sdts) if d == dt]
        self.other = [i for i, d in enumerate(sdts) if d != dt]
        t_int = np.arange(ns) * dt
        ex_speeds = speeds[self.exact]
        self.fine = [moving_readout(tm, X0, np.arange(n_fine), t_int[:n_near + 1], ex_speeds, d)
                     for d in offsets]
        self.rest = [moving_readout(tm, X0, coarse, t_int, ex_speeds, d) for d in offsets]
        self.g_near_ex = np.zeros((len(self.exact), n_off, n_fine, n_near + 1))
        self.g_ex = np.zeros((len(self.exact), n_off, n_positions, ns))
        self.m_end = ns - 1 if (self.exact or readout is not None) else 0
        self.fine_end = n_near if self.exact else 0
        # speeds sampled at their own interval: the samples of each Newmark step, as one list
        # of (speed, sample) pairs per step for the coarse and for the fine positions
        self.g_other, self.g_near_other, plans = [], [], {}
        for i in self.other:
            ns_i, nn_i = _n_samples(duration, sdts[i]), _n_near(duration, sdts[i])
            k, tau = sample_plan(dt, sdts[i], ns_i)
            self.g_other.append(np.zeros((n_off, n_positions, ns_i)))
            self.g_near_other.append(np.zeros((n_off, n_fine, nn_i + 1)))
            plans[i] = (k, tau, nn_i, np.arange(ns_i) * sdts[i])
            self.m_end = max(self.m_end, int(k[-1]) + 1)         # step k is read in step k + 1
            self.fine_end = max(self.fine_end, int(k[nn_i]) + 1)
        self.pairs = [(step_samples(tm, X0, np.arange(n_fine), plans, speeds, d, True),
                       step_samples(tm, X0, coarse, plans, speeds, d, False))
                      if self.other else ({}, {}) for d in offsets]

    def start(self, disp, vel) -> None:
        """Read the fixed points at t = 0."""
        if self.points is not None:
            self.points[:, :, 0] = self.RD @ disp[:, self.keep] + self.RV @ vel[:, self.keep]

    def read(self, m: int, disp, vel, acc, old) -> None:
        """Read step m: the state (disp, vel, acc) there and ``old``, that of step m - 1."""
        keep, coarse, fine_end = self.keep, self.coarse, self.fine_end
        if self.points is not None and m < self.ns:
            d, v = (disp, vel) if m > fine_end else (disp[:, keep], vel[:, keep])
            self.points[:, :, m] = self.RD @ d + self.RV @ v
        for o in range(len(self.pairs)):
            if m < self.ns and self.exact:
                self._read_exact(m, o, disp)
            fine_pairs, coarse_pairs = self.pairs[o]
            if m in fine_pairs:
                q, j, val = read_within(fine_pairs, m, old, acc)
                for n in range(len(q)):
                    self.g_near_other[q[n]][o, :, j[n]] = val[n]
                    self.g_other[q[n]][o, :, j[n]] = val[n, coarse]
            if m in coarse_pairs:
                if m <= fine_end:                                # still all fine columns
                    old_c, d_new = tuple(a[:, coarse] for a in old), acc[:, coarse]
                else:
                    old_c, d_new = old, acc
                q, j, val = read_within(coarse_pairs, m, old_c, d_new)
                for n in range(len(q)):
                    self.g_other[q[n]][o, :, j[n]] = val[n]

    def _read_exact(self, m: int, o: int, disp) -> None:
        """Step m of the speeds sampled at the integration step, at offset ``o``."""
        if m <= self.n_near:
            dofs, cols, Nw = self.fine[o]
            self.g_near_ex[:, o, :, m] = np.einsum("spk,spk->sp", disp[dofs[:, :, m], cols[:, :, m]],
                                                   Nw[:, :, m])
            self.g_ex[:, o, :, m] = self.g_near_ex[:, o, self.coarse, m]
        else:
            dofs, cols, Nw = self.rest[o]
            d = disp if m > self.fine_end else disp[:, self.coarse]
            self.g_ex[:, o, :, m] = np.einsum("spk,spk->sp", d[dofs[:, :, m], cols[:, :, m]],
                                              Nw[:, :, m])

    def tables(self) -> dict:
        """``{speed index: (g, g_near)}``, each with the offset axis first."""
        out = {}
        for n, i in enumerate(self.exact):
            out[i] = (self.g_ex[n], self.g_near_ex[n])
        for n, i in enumerate(self.other):
            out[i] = (self.g_other[n], self.g_near_other[n])
        return out


_ARRAYS = ("x0", "offsets", "g", "interior", "g_near", "scalars")


def write_npz(mg: MovingGreens, path) -> None:
    """Write ``mg`` to an ``.npz`` file (atomically), with its key and a checksum of the data.

    Parameters
    ----------
    mg : MovingGreens
    path : str or Path
    """
    arrays = dict(x0=mg.x0, offsets=mg.offsets, g=mg.g, interior=mg.interior, g_near=mg.g_near,
                  scalars=np.array([mg.speed, mg.dt, mg.sleeper_spacing, mg.element_length]))
    save_checked(path, mg.key, {n: arrays[n] for n in _ARRAYS})


def read_npz(path, key: dict | None = None) -> MovingGreens | None:
    """Read a table written by :func:`write_npz`; None if it is damaged or not for ``key``.

    Never unpickles.  With ``key`` given, the stored key must equal it; the table's own
    scalars (speed, time step, sleeper spacing, element length), its excitation positions, its
    offsets and the shapes of its arrays must always be those the stored key implies, and the
    key's schema and near-field settings those of this version.

    Parameters
    ----------
    path : str or Path
    key : dict, optional
    """
    loaded = load_checked(path, _ARRAYS, key)
    if loaded is None:
        return None
    stored_key, arrays = loaded
    if any(a.dtype != np.float64 for a in arrays.values()):
        return None
    sc = arrays["scalars"]
    if sc.shape != (4,) or not isinstance(stored_key, dict):
        return None
    mg = MovingGreens(speed=float(sc[0]), dt=float(sc[1]), x0=arrays["x0"],
                      offsets=arrays["offsets"], g=arrays["g"], sleeper_spacing=float(sc[2]),
                      interior=arrays["interior"], element_length=float(sc[3]),
                      g_near=arrays["g_near"], key=stored_key)
    try:
        n_off = len(stored_key["offsets"])
        ns = _n_samples(stored_key["duration"], stored_key["dt"])
        nf = stored_key["n_positions"] * stored_key["near_refinement"]
        n_near = _n_near(stored_key["duration"], stored_key["dt"])
        L = stored_key["track"]["sleeper_spacing"]
        x0_want = (np.arange(nf) * (L / nf))[::NEAR_REFINEMENT]   # as compute_moving_greens
        consistent = (stored_key["schema"] == SCHEMA
                      and stored_key["near_duration"] == NEAR_DURATION
                      and stored_key["near_refinement"] == NEAR_REFINEMENT
                      and mg.speed == stored_key["speed"] and mg.dt == stored_key["dt"]
                      and mg.sleeper_spacing == L
                      and mg.element_length == L / stored_key["track"]["elements_per_bay"]
                      and mg.offsets.shape == (n_off,) and n_off > 0
                      and mg.offsets.tolist() == stored_key["offsets"] and mg.offsets[0] == 0.0
                      and mg.g.shape == (n_off, stored_key["n_positions"], ns)
                      and mg.g_near.shape == (n_off, nf, n_near + 1)
                      and mg.interior.shape == (64,)
                      and mg.x0.shape == x0_want.shape and np.array_equal(mg.x0, x0_want))
    except (KeyError, TypeError, ZeroDivisionError, ValueError):
        return None
    if not consistent:
        return None
    if not (np.all(np.isfinite(mg.g)) and np.all(np.isfinite(mg.g_near))):
        return None
    return mg


def moving_greens(track: Track, speeds, dt: float, duration: float, n_positions: int,
                  cache: bool | str | Path = True, progress=None,
                  sample_dts=None, offsets=None) -> list[MovingGreens]:
    """Moving Green's function tables for ``speeds``, from the disk cache where possible.

    The missing ones are computed in one Newmark integration at ``dt``.

    Parameters
    ----------
    track : Track
    speeds : float or sequence of float, m/s
    dt : float, s
        Step of the Newmark integration.
    duration : float, s
    n_positions : int
    cache : bool or path
        True: the default :func:`cache_dir`; a path: that folder; False: no cache.
    progress : callable, optional
        ``progress(done, total)`` while computing.
    sample_dts : float or sequence of float, s, optional
        Sampling interval of each speed's table (default ``dt``; see
        :func:`compute_moving_greens`).
    offsets : sequence of float, m, optional
        Offsets of the observed point from the load (default ``[0.0]``, the load point; see
        :func:`compute_tables`).

    Returns
    -------
    list of MovingGreens, one per speed, in the order given
    """
    speeds = [float(s) for s in np.atleast_1d(speeds)]
    sdts = ([float(dt)] * len(speeds) if sample_dts is None
            else [float(d) for d in np.broadcast_to(np.asarray(sample_dts, dtype=float),
                                                    (len(speeds),))])
    folder = None
    if cache:
        folder = cache_dir() if cache is True else Path(cache)
    out: dict[int, MovingGreens] = {}
    missing = []
    for i, v in enumerate(speeds):
        key = greens_key(track, v, sdts[i], duration, n_positions, dt, offsets)
        if folder is not None:
            mg = read_npz(folder / f"greens-{key_hash(key)}.npz", key)
            if mg is not None:
                out[i] = mg
                continue
        missing.append(i)
    if missing:
        computed = compute_moving_greens(track, [speeds[i] for i in missing], dt, duration,
                                         n_positions, progress=progress,
                                         sample_dts=[sdts[i] for i in missing], offsets=offsets)
        for i, mg in zip(missing, computed):
            out[i] = mg
            if folder is not None:
                key = greens_key(track, speeds[i], sdts[i], duration, n_positions, dt, offsets)
                try:
                    write_npz(mg, folder / f"greens-{key_hash(key)}.npz")
                except OSError as exc:
                    # once per call: the tables are not kept, every later call recomputes them
                    warnings.warn(
                        f"the Green's-function cache folder {folder} cannot be written "
                        f"({exc.strerror or exc}): the tables are computed again every time; "
                        f"make it writable, set WHEELRAIL_CACHE to a writable folder, or turn "
                        f"the cache off (cache=False, --no-cache)", WheelrailWarning,
                        stacklevel=user_stacklevel())
                    folder = None
    return [out[i] for i in range(len(speeds))]
