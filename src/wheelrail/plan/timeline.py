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

from ..model.parameters import Model, Start

__all__ = ["uses_steady_start", "steps_per_bay", "run_time_step", "run_positions"]

#: a bay of L / (v dt) steps counts as a whole number of steps within this fraction
_WHOLE_STEPS_RTOL = 1e-9


# ----------------------------------------------------------------------------- the start
def uses_steady_start(model: Model) -> tuple[bool, str]:
    """Whether a run of ``model`` starts from the periodic steady state, and why not.

    ``Run.start = "steady"`` asks for it; a model with any combined roughness (rail or wheel
    roughness, joints, defects, out-of-roundness) has no steady state periodic over a bay
    and starts from static equilibrium instead.  Further flats are no obstacle: the run
    starts before the first of them enters the contact window.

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
    if model.irregularities.has_roughness:
        return False, ("the model's combined roughness (roughness, joints, defects or "
                       "out-of-roundness) is not periodic over a sleeper bay, so it has no "
                       "periodic steady state: the run starts from static equilibrium "
                       "run_in before the impact position")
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
    dt = model.run.time_step
    if not uses_steady_start(model)[0]:
        return float(dt)
    n = steps_per_bay(model)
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
    r = model.run
    x_impact = r.impact_position * model.track.sleeper_spacing
    if uses_steady_start(model)[0]:
        n = steps_per_bay(model)
        h = model.track.sleeper_spacing / n
        k0 = math.floor((x_impact - r.run_in) / h + 1e-9)
        k1 = math.ceil((x_impact + r.run_out) / h - 1e-9)
        return x_impact, np.arange(k0, k1 + 1) * h
    n_steps = int(math.ceil((r.run_in + r.run_out) / (r.speed * r.time_step))) + 1
    return x_impact, x_impact - r.run_in + r.speed * r.time_step * np.arange(n_steps)
