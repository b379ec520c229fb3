"""The entry of a run, the same for both solvers: the model checked, sized and planned once.

:func:`plan_checked` is the first thing :func:`wheelrail.simulate` and
:func:`wheelrail.simulate_direct` do: it refuses what is not a model, widens a default
contact window to the flats (:func:`wheelrail.plan.checks.sized_window`), runs every check
before heavy work (:func:`wheelrail.plan.checks.check_model`, which gives the run plan) and
checks the track-load points (:func:`wheelrail.plan.track_loads.track_load_spec`).
"""

from __future__ import annotations

from ..model.parameters import Model
from .checks import check_model, sized_window
from .resources import Limits
from .runplan import RunPlan
from .track_loads import track_load_spec

__all__ = ["plan_checked"]


def plan_checked(model: Model | None, solver: str, *, limits: Limits | None = None,
                 spring_forces: bool = False, roughness=None,
                 track_loads=False) -> tuple[Model, RunPlan, object]:
    """The model as it runs, its plan and its track-load points, all checked.

    Parameters
    ----------
    model : Model or None
        The model (None: the default ``Model()``).
    solver : {"fast", "direct"}
        The solver that will run it.
    limits : Limits, optional
        Memory and time limits (default :class:`~wheelrail.plan.resources.Limits`).
    spring_forces : bool
        Whether the spring forces are asked for.
    roughness : tuple (x0, dx, values), optional
        An explicit roughness table [m] at track positions [m] (the static start then).
    track_loads : bool, None or TrackLoads
        The track loads asked for (:func:`~wheelrail.plan.track_loads.track_load_spec`).

    Returns
    -------
    model : Model
        With its contact window sized to the flats.
    plan : RunPlan
    spec : TrackLoads or None
        The checked track-load points (None without track loads).

    Raises
    ------
    TypeError
        ``model`` is not a Model.
    ParameterError
        Any check before heavy work.
    """
    if model is None:
        model = Model()
    elif not isinstance(model, Model):
        name = "simulate" if solver == "fast" else "simulate_direct"
        raise TypeError(f"{name}() takes a wheelrail.Model, got {type(model).__name__}")
    model = sized_window(model)
    plan = check_model(model, limits, solver=solver, spring_forces=spring_forces,
                       roughness=roughness)
    spec = track_load_spec(track_loads, model, solver=solver, limits=limits, plan=plan)
    return model, plan, spec
