"""Discrete irregularities and the stretch a run covers.

A joint, a rail defect or a further wheel flat that the wheel meets outside the run has no
effect on it: :func:`cover_irregularities` extends the run-out to reach it (up to
:data:`MAX_EXTENDED_RUN_OUT`) or says which irregularity lies outside, and
:func:`warn_irregularities_outside` warns where the library runs a model that misses one.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

from ..errors import ParameterError, WheelrailWarning, user_stacklevel
from ..model.parameters import Model
from .runplan import RunPlan, plan_run

__all__ = ["MAX_EXTENDED_RUN_OUT", "TrackIrregularity", "discrete_irregularities", "run_stretch", "irregularities_outside", "cover_irregularities", "warn_irregularities_outside"]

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
    (wrapped to [0, 2 pi)) first hits after x_impact at x_impact + R theta (with either
    mapping of the flats, :mod:`wheelrail.model.flats`; the run-in, before x_impact, is free of
    impacts by :func:`wheelrail.model.parameters.run_in_limit`).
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
        x = x_impact + ef.wrapped_angle * model.wheel.radius
        out.append(TrackIrregularity(
            f"the impact of extra flat #{i + 1} (angle {ef.angle:.4g} rad)", x, x))
    return out


def run_stretch(model: Model, plan: RunPlan | None = None) -> tuple[float, float]:
    """First and last wheel-centre position [m] of the run (its plan's, :class:`RunPlan`).

    Parameters
    ----------
    model : Model
    plan : RunPlan, optional
        The run's plan (default :func:`wheelrail.plan.runplan.plan_run` of ``model``).
    """
    plan = plan_run(model) if plan is None else plan
    return float(plan.x_start), float(plan.x_end)


def irregularities_outside(model: Model, plan: RunPlan | None = None):
    """The discrete irregularities (:func:`discrete_irregularities`) that the run misses.

    One lies *before* the run when it ends before the run starts, *after* it when it ends
    after the run's last position (the run does not pass all of it).

    Parameters
    ----------
    model : Model
    plan : RunPlan, optional
        The run's plan (default :func:`wheelrail.plan.runplan.plan_run` of ``model``).

    Returns
    -------
    before, after : list of TrackIrregularity
    """
    items = discrete_irregularities(model)
    if not items:
        return [], []
    x0, x1 = run_stretch(model, plan)
    return [it for it in items if it.end < x0], [it for it in items if it.end > x1]


def _stretch_text(model: Model, plan: RunPlan | None = None) -> str:
    x0, x1 = run_stretch(model, plan)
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
    (:func:`wheelrail.model.parameters.run_in_limit`), so moving it is the user's choice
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


def warn_irregularities_outside(model: Model, plan: RunPlan | None = None) -> None:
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
    plan : RunPlan, optional
        The run's plan (default :func:`wheelrail.plan.runplan.plan_run` of ``model``).
    """
    before, after = irregularities_outside(model, plan)
    if before or after:
        parts = ([f"{it.name} ({it.where()}) lies before the run's start" for it in before]
                 + [f"{it.name} ({it.where()}) lies after the run's end" for it in after])
        warnings.warn(f"{'; '.join(parts)}: {_stretch_text(model, plan)}, so "
                      f"{'they have' if len(parts) > 1 else 'it has'} no effect on the result",
                      WheelrailWarning, stacklevel=user_stacklevel())
