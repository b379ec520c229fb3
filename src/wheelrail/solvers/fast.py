"""The fast solver: time stepping of the Green's-function model (paper eqs 16-20).

:func:`simulate` checks the model (:func:`wheelrail.plan.checks.check_model`), loads or computes
the track's moving Green's functions (:mod:`wheelrail.track.greens`), plans the run once
(:func:`wheelrail.plan.runplan.plan_run`: start, time step, positions, stepped span) and asks
the plan's start (:mod:`wheelrail.solvers.start`) for the kernel records, calls the numba
kernel :func:`wheelrail.core.stepping.run_fast`, lets the start fill the stretch the kernel did
not step and labels the result as an xarray Dataset (:mod:`wheelrail.results.dataset`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from ..assembly.assemble import Assembly, compile_note
from ..plan.checks import check_model, raise_for_status
from ..plan.entry import plan_checked
from ..plan.resources import Limits
from ..errors import ParameterError
from ..plan.runplan import RunPlan, plan_run
from ..core.jit import ensure_compiled
from ..core.group import run_group
from ..core.stepping import run_fast
from ..assembly.group import GroupAssembly, group_offsets
from ..track.greens import MovingGreens, moving_greens
from ..model.parameters import Model
from ..results.dataset import add_track_loads, make_dataset
from ..track.loads import fast_track_loads, static_loads
from ..track.point_tables import prepare_tables, table_kinds
from .start import StartStrategy, start_for
from .steady import SteadyState, round_model
from .steady_group import steady_for

__all__ = ["simulate", "prepare_greens", "prepare_steady", "contact_forces"]


def prepare_greens(model: Model, cache=True, progress=None,
                   plan: RunPlan | None = None) -> MovingGreens:
    """Moving Green's functions for the model's track and speed (cached on disk).

    Parameters
    ----------
    model : Model
    cache : bool or path
        See :func:`wheelrail.track.greens.moving_greens`.
    progress : callable, optional
        ``progress(done, total)`` while computing.
    plan : RunPlan, optional
        The run's plan, whose time step the table is sampled at (default
        :func:`wheelrail.plan.runplan.plan_run` of ``model``).
    """
    r = model.run
    dt = (plan_run(model) if plan is None else plan).dt
    return moving_greens(model.track, [r.speed], r.time_step, r.greens_duration, r.n_positions,
                         cache=cache, progress=progress, sample_dts=[dt],
                         offsets=group_offsets(model))[0]


def prepare_steady(model: Model, greens: MovingGreens | None = None, cache=True) -> SteadyState:
    """The periodic steady state of the model's round wheel (cached, :mod:`wheelrail.solvers.steady`).

    Parameters
    ----------
    model : Model
        Its round wheel (flats and irregularities left out) with the steady start (the
        steady state's time step, :attr:`wheelrail.plan.runplan.RunPlan.dt`).
    greens : MovingGreens, optional
        The Green's functions at that step (default :func:`prepare_greens`).
    cache : bool or path
        See :func:`wheelrail.track.greens.moving_greens`.
    """
    model = round_model(model)
    if greens is None:
        greens = prepare_greens(model, cache=cache)
    return steady_for(model, greens, cache=cache)


def simulate(model: Model | None = None, *, spring_forces: bool = False, cache=True,
             greens: MovingGreens | None = None, roughness=None, progress=None,
             limits: Limits | None = None, steady: SteadyState | None = None,
             track_loads=False):
    """Run one simulation of the fast model.

    Parameters
    ----------
    model : Model, optional
        The model; default the paper's Figure 7(a) case.
    spring_forces : bool
        Also return the force in each contact spring, ``spring_force`` (time, x_prime) [N].
    cache : bool or path
        Green's function cache (see :func:`wheelrail.track.greens.moving_greens`).
    greens : MovingGreens, optional
        Precomputed track Green's functions (:func:`prepare_greens`); they must have been
        computed for this model's track, speed, time step (the run's,
        :attr:`wheelrail.plan.runplan.RunPlan.dt`), duration and positions (ParameterError
        otherwise).
    roughness : tuple (x0, dx, values), optional
        Combined roughness r [m] sampled at track positions x0 + i dx [m] (positive for an
        asperity on the rail), linear in between; added to the roughness the model's
        ``irregularities`` describe (:mod:`wheelrail.model.irregularities`).
    progress : callable, optional
        ``progress(done, total)`` while Green's functions are computed.
    limits : Limits, optional
        Memory [bytes] and time [s] one run may take; a model that needs more is refused
        before any work (:func:`wheelrail.plan.resources.check_resources`).  Default
        :class:`~wheelrail.plan.resources.Limits`.
    steady : SteadyState, optional
        The steady state to start from (:func:`prepare_steady`; default: remembered with
        ``greens``, cached or computed).  Only with the steady start.
    track_loads : bool or TrackLoads
        Also return the loads on the track (:mod:`wheelrail.track.loads`): True for the
        default points (the four sleepers nearest the impact, the rail above them and at
        the midspans between them), or a :class:`~wheelrail.track.loads.TrackLoads` that
        names them.

    Returns
    -------
    xarray.Dataset
        Over ``time`` [s]: ``x``, ``contact_force``, ``wheel_displacement``,
        ``rail_displacement``, ``contact_length`` (and ``spring_force``); the model's
        parameters, ``x_impact``, the static force and wheel position and the timings in
        ``attrs`` (:func:`wheelrail.results.dataset.make_dataset`): ``wall_time_s`` is the time
        stepping alone; the first run in a process also has ``compile_time_s``, numba
        compiling the kernel (or loading it from its disk cache) before the clock starts.
        How it started (:meth:`wheelrail.solvers.start.StartStrategy.attrs`): ``start``
        ("steady" or "static"), ``time_step`` [s] (the step the run took), with the
        steady start ``steady_*`` (:meth:`SteadyState.attrs`: steps per bay, tolerance,
        residual, mean force, computing time ``steady_time_s``) and
        ``stepped_steps`` (the steps the kernel computed; the rest is the periodic
        solution), and ``start_note`` where the static start replaced the steady one.
        With ``track_loads``: ``pad_force``, ``ballast_force`` [N] and
        ``sleeper_displacement`` [m] over (time, sleeper) with the coordinate
        ``sleeper_x`` [m], ``bending_moment`` [N m] and ``shear_force`` [N] over
        (time, rail_point) with ``rail_point_x`` [m], the static values ``static_*`` of
        each point, and ``track_loads_time_s`` (their post-process).

    Raises
    ------
    ParameterError
        A parameter or the time step is outside its valid range (before any heavy work), or
        ``greens`` belongs to another model.
    NumericalInstabilityError
        The time stepping diverged.
    """
    model, plan, spec = plan_checked(model, "fast", limits=limits, spring_forces=spring_forces,
                                     roughness=roughness, track_loads=track_loads)
    if spec is not None:
        kinds = table_kinds(spec.resolve(model)[1], model.track.sleeper_spacing)
    t0 = time.perf_counter()
    tables = None
    if spec is not None:
        greens, tables = prepare_tables(plan.model, kinds, plan.dt, cache=cache,
                                        progress=progress, greens=greens)
    elif greens is None:
        greens = prepare_greens(plan.model, cache=cache, progress=progress, plan=plan)
    greens_time = time.perf_counter() - t0
    start = start_for(plan, steady)
    r = _run(plan, start, greens, cache, roughness, spring_forces, True)
    ds = make_dataset(plan, r.asm, greens_time=greens_time, wall_time=r.wall,
                      compile_time=r.compile_time)
    ds.attrs.update(start.attrs(r.step))
    if spec is not None:
        t1 = time.perf_counter()
        loads = fast_track_loads(plan.model, r.asm.x, r.asm.out.force, tables, spec,
                                 steady=start.steady, first=r.asm.first,
                                 n_done=r.step)
        ds = add_track_loads(ds, loads, static_loads(plan.model, spec))
        ds.attrs["track_loads_time_s"] = float(time.perf_counter() - t1)
    return ds


@dataclass
class _Run:
    asm: Assembly
    step: int
    wall: float
    compile_time: float


def _run(plan: RunPlan, start: StartStrategy, greens: MovingGreens, cache, roughness,
         spring_forces, compile_first: bool) -> _Run:
    """Assemble, step and fill one run of a checked model: what :func:`simulate` and
    :func:`contact_forces` share."""
    asm = start.assemble_fast(greens, roughness=roughness, spring_forces=spring_forces,
                              cache=cache)
    args = asm.kernel_args()
    group = isinstance(asm, GroupAssembly)
    kernel = run_group if group else run_fast
    compile_time = 0.0
    if compile_first or not getattr(kernel, "overloads", True):
        # numba: compiled before the clock
        compile_time = ensure_compiled(kernel, args, compile_note)
    t1 = time.perf_counter()
    wheel = -1
    if asm.run.n_steps <= 0:
        status, step = 0, 0
    elif group:
        status, step, wheel = kernel(*args)
    else:
        status, step = kernel(*args)
    wall = time.perf_counter() - t1
    stopped = group and wheel >= 0                  # the wheel whose contact stopped it
    raise_for_status(status, step, asm.x[asm.first:], asm.run.dt, asm.run.force_limit,
                     plan.model.contact, asm.geometry,
                     f"time stepping of wheel {wheel + 1}" if stopped else "time stepping",
                     roughness=asm.roughnesses[wheel] if stopped else asm.roughness,
                     preload=float(plan.model.wheel.preload))
    start.finish_fast(asm, step)
    return _Run(asm, int(step), wall, compile_time)


def contact_forces(models, greens: MovingGreens, *, cache=False, track_loads=None,
                   tables=None):
    """The contact force histories of several runs that share one table of Green's functions.

    What a parameter study needs of each run (:mod:`wheelrail.studies`), without a labelled
    Dataset per run: every model is checked (:func:`wheelrail.plan.checks.check_model`), the
    steady state is looked up once per wheel and contact (and computed once per table,
    :func:`wheelrail.solvers.steady.steady_state`), the kernel is compiled once.

    Parameters
    ----------
    models : iterable of Model
        Runs whose Green's functions are ``greens``.
    greens : MovingGreens
    cache : bool or path
        Where steady states are cached on disk (default: only in memory).
    track_loads : TrackLoads, optional
        Also yield the loads at these fixed points (:func:`wheelrail.track.loads.
        fast_track_loads`, the same post-process as :func:`simulate`'s).
    tables : PointTables, optional
        With ``track_loads``: the point tables at the runs' time step
        (:func:`wheelrail.track.point_tables.prepare_tables`).

    Yields
    ------
    force : ndarray (n_steps, n_wheels), N
        Contact force of a run per wheel (one wheel: n_wheels = 1), in the order of
        ``models``.
    x : ndarray (n_steps,), m
        Its wheel-centre positions.
    loads : dict
        Only with ``track_loads``: the loads over (time, point) [their units] and the
        points ``sleeper_x``, ``rail_point_x`` [m] (:func:`~wheelrail.track.loads.
        fast_track_loads`).
    """
    if track_loads is not None and tables is None:
        raise ParameterError("contact_forces(track_loads=...) needs the point tables "
                             "(tables=, wheelrail.track.point_tables.prepare_tables)")
    states = {}
    for model in models:
        plan = check_model(model, solver="fast")
        key = (model.wheel, model.contact, model.vehicle)    # a vehicle's state is its own
        start = start_for(plan, states.get(key))
        r = _run(plan, start, greens, cache, None, False, False)
        steady = start.steady
        if steady is not None:
            states[key] = steady
        if track_loads is None:
            yield r.asm.out.force, r.asm.x
            continue
        loads = fast_track_loads(plan.model, r.asm.x, r.asm.out.force, tables, track_loads,
                                 steady=steady, first=r.asm.first, n_done=r.step)
        yield r.asm.out.force, r.asm.x, loads
