"""The linear systems' responses: the Green's functions of the wheel and the moving ones of the
track (paper Fig. 4), and the track's point receptance."""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..model.units import KMH, KMH_PER_M_S
from ..results import plotting
from ..track.greens import moving_greens
from .common import default_model
from .result import FigureResult

__all__ = ["greens_figure", "receptance_figure"]


def greens_figure(path=None, *, model=None, speeds=(50 * KMH, 100 * KMH, 150 * KMH), x0=None,
                  cache=True, limits=None):
    """Wheel and moving track Green's functions (paper Fig. 4).

    Parameters
    ----------
    path : str or Path, optional
        Save the figure there (PNG, PDF, SVG by extension).
    model : Model, optional
        Wheel, track and run settings (time step, Green's function length, positions).
    speeds : sequence of float, m/s
        Speeds of the moving Green's functions (one integration for all).
    x0 : float, m, optional
        Excitation position from a sleeper; default midspan L_S / 2.
    cache : bool or path
        Green's function cache.
    limits : wheelrail.plan.resources.Limits, optional
        Memory [bytes] and time [s] the integration may take (the Green's-function part of
        :func:`wheelrail.plan.resources.estimate`); refused before any work beyond them.

    Returns
    -------
    FigureResult
        The figure and no findings.
    """
    from ..wheel.twodof import greens_function

    m = default_model(model)
    _check_greens_size(m, len(speeds), limits)
    r = m.run
    t_w, g_w = greens_function(m.wheel, r.time_step, r.greens_duration)
    mgs = moving_greens(m.track, list(speeds), r.time_step, r.greens_duration, r.n_positions,
                        cache=cache)
    x0 = m.track.sleeper_spacing / 2 if x0 is None else float(x0)
    curves = [(f"v = {mg.speed * KMH_PER_M_S:.0f} km/h", mg.t, mg.at(x0)) for mg in mgs]
    return FigureResult(plotting.plot_greens(t_w, g_w, curves, path=path, x0=x0))


def _check_greens_size(m, n_speeds, limits) -> None:
    """Raise ParameterError if the Green's-function integration of ``n_speeds`` speeds of
    the model ``m`` needs more memory or time than ``limits`` allow."""
    from ..plan.resources import Limits, estimate

    limits = Limits() if limits is None else limits
    est = estimate(m)
    memory, seconds = est.greens_memory * max(n_speeds, 1), est.greens_seconds
    what = (f"Green's functions of {est.n_lags} samples (greens_duration / dt = "
            f"{m.run.greens_duration:g} s / {m.run.time_step:g} s) at {m.run.n_positions} "
            f"positions and {n_speeds} speed(s)")
    fixes = "raise the time step (--dt), shorten the Green's functions (run.greens_duration)"
    if memory > limits.memory:
        raise ParameterError(f"the Green's functions need about {memory / 2 ** 30:.3g} GiB of "
                             f"memory, more than the limit of {limits.memory / 2 ** 30:.3g} GiB: "
                             f"{what}; {fixes}, or raise the limit (Limits(memory=...), "
                             f"--max-memory)")
    if seconds > limits.seconds:
        raise ParameterError(f"the Green's functions would take about {seconds:.3g} s, more than "
                             f"the limit of {limits.seconds:g} s: {what}; {fixes}, or raise the "
                             f"limit (Limits(seconds=...), --max-time)")


def receptance_figure(path=None, *, model=None, frequencies=None):
    """Track point receptance at midspan and above a sleeper.

    Parameters
    ----------
    path : str or Path, optional
    model : Model, optional
    frequencies : int or array_like, optional
        Number of log-spaced frequencies from 20 Hz to 3 kHz (default 400), or the
        frequencies [Hz] themselves.

    Returns
    -------
    FigureResult
        The figure and no findings.
    """
    from ..track.fe import TrackModel, pinned_pinned_frequency

    m = default_model(model)
    if frequencies is None or np.isscalar(frequencies):
        n = 400 if frequencies is None else int(frequencies)
        if not 2 <= n <= 100_000:
            raise ParameterError(f"frequencies = {frequencies!r}: the number of frequencies is "
                                 f"outside the valid range [2, 100000]")
        f = np.geomspace(20.0, 3000.0, n)
    else:
        f = np.asarray(frequencies, dtype=float)
    tm = TrackModel(m.track)
    L = m.track.sleeper_spacing
    curves = [("midspan", tm.receptance(tm.origin + L / 2, f)),
              ("above a sleeper", tm.receptance(tm.origin, f))]
    marks = [(f"pinned-pinned {pinned_pinned_frequency(m.track):.0f} Hz",
              pinned_pinned_frequency(m.track))]
    return FigureResult(plotting.plot_receptance(f, curves, path=path, marks=marks))
