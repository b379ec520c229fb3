"""Assembly: the one place where a Model becomes the kernels' inputs.

Data flow: parameters (:class:`~wheelrail.parameters.Model`) -> assembly (this module) ->
kernel (:mod:`wheelrail.core`) -> results (:mod:`wheelrail.results`).  Both solvers call
:func:`check_model` before any heavy work and then build their kernel records here; the
records are the namedtuples of :mod:`wheelrail.core.records`, plain floats and arrays in SI
units.
"""

from __future__ import annotations

import math

import numpy as np

from .contact import linear_contact_stiffness, round_gap, static_approach, window_needed
from .core.contact import approach_for_force
from .core.roughness import sample_roughness
from .core.stepping import STATUS_EDGE, STATUS_UNSTABLE
from .errors import NumericalInstabilityError, ParameterError
from .flats import flat_geometry
from .roughness import roughness_table
from .parameters import Model

__all__ = ["check_model", "check_time_step", "check_window", "max_time_step", "run_positions",
           "raise_for_status", "excitation_arrays", "extra_flat_arrays", "start_approach",
           "FORCE_LIMIT_FACTOR", "STEPS_PER_CONTACT_PERIOD"]

#: a contact force above this many times the preload is taken as numerical divergence: no
#: wheel/rail impact comes near it (the paper's largest is 2.7 P), and a run-away must be
#: caught before its contact zone spreads to the edge of the window
FORCE_LIMIT_FACTOR = 20.0

#: time steps per period of the contact resonance required by :func:`check_time_step`
STEPS_PER_CONTACT_PERIOD = 4


# ----------------------------------------------------------------------------- checks
def max_time_step(model: Model) -> float:
    """Largest time step [s] accepted for the contact stiffness.

    T_c / STEPS_PER_CONTACT_PERIOD, with T_c the period of the contact mass m_W on the wheel
    stiffness k_W plus the linearised Hertz contact stiffness at twice the preload (the
    stiffest contact state of a typical impact).  The coupling of force and displacements
    is implicit, so the scheme stays stable beyond this step; the limit is one of accuracy.

    Parameters
    ----------
    model : Model
    """
    w = model.wheel
    kc = linear_contact_stiffness(model.contact, w.radius, 2.0 * w.preload)
    omega = math.sqrt((kc + w.stiffness) / w.contact_mass)
    return 2 * math.pi / omega / STEPS_PER_CONTACT_PERIOD


def check_window(model: Model) -> None:
    """Raise ParameterError if a new flat's corners do not fit in the contact window.

    The rule is :func:`wheelrail.contact.window_needed`, for the main flat and the extra
    flats together.

    Parameters
    ----------
    model : Model
    """
    flats = [model.flat] + [ef.flat for ef in model.irregularities.extra_flats]
    required, suggested = window_needed(flats, model.wheel.radius)
    a = model.contact.half_window
    if required > a:
        deepest = max(fl.depth for fl in flats if fl.kind.value == "new")
        raise ParameterError(
            f"Contact.half_window = {a!r} m is too short for a new flat {deepest * 1e3:g} mm "
            f"deep: its corners lie {(required - 2e-3) * 1e3:.1f} mm either side of its centre "
            f"on the reduced wheel; valid range [{required * 1e3:.1f} mm, R/2); use e.g. "
            f"{suggested:g} m (--half-window {suggested * 1e3:g})")


def check_time_step(model: Model) -> None:
    """Raise ParameterError if the time step is too coarse for the contact stiffness.

    Parameters
    ----------
    model : Model
    """
    dt_max = max_time_step(model)
    dt = model.run.time_step
    if dt > dt_max:
        raise ParameterError(
            f"Run.time_step = {dt!r} s is too coarse for the contact stiffness: the contact "
            f"resonance needs at least {STEPS_PER_CONTACT_PERIOD} steps per period; valid range "
            f"(0, {dt_max:.3g}] s (use --dt {dt_max / 2:.1e} or smaller)")


def check_model(model: Model) -> None:
    """All checks that must pass before any heavy work: time step and contact window.

    Parameters
    ----------
    model : Model
    """
    check_time_step(model)
    check_window(model)


def raise_for_status(status, step, x, dt, force_limit, contact, geom, what) -> None:
    """Turn a kernel's status code into the error that tells the user what to change.

    Parameters
    ----------
    status : int
        Kernel status (:mod:`wheelrail.core.stepping`: 0 ok, 1 unstable, 2 window edge).
    step : int
        Step at which the kernel stopped.
    x : ndarray, m
        Wheel-centre positions of the steps.
    dt : float, s
    force_limit : float, N
        Force above which the run counts as unstable.
    contact : Contact
    geom : FlatGeometry
        The main flat on the reduced wheel.
    what : str
        Name of the integration for the message ("time stepping", ...).
    """
    if status == STATUS_UNSTABLE:
        raise NumericalInstabilityError(
            f"the {what} went numerically unstable at t = {step * dt:.4g} s "
            f"(x = {x[step]:.4g} m): the contact force left the range [0, {force_limit:.3g}] N. "
            f"Reduce the time step (Run.time_step = {dt:g} s, --dt), e.g. to {dt / 2:.2g} s")
    if status == STATUS_EDGE:
        need = max(contact.half_window + 0.01, math.ceil((geom.length / 2 + 0.01) * 1e3) / 1e3)
        raise ParameterError(
            f"Contact.half_window = {contact.half_window!r} m is too short: the contact reached "
            f"the edge of the window at x = {x[step]:.4g} m; the window must hold the whole "
            f"flat (reduced length {geom.length * 1e3:.3g} mm) and the contact patch; use a "
            f"larger half_window, e.g. {need:g} m (--half-window {need * 1e3:g})")


# ----------------------------------------------------------------------------- the run
def run_positions(model: Model):
    """Where the run goes: x_impact [m] (phi = 0) and the wheel-centre positions x [m].

    The run starts ``run_in`` before ``x_impact = impact_position * L_S`` and ends at least
    ``run_out`` after it, one position per time step.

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
    n_steps = int(math.ceil((r.run_in + r.run_out) / (r.speed * r.time_step))) + 1
    return x_impact, x_impact - r.run_in + r.speed * r.time_step * np.arange(n_steps)


def extra_flat_arrays(model: Model):
    """The extra flats of ``model`` as kernel arrays on the reduced wheel.

    Returns
    -------
    kinds : ndarray (n_f,), int64
    depths : ndarray (n_f,), m
    half_angles : ndarray (n_f,), rad
    angles : ndarray (n_f,), rad
        See :func:`wheelrail.core.profile.extra_flats_below`.
    """
    extra = model.irregularities.extra_flats
    geoms = [flat_geometry(ef.flat, model.wheel.radius) for ef in extra]
    return (np.array([g.code for g in geoms], dtype=np.int64),
            np.array([g.depth for g in geoms], dtype=float),
            np.array([g.half_angle for g in geoms], dtype=float),
            np.array([ef.wrapped_angle for ef in extra], dtype=float))


def excitation_arrays(model: Model, x_start: float, x_end: float, roughness=None):
    """Roughness table and extra flats of ``model`` (a Model) as the kernels take them.

    The table covers the wheel-centre positions ``x_start`` .. ``x_end`` [m] with the
    contact window and a margin (:func:`wheelrail.irregularities.roughness_table`); an
    explicit ``roughness`` table (x0, dx, values) is added to it, interpolated onto its grid
    (or used as it is when the model has none).

    Returns
    -------
    rough : ndarray, m
        Combined roughness (empty: none).
    r_x0, r_dx : float, m
    extra : tuple of four ndarrays
        See :func:`extra_flat_arrays`.
    """
    ct = model.contact
    xp = ct.positions
    table = None
    if model.irregularities.has_roughness:
        pad = 3 * ct.spring_spacing
        table = roughness_table(model, x_start + xp[0] - pad, x_end + xp[-1] + pad)
    if roughness is not None:
        e_x0, e_dx, e_val = roughness
        e_val = np.ascontiguousarray(e_val, dtype=float)
        if table is None:
            table = (float(e_x0), float(e_dx), e_val)
        else:
            x0, dx, val = table
            extra_r = np.empty(len(val))      # the kernels' interpolation of the given table
            sample_roughness(e_val, float(e_x0), float(e_dx), 0.0,
                             x0 + dx * np.arange(len(val)), extra_r)
            table = (x0, dx, val + extra_r)
    if table is None:
        rough, r_x0, r_dx = np.zeros(0), 0.0, 1.0
    else:
        r_x0, r_dx, rough = table
        rough = np.ascontiguousarray(rough, dtype=float)
        if rough.shape[0] < 2:
            raise ParameterError("a roughness table needs at least 2 samples")
    return rough, float(r_x0), float(r_dx), extra_flat_arrays(model)


def start_approach(model: Model, x_start: float, rough, r_x0: float, r_dx: float) -> float:
    """Approach [m] at which the bedding carries the preload at the start position.

    The smooth reduced wheel (:func:`wheelrail.contact.static_approach`); with roughness,
    on the gap of the round profile minus the roughness under the window at the start, so
    that the run starts from F = P exactly.

    Parameters
    ----------
    model : Model
    x_start : float, m
        Wheel-centre position at the start.
    rough : ndarray, m
        Combined roughness table (empty: none).
    r_x0, r_dx : float, m
        Its first position and spacing.
    """
    ct, w = model.contact, model.wheel
    if rough.shape[0] == 0:
        return static_approach(ct, w.radius, w.preload)
    xp = np.ascontiguousarray(ct.positions)
    r = np.empty(len(xp))
    sample_roughness(rough, r_x0, r_dx, float(x_start), xp, r)
    kdx = ct.bedding_stiffness * ct.spring_spacing
    return float(approach_for_force(float(w.preload), round_gap(ct, w.radius) - r, kdx))
