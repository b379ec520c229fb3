"""Assembly: the one place where a Model becomes the kernels' inputs.

Data flow: parameters (:class:`~wheelrail.parameters.Model`) -> assembly (this module) ->
kernel (:mod:`wheelrail.core`) -> results (:mod:`wheelrail.results`).  Both solvers call
:func:`check_model` before any heavy work, then :func:`assemble_fast` or
:func:`assemble_direct`, which build the kernel records (the namedtuples of
:mod:`wheelrail.core.records`: plain floats and arrays in SI units).  What the two solvers
share (the run, the contact, the wheel profile, the roughness, the outputs) is built by the
same code; only the track and the wheel differ: tabulated moving Green's functions and the
wheel's exact discretisation for the fast kernel, finite-element matrices along the contact
path and the wheel's Newmark matrices for the direct one.

Where a run starts is decided here too (:func:`uses_steady_start`, :func:`run_time_step`,
:func:`run_positions`): from static equilibrium ``run_in`` before the impact, or from the
periodic steady state of the round wheel (:mod:`wheelrail.steady`) on a time grid that makes
a sleeper bay a whole number of steps.
"""

from __future__ import annotations

import math
import os
import warnings
import weakref
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from . import wheel as wheel_mod
from .contact import (WINDOW_CLEARANCE, WINDOW_MARGIN, hertz_approach, linear_contact_stiffness,
                      round_gap, static_approach, suggested_half_window, window_needed)
from .core.contact import approach_for_force
from .core.profile import KIND_ROUNDED, rounded_flat_contour
from .core.records import (ContactRecord, DirectState, FETrack, GreensTrack, HistoryRecord,
                           NewmarkWheel, OutputRecord, ProfileRecord, RoughnessRecord, RunRecord,
                           StateSpaceWheel)
from .core.roughness import sample_roughness
from .core.stepping import STATUS_EDGE, STATUS_NO_CONVERGENCE, STATUS_UNSTABLE
from .errors import NumericalInstabilityError, ParameterError, WheelrailWarning
from .flats import FlatGeometry, FlatKind, flat_geometry
from .greens import MovingGreens, check_reach
from .track import TrackModel
from .irregularities import roughness_table
from .irregularities.profile_files import MAX_PROFILE_VALUE
from .parameters import Model, Start

__all__ = ["Assembly", "assemble_fast", "assemble_direct", "check_model", "check_time_step",
           "Limits", "Estimate", "estimate", "check_resources", "check_track_length",
           "check_window", "max_time_step", "run_positions", "raise_for_status",
           "roughness_half_window",
           "convolution_weights", "excitation_arrays", "extra_flat_arrays", "start_approach",
           "FORCE_LIMIT_FACTOR", "STEPS_PER_CONTACT_PERIOD", "END_MARGIN_BAYS",
           "MAX_EXTENDED_RUN_OUT", "TrackIrregularity", "discrete_irregularities", "run_stretch",
           "irregularities_outside", "cover_irregularities", "warn_irregularities_outside",
           "uses_steady_start", "steps_per_bay", "run_time_step", "static_history",
           "CONTOUR_INTERVALS", "fast_track_wheel", "check_greens", "continue_direct",
           "direct_start_range"]

#: a contact force above this many times the preload is taken as numerical divergence: no
#: wheel/rail impact comes near it (the paper's largest is 2.7 P), and a run-away must be
#: caught before its contact zone spreads to the edge of the window
FORCE_LIMIT_FACTOR = 20.0

#: time steps per period of the contact resonance required by :func:`check_time_step`
STEPS_PER_CONTACT_PERIOD = 4

#: bays of track that must stay between the contact window and either end of the
#: finite-element model in the direct solver
END_MARGIN_BAYS = 5

#: intervals of the contour table of a rounded flat (:func:`wheelrail.core.profile.
#: rounded_profile_table`) for the steady start; interpolation error below 4e-13 m at 0.9 mm
CONTOUR_INTERVALS = 256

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


def static_history(n_pre: int, preload: float) -> HistoryRecord:
    """The fast kernel's history of the static start: n_pre steps of the force P [N].

    Parameters
    ----------
    n_pre : int
        Steps of prehistory (the length of the Green's functions).
    preload : float, N
    """
    z1 = np.zeros(1)
    return HistoryRecord(pre_force=np.full(int(n_pre), float(preload)), wheel_state=np.zeros(4),
                         wheel_input=0.0, ref_force=z1, ref_input=z1, ref_rail=z1,
                         ref_wheel=z1, phase0=0, xi_wheel0=math.nan, settle_force=-1.0,
                         settle_disp=-1.0, settle_steps=0, settle_after=0)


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
        deepest = max(fl.depth for fl in flats if fl.kind is FlatKind.NEW)
        raise ParameterError(
            f"Contact.half_window = {a!r} m is too short for a new flat {deepest * 1e3:g} mm "
            f"deep: its corners lie {(required - WINDOW_CLEARANCE) * 1e3:.1f} mm either side of its centre "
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


def _physical_memory() -> float:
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

    memory: float = field(default_factory=lambda: min(4.0 * 2 ** 30, 0.5 * _physical_memory()))
    seconds: float = 120.0
    study_memory: float = field(default_factory=lambda: 0.5 * _physical_memory())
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


def estimate(model: Model, *, solver: str = "fast", spring_forces: bool = False) -> Estimate:
    """Steps, memory [bytes] and time [s] that one run of ``model`` needs (no heavy work).

    Parameters
    ----------
    model : Model
    solver : str
        ``"fast"`` or ``"direct"``.
    spring_forces : bool
        Whether the force of every spring at every step is stored.
    """
    r, tr = model.run, model.track
    # bounded, so that a speed or time step of 1e-320 gives an estimate, not an OverflowError
    n_steps = int(math.ceil(min((r.run_in + r.run_out) / r.speed / r.time_step, 1e18))) + 1
    n_lags = int(round(min(r.greens_duration / r.time_step, 1e18))) + 1
    n_springs = model.contact.n_springs
    outputs = 8.0 * n_steps * (8 + (n_springs if spring_forces else 0))
    n_elements = tr.n_bays * tr.elements_per_bay
    if solver == "direct":
        n_dof = 3 * n_elements
        memory = outputs + 8.0 * n_steps * 9 + 8.0 * n_dof * 40
        seconds = _SECONDS_PER_DIRECT_STEP_DOF * n_steps * n_dof
        return Estimate(n_steps, 0, memory, seconds)
    kernel = 8.0 * (12 * (n_steps + n_lags) + 2 * (r.n_positions + 1) * n_lags)
    # the integration reads out every position at every lag: element DOFs, shape values
    greens = 8.0 * 11 * r.n_positions * n_lags
    scale = n_elements / (70 * 8)
    greens_seconds = _SECONDS_PER_GREENS_STEP_COLUMN * scale * n_lags * r.n_positions
    seconds = _SECONDS_PER_STEP_LAG * n_steps * n_lags + greens_seconds
    return Estimate(n_steps, n_lags, max(outputs + kernel, greens), seconds,
                    greens_memory=greens, greens_seconds=greens_seconds)


def _gb(x: float) -> str:
    return f"{x / 2 ** 30:.3g} GiB"


def check_resources(model: Model, limits: Limits | None = None, *, solver: str = "fast",
                    spring_forces: bool = False) -> Estimate:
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

    Returns
    -------
    Estimate
    """
    limits = Limits() if limits is None else limits
    est = estimate(model, solver=solver, spring_forces=spring_forces)
    r = model.run
    what = (f"{est.n_steps} time steps (run_in + run_out = {r.run_in + r.run_out:g} m at "
            f"{r.speed:g} m/s with dt = {r.time_step:g} s)")
    if est.n_lags:
        what += f" and Green's functions of {est.n_lags} samples (greens_duration / dt)"
    fixes = ("shorten the run (Run.run_in, Run.run_out), raise the speed or the time step "
             "(Run.time_step, --dt), shorten the Green's functions (Run.greens_duration)")
    if spring_forces:
        fixes += " or do not store the spring forces (--springs)"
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


def check_track_length(model: Model, solver: str = "fast") -> None:
    """Raise ParameterError if the finite-element track is too short for the run.

    Fast solver: the moving load of the Green's functions must stay in the model
    (:func:`wheelrail.greens.check_reach`).  Direct solver: the whole run, with the contact
    window, must stay END_MARGIN_BAYS bays from either end of the model.

    Parameters
    ----------
    model : Model
    solver : str
        ``"fast"`` or ``"direct"``.
    """
    tr = model.track
    if solver != "direct":
        check_reach(tr, model.run.speed, model.run.greens_duration)
        return
    _, x = run_positions(model)
    L = tr.sleeper_spacing
    origin, length = (tr.n_bays // 2) * L, tr.n_bays * L      # as TrackModel lays them out
    margin = END_MARGIN_BAYS * L + model.contact.half_window
    if origin + x[0] < margin or origin + x[-1] > length - margin:
        raise ParameterError(
            f"the run from x = {x[0]:.4g} m to {x[-1]:.4g} m leaves the track model (origin "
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
                spring_forces: bool = False) -> None:
    """All checks that must pass before any heavy work: time step, contact window, track
    length, size.

    Discrete irregularities that the run misses give a warning
    (:func:`warn_irregularities_outside`), not an error.

    Parameters
    ----------
    model : Model
    limits : Limits, optional
        How much one run may take (:func:`check_resources`); default :class:`Limits`.
    solver : str
        ``"fast"`` or ``"direct"``.
    spring_forces : bool
        Whether the spring forces are stored.
    """
    check_time_step(model)
    check_window(model)
    check_track_length(model, solver)
    check_resources(model, limits, solver=solver, spring_forces=spring_forces)
    warn_irregularities_outside(model)   # discrete irregularities the run misses: a warning


# ----------------------------------------------------------------------------- irregularities
#: the longest run-out [m] that :func:`cover_irregularities` extends a run to: far enough for
#: a joint or a second flat a few metres on, short enough that a mistyped position (500 m
#: for 5.00 m) is an error instead of a run a hundred times longer than asked for
MAX_EXTENDED_RUN_OUT = 20.0


@dataclass(frozen=True)
class TrackIrregularity:
    """Where the wheel meets a discrete irregularity on the track.

    Attributes
    ----------
    name : str
        What it is, for messages ("rail joint #1", "the impact of extra flat #1 ...").
    start, end : float, m
        Track positions X of its ends (equal for the impact of a flat).
    """

    name: str
    start: float
    end: float

    def where(self) -> str:
        """Its position as text, e.g. ``x = 4.75 .. 5.25 m``."""
        if self.start == self.end:
            return f"x = {self.start:.4g} m"
        return f"x = {self.start:.4g} .. {self.end:.4g} m"


def discrete_irregularities(model: Model) -> list[TrackIrregularity]:
    """The rail joints, rail defects and the impacts of the extra flats of ``model``.

    A joint or defect spans ``position -+ length / 2``.  An extra flat at the angle theta
    (wrapped to [0, 2 pi)) first hits after x_impact at x_impact + R theta (the run-in,
    before x_impact, is free of impacts by :func:`wheelrail.parameters.run_in_limit`).
    Roughness (which covers the whole run) and out-of-roundness (periodic) are not discrete.

    Parameters
    ----------
    model : Model
    """
    irr = model.irregularities
    out = []
    for i, j in enumerate(irr.rail_joints):
        out.append(TrackIrregularity(f"rail joint #{i + 1}", j.position - j.length / 2,
                                     j.position + j.length / 2))
    for i, d in enumerate(irr.rail_defects):
        out.append(TrackIrregularity(f"rail defect #{i + 1}", d.position - d.length / 2,
                                     d.position + d.length / 2))
    x_impact = model.run.impact_position * model.track.sleeper_spacing
    for i, ef in enumerate(irr.extra_flats):
        x = x_impact + model.wheel.radius * ef.wrapped_angle
        out.append(TrackIrregularity(
            f"the impact of extra flat #{i + 1} (angle {ef.angle:.4g} rad)", x, x))
    return out


def run_stretch(model: Model) -> tuple[float, float]:
    """First and last wheel-centre position [m] of the run (:func:`run_positions`).

    Parameters
    ----------
    model : Model
    """
    _, x = run_positions(model)
    return float(x[0]), float(x[-1])


def irregularities_outside(model: Model):
    """The discrete irregularities (:func:`discrete_irregularities`) that the run misses.

    One lies *before* the run when it ends before the run starts, *after* it when it ends
    after the run's last position (the run does not pass all of it).

    Parameters
    ----------
    model : Model

    Returns
    -------
    before, after : list of TrackIrregularity
    """
    items = discrete_irregularities(model)
    if not items:
        return [], []
    x0, x1 = run_stretch(model)
    return [it for it in items if it.end < x0], [it for it in items if it.end > x1]


def _stretch_text(model: Model) -> str:
    x0, x1 = run_stretch(model)
    r = model.run
    return (f"the run goes over x = {x0:.4g} .. {x1:.4g} m (run_in = {r.run_in:g} m before and "
            f"run_out = {r.run_out:g} m after x_impact = "
            f"{r.impact_position * model.track.sleeper_spacing:.4g} m)")


def cover_irregularities(model: Model, *, extend: bool = True,
                         limit: float = MAX_EXTENDED_RUN_OUT) -> Model:
    """``model`` with its run long enough for every discrete irregularity, or an error.

    What the command line does with a model it built from what the user typed (the
    solvers only warn, :func:`warn_irregularities_outside`).  An irregularity after the
    run's end is covered by raising ``run_out`` to reach its far end plus the run-out the
    model has (as the run goes on ``run_out`` after the main impact), up to ``limit``.  One
    before the run's start is an error: the start is where the run begins from static
    equilibrium, and with flats the run-in is bounded
    (:func:`wheelrail.parameters.run_in_limit`), so moving it is the user's choice
    (``run_in``).

    Parameters
    ----------
    model : Model
    extend : bool
        False: raise for an irregularity after the end too (the user chose the run-out).
    limit : float, m
        Longest run-out the run is extended to.

    Raises
    ------
    ParameterError
        An irregularity lies before the run, or after it and cannot be covered; the message
        names it, its position and the run's stretch.
    """
    before, after = irregularities_outside(model)
    if before:
        it = before[0]
        raise ParameterError(
            f"{it.name} ({it.where()}) lies before the run's start, so it would be ignored: "
            f"{_stretch_text(model)}; lengthen the run-in (Run.run_in, --run-in) or move it")
    if not after:
        return model
    x_impact = model.run.impact_position * model.track.sleeper_spacing
    far = max(after, key=lambda it: it.end)
    need = far.end - x_impact + model.run.run_out
    if not extend:
        raise ParameterError(
            f"{far.name} ({far.where()}) lies after the run's end, so it would be ignored: "
            f"{_stretch_text(model)}; lengthen the run to Run.run_out >= {need:.4g} m "
            f"(--distance {model.run.run_in + need:.4g}) or move it")
    if need > limit:
        raise ParameterError(
            f"{far.name} ({far.where()}) lies after the run's end: {_stretch_text(model)}; "
            f"covering it takes a run-out of {need:.4g} m, more than the {limit:g} m a run is "
            f"extended to automatically; give the run's length (Run.run_out, --distance) or "
            f"move it")
    return model.replace(run_out=need)


def warn_irregularities_outside(model: Model) -> None:
    """Warn (:class:`~wheelrail.errors.WheelrailWarning`) about discrete irregularities that
    the run misses, so that they are not ignored silently.

    The solvers run the model they are given: an irregularity outside the run has no effect
    on the result, which can be intended (a study over impact positions with a joint that
    some runs do not reach), so the library warns instead of raising; the command line,
    which builds the model from what the user typed, covers them or raises
    (:func:`cover_irregularities`).

    Parameters
    ----------
    model : Model
    """
    before, after = irregularities_outside(model)
    if before or after:
        parts = ([f"{it.name} ({it.where()}) lies before the run's start" for it in before]
                 + [f"{it.name} ({it.where()}) lies after the run's end" for it in after])
        warnings.warn(f"{'; '.join(parts)}: {_stretch_text(model)}, so "
                      f"{'they have' if len(parts) > 1 else 'it has'} no effect on the result",
                      WheelrailWarning, stacklevel=4)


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


def raise_for_status(status, step, x, dt, force_limit, contact, geom, what,
                     roughness=None) -> None:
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
    if status == STATUS_EDGE:
        a, R_red = contact.half_window, geom.radius
        rough = None
        if roughness is not None and len(roughness.values) >= 2:
            approach = hertz_approach(contact, 2 * R_red, force_limit)
            rough = roughness_half_window(roughness.values, roughness.dx, R_red, approach,
                                          start=a + 1e-3)
        where = (f"Contact.half_window = {a!r} m is too short: the contact patch spread to the "
                 f"edge of the contact window at x = {x[step]:.4g} m")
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
        raise ParameterError(
            f"{where}; the window must hold the whole flat (reduced length "
            f"{geom.length * 1e3:.3g} mm), the contact patch and the roughness under it; use a "
            f"larger half_window, e.g. {need:g} m (--half-window {need * 1e3:g})",
            field="Contact.half_window")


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
        if not (math.isfinite(float(e_x0)) and float(e_dx) > 0 and math.isfinite(float(e_dx))):
            raise ParameterError(
                f"roughness table: x0 = {e_x0!r} m and dx = {e_dx!r} m must be finite, dx > 0")
        if e_val.ndim != 1 or e_val.shape[0] < 2:
            raise ParameterError(
                f"roughness table: values must be one row of at least 2 samples, got shape "
                f"{e_val.shape}")
        bad = ~np.isfinite(e_val) | (np.abs(e_val) > MAX_PROFILE_VALUE)
        if bad.any():
            i = int(np.argmax(bad))
            raise ParameterError(
                f"roughness table: value [{i}] = {float(e_val[i])!r} m is outside the valid range "
                f"[-{MAX_PROFILE_VALUE:g}, {MAX_PROFILE_VALUE:g}] m")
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
    delta = float(approach_for_force(float(w.preload), round_gap(ct, w.radius) - r, kdx))
    if not math.isfinite(delta):
        raise NumericalInstabilityError(
            f"no approach of the bedding carries the preload P = {w.preload:g} N at the start "
            f"x = {x_start:.4g} m: the roughness under the contact window holds non-finite or "
            f"absurd values; check the roughness and irregularities of the model")
    return delta


# ----------------------------------------------------------------------------- records
@dataclass(frozen=True, eq=False)
class Assembly:
    """A model as one kernel call takes it, and what labels the result.

    Attributes
    ----------
    run : RunRecord
    track : GreensTrack or FETrack
    wheel : StateSpaceWheel or NewmarkWheel
    contact : ContactRecord
    profile : ProfileRecord
    roughness : RoughnessRecord
    out : OutputRecord
    state : DirectState or HistoryRecord
        The direct kernel's state, or the fast kernel's history.
    x : ndarray (n_steps,), m
        Wheel-centre position of each step.
    geometry : FlatGeometry
        The main flat on the reduced wheel (for messages).
    first : int
        Index in ``x`` of the kernel's step 0 (the steady start steps only part of the run).
    """

    run: RunRecord
    track: tuple
    wheel: tuple
    contact: ContactRecord
    profile: ProfileRecord
    roughness: RoughnessRecord
    out: OutputRecord
    state: tuple
    x: np.ndarray
    geometry: FlatGeometry
    first: int = 0

    def kernel_args(self) -> tuple:
        """The records in the order the kernels take them after their own arguments."""
        head = (self.run, self.track, self.wheel, self.contact, self.profile, self.roughness)
        return head + (self.state, self.kernel_out())

    def kernel_out(self) -> OutputRecord:
        """The output record of the kernel's steps: ``out`` from step ``first`` on."""
        if not self.first:
            return self.out
        o, f = self.out, self.first
        return o._replace(force=o.force[f:], xi_wheel=o.xi_wheel[f:], xi_rail=o.xi_rail[f:],
                          contact_length=o.contact_length[f:],
                          springs=o.springs[f:] if o.springs.shape[0] else o.springs)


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


def _shared(model: Model, roughness, spring_forces: bool, x=None, contour: bool = False):
    """The records both kernels take: run, contact, profile, roughness and outputs.

    ``x`` [m]: the wheel-centre positions of the steps (default :func:`run_positions`);
    ``contour``: give a rounded main flat its contour table (the steady start's profile).
    """
    run, w, ct = model.run, model.wheel, model.contact
    x_impact, x_run = run_positions(model)
    x = x_run if x is None else np.asarray(x, dtype=float)
    n_steps = len(x)
    rough, r_x0, r_dx, extra = excitation_arrays(model, float(x[0]), float(x[-1]), roughness)
    geom = flat_geometry(model.flat, w.radius)
    xp = np.ascontiguousarray(ct.positions, dtype=float)
    run_rec = RunRecord(
        n_steps=int(n_steps), dt=float(run_time_step(model)), speed=float(run.speed),
        x_start=float(x[0]), x_impact=float(x_impact), preload=float(w.preload),
        static_approach=float(start_approach(model, float(x[0]), rough, r_x0, r_dx)),
        force_limit=float(FORCE_LIMIT_FACTOR * w.preload))
    contact = ContactRecord(xp=xp, kdx=float(ct.bedding_stiffness * ct.spring_spacing))
    table = np.zeros((0, 4))
    if contour and geom.code == KIND_ROUNDED:
        table = np.empty((CONTOUR_INTERVALS + 1, 4))
        rounded_flat_contour(float(geom.radius), float(geom.depth), float(geom.half_angle),
                             CONTOUR_INTERVALS, table)
    profile = ProfileRecord(
        radius=float(geom.radius), kind=int(geom.code), depth=float(geom.depth),
        half_angle=float(geom.half_angle), true_radius=float(w.radius), extra_kind=extra[0],
        extra_depth=extra[1], extra_half_angle=extra[2], extra_angle=extra[3],
        contour=table)
    rough_rec = RoughnessRecord(values=rough, x0=r_x0, dx=r_dx,
                                max=float(rough.max()) if rough.shape[0] else 0.0)
    out = OutputRecord(force=np.zeros(n_steps), xi_wheel=np.zeros(n_steps),
                       xi_rail=np.zeros(n_steps), contact_length=np.zeros(n_steps),
                       springs=np.zeros((n_steps if spring_forces else 0, len(xp))),
                       xi_wheel0=np.zeros(1), state=np.zeros(5))
    return dict(run=run_rec, contact=contact, profile=profile, roughness=rough_rec, out=out,
                x=x, geometry=geom)


_TRACK_WHEEL_MEMO: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def fast_track_wheel(model: Model, greens: MovingGreens):
    """The fast kernel's track and wheel records of ``model`` with the table ``greens``.

    Remembered for as long as ``greens`` lives (the convolution weights are the same for
    every run with that table), per wheel.

    Parameters
    ----------
    model : Model
    greens : MovingGreens
        Checked for the model by the caller.

    Returns
    -------
    GreensTrack, StateSpaceWheel
    """
    per_table = _TRACK_WHEEL_MEMO.setdefault(greens, {})
    key = (model.wheel, float(greens.dt))
    if key in per_table:
        return per_table[key]
    W, W_near = convolution_weights(greens)
    track = GreensTrack(W=W, W_near=W_near,
                        interior=np.ascontiguousarray(np.append(greens.interior, greens.interior[0])),
                        element_length=float(greens.element_length),
                        sleeper_spacing=float(greens.sleeper_spacing))
    Phi, G0, G1, C = wheel_mod.discretise(model.wheel, greens.dt)
    wheel = StateSpaceWheel(Phi=np.ascontiguousarray(Phi), G0=np.ascontiguousarray(G0),
                            G1=np.ascontiguousarray(G1), C=np.ascontiguousarray(C, dtype=float))
    if len(per_table) >= 8:
        per_table.pop(next(iter(per_table)))
    per_table[key] = (track, wheel)
    return track, wheel


def check_greens(model: Model, greens: MovingGreens) -> None:
    """Raise ParameterError unless ``greens`` is the table a run of ``model`` needs.

    Sampled at :func:`run_time_step`, integrated at ``Run.time_step``.

    Parameters
    ----------
    model : Model
    greens : MovingGreens
    """
    r = model.run
    greens.check_for(model.track, r.speed, run_time_step(model), r.greens_duration,
                     r.n_positions, r.time_step)


def assemble_fast(model: Model, greens: MovingGreens, *, roughness=None,
                  spring_forces: bool = False, x=None, history: HistoryRecord | None = None,
                  contour: bool = False, first: int = 0) -> Assembly:
    """The fast kernel's inputs (:func:`wheelrail.core.stepping.run_fast`).

    Parameters
    ----------
    model : Model
        A checked model (:func:`check_model`).
    greens : MovingGreens
        The track's moving Green's functions for this model (checked here).
    roughness : tuple (x0, dx, values), optional
        Extra combined roughness [m] over track position [m] (see :func:`excitation_arrays`).
    spring_forces : bool
        Allocate the output of the force in each spring.
    x : ndarray, m, optional
        Wheel-centre positions of the output (default :func:`run_positions`).
    history : HistoryRecord, optional
        Where the kernel starts from (default the static start, :func:`static_history`).
    contour : bool
        Read a rounded main flat's profile from its contour table.
    first : int
        The kernel steps the positions ``x[first:]`` only (the output arrays cover all).
    """
    check_greens(model, greens)
    track, wheel = fast_track_wheel(model, greens)
    shared = _shared(model, roughness, spring_forces, x=x, contour=contour)
    if history is None:
        history = static_history(track.W.shape[1], model.wheel.preload)
    xs = shared["x"]
    if first:
        shared["run"] = shared["run"]._replace(
            n_steps=int(len(xs) - first), x_start=float(xs[first]) if first < len(xs) else 0.0)
    return Assembly(track=track, wheel=wheel, state=history, first=int(first), **shared)


def _csr(A):
    A = A.tocsr()
    A.sort_indices()
    return (np.ascontiguousarray(A.indptr, dtype=np.int64),
            np.ascontiguousarray(A.indices, dtype=np.int64),
            np.ascontiguousarray(A.data, dtype=float))


def assemble_direct(model: Model, *, roughness=None, spring_forces: bool = False,
                    x=None) -> Assembly:
    """The direct kernel's inputs (:func:`wheelrail.core.direct.run_direct`).

    Assembles the finite-element track, factorises its Newmark matrix
    K + (4/dt^2) M + (2/dt) C (banded Cholesky), locates the contact path in the elements and
    sets the initial state: the static deflection under P at the start position, the wheel
    at rest in its static equilibrium.

    Parameters
    ----------
    model : Model
        A checked model (:func:`check_model`).
    roughness : tuple (x0, dx, values), optional
        Extra combined roughness [m] over track position [m] (see :func:`excitation_arrays`).
    spring_forces : bool
        Allocate the output of the force in each spring.
    x : ndarray, m, optional
        Wheel-centre positions of the steps (default :func:`run_positions`).

    """
    shared = _shared(model, roughness, spring_forces, x=x)
    x = shared["x"]
    tr, dt = model.track, model.run.time_step
    tm = TrackModel(tr)
    bw = tm.bandwidth
    a0, a1 = 4.0 / dt ** 2, 2.0 / dt
    U = scipy.linalg.cholesky_banded(tm.banded(tm.K + a0 * tm.M + a1 * tm.C, bw))
    Mp, Mi, Md = _csr(tm.M)
    Cp, Ci, Cd = _csr(tm.C)
    dofs, Nw, cint = tm.contact_path(tm.origin + x)
    track = FETrack(U=np.ascontiguousarray(U), M_ptr=Mp, M_ind=Mi, M_dat=Md, C_ptr=Cp,
                    C_ind=Ci, C_dat=Cd, dofs=dofs, Nw=Nw, cint=cint,
                    x=np.ascontiguousarray(x, dtype=float))
    Mw, Cw, Kw = wheel_mod.matrices(model.wheel)
    wheel = NewmarkWheel(M=Mw, C=Cw, K_eff_inv=np.ascontiguousarray(np.linalg.inv(Kw + a0 * Mw + a1 * Cw)))
    # static equilibrium under P at the start position
    f0 = tm.load_vector([tm.origin + x[0]])[:, 0] * model.wheel.preload
    Ks = scipy.linalg.cholesky_banded(tm.banded(tm.K, bw))
    u = np.ascontiguousarray(scipy.linalg.cho_solve_banded((Ks, False), f0))
    state = DirectState(u=u, ud=np.zeros_like(u), udd=np.zeros_like(u), z=np.zeros(2),
                        zd=np.zeros(2), zdd=np.zeros(2), work=np.zeros((4, len(u))))
    return Assembly(track=track, wheel=wheel, state=state, **shared)


def continue_direct(model: Model, before: Assembly, x, *, spring_forces: bool = False) -> Assembly:
    """The direct kernel's inputs to go on from the state of ``before`` with ``model``.

    The same finite-element matrices and state (updated in place by the kernel); the
    contact path, profile and outputs of the positions ``x`` [m], whose first is the last
    position of ``before``: the kernel steps from 1 (step 0 holds ``before``'s last output).

    Parameters
    ----------
    model : Model
        The model to go on with (its wheel profile may differ from ``before``'s).
    before : Assembly
        From :func:`assemble_direct`, after the kernel ran to its end.
    x : ndarray (n,), m
    spring_forces : bool
    """
    shared = _shared(model, None, spring_forces, x=x)
    tm = TrackModel(model.track)
    dofs, Nw, cint = tm.contact_path(tm.origin + shared["x"])
    track = before.track._replace(dofs=dofs, Nw=Nw, cint=cint,
                                  x=np.ascontiguousarray(shared["x"], dtype=float))
    out, o = shared["out"], before.out
    out.xi_wheel0[0] = o.xi_wheel0[0]
    out.force[0], out.xi_wheel[0], out.xi_rail[0] = o.force[-1], o.xi_wheel[-1], o.xi_rail[-1]
    out.contact_length[0] = o.contact_length[-1]
    return Assembly(track=track, wheel=before.wheel, state=before.state, **shared)
