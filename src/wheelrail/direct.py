"""The direct solver: time integration of the finite-element track, the wheel and the contact.

An independent check of the fast solver (:mod:`wheelrail.solver`).  It solves the same model
(the finite-element track of :mod:`wheelrail.track`, the 2-DOF wheel of
:mod:`wheelrail.wheel` below a fixed suspension top, the Winkler bedding of
:mod:`wheelrail.contact` on the reduced wheel with the flat of :mod:`wheelrail.flats`, the
further flats and the combined roughness table of :mod:`wheelrail.irregularities`) but
shares none of the fast solver's approximations: there are no Green's functions, so nothing
is tabulated over excitation positions, interpolated, truncated in time or convolved.  The
moving contact force is applied to the track model directly, at the model position
``origin + x(t)`` through the element shape functions, and the element-interior compliance is
evaluated with the exact formula at every step (the fast solver interpolates a sampled copy).

Scheme: Newmark average acceleration for track and wheel together at the time step
``Run.time_step``, with the contact force converged within each step (see
:mod:`wheelrail.core.direct` for the equations).  The run starts from static equilibrium
under the preload P: the static finite-element deflection under P at the start position, the
wheel at rest in its static equilibrium, F_0 = P.  (The fast solver starts from a history of
constant force P at train speed, the quasi-static moving-load state; after the run-in the two
starts are equivalent, see ``docs/accuracy.md``.)
"""

from __future__ import annotations

import time

import numpy as np

from .assembly import Limits, assemble_direct, check_model, raise_for_status
from .core.direct import run_direct
from .core.jit import ensure_compiled
from .errors import NumericalInstabilityError
from .parameters import Model
from .results import make_dataset

__all__ = ["simulate_direct"]

#: number of chunks a run is split into for ``progress`` reports
_N_CHUNKS = 20


def simulate_direct(model: Model | None = None, *, spring_forces: bool = False, roughness=None,
                    progress=None, limits: Limits | None = None):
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
        ``irregularities``, as in :func:`wheelrail.solver.simulate`.  The roughness reaches
        the bedding through the same table and interpolation as in the fast solver.
    progress : callable, optional
        Called as ``progress(done, total)`` (steps) during the time stepping.
    limits : Limits, optional
        Memory [bytes] and time [s] one run may take (as in :func:`wheelrail.solver.simulate`).

    Returns
    -------
    xarray.Dataset
        The same variables as :func:`wheelrail.solver.simulate` over the same ``time`` [s]
        and ``x`` [m] samples: ``contact_force`` [N], ``wheel_displacement`` and
        ``rail_displacement`` [m] at the contact point (downward), ``contact_length`` [m]
        (and ``spring_force`` [N]); ``attrs["solver"] = "direct"``, ``greens_time_s = 0``,
        ``setup_time_s`` (assembly and factorisation), ``wall_time_s`` (time stepping) and,
        on the first run in a process, ``compile_time_s`` (numba compiling the kernel).

    Raises
    ------
    ParameterError
        A parameter, the time step or the contact window is outside its valid range
        (checked before any heavy work, :func:`wheelrail.assembly.check_model`), the run
        leaves the track model, or the contact reaches the edge of the contact window.
    NumericalInstabilityError
        The contact force diverged.
    """
    if model is None:
        model = Model()
    elif not isinstance(model, Model):
        raise TypeError(f"simulate_direct() takes a wheelrail.Model, got {type(model).__name__}")
    check_model(model, limits, solver="direct", spring_forces=spring_forces)
    t0 = time.perf_counter()
    asm = assemble_direct(model, roughness=roughness, spring_forces=spring_forces)
    setup = time.perf_counter() - t0
    n_steps, dt = asm.run.n_steps, asm.run.dt
    compile_time = ensure_compiled(run_direct, (0, 0, *asm.kernel_args()))   # before the clock
    t1 = time.perf_counter()
    bounds = np.linspace(0, n_steps, min(_N_CHUNKS, n_steps) + 1).astype(int)
    status, step = 0, n_steps
    for n0, n1 in zip(bounds[:-1], bounds[1:]):
        status, step = run_direct(int(n0), int(n1), *asm.kernel_args())
        if status != 0:
            break
        if progress is not None:
            progress(int(n1), n_steps)
    wall = time.perf_counter() - t1
    raise_for_status(status, step, asm.x, dt, asm.run.force_limit, model.contact,
                     asm.geometry, "direct time integration")
    out = asm.out
    if not all(np.all(np.isfinite(a)) for a in (out.force, out.xi_wheel, out.xi_rail)):
        raise NumericalInstabilityError(
            f"the direct time integration produced non-finite values; reduce the time step "
            f"(Run.time_step = {dt:g} s), e.g. to {dt / 2:.2g} s")
    ds = make_dataset(model, asm.x, dt, out.force, out.xi_wheel, out.xi_rail,
                      out.contact_length, asm.contact.xp, out.springs if spring_forces else None,
                      greens_time=0.0, wall_time=wall, x_impact=asm.run.x_impact,
                      static_wheel=float(out.xi_wheel0[0]), compile_time=compile_time)
    ds.attrs["solver"] = "direct"
    ds.attrs["setup_time_s"] = float(setup)
    return ds
