"""Moving Green's functions of the track, tabulated over a sleeper bay, and their cache.

For an impulse on the rail at x0 at t = 0, the moving Green's function g_R,v^x0(t) is the
rail displacement at the point x0 + v t that moves away from the excitation at train speed v
(paper section 3.1, eq. 18).  Because the rail is discretely supported it depends on where
x0 lies in a sleeper bay; it is tabulated at ``n_positions`` equally spaced x0 in the middle
bay of the model and interpolated linearly (periodically) in between.

Computation: the impulse is the initial velocity M^-1 N(x0) of the finite-element track
(:mod:`wheelrail.track`), integrated in time with the Newmark average-acceleration scheme
(unconditionally stable, no numerical damping), all x0 at once as columns of one banded
solve.  The nodal field does not depend on the speed, so any number of speeds are read out of
one integration, at x0 + v t with the element shape functions.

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
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import scipy.linalg

from .errors import NumericalInstabilityError, ParameterError
from .parameters import Track
from .track import TrackModel, shape_functions

__all__ = ["MovingGreens", "compute_moving_greens", "moving_greens", "cache_dir", "SCHEMA",
           "NEAR_DURATION", "NEAR_REFINEMENT", "write_npz", "read_npz", "greens_key",
           "check_reach"]

#: bump when the computation changes, so that old cache files are not used
SCHEMA = 2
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
        Sampling interval; g[:, m] is the value at t = m dt.
    x0 : ndarray, shape (n_positions,), m
        Excitation positions within the bay, measured from a sleeper.
    g : ndarray, shape (n_positions, n_samples), m/(N s)
        Rail displacement at x0 + v t per unit impulse at x0.
    sleeper_spacing : float, m
    interior : ndarray, shape (n_interior,), m/N
        Element-interior compliance sampled over one element (periodic with l_e), added to the
        rail displacement at the contact point under the current force.
    element_length : float, m
    g_near : ndarray, shape (n_positions * NEAR_REFINEMENT, n_near + 1), m/(N s)
        The first n_near + 1 samples of the same functions at the finer positions
        x0_near[k] = k L_S / (n_positions NEAR_REFINEMENT) (every NEAR_REFINEMENT-th of
        them is a position of ``x0``).
    key : dict
        What the table was computed for: the schema, the track's parameters, speed [m/s],
        dt [s], duration [s], n_positions and the near-field settings (:func:`greens_key`).
    """

    speed: float
    dt: float
    x0: np.ndarray
    g: np.ndarray
    sleeper_spacing: float
    interior: np.ndarray
    element_length: float
    g_near: np.ndarray
    key: dict

    def check_for(self, track: Track, speed: float, dt: float, duration: float,
                  n_positions: int) -> None:
        """Raise ParameterError unless the table was computed for this track and settings.

        Parameters
        ----------
        track : Track
        speed : float, m/s
        dt : float, s
        duration : float, s
        n_positions : int
        """
        want = greens_key(track, speed, dt, duration, n_positions)
        if self.key == want:
            return
        got_track = self.key.get("track") or {}
        diff = [f"track.{f} {got_track.get(f)!r} (the model's: {v!r})"
                for f, v in want["track"].items() if got_track.get(f) != v]
        diff += [f"{name} {self.key.get(name)!r} (the model's: {v!r})"
                 for name, v in want.items() if name != "track" and self.key.get(name) != v]
        raise ParameterError(
            f"the Green's functions passed in (greens=) were computed for another model: "
            f"{'; '.join(diff)}; compute them for this model "
            f"(wheelrail.solver.prepare_greens(model)) or leave greens= out")

    @property
    def t(self):
        """Sample times [s], shape (n_samples,)."""
        return np.arange(self.g.shape[1]) * self.dt

    def at(self, x0: float) -> np.ndarray:
        """Interpolated g_R,v^x0(t) [m/(N s)] for an excitation at ``x0`` [m] (any x0, periodic)."""
        n = len(self.x0)
        s = (x0 / self.sleeper_spacing) % 1.0 * n
        i = int(np.floor(s)) % n
        a = s - np.floor(s)
        return (1 - a) * self.g[i] + a * self.g[(i + 1) % n]


def cache_dir() -> Path:
    """Cache folder: ``$WHEELRAIL_CACHE``, else ``~/.cache/wheelrail``."""
    env = os.environ.get("WHEELRAIL_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "wheelrail"


def _bays_needed(track: Track, speed: float, duration: float) -> int:
    """Fewest bays n with (n // 2 + 1) L + v T <= (n - 5) L (see :func:`check_reach`)."""
    n = 13
    while (n // 2 + 1) * track.sleeper_spacing + speed * duration > (n - 5) * track.sleeper_spacing:
        n += 1
    return n


def check_reach(track: Track, speed: float, duration: float) -> None:
    """Raise ParameterError if the moving load leaves the track model within ``duration``.

    The excitation starts in the middle bay (index n_bays // 2, from the model coordinate
    (n_bays // 2) L) and moves v T during the Green's function; it must stay 5 bays from the
    model's end: (n_bays // 2 + 1) L + v T <= (n_bays - 5) L.

    Parameters
    ----------
    track : Track
    speed : float, m/s
    duration : float, s
        Length of the Green's functions.
    """
    L, n = track.sleeper_spacing, track.n_bays
    if (n // 2 + 1) * L + speed * duration > (n - 5) * L:
        raise ParameterError(
            f"Track.n_bays = {n!r} is too few for the Green's functions: the moving load "
            f"travels speed * greens_duration = {speed * duration:.3g} m from the middle bay, "
            f"but only {(n - 5 - n // 2 - 1) * L:.3g} m of track lie beyond it (5 bays are "
            f"kept free at the end); use at least {_bays_needed(track, speed, duration)} bays "
            f"(Track.n_bays) or shorter Green's functions (Run.greens_duration)")


def greens_key(track: Track, speed: float, dt: float, duration: float, n_positions: int) -> dict:
    """What a table depends on (the cache key): schema, track, speed [m/s], dt [s],
    duration [s], n_positions and the near-field settings.

    Parameters
    ----------
    track : Track
    speed : float, m/s
    dt : float, s
    duration : float, s
    n_positions : int
    """
    return dict(schema=SCHEMA, track=asdict(track), speed=float(speed), dt=float(dt),
                duration=float(duration), n_positions=int(n_positions),
                near_duration=NEAR_DURATION, near_refinement=NEAR_REFINEMENT)


def _key_hash(key: dict) -> str:
    return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:32]


def _checksum(*arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def _n_samples(duration: float, dt: float) -> int:
    return int(round(duration / dt)) + 1


def _n_near(duration: float, dt: float) -> int:
    """Near-field lags n_near: the table holds samples 0 .. n_near (weights of lags < n_near)."""
    return max(1, min(int(round(NEAR_DURATION / dt)), _n_samples(duration, dt) - 1))


def compute_moving_greens(track: Track, speeds, dt: float, duration: float, n_positions: int,
                          progress=None) -> list[MovingGreens]:
    """Compute moving Green's function tables for several speeds in one time integration.

    Parameters
    ----------
    track : Track
    speeds : sequence of float, m/s
        Speeds to read out (0 gives the stationary impulse response).
    dt : float, s
        Time step of the Newmark integration and sampling interval.
    duration : float, s
        Length of the Green's functions.
    n_positions : int
        Excitation positions per bay.
    progress : callable, optional
        Called as ``progress(done, total)`` during the integration.

    Returns
    -------
    list of MovingGreens, one per speed
    """
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    check_reach(track, float(np.max(speeds, initial=0.0)), duration)
    tm = TrackModel(track)
    L = track.sleeper_spacing
    ns = _n_samples(duration, dt)
    n_near = _n_near(duration, dt)
    n_fine = n_positions * NEAR_REFINEMENT
    coarse = np.arange(0, n_fine, NEAR_REFINEMENT)              # coarse positions among the fine
    x0_fine = np.arange(n_fine) * (L / n_fine)
    X0 = tm.origin + x0_fine
    F = tm.load_vector(X0)                                       # (n_dof, n_fine)
    u = tm.bandwidth
    Mb = tm.banded(tm.M, u)
    cM = scipy.linalg.cholesky_banded(Mb)
    a0, a1 = 4.0 / dt ** 2, 2.0 / dt
    Keff = tm.banded(tm.K, u) + a0 * Mb + a1 * tm.banded(tm.C, u)
    cK = scipy.linalg.cholesky_banded(Keff)
    M, C = tm.M, tm.C

    vel = scipy.linalg.cho_solve_banded((cM, False), F)          # impulse -> initial velocity
    acc = scipy.linalg.cho_solve_banded((cM, False), -(C @ vel))
    disp = np.zeros_like(vel)

    def readout(positions, n_t):
        """Element DOFs and shape values at x0 + v t for these columns: (speed, pos, t, 4)."""
        t = np.arange(n_t) * dt
        xr = X0[positions][None, :, None] + speeds[:, None, None] * t[None, None, :]
        e, xi = tm.locate(xr)
        Nw = shape_functions(xi, tm.le, tm.phi)[0]
        dofs = tm.element_dofs(e)
        cols = np.broadcast_to(np.arange(len(positions))[None, :, None, None], dofs.shape)
        return dofs, cols, Nw

    fine = readout(np.arange(n_fine), n_near + 1)
    rest = readout(coarse, ns)
    g_near = np.zeros((len(speeds), n_fine, n_near + 1))
    g = np.zeros((len(speeds), n_positions, ns))
    for m in range(1, ns):
        if m == n_near + 1:                                      # near field done: coarse only
            disp, vel, acc = disp[:, coarse], vel[:, coarse], acc[:, coarse]
        rhs = M @ (a0 * disp + (4.0 / dt) * vel + acc) + C @ (a1 * disp + vel)
        new = scipy.linalg.cho_solve_banded((cK, False), rhs)
        vel_new = (2.0 / dt) * (new - disp) - vel
        acc = a0 * (new - disp) - (4.0 / dt) * vel - acc
        vel = vel_new
        disp = new
        if m <= n_near:
            dofs, cols, Nw = fine
            g_near[:, :, m] = np.einsum("spk,spk->sp", disp[dofs[:, :, m], cols[:, :, m]], Nw[:, :, m])
            g[:, :, m] = g_near[:, coarse, m]
        else:
            dofs, cols, Nw = rest
            g[:, :, m] = np.einsum("spk,spk->sp", disp[dofs[:, :, m], cols[:, :, m]], Nw[:, :, m])
        if progress is not None and (m % 500 == 0 or m == ns - 1):
            progress(m, ns - 1)
    if not (np.all(np.isfinite(g)) and np.all(np.isfinite(g_near))):
        raise NumericalInstabilityError(
            "non-finite values in the track Green's functions: the Newmark integration of the "
            "finite-element track diverged; check the track parameters (Track) and reduce the "
            "time step (Run.time_step, --dt)")
    xi_int = np.linspace(0.0, 1.0, 65)[:-1]
    interior = tm.interior_compliance(tm.origin + xi_int * tm.le)
    x0 = x0_fine[coarse]
    return [MovingGreens(float(v), float(dt), x0, g[i], L, interior, tm.le, g_near[i],
                         greens_key(track, v, dt, duration, n_positions))
            for i, v in enumerate(speeds)]


_ARRAYS = ("x0", "g", "interior", "g_near", "scalars")


def write_npz(mg: MovingGreens, path) -> None:
    """Write ``mg`` to an ``.npz`` file (atomically), with its key and a checksum of the data.

    Parameters
    ----------
    mg : MovingGreens
    path : str or Path
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = dict(x0=mg.x0, g=mg.g, interior=mg.interior, g_near=mg.g_near,
                  scalars=np.array([mg.speed, mg.dt, mg.sleeper_spacing, mg.element_length]))
    checksum = _checksum(*(arrays[n] for n in _ARRAYS))
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp.npz")
    os.close(fd)
    try:
        np.savez(tmp, key=np.array(json.dumps(mg.key, sort_keys=True)),
                 checksum=np.array(checksum), **arrays)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def read_npz(path, key: dict | None = None) -> MovingGreens | None:
    """Read a table written by :func:`write_npz`; None if it is damaged or not for ``key``.

    Never unpickles.  With ``key`` given, the stored key must equal it; the stored speed and
    time step must always equal those of the stored key, and the array shapes must be those
    the key implies.

    Parameters
    ----------
    path : str or Path
    key : dict, optional
    """
    try:
        with np.load(path, allow_pickle=False) as z:
            stored_key = json.loads(str(z["key"]))
            if key is not None and stored_key != key:
                return None
            arrays = {n: np.array(z[n]) for n in _ARRAYS}
            if str(z["checksum"]) != _checksum(*(arrays[n] for n in _ARRAYS)):
                return None
    except Exception:
        return None
    if any(a.dtype != np.float64 for a in arrays.values()):
        return None
    sc = arrays["scalars"]
    if sc.shape != (4,) or not isinstance(stored_key, dict):
        return None
    mg = MovingGreens(float(sc[0]), float(sc[1]), arrays["x0"], arrays["g"], float(sc[2]),
                      arrays["interior"], float(sc[3]), arrays["g_near"], stored_key)
    try:
        ns = _n_samples(stored_key["duration"], stored_key["dt"])
        nf = stored_key["n_positions"] * stored_key["near_refinement"]
        n_near = _n_near(stored_key["duration"], stored_key["dt"])
        consistent = (mg.speed == stored_key["speed"] and mg.dt == stored_key["dt"]
                      and mg.sleeper_spacing == stored_key["track"]["sleeper_spacing"]
                      and mg.g.shape == (stored_key["n_positions"], ns)
                      and mg.g_near.shape == (nf, n_near + 1))
    except (KeyError, TypeError):
        return None
    if not consistent:
        return None
    if not (np.all(np.isfinite(mg.g)) and np.all(np.isfinite(mg.g_near))):
        return None
    return mg


def moving_greens(track: Track, speeds, dt: float, duration: float, n_positions: int,
                  cache: bool | str | Path = True, progress=None) -> list[MovingGreens]:
    """Moving Green's function tables for ``speeds``, from the disk cache where possible.

    Parameters
    ----------
    track : Track
    speeds : float or sequence of float, m/s
    dt : float, s
    duration : float, s
    n_positions : int
    cache : bool or path
        True: the default :func:`cache_dir`; a path: that folder; False: no cache.
    progress : callable, optional
        ``progress(done, total)`` while computing.

    Returns
    -------
    list of MovingGreens, one per speed, in the order given
    """
    speeds = [float(s) for s in np.atleast_1d(speeds)]
    folder = None
    if cache:
        folder = cache_dir() if cache is True else Path(cache)
    out: dict[int, MovingGreens] = {}
    missing = []
    for i, v in enumerate(speeds):
        key = greens_key(track, v, dt, duration, n_positions)
        if folder is not None:
            mg = read_npz(folder / f"greens-{_key_hash(key)}.npz", key)
            if mg is not None:
                out[i] = mg
                continue
        missing.append(i)
    if missing:
        computed = compute_moving_greens(track, [speeds[i] for i in missing], dt, duration,
                                         n_positions, progress=progress)
        for i, mg in zip(missing, computed):
            out[i] = mg
            if folder is not None:
                key = greens_key(track, speeds[i], dt, duration, n_positions)
                try:
                    write_npz(mg, folder / f"greens-{_key_hash(key)}.npz")
                except OSError:
                    pass
    return [out[i] for i in range(len(speeds))]
