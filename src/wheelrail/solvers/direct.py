"""The direct solver: time integration of the finite-element track, the wheel and the contact.

An independent check of the fast solver (:mod:`wheelrail.solvers.fast`).  It solves the same model
(the finite-element track of :mod:`wheelrail.track.fe`, the 2-DOF wheel of
:mod:`wheelrail.wheel.twodof` below a fixed suspension top, the Winkler bedding of
:mod:`wheelrail.contact.rules` on the reduced wheel with the flat of :mod:`wheelrail.model.flats`, the
further flats and the combined roughness table of :mod:`wheelrail.model.irregularities`) but
shares none of the fast solver's approximations: there are no Green's functions, so nothing
is tabulated over excitation positions, interpolated, truncated in time or convolved.  The
moving contact force is applied to the track model directly, at the model position
``origin + x(t)`` through the element shape functions, and the element-interior compliance is
evaluated with the exact formula at every step (the fast solver interpolates a sampled copy).

Scheme: Newmark average acceleration for track and wheel together at the run's time step
(:func:`wheelrail.plan.timeline.run_time_step`), with the contact force converged within each
step (see :mod:`wheelrail.core.direct` for the equations).

Start (``Run.start``, as in the fast solver):

* ``"static"``: from static equilibrium under the preload P at the start of the run-in:
  the static finite-element deflection under P there, the wheel at rest in its static
  equilibrium, F_0 = P.  (The fast solver starts from a history of constant force P at
  train speed, the quasi-static moving-load state; after the run-in the two starts are
  equivalent, see ``docs/accuracy.md``.)
* ``"steady"``: from the round wheel's steady state, which the direct solver reaches by
  rolling: from static equilibrium above a sleeper ``DIRECT_SETTLE_TIME`` of travel (whole
  bays, as far as the track model allows) before the step at which the fast solver's steady
  start begins stepping (:func:`wheelrail.solvers.steady.stepped_range`), on the same grid, a round
  wheel up to that step, the model's wheel from there on.  The output covers the same
  stretch as the fast solver's; ``steady_residual_N`` says how far the last round bay
  repeats the one before.  No periodic state is assumed: this is the fast steady start's
  independent check.
"""

from __future__ import annotations

import time

import numpy as np

from ..assembly.assemble import assemble_direct, compile_note, continue_direct
from ..plan.checks import Limits, check_model, sized_window, direct_start_range, raise_for_status
from ..plan.timeline import run_positions, steps_per_bay, uses_steady_start
from ..core.direct import run_direct
from ..core.jit import ensure_compiled
from ..errors import NumericalInstabilityError
from ..model.parameters import Model
from ..results.dataset import add_track_loads, make_dataset
from ..plan.track_loads import track_load_spec
from ..track.loads import direct_readout, split_direct, static_loads
from ..contact.winkler import bedding_spring_forces, round_profile_values
from .steady import round_model, stepped_range

__all__ = ["simulate_direct", "DIRECT_SETTLE_TIME"]

#: number of chunks a run is split into for ``progress`` reports
_N_CHUNKS = 20

#: travel time [s] of round-wheel rolling before the steady start's first step: the fast
#: solver's steady states converge to 0.01 N within 0.13-0.4 s at 20-200 km/h
DIRECT_SETTLE_TIME = 0.4


def _integrate(asm, n_first, n_total, done, progress):
    """Run the direct kernel over steps n_first .. len - 1 of ``asm`` in chunks."""
    n_steps = asm.run.n_steps
    bounds = np.linspace(n_first, n_steps, min(_N_CHUNKS, max(n_steps - n_first, 1)) + 1).astype(int)
    for n0, n1 in zip(bounds[:-1], bounds[1:]):
        status, step = run_direct(int(n0), int(n1), *asm.kernel_args())
        if status != 0:
            return status, step
        if progress is not None:
            progress(done + int(n1) - n_first, n_total)
    return 0, n_steps


def simulate_direct(model: Model | None = None, *, spring_forces: bool = False, roughness=None,
                    progress=None, limits: Limits | None = None, track_loads=False):
    """Run one simulation by direct time integration (the verification solver).

    Parameters
    ----------
    model : Model, optional
        The model; default the paper's Figure 7(a) case.  ``Run.greens_duration`` and
        ``Run.n_positions`` do not enter (there are no Green's functions).
    spring_forces : bool
        Also return the force in each contact spring, ``spring_force`` (time, x_prime) [N].
    roughness : tuple (x0, dx, values), optional
        Combined roughness table [m] over track positions [m], added to the model's
        ``irregularities``, as in :func:`wheelrail.solvers.fast.simulate`.  The roughness reaches
        the bedding through the same table and interpolation as in the fast solver.
    progress : callable, optional
        Called as ``progress(done, total)`` (steps) during the time stepping.
    limits : Limits, optional
        Memory [bytes] and time [s] one run may take (as in :func:`wheelrail.solvers.fast.simulate`).
    track_loads : bool or TrackLoads
        Also return the loads on the track, read from the finite-element state at every
        step (as in :func:`wheelrail.solvers.fast.simulate`).

    Returns
    -------
    xarray.Dataset
        The same variables as :func:`wheelrail.solvers.fast.simulate` over the same ``time`` [s]
        and ``x`` [m] samples: ``contact_force`` [N], ``wheel_displacement`` and
        ``rail_displacement`` [m] at the contact point (downward), ``contact_length`` [m]
        (and ``spring_force`` [N]); ``attrs["solver"] = "direct"``, ``greens_time_s = 0``,
        ``setup_time_s`` (assembly and factorisation), ``wall_time_s`` (time stepping) and,
        on the first run in a process, ``compile_time_s`` (numba compiling the kernel).

    Raises
    ------
    ParameterError
        A parameter, the time step or the contact window is outside its valid range
        (checked before any heavy work, :func:`wheelrail.plan.checks.check_model`), the run
        leaves the track model, or the contact reaches the edge of the contact window.
    NumericalInstabilityError
        The contact force diverged.
    """
    if model is None:
        model = Model()
    elif not isinstance(model, Model):
        raise TypeError(f"simulate_direct() takes a wheelrail.Model, got {type(model).__name__}")
    model = sized_window(model)
    check_model(model, limits, solver="direct", spring_forces=spring_forces)
    spec = track_load_spec(track_loads, model, solver="direct")
    readout = None if spec is None else direct_readout(model, spec)
    use_steady, note = uses_steady_start(model)
    if roughness is not None and use_steady:
        use_steady, note = False, ("an explicit roughness table (roughness=) is not periodic "
                                   "over a sleeper bay: the run starts from static equilibrium "
                                   "run_in before the impact position")
        model = model.replace(start="static")
    if use_steady:
        ds, loads = _simulate_direct_steady(model, spring_forces, progress, readout)
        return _with_loads(ds, model, spec, readout, loads)
    t0 = time.perf_counter()
    asm = assemble_direct(model, roughness=roughness, spring_forces=spring_forces,
                          readout=None if readout is None else readout[0])
    setup = time.perf_counter() - t0
    n_steps, dt = asm.run.n_steps, asm.run.dt
    # compiled before the clock
    compile_time = ensure_compiled(run_direct, (0, 0, *asm.kernel_args()), compile_note)
    t1 = time.perf_counter()
    status, step = _integrate(asm, 0, n_steps, 0, progress)
    wall = time.perf_counter() - t1
    raise_for_status(status, step, asm.x, dt, asm.run.force_limit, model.contact,
                     asm.geometry, "direct time integration", roughness=asm.roughness)
    out = asm.out
    if not all(np.all(np.isfinite(a)) for a in (out.force, out.xi_wheel, out.xi_rail)):
        raise NumericalInstabilityError(
            f"the direct time integration produced non-finite values; reduce the time step "
            f"(Run.time_step = {dt:g} s), e.g. to {dt / 2:.2g} s")
    ds = make_dataset(model, asm.x, dt, out.force, out.xi_wheel, out.xi_rail,
                      out.contact_length, asm.contact.xp, out.springs if spring_forces else None,
                      greens_time=0.0, wall_time=wall, x_impact=asm.run.x_impact,
                      static_wheel=float(out.xi_wheel0[0]), compile_time=compile_time,
                      contact_area=out.contact_area, peak_pressure=out.peak_pressure,
                      roughness=asm.roughness)
    ds.attrs["solver"] = "direct"
    ds.attrs["setup_time_s"] = float(setup)
    ds.attrs.update(start="static", time_step=float(dt))
    if note:
        ds.attrs["start_note"] = note
    return _with_loads(ds, model, spec, readout, out.track_loads)


def _with_loads(ds, model: Model, spec, readout, values):
    """``ds`` with the track loads of the kernel's readout (unchanged without)."""
    if spec is None:
        return ds
    _, s, r = readout
    return add_track_loads(ds, split_direct(values, s, r), static_loads(model, spec))


def _simulate_direct_steady(model: Model, spring_forces: bool, progress, readout=None):
    """The steady start of the direct solver (module docstring)."""
    t0 = time.perf_counter()
    x_impact, x = run_positions(model)
    n = steps_per_bay(model)
    L = model.track.sleeper_spacing
    h = L / n
    first, _ = stepped_range(model, x)
    k0 = int(round(x[0] / h))
    k_sw = k0 + first                     # grid index at which the model's wheel takes over
    x_a = direct_start_range(model, k_sw * h, DIRECT_SETTLE_TIME * model.run.speed)
    k_a = int(round(x_a / h))
    k_end = k0 + len(x) - 1
    # rolling with the round wheel from static equilibrium above a sleeper ...
    roll = assemble_direct(round_model(model), x=np.arange(k_a, k_sw) * h,
                           readout=None if readout is None else readout[0])
    setup = time.perf_counter() - t0
    dt = roll.run.dt
    n_total = (k_sw - k_a) + (k_end - k_sw + 1)
    compile_time = ensure_compiled(run_direct, (0, 0, *roll.kernel_args()), compile_note)
    t1 = time.perf_counter()
    status, step = _integrate(roll, 0, n_total, 0, progress)
    raise_for_status(status, step, roll.x, dt, roll.run.force_limit, model.contact,
                     roll.geometry, "direct time integration")
    # ... and on with the model's wheel from the last rolling position
    t2 = time.perf_counter()
    on = continue_direct(model, roll, np.arange(k_sw - 1, k_end + 1) * h,
                         spring_forces=spring_forces)
    setup += time.perf_counter() - t2
    t1 += time.perf_counter() - t2
    status, step = _integrate(on, 1, n_total, k_sw - k_a, progress)
    raise_for_status(status, step, on.x, dt, on.run.force_limit, model.contact, on.geometry,
                     "direct time integration")
    wall = time.perf_counter() - t1
    # the stretch: rolling steps before the take-over, then the model's
    ra, oa = roll.out, on.out
    n_roll = min(first, len(x))
    i_roll = np.arange(k0, k0 + n_roll) - k_a
    i_on = np.arange(k0 + n_roll, k_end + 1) - (k_sw - 1)

    def join(a, b):
        return np.concatenate([a[i_roll], b[i_on]])

    F, xiw, xir = join(ra.force, oa.force), join(ra.xi_wheel, oa.xi_wheel), join(ra.xi_rail, oa.xi_rail)
    clen = join(ra.contact_length, oa.contact_length)
    springs = None
    if spring_forces:
        base = round_profile_values(on.contact.xp, on.profile.radius)
        delta = (ra.xi_wheel - ra.xi_rail)[i_roll]
        springs = np.concatenate([bedding_spring_forces(delta, base, on.contact.kdx),
                                  oa.springs[i_on]])
    if not all(np.all(np.isfinite(a)) for a in (F, xiw, xir)):
        raise NumericalInstabilityError(
            f"the direct time integration produced non-finite values; reduce the time step "
            f"(Run.time_step = {model.run.time_step:g} s), e.g. to {dt / 2:.2g} s")
    area = {a: join(getattr(ra, a), getattr(oa, a)) if getattr(oa, a).shape[0] else None
            for a in ("contact_area", "peak_pressure")}
    ds = make_dataset(model, x, dt, F, xiw, xir, clen, on.contact.xp, springs, greens_time=0.0,
                      wall_time=wall, x_impact=x_impact, static_wheel=float(ra.xi_wheel0[0]),
                      compile_time=compile_time, **area)
    Fr = ra.force
    residual = float(np.max(np.abs(Fr[-n:] - Fr[-2 * n:-n]))) if len(Fr) >= 2 * n else float("inf")
    ds.attrs.update(solver="direct", setup_time_s=float(setup), start="steady",
                    time_step=float(dt), steady_steps_per_bay=int(n),
                    steady_residual_N=residual, steady_distance_m=float((k_sw - k_a) * h))
    loads = join(ra.track_loads, oa.track_loads) if ra.track_loads.shape[0] else None
    return ds, loads
