"""The fast solver: time stepping of the Green's-function model (paper eqs 16-20).

:func:`simulate` checks the model, loads or computes the Green's functions, unpacks the
dataclasses into plain arrays (the roughness and irregularities of :mod:`wheelrail.roughness`
become one combined roughness table and the arrays of further flats), calls the numba kernel
:func:`wheelrail.core.stepping.run_fast` and labels the result as an xarray Dataset
(:mod:`wheelrail.results`).
"""

from __future__ import annotations

import math
import time

import numpy as np

from . import wheel as wheel_mod
from .assembly import (FORCE_LIMIT_FACTOR, check_model, excitation_arrays, raise_for_status,
                       run_positions, start_approach)
from .core.stepping import run_fast
from .errors import ParameterError
from .flats import flat_geometry
from .greens import MovingGreens, moving_greens
from .parameters import Model
from .results import make_dataset

__all__ = ["simulate", "convolution_weights", "prepare_greens"]

def _foh_weights(g: np.ndarray, dt: float, n_lags: int) -> np.ndarray:
    """First-order-hold weights of lags 0 .. n_lags-1 from samples g[:, 0 ..] (zero beyond)."""
    gp = np.zeros((g.shape[0], n_lags + 1))
    k = min(g.shape[1], n_lags + 1)
    gp[:, :k] = g[:, :k]
    W = np.empty((g.shape[0], n_lags))
    W[:, 1:] = dt * (gp[:, :-2][:, :n_lags - 1] + 4 * gp[:, 1:n_lags] + gp[:, 2:n_lags + 1]) / 6.0
    W[:, 0] = dt * (2 * gp[:, 0] + gp[:, 1]) / 6.0
    return np.ascontiguousarray(np.vstack([W, W[:1]]))


def convolution_weights(mg: MovingGreens):
    """Track convolution weights [m/N]: the main table and the finer near-field table.

    For F and g both linear between samples, int F(tau) g(t_n - tau) dtau = sum_m W[m] F_{n-m}
    with W[m] = dt (g[m-1] + 4 g[m] + g[m+1]) / 6 for m >= 1 and W[0] = dt g[1] / 6
    (g[0] = 0 for an impulse response).  The last row of each table repeats the first
    (periodic bay).

    Parameters
    ----------
    mg : MovingGreens

    Returns
    -------
    W : ndarray, shape (n_positions + 1, n_samples)
        Weights of all lags at the main positions (the kernel uses lags >= n_near).
    W_near : ndarray, shape (n_near_positions + 1, n_near)
        Weights of lags 0 .. n_near - 1 at the near-field positions.
    """
    n_near = mg.g_near.shape[1] - 1
    return _foh_weights(mg.g, mg.dt, mg.g.shape[1]), _foh_weights(mg.g_near, mg.dt, n_near)


def prepare_greens(model: Model, cache=True, progress=None) -> MovingGreens:
    """Moving Green's functions for the model's track and speed (cached on disk).

    Parameters
    ----------
    model : Model
    cache : bool or path
        See :func:`wheelrail.greens.moving_greens`.
    progress : callable, optional
        ``progress(done, total)`` while computing.
    """
    r = model.run
    return moving_greens(model.track, [r.speed], r.time_step, r.greens_duration, r.n_positions,
                         cache=cache, progress=progress)[0]


def simulate(model: Model | None = None, *, spring_forces: bool = False, cache=True,
             greens: MovingGreens | None = None, roughness=None, progress=None):
    """Run one simulation of the fast model.

    Parameters
    ----------
    model : Model, optional
        The model; default the paper's Figure 7(a) case.
    spring_forces : bool
        Also return the force in each contact spring, ``spring_force`` (time, x_prime) [N].
    cache : bool or path
        Green's function cache (see :func:`wheelrail.greens.moving_greens`).
    greens : MovingGreens, optional
        Precomputed track Green's functions for this model's track, speed and time step.
    roughness : tuple (x0, dx, values), optional
        Combined roughness r [m] sampled at track positions x0 + i dx [m] (positive for an
        asperity on the rail), linear in between; added to the roughness the model's
        ``irregularities`` describe (:mod:`wheelrail.roughness`).
    progress : callable, optional
        ``progress(done, total)`` while Green's functions are computed.

    Returns
    -------
    xarray.Dataset
        Over ``time`` [s]: ``x``, ``contact_force``, ``wheel_displacement``,
        ``rail_displacement``, ``contact_length`` (and ``spring_force``); model parameters
        and the summary in ``attrs``.

    Raises
    ------
    ParameterError
        A parameter or the time step is outside its valid range (before any heavy work).
    NumericalInstabilityError
        The time stepping diverged.
    """
    model = Model() if model is None else model
    check_model(model)
    run, w, ct = model.run, model.wheel, model.contact
    L = model.track.sleeper_spacing
    t0 = time.perf_counter()
    if greens is None:
        greens = prepare_greens(model, cache=cache, progress=progress)
    else:
        if abs(greens.dt - run.time_step) > 1e-15 or abs(greens.speed - run.speed) > 1e-12:
            raise ParameterError(
                f"greens were computed for speed {greens.speed} m/s and dt {greens.dt} s, the "
                f"model has speed {run.speed} m/s and dt {run.time_step} s")
    greens_time = time.perf_counter() - t0

    dt, v = run.time_step, run.speed
    W, W_near = convolution_weights(greens)
    interior = np.ascontiguousarray(np.append(greens.interior, greens.interior[0]))
    Phi, G0, G1, Cw = wheel_mod.discretise(w, dt)
    geom = flat_geometry(model.flat, w.radius)
    xp = np.ascontiguousarray(ct.positions)
    kdx = ct.bedding_stiffness * ct.spring_spacing
    x_impact, x = run_positions(model)
    x_start, n_steps = float(x[0]), len(x)
    rough, r_x0, r_dx, extra = excitation_arrays(model, x_start, float(x[-1]), roughness)
    delta_p = start_approach(model, x_start, rough, r_x0, r_dx)

    F = np.empty(n_steps)
    xiw = np.empty(n_steps)
    xir = np.empty(n_steps)
    clen = np.empty(n_steps)
    springs = np.zeros((n_steps if spring_forces else 0, len(xp)))
    xiw0 = np.zeros(1)
    force_limit = FORCE_LIMIT_FACTOR * w.preload
    t1 = time.perf_counter()
    status, step = run_fast(n_steps, dt, v, x_start, L, W, W_near, interior, greens.element_length,
                            Phi, G0, G1, Cw, delta_p, w.preload,
                            xp, geom.radius, geom.code, geom.depth, geom.half_angle, w.radius,
                            x_impact, *extra, rough, float(r_x0), float(r_dx), kdx, force_limit,
                            F, xiw, xir, clen, springs, xiw0)
    wall = time.perf_counter() - t1
    raise_for_status(status, step, x, dt, force_limit, ct, geom, "time stepping")
    return make_dataset(model, x, dt, F, xiw, xir, clen, xp, springs if spring_forces else None,
                        greens_time=greens_time, wall_time=wall, x_impact=x_impact,
                        static_wheel=float(xiw0[0]))
