"""The periodic steady state of a group of round wheels (a vehicle on the discrete track).

The group of round wheels at fixed offsets rolling at constant speed settles, like one
wheel (:mod:`wheelrail.solvers.steady`), into a response that repeats with every sleeper
bay: every wheel's force and displacements are periodic in the bay, each at its own phase
(wheel j stands rel_j from the wheel with the main flat, whose position x gives the phase).
:func:`compute_group_steady_state` marches the group kernel (:func:`wheelrail.core.group.
run_group`) from static equilibrium bay by bay until the forces of every wheel in the last
bay repeat the bay before within the tolerance, and builds the reference a run starts from:

* the rail at each wheel from the periodic past of every wheel's force
  (:func:`wheelrail.core.group.reference_group_rail`, the cross terms included);
* the vehicle's periodic state: (I - Phi^N) x = x_rest, solved as the correction of the
  march's own end state of least norm.  With the preload frame the matrix is regular and
  this is the exact periodic solution, as for one wheel; a bogie frame's pitch with its
  wheels is a rigid-body mode of the vehicle alone (restrained only by the track), which
  the matrix cannot fix and which the march, on the track, has found.

One more bay of the kernel from that reference checks it (``consistency``), as for one
wheel.  The result is a :class:`~wheelrail.solvers.steady.SteadyState` over
(phase, wheel), with each wheel's static position in ``wheel_positions``; it is cached as
one wheel's is, keyed by the vehicle too.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from ..assembly.assemble import compile_note
from ..assembly.group import GroupAssembly, assemble_group
from ..core.group import periodic_vehicle, reference_group_rail, run_group
from ..core.jit import ensure_compiled
from ..errors import NumericalInstabilityError
from ..model.parameters import Model
from ..plan.checks import raise_for_status
from ..plan.runplan import RunPlan
from ..track.greens import MovingGreens
from ..core.records import GroupHistory
from .steady import (MAX_BAYS, SETTLE_DISPLACEMENT, SETTLE_FORCE, SETTLE_TIME, SteadyState,
                     steady_setup, steady_state)

__all__ = ["compute_group_steady_state", "steady_for", "group_history"]

_AREA = ("contact_area", "peak_pressure")
#: singular values of I - Phi^N below this share of the largest belong to a rigid-body
#: mode of the vehicle (the bogie's pitch with its wheels: 1.9e-11 of it at 100 km/h; the
#: elastic modes' smallest is 1.8e-3 of it) and are left to the march
RIGID_MODE_RCOND = 1e-7


def _bay_out(asm: GroupAssembly, n: int):
    """Fresh outputs of one bay of the group kernel."""
    n_w = asm.out.force.shape[1]
    z = np.zeros((n, n_w))
    o = asm.out
    return o._replace(force=z.copy(), xi_wheel=z.copy(), xi_rail=z.copy(),
                      contact_length=z.copy(),
                      contact_area=np.zeros((n if o.contact_area.shape[0] else 0, n_w)),
                      peak_pressure=np.zeros((n if o.peak_pressure.shape[0] else 0, n_w)),
                      springs=np.zeros((0, o.springs.shape[1])),
                      xi_wheel0=np.zeros(n_w), state=np.zeros_like(o.state))


def _step(asm: GroupAssembly, model: Model, run, hist, out, x):
    """One bay of the group kernel, its status turned into the error it means."""
    status, step, _ = run_group(run, asm.track, asm.vehicle, asm.group, asm.contact, asm.wss,
                                asm.profiles, asm.roughnesses, hist, out)
    raise_for_status(status, step, x, run.dt, run.force_limit, model.contact, asm.geometry,
                     "steady-state computation", preload=float(model.wheel.preload))


def _reference(asm: GroupAssembly, F, x_end, P: float):
    """Rail and vehicle displacements of the periodic forces F (n, n_wheels) from their past
    steps, the vehicle's state corrected to the periodic one (module docstring)."""
    n, n_w = F.shape
    run0 = asm.run._replace(x_start=0.0, n_steps=n)
    rail = np.empty((n, n_w))
    reference_group_rail(run0, asm.track, asm.group, np.ascontiguousarray(F), rail)
    u = np.ascontiguousarray(F - P)
    wheel = np.empty((n, n_w))
    x_rest = periodic_vehicle(asm.vehicle, u, np.zeros_like(x_end), wheel)
    A = np.eye(len(x_end)) - np.linalg.matrix_power(asm.vehicle.Phi, n)
    # a rigid-body mode's singular value is ~1e-11 of the largest, the others above 1e-3
    x_per = x_end + np.linalg.lstsq(A, x_rest - A @ x_end, rcond=RIGID_MODE_RCOND)[0]
    periodic_vehicle(asm.vehicle, u, x_per, wheel)
    return rail, wheel


def compute_group_steady_state(model: Model, greens: MovingGreens, *, tolerance: float,
                               plan: RunPlan | None = None) -> SteadyState:
    """The periodic steady state of the model's group of round wheels (module docstring).

    Parameters
    ----------
    model : Model
        A checked model of several wheels; its flat and irregularities do not enter.
    greens : MovingGreens
        With the vehicle's offsets, at the steady grid's step.
    tolerance : float, N
    plan : RunPlan, optional
        A steady start's plan of the run (only its step, steps per bay and impact position
        are read).

    Raises
    ------
    NumericalInstabilityError
        The march diverged or did not settle within MAX_BAYS bays.
    """
    t0 = time.perf_counter()
    rm, plan, key = steady_setup(model, greens, tolerance, plan)
    n, L, P = plan.steps_per_bay, rm.track.sleeper_spacing, float(rm.wheel.preload)
    x = np.arange(n) * (L / n)
    asm = assemble_group(rm, greens, x=x, plan=plan)
    n_x, n_g = asm.vehicle.Phi.shape[0], asm.track.W.shape[2]
    hist = asm.state
    ensure_compiled(run_group, asm.kernel_args(), compile_note)
    prev, residual, xi_w0, st = None, math.inf, None, None
    rate, check_at = 0.5, 1
    for b in range(MAX_BAYS):
        out = _bay_out(asm, n)
        run = asm.run._replace(x_start=b * L, n_steps=n)
        _step(asm, rm, run, hist, out, x + b * L)
        F = out.force.copy()
        if b == 0:
            xi_w0 = out.xi_wheel0.copy()
        if prev is not None:
            res = float(np.max(np.abs(F - prev)))
            if math.isfinite(residual) and residual > 0:
                rate = min(max(res / residual, 0.05), 0.95)
            residual = res
            if residual <= tolerance and b >= check_at:
                st = _sweep(asm, rm, F, out.state[:n_x].copy(), xi_w0, key, (b + 1) * L,
                            residual, P)
                if st.consistency <= tolerance:
                    break
                more = math.log(tolerance / st.consistency) / math.log(rate)
                check_at = b + max(1, int(math.ceil(more)))
                st = None
        prev = F
        past = np.ascontiguousarray(np.concatenate([hist.pre_force, F.T], axis=1)[:, -n_g:])
        hist = hist._replace(pre_force=past, state=out.state[:n_x].copy(),
                             inputs=out.state[n_x:].copy(), xi_wheel0=xi_w0)
    else:
        raise NumericalInstabilityError(
            f"the round wheels' response did not settle into a periodic steady state within "
            f"{MAX_BAYS} sleeper bays (the last bay repeats the one before within "
            f"{residual:.3g} N, tolerance {tolerance:g} N); start from static equilibrium "
            f"(Run.start = \"static\", --start static) or check the damping of track, wheel "
            f"and vehicle")
    return dataclasses.replace(st, compute_time=time.perf_counter() - t0)


def _sweep(asm: GroupAssembly, rm: Model, F, x_end, xi_w0, key, distance, residual,
           P) -> SteadyState:
    """The reference of the periodic forces F and one bay of the kernel from it: the
    steady state with its consistency."""
    n, n_w = F.shape
    rail, wheel = _reference(asm, F, x_end, P)
    L = rm.track.sleeper_spacing
    st = SteadyState(float(rm.run.speed), float(asm.run.dt), n, float(L), F, F, F, F, F,
                     rail, wheel, float(xi_w0[asm.group.main]), residual, math.inf, distance,
                     0.0, key, wheel_positions=xi_w0)
    out = _bay_out(asm, n)
    run = asm.run._replace(x_start=0.0, n_steps=n)
    hist = group_history(st, 0, asm.vehicle.Phi.shape[0], settle=False)
    _step(asm, rm, run, hist, out, np.arange(n) * (L / n))
    area = {a: getattr(out, a).copy() if getattr(out, a).shape[0] else None for a in _AREA}
    return SteadyState(st.speed, st.dt, n, st.sleeper_spacing, F, out.force.copy(),
                       out.xi_wheel.copy(), out.xi_rail.copy(), out.contact_length.copy(),
                       rail, wheel, st.xi_wheel0, residual,
                       float(np.max(np.abs(out.force - F))), distance, 0.0, key,
                       wheel_positions=xi_w0, **area)


def steady_for(model: Model, greens: MovingGreens, cache=True, *,
               plan: RunPlan | None = None) -> SteadyState:
    """The steady state of the model's wheel or group of wheels: remembered, cached or
    computed (:func:`wheelrail.solvers.steady.steady_state`, with
    :func:`compute_group_steady_state` for several wheels).

    Parameters
    ----------
    model : Model
    greens : MovingGreens
    cache : bool or path
    plan : RunPlan, optional
    """
    compute = None if model.vehicle.is_single else compute_group_steady_state
    return steady_state(model, greens, cache, plan=plan, compute=compute)


def group_history(steady: SteadyState, phase0: int, n_states: int, settle_after: int = 0,
                  settle: bool = True) -> GroupHistory:
    """The group kernel's history record of a run whose step 0 is at phase ``phase0``
    (:meth:`SteadyState.history` for several wheels).

    Parameters
    ----------
    steady : SteadyState
        The group's steady state.
    phase0 : int
    n_states : int
        States of the vehicle's discretisation.
    settle_after : int
    settle : bool
    """
    n_w = steady.force.shape[1]
    return GroupHistory(
        pre_force=np.zeros((n_w, 0)), state=np.zeros(n_states), inputs=np.zeros(n_w),
        ref_force=np.ascontiguousarray(steady.force),
        ref_input=np.ascontiguousarray(steady.force - steady.key["preload"]),
        ref_rail=np.ascontiguousarray(steady.rail_history),
        ref_wheel=np.ascontiguousarray(steady.wheel_history),
        phase0=int(phase0) % steady.steps_per_bay,
        xi_wheel0=np.asarray(steady.wheel_positions, dtype=float),
        settle_force=SETTLE_FORCE if settle else -1.0, settle_disp=SETTLE_DISPLACEMENT,
        settle_steps=max(1, int(round(SETTLE_TIME / steady.dt))),
        settle_after=int(settle_after))
