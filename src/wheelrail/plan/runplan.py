"""The run plan: a run's start, time step, positions and stepped span, computed once.

:func:`plan_run` derives from a model everything about *when and where* its run goes: the
start it takes and why (:func:`wheelrail.plan.timeline.uses_steady_start`), the time step
(:func:`~wheelrail.plan.timeline.run_time_step`), the steps per sleeper bay of the steady
start's grid (:func:`~wheelrail.plan.timeline.steps_per_bay`), the impact position and the
wheel-centre positions (:func:`~wheelrail.plan.timeline.run_positions`) and the steps the
kernel must march (:func:`stepped_range`).  The solvers compute one :class:`RunPlan` per run
and hand it down to the checks, the assembly, the start (:mod:`wheelrail.solvers.start`),
the track loads and the results, which read it instead of deriving it again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..contact.rules import window_half_length
from ..core.profile import KIND_NONE, window_half_angle
from ..model.flats import angle_scale, flat_geometry
from ..model.parameters import Model, Start
from .timeline import grid_time_step, static_grid, steady_grid, steps_per_bay, uses_steady_start

__all__ = ["RunPlan", "plan_run", "stepped_range", "extra_flat_arrays", "ENTRY_MARGIN",
           "ROUGHNESS_TABLE_NOTE"]

#: steps the steady start marches before a flat can first touch (the kernel's run-up)
ENTRY_MARGIN = 2

#: why an explicit roughness table (``roughness=`` of the solvers) gets the static start
ROUGHNESS_TABLE_NOTE = ("an explicit roughness table (roughness=) is not periodic over a "
                       "sleeper bay: the run starts from static equilibrium run_in before "
                       "the impact position")


@dataclass(frozen=True, eq=False)
class RunPlan:
    """When and where a run goes, computed once from its model (:func:`plan_run`).

    Attributes
    ----------
    model : Model
        The model the plan is for, as it runs: the given one, with the static start where
        an explicit roughness table rules out the steady one.
    start : Start
        The start the run takes (``Start.STEADY`` or ``Start.STATIC``).
    note : str
        Why the static start replaces the steady one that was asked for ("" otherwise).
    dt : float, s
        The time step of the run (:func:`wheelrail.plan.timeline.run_time_step`).
    steps_per_bay : int or None
        Steps N of a sleeper bay on the steady start's grid (None for the static start).
    x_impact : float, m
        Where phi = 0: ``Run.impact_position`` sleeper bays from x = 0.
    n_steps : int
        Wheel-centre positions of the run, one per time step.
    spacing : float, m
        Distance between two positions: L_S / N (steady) or v ``Run.time_step`` (static).
    first_index : int or None
        Steady start: the grid index k0 of the first position (x = k h); None for static.
    x_start : float, m
        The first position.
    run_in, run_out : float, m
        The run's stretch before and after ``x_impact`` (``Run.run_in``, ``Run.run_out``).
    """

    model: Model
    start: Start
    note: str
    dt: float
    steps_per_bay: int | None
    x_impact: float
    n_steps: int
    spacing: float
    first_index: int | None
    x_start: float
    run_in: float
    run_out: float

    @classmethod
    def of(cls, model: Model, roughness=None) -> RunPlan:
        """The plan of a run of ``model`` (:func:`plan_run`).

        Parameters
        ----------
        model : Model
        roughness : tuple (x0, dx, values), optional
            An explicit roughness table of the run.
        """
        return plan_run(model, roughness)

    @property
    def steady(self) -> bool:
        """Whether the run starts from the periodic steady state."""
        return self.start is Start.STEADY

    @property
    def x_end(self) -> float:
        """The last wheel-centre position [m] (``x[-1]``, without building ``x``)."""
        if self.first_index is not None:
            return float((self.first_index + self.n_steps - 1) * self.spacing)
        return float(self.x_start + self.spacing * (self.n_steps - 1))

    @cached_property
    def x(self) -> np.ndarray:
        """The wheel-centre positions [m], shape (n_steps,) (built on first use)."""
        if self.first_index is not None:
            return np.arange(self.first_index, self.first_index + self.n_steps) * self.spacing
        return self.x_start + self.spacing * np.arange(self.n_steps)

    @property
    def window(self) -> float:
        """The largest abs(x') [m] at which the contact reads the wheel profile
        (:func:`wheelrail.contact.rules.window_half_length`)."""
        return window_half_length(self.model.contact)

    @cached_property
    def stepped(self) -> tuple[int, int]:
        """The steps the kernel marches: ``first`` and ``last`` (one past the last) of
        :func:`stepped_range` for the steady start, (0, n_steps) for the static one."""
        if not self.steady:
            return 0, self.n_steps
        return stepped_range(self.model, self.x)


def plan_run(model: Model, roughness=None) -> RunPlan:
    """The plan of a run of ``model``: its start, time step, positions and stepped span.

    Parameters
    ----------
    model : Model
        A model (sized and checked by the solvers; the plan itself builds no array).
    roughness : tuple (x0, dx, values), optional
        An explicit roughness table of the run: it is not periodic over a bay, so the run
        starts from static equilibrium (``RunPlan.model`` then has ``Run.start = "static"``).

    Returns
    -------
    RunPlan
    """
    steady, note = uses_steady_start(model)
    if roughness is not None and steady:
        steady, note = False, ROUGHNESS_TABLE_NOTE
        model = model.replace(start="static")
    r = model.run
    x_impact = r.impact_position * model.track.sleeper_spacing
    if steady:
        n = steps_per_bay(model)
        k0, n_steps, h = steady_grid(model, n)
        return RunPlan(model, Start.STEADY, note, grid_time_step(model, n), n, x_impact,
                       n_steps, h, k0, float(k0 * h), float(r.run_in), float(r.run_out))
    x0, h, n_steps = static_grid(model)
    return RunPlan(model, Start.STATIC, note, float(r.time_step), None, x_impact, n_steps, h,
                   None, float(x0), float(r.run_in), float(r.run_out))


def extra_flat_arrays(model: Model):
    """The extra flats of ``model`` as kernel arrays on the reduced wheel.

    Parameters
    ----------
    model : Model

    Returns
    -------
    kinds : ndarray (n_f,), int64
    depths : ndarray (n_f,), m
    half_angles : ndarray (n_f,), rad
    angles : ndarray (n_f,), rad
    scales : ndarray (n_f,)
        Each flat's angle scale under the main flat's mapping
        (:func:`wheelrail.model.flats.angle_scale`).  See
        :func:`wheelrail.core.profile.extra_flats_below`.
    """
    extra = model.irregularities.extra_flats
    reduced = model.contact.reduced_wheel
    R = model.wheel.radius
    geoms = [flat_geometry(ef.flat, R, reduced=reduced) for ef in extra]
    return (np.array([g.code for g in geoms], dtype=np.int64),
            np.array([g.depth for g in geoms], dtype=float),
            np.array([g.half_angle for g in geoms], dtype=float),
            np.array([ef.wrapped_angle for ef in extra], dtype=float),
            np.array([angle_scale(ef.flat, R, reduced, model.flat.mapping) for ef in extra],
                     dtype=float))


def stepped_range(model: Model, x) -> tuple[int, int]:
    """Which steps of a steady start must be time-stepped: ``first`` (ENTRY_MARGIN steps
    before any flat can touch) and ``last`` (one past the last step at which one can; the
    run may stop once settled after it).  Both len(x) when no flat touches.

    The rule of when a flat can touch is the kernels' (|phi - theta_k| wrapped below
    :func:`wheelrail.core.profile.window_half_angle`, as in
    :func:`~wheelrail.core.profile.flat_in_window`); the solvers share this function
    through :attr:`RunPlan.stepped`.

    Parameters
    ----------
    model : Model
    x : ndarray (n,), m
        Wheel-centre positions of the run.
    """
    x = np.asarray(x, dtype=float)
    reduced = model.contact.reduced_wheel
    geom = flat_geometry(model.flat, model.wheel.radius, reduced=reduced)
    kinds, _, half_angles, angles, scales = extra_flat_arrays(model)
    scale = angle_scale(model.flat, model.wheel.radius, reduced)
    phi = ((x - model.run.impact_position * model.track.sleeper_spacing)
           * (1.0 / model.wheel.radius))      # as the kernels: (x - x_impact) angle_rate
    a = window_half_length(model.contact)
    mask = np.zeros(len(x), dtype=bool)
    for kind, half, theta, s in [(geom.code, geom.half_angle, 0.0, scale),
                                 *zip(kinds, half_angles, angles, scales)]:
        if kind != KIND_NONE:
            d = np.abs((phi - theta + math.pi) % (2.0 * math.pi) - math.pi)
            if s != 1.0:                    # the mapped angle (core.profile.mapped_angle)
                d = np.minimum(d * s, math.pi)
            mask |= d < window_half_angle(float(half), a, float(geom.radius))
    touch = np.flatnonzero(mask)
    if touch.size == 0:
        return len(x), len(x)
    return max(0, int(touch[0]) - ENTRY_MARGIN), int(touch[-1]) + 1
