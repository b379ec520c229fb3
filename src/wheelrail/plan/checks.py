"""Every check of a model before heavy work, and the reading of a kernel's status.

Both solvers call :func:`check_model` before they compute anything: the contact window, the
time step, the length of the track model and the memory and time a run needs
(:func:`wheelrail.plan.resources.check_resources`, with the
:class:`~wheelrail.plan.resources.Limits` of one run).  After a
kernel ran, :func:`raise_for_status` turns its status code into an error that says what went
wrong and what to change.  Values far outside their field's plausibility band (most likely
unit slips) give a warning (:func:`check_plausible`).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from ..contact.registry import contact_law
from ..contact.rules import (WINDOW_CLEARANCE, WINDOW_MARGIN, auto_window, hertz_approach, linear_contact_stiffness,
                      suggested_half_window, window_needed)
from ..core.stepping import STATUS_EDGE, STATUS_NO_CONVERGENCE, STATUS_UNSTABLE
from .coverage import warn_irregularities_outside
from ..errors import ImplausibleValueWarning, NumericalInstabilityError, ParameterError, user_stacklevel
from ..model.flats import FlatKind
from ..track.ends import END_MARGIN_BAYS, check_ends, check_reach
from ..model.parameters import Model
from .resources import Limits, check_resources
from .runplan import RunPlan, plan_run
from ..model.validation import implausible, slip_message

__all__ = ["check_model", "sized_window", "check_plausible", "plausibility", "ROUGHNESS_BAND", "check_time_step", "check_window", "max_time_step", "check_track_length", "direct_start_range", "raise_for_status", "roughness_half_window", "STEPS_PER_CONTACT_PERIOD"]

#: time steps per period of the contact resonance required by :func:`check_time_step`
STEPS_PER_CONTACT_PERIOD = 4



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
        warnings.warn(f"{note}; Contact.half_window sets it", WheelrailWarning, stacklevel=user_stacklevel())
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


def check_track_length(model: Model, solver: str = "fast", plan: RunPlan | None = None) -> None:
    """Raise ParameterError if the finite-element track is too short for the run.

    Fast solver: the moving load of the Green's functions must stay in the model
    (:func:`wheelrail.track.ends.check_reach`), and the waves reflected at the rail ends must
    have decayed (:func:`wheelrail.track.ends.check_ends`).  Direct solver: the whole run, with the contact
    window, must stay END_MARGIN_BAYS bays from either end of the model.  With several
    wheels the Green's functions must reach across the whole group, and the direct run
    covers every wheel's path.

    Parameters
    ----------
    model : Model
    solver : str
        ``"fast"`` or ``"direct"``.
    plan : RunPlan, optional
        The run's plan (default :func:`wheelrail.plan.runplan.plan_run` of ``model``).
    """
    tr, rel = model.track, model.vehicle.relative_offsets
    if solver != "direct":
        # the rail at each wheel under every other wheel's load: the group's length
        check_reach(tr, model.run.speed, model.run.greens_duration, max(rel) - min(rel))
        check_ends(tr, model.run.speed, model.run.greens_duration)
        return
    plan = plan_run(model) if plan is None else plan
    x0, x1 = plan.x_start + min(rel), plan.x_end + max(rel)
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
        raise ParameterError(f"limits = {limits!r} must be a wheelrail.plan.resources.Limits, e.g. "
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
        warnings.warn(w, stacklevel=user_stacklevel())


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
