"""Every check of a model before heavy work, and the reading of a kernel's status.

Both solvers call :func:`check_model` before they compute anything: the contact window, the
time step, the length of the track model and the memory and time a run needs
(:func:`estimate`, :func:`check_resources`, with the :class:`Limits` of one run).  After a
kernel ran, :func:`raise_for_status` turns its status code into an error that says what went
wrong and what to change.  Values far outside their field's plausibility band (most likely
unit slips) give a warning (:func:`check_plausible`).
"""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass, field

import numpy as np

from ..contact.registry import contact_law
from ..contact.rules import (WINDOW_CLEARANCE, WINDOW_MARGIN, auto_window, hertz_approach, linear_contact_stiffness,
                      suggested_half_window, window_needed)
from ..core.stepping import STATUS_EDGE, STATUS_NO_CONVERGENCE, STATUS_UNSTABLE
from .coverage import warn_irregularities_outside
from ..errors import ImplausibleValueWarning, NumericalInstabilityError, ParameterError
from ..model.flats import FlatKind
from ..track.ends import check_ends, check_reach
from ..model.parameters import Model
from .runplan import RunPlan, plan_run
from ..model.validation import implausible, slip_message

__all__ = ["physical_memory", "check_model", "sized_window", "check_plausible", "plausibility", "ROUGHNESS_BAND", "check_time_step", "check_window", "max_time_step", "Limits", "Estimate", "estimate", "check_resources", "check_track_length", "direct_start_range", "raise_for_status", "roughness_half_window", "STEPS_PER_CONTACT_PERIOD", "END_MARGIN_BAYS"]

#: time steps per period of the contact resonance required by :func:`check_time_step`
STEPS_PER_CONTACT_PERIOD = 4

#: bays of track that must stay between the contact window and either end of the
#: finite-element model in the direct solver
END_MARGIN_BAYS = 5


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


def sized_window(model: Model, depths=()) -> Model:
    """``model`` with a default contact window widened for its deepest new flat
    (:func:`wheelrail.contact.rules.auto_window`, the policy of the command line too), with a
    :class:`~wheelrail.errors.WheelrailWarning` that says so; what the solvers and the
    studies run.

    Parameters
    ----------
    model : Model
    depths : sequence of float, m
        Depths of further new flats (a study's grid).
    """
    import warnings

    from ..errors import WheelrailWarning

    wider, note = auto_window(model, depths)
    if note:
        warnings.warn(f"{note}; Contact.half_window sets it", WheelrailWarning, stacklevel=3)
    return wider


def check_window(model: Model) -> None:
    """Raise ParameterError if a new flat's corners do not fit in the contact window.

    The rule is :func:`wheelrail.contact.rules.window_needed`, for the main flat and the extra
    flats together.

    Parameters
    ----------
    model : Model
    """
    flats = [model.flat] + [ef.flat for ef in model.irregularities.extra_flats]
    required, suggested = window_needed(flats, model.wheel.radius, model.contact)
    a = model.contact.half_window
    if required > a:
        deepest = max(fl.depth for fl in flats if fl.kind is FlatKind.NEW)
        wheel = "reduced wheel" if model.contact.reduced_wheel else "true wheel"
        reason = (f"is too short for a new flat {deepest * 1e3:g} mm deep: its corners lie "
                  f"{(required - WINDOW_CLEARANCE) * 1e3:.1f} mm either side of its centre on "
                  f"the {wheel} (Contact.model = {model.contact.model.value!r})")
        raise ParameterError(
            f"Contact.half_window = {a!r} m {reason}; valid range [{required:.4g}, "
            f"{model.wheel.radius / 2:g}) m; use e.g. Contact.half_window = {suggested:g} m",
            field="Contact.half_window", reason=reason,
            valid=(required, model.wheel.radius / 2, False, True, "m"))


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


def physical_memory() -> float:
    """Physical memory of this machine [bytes] (8 GiB where it cannot be read)."""
    try:
        return float(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):
        return 8.0 * 2 ** 30


@dataclass(frozen=True)
class Limits:
    """How much one run may take; :func:`check_model` refuses a model that needs more.

    Attributes
    ----------
    memory : float, bytes
        Memory of one run's arrays (kernel history and tables, outputs, spring forces, the
        Green's-function integration).  Default 4 GiB, or half of this machine's physical
        memory where that is less.
    seconds : float, s
        Estimated time of one run's time stepping plus its Green's functions on one core.
        Default 120 s (the paper's default case takes 0.04 s plus 3 s for its Green's
        functions).
    study_memory : float, bytes
        Memory of a whole parameter study (:func:`wheelrail.studies.sweep`): its grid and
        results, the Green's-function tables of all its speeds and track variants and its
        local worker processes together.  Default half of this machine's physical memory.
    study_seconds : float, s
        Estimated wall-clock time of a whole parameter study with its workers.  Default 24 h.
    """

    memory: float = field(default_factory=lambda: min(4.0 * 2 ** 30, 0.5 * physical_memory()))
    seconds: float = 120.0
    study_memory: float = field(default_factory=lambda: 0.5 * physical_memory())
    study_seconds: float = 86400.0

    def __post_init__(self):
        import numbers

        for f in self.__dataclass_fields__:
            v = getattr(self, f)
            if (isinstance(v, bool) or not isinstance(v, numbers.Real)
                    or not (math.isfinite(v) and v > 0)):
                raise ParameterError(f"Limits.{f} = {v!r} is outside the valid range (0, inf)",
                                     field=f"Limits.{f}")


@dataclass(frozen=True)
class Estimate:
    """What one run of a model costs, estimated before any work (:func:`estimate`).

    Attributes
    ----------
    n_steps : int
        Time steps of the run.
    n_lags : int
        Samples of each moving Green's function (the convolution length).
    memory : float, bytes
        Largest memory of one stage (Green's functions or time stepping).
    seconds : float, s
        Time of the Green's functions (when not cached) plus the time stepping, on one core.
    greens_memory : float, bytes
        Memory of the Green's-function integration for this speed (0 for the direct solver);
        an integration of several speeds at once takes this much per speed.
    greens_seconds : float, s
        The part of ``seconds`` that the Green's-function integration takes (0 for the direct
        solver); one integration serves every speed of a track.
    """

    n_steps: int
    n_lags: int
    memory: float
    seconds: float
    greens_memory: float = 0.0
    greens_seconds: float = 0.0


#: measured on the development machine (benchmarks/bench_single.py): time per step and
#: convolution lag of the fast kernel [s], per step of the direct kernel and degree of
#: freedom [s], per Green's-function step and excitation position at 70 bays x 8 elements [s]
_SECONDS_PER_STEP_LAG = 2.5e-9
_SECONDS_PER_DIRECT_STEP_DOF = 4e-8
_SECONDS_PER_GREENS_STEP_COLUMN = 5e-5
#: measured likewise (a contact model's own cost: ContactLaw.cost_seconds): the roughness
#: table per point and source [s] with its peak memory per point [bytes] while it is
#: evaluated (a 10 um defect: 310 ns, 33 bytes)
_SECONDS_PER_ROUGHNESS_POINT = 3.5e-7
_BYTES_PER_ROUGHNESS_POINT = 40.0
#: copies of the spring forces a run holds at once (the kernel's output; tests/test_resources.py
#: measures the fast solver's peak within 25 % of this)
_SPRING_COPIES = 1
#: the spring forces' share more that writing the result to NetCDF-4 holds at once (zlib
#: chunks and HDF5 buffers; measured above the run's own peak: 0.10 GiB for 0.56 GiB of
#: spring forces at 42 m)
_NETCDF_SPRING_COPIES = 0.25


def _roughness_cost(model: Model) -> tuple[float, float]:
    """Memory [bytes] and time [s] of the roughness table (and spectrum realisations)."""
    irr = model.irregularities
    if not irr.has_roughness:
        return 0.0, 0.0
    from ..model.irregularities.sources import SpectrumRoughness
    from ..model.irregularities.table import table_spacing

    ct, r = model.contact, model.run
    dx = table_spacing(model)
    span = min(r.run_in + r.run_out + 2 * ct.half_window + 6 * ct.spring_spacing, 1e18)
    n_table = min(span / dx, 1e18) + 1
    n_sources = max(1, len(irr.rail_roughness) + len(irr.wheel_roughness) + len(irr.rail_joints)
                    + len(irr.rail_defects) + (irr.out_of_roundness is not None))
    memory = _BYTES_PER_ROUGHNESS_POINT * n_table
    # a spectrum is realised by one inverse FFT over its period at the table spacing
    periods = [s.length for s in irr.rail_roughness if isinstance(s, SpectrumRoughness)]
    periods += [2 * math.pi * model.wheel.radius for s in irr.wheel_roughness
                if isinstance(s, SpectrumRoughness)]
    for period in periods:
        memory = max(memory, 8.0 * 4 * min(period / dx, 1e18))
    return memory, _SECONDS_PER_ROUGHNESS_POINT * n_table * n_sources


def estimate(model: Model, *, solver: str = "fast", spring_forces: bool = False,
             netcdf: bool = False) -> Estimate:
    """Steps, memory [bytes] and time [s] that one run of ``model`` needs (no heavy work).

    Parameters
    ----------
    model : Model
    solver : str
        ``"fast"`` or ``"direct"``.
    spring_forces : bool
        Whether the force of every spring at every step is stored.
    netcdf : bool
        Whether the result is then written to NetCDF (``wheelrail run --out``), which holds
        buffers of its own while the result is still in memory.
    """
    r, tr = model.run, model.track
    # bounded, so that a speed or time step of 1e-320 gives an estimate, not an OverflowError
    n_steps = int(math.ceil(min((r.run_in + r.run_out) / r.speed / r.time_step, 1e18))) + 1
    n_lags = int(round(min(r.greens_duration / r.time_step, 1e18))) + 1
    n_springs = model.contact.n_springs
    copies = _SPRING_COPIES + (_NETCDF_SPRING_COPIES if netcdf else 0.0)
    outputs = 8.0 * n_steps * (8 + (copies * n_springs if spring_forces else 0))
    n_elements = tr.n_bays * tr.elements_per_bay
    rough_memory, rough_seconds = _roughness_cost(model)
    contact_seconds = contact_law(model.contact).cost_seconds(model.contact, n_steps)
    if solver == "direct":
        n_dof = 3 * n_elements
        memory = outputs + 8.0 * n_steps * 9 + 8.0 * n_dof * 40 + rough_memory
        seconds = _SECONDS_PER_DIRECT_STEP_DOF * n_steps * n_dof + contact_seconds + rough_seconds
        return Estimate(n_steps, 0, memory, seconds)
    kernel = 8.0 * (12 * (n_steps + n_lags) + 2 * (r.n_positions + 1) * n_lags)
    # the integration reads out every position at every lag: element DOFs, shape values
    greens = 8.0 * 11 * r.n_positions * n_lags
    scale = n_elements / (70 * 8)
    greens_seconds = _SECONDS_PER_GREENS_STEP_COLUMN * scale * n_lags * r.n_positions
    seconds = (_SECONDS_PER_STEP_LAG * n_steps * n_lags + greens_seconds + contact_seconds
               + rough_seconds)
    return Estimate(n_steps, n_lags, max(outputs + kernel + rough_memory, greens), seconds,
                    greens_memory=greens, greens_seconds=greens_seconds)


def _gb(x: float) -> str:
    return f"{x / 2 ** 30:.3g} GiB"


def check_resources(model: Model, limits: Limits | None = None, *, solver: str = "fast",
                    spring_forces: bool = False, netcdf: bool = False) -> Estimate:
    """Raise ParameterError if one run of ``model`` needs more than ``limits`` allow.

    The message gives the estimate, the limit and what to change.

    Parameters
    ----------
    model : Model
    limits : Limits, optional
        Default :class:`Limits`.
    solver : str
        ``"fast"`` or ``"direct"``.
    spring_forces : bool
        Whether the spring forces are stored.
    netcdf : bool
        Whether the result is then written to NetCDF (see :func:`estimate`).

    Returns
    -------
    Estimate
    """
    limits = Limits() if limits is None else limits
    est = estimate(model, solver=solver, spring_forces=spring_forces, netcdf=netcdf)
    r = model.run
    what = (f"{est.n_steps} time steps (run_in + run_out = {r.run_in + r.run_out:g} m at "
            f"{r.speed:g} m/s with dt = {r.time_step:g} s)")
    if est.n_lags:
        what += f" and Green's functions of {est.n_lags} samples (greens_duration / dt)"
    fixes = ("shorten the run (Run.run_in, Run.run_out), raise the speed or the time step "
             "(Run.time_step, --dt), shorten the Green's functions (Run.greens_duration)")
    if spring_forces:
        what += (f", the force of each of {model.contact.n_springs} contact springs at every "
                 f"step" + (" and its NetCDF write" if netcdf else ""))
        fixes += " or do not store the spring forces (--springs)"
    hint = contact_law(model.contact).resource_hint(model.contact)
    if hint is not None:
        what += f", {hint[0]}"
        fixes += f", {hint[1]}"
    if model.irregularities.has_roughness:
        from ..model.irregularities.table import table_spacing

        what += (f", a roughness table at {table_spacing(model):.3g} m spacing (32 points per "
                 f"shortest wavelength or defect length)")
        fixes += (", use longer roughness wavelengths or defects, or a shorter spectrum "
                  "realisation (length)")
    if est.memory > limits.memory:
        raise ParameterError(
            f"the run needs about {_gb(est.memory)} of memory, more than the limit of "
            f"{_gb(limits.memory)}: {what}; {fixes}, or raise the limit "
            f"(Limits(memory=...), --max-memory)")
    if est.seconds > limits.seconds:
        raise ParameterError(
            f"the run would take about {est.seconds:.3g} s on one core, more than the limit of "
            f"{limits.seconds:g} s: {what}; {fixes}, or raise the limit "
            f"(Limits(seconds=...), --max-time)")
    return est


def check_track_length(model: Model, solver: str = "fast", plan: RunPlan | None = None) -> None:
    """Raise ParameterError if the finite-element track is too short for the run.

    Fast solver: the moving load of the Green's functions must stay in the model
    (:func:`wheelrail.track.ends.check_reach`), and the waves reflected at the rail ends must
    have decayed (:func:`wheelrail.track.ends.check_ends`).  Direct solver: the whole run, with the contact
    window, must stay END_MARGIN_BAYS bays from either end of the model.

    Parameters
    ----------
    model : Model
    solver : str
        ``"fast"`` or ``"direct"``.
    plan : RunPlan, optional
        The run's plan (default :func:`wheelrail.plan.runplan.plan_run` of ``model``).
    """
    tr = model.track
    if solver != "direct":
        check_reach(tr, model.run.speed, model.run.greens_duration)
        check_ends(tr, model.run.speed, model.run.greens_duration)
        return
    plan = plan_run(model) if plan is None else plan
    x0, x1 = plan.x_start, plan.x_end
    L = tr.sleeper_spacing
    origin, length = (tr.n_bays // 2) * L, tr.n_bays * L      # as TrackModel lays them out
    margin = END_MARGIN_BAYS * L + model.contact.half_window
    if origin + x0 < margin or origin + x1 > length - margin:
        raise ParameterError(
            f"the run from x = {x0:.4g} m to {x1:.4g} m leaves the track model (origin "
            f"{origin:g} m, length {length:g} m, {END_MARGIN_BAYS} bays kept free at "
            f"either end); shorten Run.run_in / Run.run_out or use more bays (Track.n_bays = "
            f"{tr.n_bays})")


def direct_start_range(model: Model, x_first: float, want: float) -> float:
    """Where the direct solver's steady start begins: above a sleeper, at most ``want``
    [m] before ``x_first`` [m] and far enough from the model's end (END_MARGIN_BAYS bays and
    the contact window), in whole bays.

    Parameters
    ----------
    model : Model
    x_first : float, m
        Wheel-centre position at which the model's own wheel takes over.
    want : float, m
        Distance of round-wheel rolling wanted before it.

    Returns
    -------
    float, m
        The start position (x_first minus a whole number of bays, at least one).
    """
    tr = model.track
    L = tr.sleeper_spacing
    origin = (tr.n_bays // 2) * L
    x_min = -origin + END_MARGIN_BAYS * L + model.contact.half_window
    bay = math.floor(x_first / L + 1e-9)
    first_bay = max(bay - math.ceil(want / L), math.ceil(x_min / L - 1e-9))
    return float(min(first_bay, bay - 1) * L)


def check_model(model: Model, limits: Limits | None = None, *, solver: str = "fast",
                spring_forces: bool = False, plan: RunPlan | None = None,
                roughness=None) -> RunPlan:
    """All checks that must pass before any heavy work: time step, contact window, track
    length, size.

    Discrete irregularities that the run misses give a warning
    (:func:`warn_irregularities_outside`), not an error, and so do values far outside their
    fields' plausibility bands (:func:`check_plausible`).

    Parameters
    ----------
    model : Model
    limits : Limits, optional
        How much one run may take (:func:`check_resources`); default :class:`Limits`.
    solver : str
        ``"fast"`` or ``"direct"``.
    spring_forces : bool
        Whether the spring forces are stored.
    plan : RunPlan, optional
        The run's plan (:func:`wheelrail.plan.runplan.plan_run`; default: planned here,
        once the time step, the window and the size have passed).
    roughness : tuple (x0, dx, values), optional
        The run's explicit roughness table (for the plan's start).

    Returns
    -------
    RunPlan
        The checked run's plan.
    """
    if limits is not None and not isinstance(limits, Limits):
        raise ParameterError(f"limits = {limits!r} must be a wheelrail.plan.checks.Limits, e.g. "
                             f"Limits(memory=4 * 2**30, seconds=120), got "
                             f"{type(limits).__name__}", field="limits")
    if spring_forces and not contact_law(model.contact).has_springs:
        raise ParameterError(
            f"spring forces (spring_forces=True, --springs) are the forces of the Winkler "
            f"bedding's springs; Contact.model = {model.contact.model.value!r} has none (the "
            f"half-space's result holds its contact area and peak pressure)")
    check_time_step(model)
    check_window(model)
    if solver == "direct" and plan is None:
        plan = plan_run(model, roughness)
    check_track_length(model, solver, plan)
    check_resources(model, limits, solver=solver, spring_forces=spring_forces)
    if plan is None:
        plan = plan_run(model, roughness)
    warn_irregularities_outside(model, plan)   # discrete irregularities the run misses: a warning
    check_plausible(model)               # values far outside the usual (unit slips): warnings
    return plan


#: the plausibility band of a roughness amplitude (as the field metadata's ``band``): rail and
#: wheel roughness of a few um up to the 0.1 mm of corrugation; a measured file with more
#: than 0.5 mm is most likely in mm or um, not m
ROUGHNESS_BAND = dict(band=(0.0, 0.5e-3, "mm"), unit="m", doc="roughness amplitude",
                      slips=("m", "mm", "um"))


def plausibility(model: Model) -> list:
    """The values of ``model`` outside their fields' plausibility bands (most likely unit
    slips), as warnings ready to be issued.

    The fields of the five sections that the model uses (not the length of a new flat, nor
    the half-space's grid under the Winkler bedding), the irregularities' items, and the
    largest amplitude of each measured roughness file (:data:`ROUGHNESS_BAND`).

    Parameters
    ----------
    model : Model

    Returns
    -------
    list of ImplausibleValueWarning
        Each names the field, the value, the usual band and the likely slip
        (:func:`wheelrail.model.validation.slip_message`).
    """
    found = []
    for name in ("wheel", "track", "contact", "flat", "run"):
        found += implausible(getattr(model, name))
    used = contact_law(model.contact).fields      # the others have no effect, not checked
    kind = model.flat.kind
    found = [f for f in found if not (
        (f[0].startswith("Contact.") and f[0].split(".")[1] not in used)
        or (f[0] == "Flat.length" and kind is not FlatKind.ROUNDED)
        or (f[0] == "Flat.depth" and kind is FlatKind.NONE))]
    irr = model.irregularities
    for name in ("rail_roughness", "wheel_roughness", "rail_joints", "rail_defects",
                 "extra_flats"):
        for i, item in enumerate(getattr(irr, name)):
            where = f"Irregularities.{name}[{i}]"
            if hasattr(item, "__dataclass_fields__"):
                found += implausible(item, where)
            values = getattr(item, "values", None)
            if values is not None and len(values):
                peak = float(np.max(np.abs(values)))
                if peak > ROUGHNESS_BAND["band"][1]:
                    found.append((f"{where} (file {item.path!r}, largest |value|)", peak,
                                  dict(ROUGHNESS_BAND, doc=f"roughness file in "
                                                           f"{getattr(item, 'units', 'm')}")))
    out = []
    for where, value, md in found:
        text, _ = slip_message(where, value, md)
        if where.endswith("largest |value|)"):
            text += (" (a measured file in mm or um: give its unit, units = \"mm\" in its "
                     "[irregularities] table or --roughness-units mm)")
        out.append(ImplausibleValueWarning(text, field=where, value=value, metadata=md))
    return out


def check_plausible(model: Model) -> None:
    """Warn (:class:`~wheelrail.errors.ImplausibleValueWarning`) of every value of ``model``
    outside its field's plausibility band (:func:`plausibility`): a valid value, but most
    likely a unit slip.

    Parameters
    ----------
    model : Model
    """
    for w in plausibility(model):
        warnings.warn(w, stacklevel=3)


def roughness_half_window(values, dx: float, reduced_radius: float, approach: float,
                          start: float = 0.0):
    """Shortest half-window [m] whose edges the round reduced wheel clears over a roughness.

    The springs at the window's edges x' = +-a' stay out of contact when the wheel's rise
    there, a'^2 / (2 R*), exceeds the largest rise of the combined roughness within any
    stretch 2 a' long plus the approach: a'^2 / (2 R*) > max over x of (max - min of r over
    [x - a', x + a']) + approach.  Searched in whole mm from ``start``; WINDOW_CLEARANCE is
    added.

    Parameters
    ----------
    values : ndarray, m
        Combined roughness sampled every ``dx``.
    dx : float, m
    reduced_radius : float, m
        R* = R/2.
    approach : float, m
        Approach of the wheel onto the rail to allow for (e.g. at the force limit).
    start : float, m
        Shortest half-window to try.

    Returns
    -------
    float or None
        The half-window [m], None if none shorter than R* clears the roughness.
    """
    from scipy.ndimage import maximum_filter1d, minimum_filter1d

    r = np.asarray(values, dtype=float)
    if r.size < 2 or not np.isfinite(r).all():
        return None
    for mm in range(max(1, int(math.ceil(start * 1e3))), int(reduced_radius * 1e3)):
        a = mm * 1e-3
        n = 2 * int(math.ceil(a / dx)) + 1
        rise = float((maximum_filter1d(r, n, mode="nearest")
                      - minimum_filter1d(r, n, mode="nearest")).max())
        if a * a / (2 * reduced_radius) > rise + approach:
            need = a + WINDOW_CLEARANCE
            return need if need < reduced_radius else None
    return None


def _load_spread(contact, reduced_radius: float, force_limit: float, preload) -> str:
    """Why a round wheel without roughness reached the window's edge, and the fix: its
    patch on the bedding is 2 sqrt(2 R* delta) long under the approach delta of the load."""
    if preload is not None:
        a_p = math.sqrt(2 * reduced_radius * hertz_approach(contact, 2 * reduced_radius, preload))
        if a_p + WINDOW_CLEARANCE > contact.half_window:
            need = math.ceil((a_p + WINDOW_CLEARANCE) * 1e3) / 1e3
            fix = (f"use half_window = {need:g} m (--half-window {need * 1e3:g})"
                   if need < reduced_radius else "no window shorter than R* holds it")
            return (f"the round wheel meets no roughness here, and under the preload alone, "
                    f"Wheel.preload = {preload:g} N ({preload / 1e3:g} kN), its contact patch "
                    f"is {2 * a_p * 1e3:.3g} mm long, longer than the window "
                    f"({2 * contact.half_window * 1e3:g} mm); check the preload (a wheel's "
                    f"static load is typically 50 to 150 kN; --preload is in kN) or {fix}")
    return (f"the round wheel meets no roughness here, so its load alone spread the contact "
            f"patch (a dynamic force up to the limit {force_limit:.3g} N); check the preload "
            f"and the track's stiffness, or use a larger half_window")


def raise_for_status(status, step, x, dt, force_limit, contact, geom, what,
                     roughness=None, preload=None) -> None:
    """Turn a kernel's status code into the error that tells the user what to change.

    Parameters
    ----------
    status : int
        Kernel status (:mod:`wheelrail.core.stepping`: 0 ok, 1 unstable, 2 window edge,
        3 no convergence of the contact equation).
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
    roughness : RoughnessRecord, optional
        The run's combined roughness table; with it, a window that reaches the edge gets a
        suggestion that the wheel clears over the roughness (:func:`roughness_half_window`).
    preload : float, N, optional
        The wheel's static load; with it, a round wheel without roughness whose patch
        reaches the window's edge is told whether the preload alone does it.
    """
    if status == STATUS_UNSTABLE:
        raise NumericalInstabilityError(
            f"the {what} went numerically unstable at t = {step * dt:.4g} s "
            f"(x = {x[step]:.4g} m): the contact force left the range [0, {force_limit:.3g}] N. "
            f"Reduce the time step (Run.time_step = {dt:g} s, --dt), e.g. to {dt / 2:.2g} s; "
            f"if a shorter step fails alike, check the model's masses and stiffnesses (a very "
            f"light or soft wheel or track) and the length of the Green's functions "
            f"(Run.greens_duration)")
    if status == STATUS_NO_CONVERGENCE:
        raise NumericalInstabilityError(
            f"the contact equation of the {what} did not converge at t = {step * dt:.4g} s "
            f"(x = {x[step]:.4g} m): the gap function holds non-finite or absurd values; "
            f"check the roughness and irregularities of the model")
    if status == STATUS_EDGE and not contact.reduced_wheel:
        raise ParameterError(
            f"the contact patch of the half-space spread to the edge of its potential contact "
            f"area at x = {x[step]:.4g} m: Contact.half_window = {contact.half_window!r} m "
            f"(along the rail, it must hold the flat's contact) or Contact.half_width = "
            f"{contact.half_width!r} m (across) is too short; enlarge the one the patch "
            f"reached, e.g. by 10 mm", field="Contact.half_window")
    if status == STATUS_EDGE:
        a, R_red = contact.half_window, geom.radius
        rough = None
        if roughness is not None and len(roughness.values) >= 2:
            approach = hertz_approach(contact, 2 * R_red, force_limit)
            rough = roughness_half_window(roughness.values, roughness.dx, R_red, approach,
                                          start=a + 1e-3)
        where = (f"Contact.half_window = {a!r} m is too short: the contact patch spread to the "
                 f"edge of the contact window at x = {x[step]:.4g} m")
        smooth = roughness is None or not np.any(np.asarray(roughness.values))
        if geom.kind is FlatKind.NONE and smooth:
            raise ParameterError(f"{where}: {_load_spread(contact, R_red, force_limit, preload)}",
                                 field="Contact.half_window")
        if geom.kind is FlatKind.NONE:
            why = ("the roughness or irregularities rise more steeply or deeply within the "
                   "window than the round wheel clears at its edges (or the window is too "
                   "short)")
            if rough is not None:
                fix = (f"use a window the wheel clears over this roughness, half_window = "
                       f"{rough:g} m (--half-window {rough * 1e3:g}), or a smoother or shallower "
                       f"roughness")
            elif roughness is not None and len(roughness.values) >= 2:
                fix = (f"no window shorter than R* = R/2 = {R_red:g} m clears this roughness: "
                       f"make it smoother or shallower")
            else:
                fix = (f"use a window whose edges the reduced wheel (R* = {R_red:g} m) clears "
                       f"over the roughness, a'^2 / (2 R*) above the roughness' largest rise "
                       f"within 2 a' plus the approach, or a smoother or shallower roughness")
            raise ParameterError(f"{where}: {why}; {fix}", field="Contact.half_window")
        need = max(a + WINDOW_MARGIN, suggested_half_window(geom.length / 2), rough or 0.0)
        load = ""
        if preload is not None and smooth:
            a_p = math.sqrt(2 * R_red * hertz_approach(contact, 2 * R_red, preload))
            if a_p + WINDOW_CLEARANCE > a:
                load = (f"; under the preload alone, Wheel.preload = {preload:g} N "
                        f"({preload / 1e3:g} kN), the round wheel's patch is "
                        f"{2 * a_p * 1e3:.3g} mm long: check the preload (a wheel's static "
                        f"load is typically 50 to 150 kN; --preload is in kN)")
        raise ParameterError(
            f"{where}; the window must hold the whole flat (reduced length "
            f"{geom.length * 1e3:.3g} mm), the contact patch and the roughness under it; use a "
            f"larger half_window, e.g. {need:g} m (--half-window {need * 1e3:g}){load}",
            field="Contact.half_window")
