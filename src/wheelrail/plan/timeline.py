"""Where a run starts, its time step and the wheel-centre positions it covers.

A run starts either from static equilibrium ``run_in`` before the impact position, at
``Run.time_step``, or from the periodic steady state of the round wheel
(:mod:`wheelrail.solvers.steady`) on a time grid that makes a sleeper bay a whole number of steps
(:func:`steps_per_bay`, :func:`run_time_step`).  Both solvers and every check take these
from here.
"""

from __future__ import annotations

import math

import numpy as np

from ..contact.registry import contact_law
from ..model.parameters import Model, Start

__all__ = ["uses_steady_start", "steps_per_bay", "run_time_step", "grid_time_step",
           "run_positions", "steady_grid", "static_grid"]

#: a bay of L / (v dt) steps counts as a whole number of steps within this fraction
_WHOLE_STEPS_RTOL = 1e-9


# ----------------------------------------------------------------------------- the start
def uses_steady_start(model: Model) -> tuple[bool, str]:
    """Whether a run of ``model`` starts from the periodic steady state, and why not.

    ``Run.start = "steady"`` asks for it; a model with any combined roughness (rail or wheel
    roughness, joints, defects, out-of-roundness) has no steady state periodic over a bay
    and starts from static equilibrium instead, as does a contact model that declares no
    steady start (:attr:`~wheelrail.contact.base.ContactLaw.steady_start`).  Further flats
    are no obstacle: the run starts before the first of them enters the contact window.

    Parameters
    ----------
    model : Model

    Returns
    -------
    steady : bool
    note : str
        Why the static start is used although the steady one was asked for ("" otherwise).
    """
    if model.run.start is not Start.STEADY:
        return False, ""
    static = "the run starts from static equilibrium run_in before the impact position"
    if model.irregularities.has_roughness:
        return False, ("the model's combined roughness (roughness, joints, defects or "
                       "out-of-roundness) is not periodic over a sleeper bay, so it has no "
                       f"periodic steady state: {static}")
    law = contact_law(model.contact)
    if not law.steady_start:
        return False, f"the {law.name} contact model has no periodic steady state: {static}"
    return True, ""


def steps_per_bay(model: Model) -> int:
    """Time steps N of one sleeper bay on the steady start's grid: ceil(L_S / (v dt)).

    A bay within 1e-9 of a whole number of steps ``Run.time_step`` counts as whole (the
    default 50 km/h at 2e-5 s: 2340 steps).

    Parameters
    ----------
    model : Model
    """
    q = model.track.sleeper_spacing / (model.run.speed * model.run.time_step)
    n = round(q)
    if n >= 1 and abs(q - n) <= _WHOLE_STEPS_RTOL * q:
        return int(n)
    return int(math.ceil(q))


def run_time_step(model: Model) -> float:
    """The time step [s] a run of ``model`` takes.

    ``Run.time_step`` for the static start; for the steady start the largest step not
    above it that makes a sleeper bay a whole number N of steps, dt_v = L_S / (v N) with
    N = :func:`steps_per_bay` (``Run.time_step`` itself when the bay is whole already), so
    that the periodic steady state repeats exactly every N steps.

    Parameters
    ----------
    model : Model
    """
    if not uses_steady_start(model)[0]:
        return float(model.run.time_step)
    return grid_time_step(model, steps_per_bay(model))


def grid_time_step(model: Model, n: int) -> float:
    """The steady start's time step [s] for ``n`` steps per sleeper bay: ``Run.time_step``
    when the bay is that whole number of steps already, L_S / (v n) otherwise.

    Parameters
    ----------
    model : Model
    n : int
        Steps per bay (:func:`steps_per_bay`).
    """
    dt = model.run.time_step
    q = model.track.sleeper_spacing / (model.run.speed * dt)
    if abs(q - n) <= _WHOLE_STEPS_RTOL * q:
        return float(dt)
    return float(model.track.sleeper_spacing / (model.run.speed * n))


# ----------------------------------------------------------------------------- the run
def run_positions(model: Model):
    """Where the run goes: x_impact [m] (phi = 0) and the wheel-centre positions x [m].

    The run starts ``run_in`` before ``x_impact = impact_position * L_S`` and ends at least
    ``run_out`` after it, one position per time step.  With the steady start
    (:func:`uses_steady_start`) the positions lie on the grid k L_S / N of the steady state
    (N = :func:`steps_per_bay`, x = 0 at a sleeper), from the last point at or before
    ``x_impact - run_in`` to the first at or after ``x_impact + run_out``; the static start's
    begin at ``x_impact - run_in`` itself.

    Parameters
    ----------
    model : Model

    Returns
    -------
    x_impact : float, m
    x : ndarray (n_steps,), m
    """
    x_impact = model.run.impact_position * model.track.sleeper_spacing
    if uses_steady_start(model)[0]:
        k0, n_steps, h = steady_grid(model, steps_per_bay(model))
        return x_impact, np.arange(k0, k0 + n_steps) * h
    x0, h, n_steps = static_grid(model)
    return x_impact, x0 + h * np.arange(n_steps)


def steady_grid(model: Model, n: int) -> tuple[int, int, float]:
    """The steady start's positions k h, k = k0 .. k0 + n_steps - 1, h = L_S / n [m]: from
    the last grid point at or before ``x_impact - run_in`` to the first at or after
    ``x_impact + run_out``.

    Parameters
    ----------
    model : Model
    n : int
        Steps per bay (:func:`steps_per_bay`).

    Returns
    -------
    k0 : int
    n_steps : int
    h : float, m
    """
    r = model.run
    x_impact = r.impact_position * model.track.sleeper_spacing
    h = model.track.sleeper_spacing / n
    k0 = math.floor((x_impact - r.run_in) / h + 1e-9)
    k1 = math.ceil((x_impact + r.run_out) / h - 1e-9)
    return int(k0), int(k1 - k0 + 1), h


def static_grid(model: Model) -> tuple[float, float, int]:
    """The static start's positions x0 + i h, i = 0 .. n_steps - 1: x0 = x_impact - run_in
    [m], h = v Run.time_step [m], at least ``run_out`` past x_impact.

    Parameters
    ----------
    model : Model

    Returns
    -------
    x0 : float, m
    h : float, m
    n_steps : int
    """
    r = model.run
    x_impact = r.impact_position * model.track.sleeper_spacing
    n_steps = int(math.ceil((r.run_in + r.run_out) / (r.speed * r.time_step))) + 1
    return x_impact - r.run_in, r.speed * r.time_step, n_steps
