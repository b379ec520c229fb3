"""How a run starts: one strategy object per start, for the fast and the direct solver.

A run starts either from static equilibrium (:class:`StaticStart`) or from the periodic
steady state of the round wheel (:class:`SteadyStart`, :mod:`wheelrail.solvers.steady`);
its plan (:attr:`wheelrail.plan.runplan.RunPlan.start`) says which, and :func:`start_for`
gives the strategy of a plan, as ``scipy.integrate`` maps a method to its class.  A strategy
holds the whole contract of its start (:class:`StartStrategy`): how the kernel's initial
state or history is built, how the steps the kernel did not march are filled in, and what
the result records about the start.  The solvers ask it and never branch on the start.
"""

from __future__ import annotations

import dataclasses
from functools import cached_property

import numpy as np

from ..contact.winkler import bedding_spring_forces, round_profile_values
from ..assembly.assemble import Assembly, assemble_direct, assemble_fast, continue_direct
from ..assembly.group import assemble_group
from ..model.parameters import Model, Start
from ..plan.checks import direct_start_range
from ..plan.runplan import RunPlan, plan_run
from ..track.greens import MovingGreens
from .steady import SteadyState, round_model
from .steady_group import group_history, steady_for

__all__ = ["StartStrategy", "StaticStart", "SteadyStart", "STARTS", "start_for",
           "assemble_steady", "assemble_steady_group", "fill_steady", "DIRECT_SETTLE_TIME"]

#: travel time [s] of round-wheel rolling before the steady start's first step in the
#: direct solver: the fast solver's steady states converge to 0.01 N within 0.13-0.4 s at
#: 20-200 km/h
DIRECT_SETTLE_TIME = 0.4


class StartStrategy:
    """The contract of a start: what a solver asks of it.

    A start is made for one run's plan (``start_for(plan)``).  The fast solver asks it for
    the kernel's inputs (:meth:`assemble_fast`), lets the kernel march
    ``asm.run.n_steps`` steps from ``asm.first`` and hands back how many it did to
    :meth:`finish_fast`, which fills the rest of the output; :meth:`attrs` says in the
    result how the run started.  The direct solver asks for the first stage's inputs
    (:meth:`assemble_direct`, marched from step 0), then for a second stage that goes on from
    its state (:meth:`continue_direct`, marched from step 1; None when there is none) and
    for the joined output and its attributes (:meth:`finish_direct`).  :attr:`direct_steps`
    is the steps of both stages together (for progress reports).

    Parameters
    ----------
    plan : RunPlan
        The run's plan (:func:`wheelrail.plan.runplan.plan_run`).
    """

    #: the setting this strategy serves
    kind: Start = Start.STATIC
    #: the steady state the run starts from (None: the static start)
    steady: SteadyState | None = None

    def __init__(self, plan: RunPlan):
        self.plan = plan

    # ----------------------------------------------------------------- fast solver
    def assemble_fast(self, greens: MovingGreens, *, roughness=None,
                      spring_forces: bool = False, cache=True) -> Assembly:
        """The fast kernel's inputs of the run.

        Parameters
        ----------
        greens : MovingGreens
        roughness : tuple (x0, dx, values), optional
            An explicit roughness table (only with the static start).
        spring_forces : bool
        cache : bool or path
            Where a steady state is cached (:func:`wheelrail.solvers.steady.steady_state`).
        """
        raise NotImplementedError

    def finish_fast(self, asm: Assembly, n_done: int) -> None:
        """Fill the output of ``asm`` that the kernel's ``n_done`` steps did not compute.

        Parameters
        ----------
        asm : Assembly
            From :meth:`assemble_fast`, after the kernel ran.
        n_done : int
        """

    def attrs(self, n_done: int) -> dict:
        """What the fast solver's result records about the start (``start``,
        ``time_step``, ...).

        Parameters
        ----------
        n_done : int
            Steps the kernel computed.
        """
        raise NotImplementedError

    # ----------------------------------------------------------------- direct solver
    @property
    def direct_steps(self) -> int:
        """Steps the direct kernel marches in all stages."""
        return self.plan.n_steps

    def assemble_direct(self, *, roughness=None, spring_forces: bool = False,
                        readout=None) -> Assembly:
        """The direct kernel's inputs of the first stage.

        Parameters
        ----------
        roughness : tuple (x0, dx, values), optional
        spring_forces : bool
        readout : (D, V), optional
            Loads at fixed points to record (:func:`wheelrail.assembly.assemble.assemble_direct`).
        """
        raise NotImplementedError

    def continue_direct(self, before: Assembly, *, spring_forces: bool = False):
        """The direct kernel's inputs of the second stage (None: there is none).

        Parameters
        ----------
        before : Assembly
            The first stage, after the kernel ran.
        spring_forces : bool
        """
        return None

    def finish_direct(self, first: Assembly, then: Assembly | None,
                      spring_forces: bool = False) -> tuple[Assembly, dict]:
        """The run's output over the plan's positions and the attributes of the start.

        Parameters
        ----------
        first, then : Assembly
            The stages, after the kernel ran.
        spring_forces : bool

        Returns
        -------
        Assembly
            Its ``out`` over ``plan.x``.
        dict
            ``start``, ``time_step`` [s] and the start's own attributes.
        """
        raise NotImplementedError

    def _note(self, attrs: dict) -> dict:
        if self.plan.note:
            attrs["start_note"] = self.plan.note
        return attrs


class StaticStart(StartStrategy):
    """From static equilibrium under the preload ``run_in`` before the impact position:
    the fast kernel from a history of constant force P, the direct one from the static
    finite-element deflection (:mod:`wheelrail.solvers.direct`)."""

    kind = Start.STATIC

    def assemble_fast(self, greens: MovingGreens, *, roughness=None,
                      spring_forces: bool = False, cache=True) -> Assembly:
        """The fast kernel's inputs from the static history (see :class:`StartStrategy`).

        Parameters
        ----------
        greens : MovingGreens
        roughness : tuple (x0, dx, values), optional
        spring_forces : bool
        cache : bool or path
            Not used.
        """
        p = self.plan
        if not p.model.vehicle.is_single:
            return assemble_group(p.model, greens, roughness=roughness,
                                  spring_forces=spring_forces, plan=p)
        return assemble_fast(p.model, greens, roughness=roughness,
                             spring_forces=spring_forces, plan=p)

    def attrs(self, n_done: int) -> dict:
        """``start = "static"``, ``time_step`` [s] and ``start_note`` (see
        :class:`StartStrategy`).

        Parameters
        ----------
        n_done : int
        """
        return self._note(dict(start="static", time_step=float(self.plan.model.run.time_step)))

    def assemble_direct(self, *, roughness=None, spring_forces: bool = False,
                        readout=None) -> Assembly:
        """The direct kernel's inputs of the whole run (see :class:`StartStrategy`).

        Parameters
        ----------
        roughness : tuple (x0, dx, values), optional
        spring_forces : bool
        readout : (D, V), optional
        """
        p = self.plan
        return assemble_direct(p.model, roughness=roughness, spring_forces=spring_forces,
                               readout=readout, plan=p)

    def finish_direct(self, first: Assembly, then: Assembly | None,
                      spring_forces: bool = False) -> tuple[Assembly, dict]:
        """The one stage as it ran (see :class:`StartStrategy`).

        Parameters
        ----------
        first, then : Assembly
        spring_forces : bool
        """
        return first, self._note(dict(start="static", time_step=float(first.run.dt)))


class SteadyStart(StartStrategy):
    """From the periodic steady state of the round wheel.

    The fast solver reads the steady state (:func:`wheelrail.solvers.steady.steady_state`)
    and marches only the plan's stepped span (:func:`assemble_steady`, :func:`fill_steady`).
    The direct solver reaches it by rolling: a round wheel from static equilibrium above a
    sleeper :data:`DIRECT_SETTLE_TIME` of travel before the span's first step (the first
    stage), the model's wheel from there on (the second).

    Parameters
    ----------
    plan : RunPlan
    steady : SteadyState, optional
        The steady state to start from (default: remembered, cached or computed).
    """

    kind = Start.STEADY

    def __init__(self, plan: RunPlan, steady: SteadyState | None = None):
        super().__init__(plan)
        self.steady = steady
        self._h = plan.spacing
        self._k0 = plan.first_index
        self._k_sw = plan.first_index + plan.stepped[0]   # where the model's wheel takes over
        self._k_end = plan.first_index + plan.n_steps - 1

    def assemble_fast(self, greens: MovingGreens, *, roughness=None,
                      spring_forces: bool = False, cache=True) -> Assembly:
        """The fast kernel's inputs from the steady state (see :class:`StartStrategy`).

        Parameters
        ----------
        greens : MovingGreens
        roughness : tuple (x0, dx, values), optional
            Not allowed with this start (the plan gives the static one then).
        spring_forces : bool
        cache : bool or path
        """
        p = self.plan
        if self.steady is None:
            self.steady = steady_for(p.model, greens, cache=cache, plan=p)
        if not p.model.vehicle.is_single:
            return assemble_steady_group(p.model, greens, self.steady,
                                         spring_forces=spring_forces, plan=p)
        return assemble_steady(p.model, greens, self.steady, spring_forces=spring_forces,
                               plan=p)

    def finish_fast(self, asm: Assembly, n_done: int) -> None:
        """Fill the unstepped output from the steady state (:func:`fill_steady`).

        Parameters
        ----------
        asm : Assembly
        n_done : int
        """
        fill_steady(asm, self.steady, n_done)

    def attrs(self, n_done: int) -> dict:
        """``start = "steady"``, ``time_step`` [s], the steady state's ``steady_*``, a
        ``time_step_note`` and ``stepped_steps`` (see :class:`StartStrategy`).

        Parameters
        ----------
        n_done : int
        """
        st, p = self.steady, self.plan
        attrs = dict(start="steady", time_step=float(p.dt))
        attrs.update(st.attrs())
        attrs["time_step_note"] = (
            f"the steady start steps at dt = L_S / (v N) = {st.dt:.10g} s "
            f"(N = {st.steps_per_bay} steps per sleeper bay), the largest step not above "
            f"Run.time_step = {p.model.run.time_step:g} s that makes a bay a whole number of "
            f"steps")
        self._note(attrs)
        attrs["stepped_steps"] = int(n_done)
        return attrs

    @property
    def direct_steps(self) -> int:
        """Steps of the rolling and of the run from the take-over on."""
        return (self._k_sw - self._roll_start) + (self._k_end - self._k_sw + 1)

    @cached_property
    def _roll_start(self) -> int:
        """Grid index at which the direct solver's round wheel starts rolling."""
        p = self.plan
        x_a = direct_start_range(p.model, self._k_sw * self._h,
                                 DIRECT_SETTLE_TIME * p.model.run.speed)
        return int(round(x_a / self._h))

    def assemble_direct(self, *, roughness=None, spring_forces: bool = False,
                        readout=None) -> Assembly:
        """The round wheel's rolling up to the take-over (see :class:`StartStrategy`).

        Parameters
        ----------
        roughness : tuple (x0, dx, values), optional
            Not allowed with this start.
        spring_forces : bool
            Not used (the rolling's spring forces follow from its displacements).
        readout : (D, V), optional
        """
        p, h = self.plan, self._h
        return assemble_direct(round_model(p.model), x=np.arange(self._roll_start, self._k_sw) * h,
                               readout=readout, plan=p)

    def continue_direct(self, before: Assembly, *, spring_forces: bool = False) -> Assembly:
        """The model's wheel from the last rolling position on (see :class:`StartStrategy`).

        Parameters
        ----------
        before : Assembly
        spring_forces : bool
        """
        p, h = self.plan, self._h
        return continue_direct(p.model, before, np.arange(self._k_sw - 1, self._k_end + 1) * h,
                               spring_forces=spring_forces, plan=p)

    def finish_direct(self, first: Assembly, then: Assembly | None,
                      spring_forces: bool = False) -> tuple[Assembly, dict]:
        """The rolling steps before the take-over, then the model's (see
        :class:`StartStrategy`); ``steady_residual_N`` says how far the last rolled bay
        repeats the one before.

        Parameters
        ----------
        first, then : Assembly
        spring_forces : bool
        """
        p = self.plan
        ra, oa = first.out, then.out
        k_a = self._k_sw - len(first.x)
        n_roll = min(p.stepped[0], p.n_steps)
        i_roll = np.arange(self._k0, self._k0 + n_roll) - k_a
        i_on = np.arange(self._k0 + n_roll, self._k_end + 1) - (self._k_sw - 1)

        def join(a, b):
            return np.concatenate([a[i_roll], b[i_on]])

        springs = oa.springs
        if spring_forces:
            base = round_profile_values(then.contact.xp, then.profile.radius)
            delta = (ra.xi_wheel - ra.xi_rail)[i_roll, 0]     # the one wheel
            springs = np.concatenate([bedding_spring_forces(delta, base, then.contact.kdx),
                                      oa.springs[i_on]])
        out = oa._replace(
            force=join(ra.force, oa.force), xi_wheel=join(ra.xi_wheel, oa.xi_wheel),
            xi_rail=join(ra.xi_rail, oa.xi_rail),
            contact_length=join(ra.contact_length, oa.contact_length), springs=springs,
            xi_wheel0=ra.xi_wheel0,
            contact_area=(join(ra.contact_area, oa.contact_area) if oa.contact_area.shape[0]
                          else oa.contact_area),
            peak_pressure=(join(ra.peak_pressure, oa.peak_pressure)
                           if oa.peak_pressure.shape[0] else oa.peak_pressure),
            track_loads=(join(ra.track_loads, oa.track_loads) if ra.track_loads.shape[0]
                         else oa.track_loads))
        n, Fr = p.steps_per_bay, ra.force[:, 0]
        residual = (float(np.max(np.abs(Fr[-n:] - Fr[-2 * n:-n]))) if len(Fr) >= 2 * n
                    else float("inf"))
        attrs = dict(start="steady", time_step=float(first.run.dt),
                     steady_steps_per_bay=int(n), steady_residual_N=residual,
                     steady_distance_m=float(len(first.x) * self._h))
        return dataclasses.replace(then, out=out, x=p.x, first=0), attrs


#: the strategy of each start, as ``scipy.integrate`` keeps one class per method
STARTS = {Start.STATIC: StaticStart, Start.STEADY: SteadyStart}


def start_for(plan: RunPlan, steady: SteadyState | None = None) -> StartStrategy:
    """The strategy of the start that ``plan`` takes.

    Parameters
    ----------
    plan : RunPlan
    steady : SteadyState, optional
        With the steady start: the steady state to start from (default: remembered,
        cached or computed when the fast solver assembles).
    """
    if plan.steady:
        return SteadyStart(plan, steady)
    return StaticStart(plan)


def assemble_steady(model: Model, greens: MovingGreens, steady: SteadyState, *,
                    spring_forces: bool = False, plan: RunPlan | None = None) -> Assembly:
    """The fast kernel's inputs for a run that starts from ``steady``.

    The output covers the plan's positions; the kernel steps from ENTRY_MARGIN steps
    before the first flat can touch (``Assembly.first``, the plan's stepped span) and may
    stop once the run has settled after the last one.

    Parameters
    ----------
    model : Model
        A checked model with the steady start.
    greens : MovingGreens
    steady : SteadyState
        For this model and table (:func:`wheelrail.solvers.steady.steady_state`).
    spring_forces : bool
    plan : RunPlan, optional
        The run's plan (default :func:`wheelrail.plan.runplan.plan_run` of ``model``).
    """
    plan = plan_run(model) if plan is None else plan
    x = plan.x
    asm = assemble_fast(model, greens, spring_forces=spring_forces, contour=True, plan=plan)
    first, last = plan.stepped
    phase0 = int(steady.phases(x[:1])[0]) + first
    hist = steady.history(phase0, settle_after=last - first, settle=last < len(x))
    run = asm.run._replace(n_steps=int(len(x) - first),
                           x_start=float(x[first]) if first < len(x) else float(x[-1]))
    return Assembly(run=run, track=asm.track, wheel=asm.wheel, contact=asm.contact,
                    profile=asm.profile, roughness=asm.roughness, out=asm.out, state=hist,
                    x=x, geometry=asm.geometry, first=first)


def assemble_steady_group(model: Model, greens: MovingGreens, steady: SteadyState, *,
                          spring_forces: bool = False, plan: RunPlan | None = None):
    """The group kernel's inputs for a run of several wheels that starts from ``steady``
    (:func:`assemble_steady` for a vehicle; the stepped span is the main flat's).

    Parameters
    ----------
    model : Model
    greens : MovingGreens
    steady : SteadyState
        The group's (:func:`wheelrail.solvers.steady.steady_state`).
    spring_forces : bool
    plan : RunPlan, optional
    """
    plan = plan_run(model) if plan is None else plan
    x = plan.x
    first, last = plan.stepped
    asm = assemble_group(model, greens, spring_forces=spring_forces, contour=True, plan=plan,
                         first=first)
    phase0 = int(steady.phases(x[:1])[0]) + first
    hist = group_history(steady, phase0, asm.vehicle.Phi.shape[0], settle_after=last - first,
                         settle=last < len(x))
    return dataclasses.replace(asm, state=hist)


def fill_steady(asm: Assembly, steady: SteadyState, n_done: int) -> None:
    """Fill the output outside the kernel's steps ``first .. first + n_done - 1`` from the
    steady state (force, displacements, contact length, spring forces).

    Parameters
    ----------
    asm : Assembly
        From :func:`assemble_steady`, after the kernel ran.
    steady : SteadyState
    n_done : int
        Steps the kernel computed.
    """
    o = asm.out
    n = len(asm.x)
    idx = np.r_[0:asm.first, asm.first + n_done:n]
    if idx.size == 0:
        return
    p = steady.phases(asm.x[idx])
    o.force[idx] = steady.contact_force[p]           # both over (step or phase, wheel)
    o.xi_wheel[idx] = steady.wheel_displacement[p]
    o.xi_rail[idx] = steady.rail_displacement[p]
    o.contact_length[idx] = steady.contact_length[p]
    if o.contact_area.shape[0] and steady.contact_area is not None:
        o.contact_area[idx] = steady.contact_area[p]
        o.peak_pressure[idx] = steady.peak_pressure[p]
    if o.springs.shape[0]:
        base = round_profile_values(asm.contact.xp, asm.profile.radius)
        main = getattr(getattr(asm, "group", None), "main", 0)    # the springs' wheel
        delta = (steady.wheel_displacement - steady.rail_displacement)[p, main]
        block = 4096                                 # rows at a time: no full-size temporaries
        for k in range(0, len(idx), block):
            o.springs[idx[k:k + block]] = bedding_spring_forces(delta[k:k + block], base,
                                                                asm.contact.kdx)
    if steady.wheel_positions is None:
        o.xi_wheel0[0] = steady.xi_wheel0
    else:
        o.xi_wheel0[:] = steady.wheel_positions
