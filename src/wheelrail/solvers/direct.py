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
(:attr:`wheelrail.plan.runplan.RunPlan.dt`), with the contact force converged within each
step (see :mod:`wheelrail.core.direct` for the equations).

Start (``Run.start``, as in the fast solver; one strategy each, :mod:`wheelrail.solvers.start`):

* ``"static"``: from static equilibrium under the preload P at the start of the run-in:
  the static finite-element deflection under P there, the wheel at rest in its static
  equilibrium, F_0 = P.  (The fast solver starts from a history of constant force P at
  train speed, the quasi-static moving-load state; after the run-in the two starts are
  equivalent, see ``docs/accuracy.md``.)
* ``"steady"``: from the round wheel's steady state, which the direct solver reaches by
  rolling: from static equilibrium above a sleeper ``DIRECT_SETTLE_TIME`` of travel (whole
  bays, as far as the track model allows) before the step at which the fast solver's steady
  start begins stepping (:attr:`wheelrail.plan.runplan.RunPlan.stepped`), on the same grid, a round
  wheel up to that step, the model's wheel from there on.  The output covers the same
  stretch as the fast solver's; ``steady_residual_N`` says how far the last round bay
  repeats the one before.  No periodic state is assumed: this is the fast steady start's
  independent check.
"""

from __future__ import annotations

import time

import numpy as np

from ..assembly.assemble import compile_note
from ..plan.checks import raise_for_status
from ..plan.entry import plan_checked
from ..plan.resources import Limits
from ..assembly.direct_group import DirectGroupAssembly
from ..core.direct import run_direct
from ..core.direct_group import run_direct_group
from ..core.jit import ensure_compiled
from ..errors import NumericalInstabilityError
from ..model.parameters import Model
from ..results.dataset import add_track_loads, make_dataset
from ..track.loads import direct_readout, split_direct, static_loads
from .start import DIRECT_SETTLE_TIME, start_for

__all__ = ["simulate_direct", "DIRECT_SETTLE_TIME"]

#: number of chunks a run is split into for ``progress`` reports
_N_CHUNKS = 20


def _kernel(asm):
    """The direct kernel of ``asm``: one wheel or a vehicle of several."""
    return run_direct_group if isinstance(asm, DirectGroupAssembly) else run_direct


def _integrate(asm, n_first, n_total, done, progress):
    """Run the direct kernel over steps n_first .. len - 1 of ``asm`` in chunks; the
    status, the step and the wheel (-1: none or one wheel) at which it stopped."""
    n_steps = asm.run.n_steps
    bounds = np.linspace(n_first, n_steps, min(_N_CHUNKS, max(n_steps - n_first, 1)) + 1).astype(int)
    group = isinstance(asm, DirectGroupAssembly)
    for n0, n1 in zip(bounds[:-1], bounds[1:]):
        if group:
            status, step, wheel = run_direct_group(int(n0), int(n1), *asm.kernel_args())
        else:
            (status, step), wheel = run_direct(int(n0), int(n1), *asm.kernel_args()), -1
        if status != 0:
            return status, step, wheel
        if progress is not None:
            progress(done + int(n1) - n_first, n_total)
    return 0, n_steps, -1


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
    model, plan, spec = plan_checked(model, "direct", limits=limits,
                                     spring_forces=spring_forces, roughness=roughness,
                                     track_loads=track_loads)
    readout = None if spec is None else direct_readout(model, spec)
    start = start_for(plan)
    t0 = time.perf_counter()
    first = start.assemble_direct(roughness=roughness, spring_forces=spring_forces,
                                  readout=None if readout is None else readout[0])
    setup = time.perf_counter() - t0
    n_total = start.direct_steps
    # compiled before the clock
    compile_time = ensure_compiled(_kernel(first), (0, 0, *first.kernel_args()), compile_note)
    t1 = time.perf_counter()
    _march(first, 0, n_total, 0, progress, plan.model)
    t2 = time.perf_counter()
    then = start.continue_direct(first, spring_forces=spring_forces)
    if then is not None:
        setup += time.perf_counter() - t2
        t1 += time.perf_counter() - t2
        _march(then, 1, n_total, len(first.x), progress, plan.model)
    wall = time.perf_counter() - t1
    asm, attrs = start.finish_direct(first, then, spring_forces)
    out = asm.out
    if not all(np.all(np.isfinite(a)) for a in (out.force, out.xi_wheel, out.xi_rail)):
        raise NumericalInstabilityError(
            f"the direct time integration produced non-finite values; reduce the time step "
            f"(Run.time_step = {plan.model.run.time_step:g} s), e.g. to {plan.dt / 2:.2g} s")
    ds = make_dataset(plan, asm, greens_time=0.0, wall_time=wall, compile_time=compile_time)
    ds.attrs["solver"] = "direct"
    ds.attrs["setup_time_s"] = float(setup)
    ds.attrs.update(attrs)
    if spec is None:
        return ds
    _, s, r = readout
    return add_track_loads(ds, split_direct(out.track_loads, s, r),
                           static_loads(plan.model, spec))


def _march(asm, n_first, n_total, done, progress, model: Model) -> None:
    """:func:`_integrate` one stage and raise for a kernel that failed."""
    status, step, wheel = _integrate(asm, n_first, n_total, done, progress)
    what = "direct time integration" + (f" (wheel {wheel + 1})" if wheel >= 0 else "")
    raise_for_status(status, step, asm.x, asm.run.dt, asm.run.force_limit, model.contact,
                     asm.geometry, what, roughness=asm.roughness)
