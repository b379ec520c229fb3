"""The track model's length: how far the moving load travels, and what the rail ends return.

The moving Green's functions (:mod:`wheelrail.track.greens`) stand for an infinite track, but
the finite-element model (:mod:`wheelrail.track.fe`) has free ends.  The load must stay well
inside the model during a function (:func:`check_reach`), and the waves that the ends reflect
must have decayed before they come back (:func:`check_ends`, from the Floquet waves of the
periodic track, :func:`bay_waves`).
"""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

import numpy as np

from ..errors import ParameterError
from ..model.track import Track
from .fe import element_matrices

__all__ = ["END_MARGIN_BAYS", "bay_waves", "end_return", "check_ends", "check_reach", "bays_needed", "END_BAND", "MAX_END_RETURN"]

#: bays of track kept free between what a computation uses (the moving load of the Green's
#: functions, the direct solver's contact window) and either end of the finite-element model
END_MARGIN_BAYS = 5

#: frequency band [Hz] (and its number of points, evenly spaced) over which
#: :func:`end_return` averages the waves reflected at the rail ends: the band of a wheel's
#: impacts on the rail (P2 to above the pinned-pinned resonance)
END_BAND = (50.0, 2000.0, 100)
#: largest mean amplitude of the reflected waves that a track model may return into its
#: Green's functions (:func:`check_ends`).  Calibrated with ``wheelrail verify --flat none
#: --speed 138 --start static`` at 70 bays (fast against direct, peak): pad damping 16 kN s/m
#: (the paper's) 0.012, +0.057 %; 10 kN s/m 0.048, +0.088 %; 8 kN s/m 0.078, +0.22 %;
#: 5 kN s/m 0.17, +0.66 % (at 110 bays -0.072 %, 145 bays +0.056 %); the tolerance is 0.12 %
MAX_END_RETURN = 0.05


def bay_waves(track: Track, frequency):
    """Decay and phase per sleeper bay of the least attenuated free wave of the infinite track.

    Floquet waves of the periodic track: one bay (its rail elements, the pad, sleeper and
    ballast at its first node) has the dynamic stiffness K - w^2 M + i w C; condensed to the
    rail DOFs (w, theta) at its two ends it reads S = [[S_LL, S_LR], [S_RL, S_RR]].  A wave
    u_{j+1} = lam u_j satisfies (S_RL / lam + S_LL + S_RR + S_LR lam) u_j = 0, a quadratic
    eigenproblem whose four roots come in pairs (lam, 1/lam).  Of the two roots with
    |lam| < 1 the one nearest the unit circle is the wave that travels furthest.

    Parameters
    ----------
    track : Track
    frequency : array_like, Hz
        Positive frequencies.

    Returns
    -------
    decay : ndarray, Np per bay
        -ln |lam| of that wave (its amplitude falls by exp(-decay) per bay).
    phase : ndarray, rad per bay
        |arg lam| in [0, pi] (the Bloch wavenumber times L_S, folded into the first zone).
    """
    t = track
    n_el = t.elements_per_bay
    le = t.sleeper_spacing / n_el
    Ke, Me = element_matrices(t.bending_stiffness, t.shear_stiffness, t.mass_per_length,
                              t.rotary_inertia, le)
    n = 2 * (n_el + 1) + 1                       # rail (w, theta) per node, then the sleeper
    K, M, C = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    for e in range(n_el):
        d = slice(2 * e, 2 * e + 4)
        K[d, d] += Ke
        M[d, d] += Me
    s = n - 1
    for A, v in ((K, t.pad_stiffness), (C, t.pad_damping)):
        A[0, 0] += v
        A[s, s] += v
        A[0, s] -= v
        A[s, 0] -= v
    K[s, s] += t.ballast_stiffness
    C[s, s] += t.ballast_damping
    M[s, s] += t.sleeper_mass
    w = 2 * np.pi * np.atleast_1d(np.asarray(frequency, dtype=float))[:, None, None]
    D = K - w ** 2 * M + 1j * w * C
    ends = np.array([0, 1, 2 * n_el, 2 * n_el + 1])
    inner = np.setdiff1d(np.arange(n), ends)
    Dbi = D[:, ends][:, :, inner]
    S = D[:, ends][:, :, ends] - Dbi @ np.linalg.solve(D[:, inner][:, :, inner],
                                                       np.swapaxes(Dbi, 1, 2))
    LL, LR, RL, RR = S[:, :2, :2], S[:, :2, 2:], S[:, 2:, :2], S[:, 2:, 2:]
    inv = np.linalg.inv(LR)
    Z = np.zeros_like(LL)
    eye = np.broadcast_to(np.eye(2), LL.shape)
    lam = np.linalg.eigvals(np.block([[Z, eye], [-inv @ RL, -inv @ (LL + RR)]]))
    lam = np.where(np.abs(lam) < 1, lam, 1 / lam)          # the decaying root of each pair
    best = np.take_along_axis(lam, np.argmax(np.abs(lam), axis=1)[:, None], axis=1)[:, 0]
    return -np.log(np.abs(best)), np.abs(np.angle(best))


def bays_needed(track: Track, speed: float, duration: float) -> int:
    """Fewest bays n with (n // 2 + 1) L + v T <= (n - END_MARGIN_BAYS) L (see :func:`check_reach`) whose
    rail ends return at most MAX_END_RETURN (see :func:`check_ends`); 1001 if none of the
    valid 13 .. 1000 does.

    Parameters
    ----------
    track : Track
    speed : float, m/s
        The speed the reach is checked at (a group: the speed plus its length over the
        duration).
    duration : float, s
        Length of the Green's functions.
    """
    n = 13
    while ((n // 2 + 1) * track.sleeper_spacing + speed * duration
           > (n - END_MARGIN_BAYS) * track.sleeper_spacing):
        n += 1
    while n <= 1000 and end_return(track, speed, duration, n) > MAX_END_RETURN:
        n += 1
    return n


@lru_cache(maxsize=64)
def _end_waves(track: Track):
    """Decay [Np/bay] and group velocity [m/s] of the least attenuated wave over END_BAND."""
    f = np.linspace(*END_BAND)
    decay, phase = bay_waves(track, f)
    with np.errstate(divide="ignore", invalid="ignore"):
        cg = track.sleeper_spacing * np.abs(np.gradient(2 * np.pi * f, phase))
    return decay, np.where(np.isfinite(cg), cg, np.inf)


def end_return(track: Track, speed: float, duration: float, n_bays: int | None = None) -> float:
    """Mean amplitude [-] of the waves that the free rail ends reflect back into the
    Green's functions, relative to the waves sent out.

    An impulse in the middle bay sends waves to both ends; the one towards the end the
    moving load approaches comes back after d = n_bays - 1 - v T / L_S bays there and back.
    Over the frequencies of END_BAND, the least attenuated Floquet wave of the track
    (:func:`bay_waves`: decay alpha per bay, group velocity c_g) returns
    with exp(-alpha d) of its amplitude if it arrives within the Green's functions'
    duration (d L_S / c_g <= T), with nothing otherwise; this is the mean over the band.
    The free end reflects a bending wave fully, so this is the part of a table that the
    infinite track it stands for does not have.

    Parameters
    ----------
    track : Track
    speed : float, m/s
    duration : float, s
        Length of the Green's functions.
    n_bays : int, optional
        Model length [bays] (default ``track.n_bays``).
    """
    n = track.n_bays if n_bays is None else n_bays
    decay, cg = _end_waves(replace(track, n_bays=70))       # the waves do not depend on it
    L = track.sleeper_spacing
    d = max(n - 1 - speed * duration / L, 1.0)
    return float(np.mean(np.where(d * L <= cg * duration, np.exp(-decay * d), 0.0)))


def check_ends(track: Track, speed: float, duration: float) -> None:
    """Raise ParameterError if the track model is too short for its damping.

    Waves reflected at the free rail ends come back into the moving Green's functions, and
    since every tabulated impulse sits in the same middle bay the fast solver adds them up
    (a lightly damped track of 70 bays: +0.66 % in the peak force against the direct
    solver).  Refused when their mean amplitude (:func:`end_return`) exceeds
    MAX_END_RETURN; the message gives the number of bays that suffices.

    Parameters
    ----------
    track : Track
    speed : float, m/s
    duration : float, s
        Length of the Green's functions.
    """
    got = end_return(track, speed, duration)
    if got <= MAX_END_RETURN:
        return
    need = bays_needed(track, speed, duration)
    decay = float(np.median(_end_waves(replace(track, n_bays=70))[0]))
    undamped = ("the track has no damping (Track.pad_damping = 0 N s/m, Track.ballast_damping "
                "= 0 N s/m): " if track.pad_damping == 0 and track.ballast_damping == 0 else "")
    what = (f"{undamped}Track.n_bays = {track.n_bays!r} is too few for this track's damping: "
            f"the waves "
            f"reflected at the free rail ends come back into the Green's functions with "
            f"{got:.2g} of their amplitude (mean over {END_BAND[0]:g}-{END_BAND[1]:g} Hz, at "
            f"most {MAX_END_RETURN:g} is accepted; they decay by only {decay:.3g} Np per bay)")
    if need > 1000:
        raise ParameterError(
            f"{what}, and no model of up to 1000 bays is long enough; add damping "
            f"(Track.pad_damping, Track.ballast_damping) or shorten the Green's functions "
            f"(Run.greens_duration)")
    raise ParameterError(
        f"{what}; use at least {need} bays (Track.n_bays, --set track.n_bays={need}) or "
        f"shorter Green's functions (Run.greens_duration)")


def check_reach(track: Track, speed: float, duration: float, offset: float = 0.0) -> None:
    """Raise ParameterError if the observed point leaves the track model within ``duration``.

    The excitation starts in the middle bay (index n_bays // 2, from the model coordinate
    (n_bays // 2) L) and the point observed moves ``|d| + v T`` from it during the Green's
    function (d: the largest offset from the load, :mod:`wheelrail.track.coupling`); it must
    stay END_MARGIN_BAYS bays from the model's end: ``(n_bays // 2 + 1) L + |d| + v T <=
    (n_bays - END_MARGIN_BAYS) L``.

    Parameters
    ----------
    track : Track
    speed : float, m/s
    duration : float, s
        Length of the Green's functions.
    offset : float, m
        The largest offset ``|d|`` of an observed point from the load (0: the load point).
    """
    L, n = track.sleeper_spacing, track.n_bays
    offset = abs(float(offset))
    if (n // 2 + 1) * L + speed * duration + offset > (n - END_MARGIN_BAYS) * L:
        travel = (f"the moving load travels speed * greens_duration = {speed * duration:.3g} m"
                  if offset == 0.0 else
                  f"the point observed {offset:.3g} m from the moving load reaches "
                  f"{offset:.3g} + speed * greens_duration = {offset + speed * duration:.3g} m")
        raise ParameterError(
            f"Track.n_bays = {n!r} is too few for the Green's functions: {travel} from the middle bay, "
            f"but only {(n - END_MARGIN_BAYS - n // 2 - 1) * L:.3g} m of track lie beyond it "
            f"({END_MARGIN_BAYS} bays are "
            f"kept free at the end); use at least {bays_needed(track, speed + offset / duration, duration)} bays "
            f"(Track.n_bays) or shorter Green's functions (Run.greens_duration)")

