"""The fast solver: time stepping of the Green's-function model (paper eqs 16-20).

:func:`simulate` checks the model (:func:`wheelrail.assembly.check_model`), loads or computes
the track's moving Green's functions (:mod:`wheelrail.greens`), builds the kernel records
(:func:`wheelrail.assembly.assemble_fast`), calls the numba kernel
:func:`wheelrail.core.stepping.run_fast` and labels the result as an xarray Dataset
(:mod:`wheelrail.results`).
"""

from __future__ import annotations

import time

from .assembly import Limits, assemble_fast, check_model, raise_for_status
from .core.jit import ensure_compiled
from .core.stepping import run_fast
from .greens import MovingGreens, moving_greens
from .parameters import Model
from .results import make_dataset

__all__ = ["simulate", "prepare_greens"]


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
             greens: MovingGreens | None = None, roughness=None, progress=None,
             limits: Limits | None = None):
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
        Precomputed track Green's functions (:func:`prepare_greens`); they must have been
        computed for this model's track, speed, time step, duration and positions
        (ParameterError otherwise).
    roughness : tuple (x0, dx, values), optional
        Combined roughness r [m] sampled at track positions x0 + i dx [m] (positive for an
        asperity on the rail), linear in between; added to the roughness the model's
        ``irregularities`` describe (:mod:`wheelrail.irregularities`).
    progress : callable, optional
        ``progress(done, total)`` while Green's functions are computed.
    limits : Limits, optional
        Memory [bytes] and time [s] one run may take; a model that needs more is refused
        before any work (:func:`wheelrail.assembly.check_resources`).  Default
        :class:`~wheelrail.assembly.Limits`.

    Returns
    -------
    xarray.Dataset
        Over ``time`` [s]: ``x``, ``contact_force``, ``wheel_displacement``,
        ``rail_displacement``, ``contact_length`` (and ``spring_force``); the model's
        parameters, ``x_impact``, the static force and wheel position and the timings in
        ``attrs`` (:func:`wheelrail.results.make_dataset`): ``wall_time_s`` is the time
        stepping alone; the first run in a process also has ``compile_time_s``, numba
        compiling the kernel (or loading it from its disk cache) before the clock starts.

    Raises
    ------
    ParameterError
        A parameter or the time step is outside its valid range (before any heavy work), or
        ``greens`` belongs to another model.
    NumericalInstabilityError
        The time stepping diverged.
    """
    if model is None:
        model = Model()
    elif not isinstance(model, Model):
        raise TypeError(f"simulate() takes a wheelrail.Model, got {type(model).__name__}")
    check_model(model, limits, solver="fast", spring_forces=spring_forces)
    t0 = time.perf_counter()
    if greens is None:
        greens = prepare_greens(model, cache=cache, progress=progress)
    greens_time = time.perf_counter() - t0
    asm = assemble_fast(model, greens, roughness=roughness, spring_forces=spring_forces)
    args = asm.kernel_args()
    compile_time = ensure_compiled(run_fast, args)   # numba: compiled before the clock starts
    t1 = time.perf_counter()
    status, step = run_fast(*args)
    wall = time.perf_counter() - t1
    raise_for_status(status, step, asm.x, asm.run.dt, asm.run.force_limit, model.contact,
                     asm.geometry, "time stepping")
    out = asm.out
    return make_dataset(model, asm.x, asm.run.dt, out.force, out.xi_wheel, out.xi_rail,
                        out.contact_length, asm.contact.xp, out.springs if spring_forces else None,
                        greens_time=greens_time, wall_time=wall, x_impact=asm.run.x_impact,
                        static_wheel=float(out.xi_wheel0[0]), compile_time=compile_time)
