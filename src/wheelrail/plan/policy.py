"""The run a model is planned with: its run-in, its run-out and its contact window.

Decisions that follow from the model itself, the same for the command line and a library
user who builds a model by hand:

* :func:`fit_run_in`: the run-in that no earlier impact of the extra flats falls into (an
  extra flat half a turn on hits pi R = 1.41 m before the main impact, closer than the
  default run-in of 2 m);
* :func:`cover_run`: the run-out that reaches every discrete irregularity after the run's
  end, at each impact position of a study;
* :func:`choose_window`: the contact window widened for the deepest new flat where it was
  left at its default, or checked where it was chosen.
"""

from __future__ import annotations

import math

from ..contact.rules import auto_window
from ..errors import ParameterError
from ..model.flats import Flat
from ..model.irregularities import Irregularities
from ..model.parameters import Model, Run, run_in_limit
from .checks import check_window
from .coverage import MAX_EXTENDED_RUN_OUT, cover_irregularities, discrete_irregularities

__all__ = ["MIN_FITTED_RUN_IN", "fit_run_in", "cover_run", "choose_window", "fit_track_to_vehicle"]

#: the shortest run-in [m] that :func:`fit_run_in` shortens a run-in to
MIN_FITTED_RUN_IN = 0.1


def fit_run_in(model_or_flat, wheel_radius: float | None = None, irregularities=None, *,
               run_in: float | None = None) -> float:
    """The run-in [m] that no flat impact falls into: ``run_in`` where it fits, else shortened
    for the extra flats.

    A run-in ends at the impact position, so the last impacts of the flats before it must
    lie before its start (:func:`wheelrail.model.parameters.run_in_limit`).  Where
    ``run_in`` is longer than that limit and the extra flats set it (an extra flat 1.4 m
    after the main one leaves 2 pi R - 1.4 m - 0.5 m = 0.93 m on a wheel of R = 0.45 m),
    the run-in is the longest whole number of decimetres within the limit (0.9 m), at
    least :data:`MIN_FITTED_RUN_IN`.

    Parameters
    ----------
    model_or_flat : Model or Flat
        The model (its own run-in is not used), or its main flat.
    wheel_radius : float, m
        True wheel radius R (with a Flat).
    irregularities : Irregularities, optional
        Extra flats (with a Flat).
    run_in : float, m, optional
        The run-in wanted (default: that of :class:`~wheelrail.model.parameters.Run`, 2 m).

    Returns
    -------
    float, m
        ``run_in`` when no impact falls into it, else the shortened run-in.

    Raises
    ------
    ParameterError
        The main flat alone leaves less than ``run_in`` (the wheel is too small for it;
        shortening for extra flats does not apply), or the extra flats leave less than
        :data:`MIN_FITTED_RUN_IN`.
    """
    if isinstance(model_or_flat, Model):
        flat, radius = model_or_flat.flat, model_or_flat.wheel.radius
        irr = model_or_flat.irregularities
    else:
        flat, radius = model_or_flat, float(wheel_radius)
        irr = Irregularities() if irregularities is None else irregularities
    wanted = Run.__dataclass_fields__["run_in"].default if run_in is None else float(run_in)
    limit = run_in_limit(flat, radius, irr)
    if wanted <= limit:
        return wanted
    one_turn = run_in_limit(flat, radius)
    if not irr.extra_flats or one_turn < wanted:
        raise ParameterError(f"Run.run_in = {wanted:g} m: the main flat alone leaves "
                             f"{one_turn:.4g} m free of impacts (the wheel turns once in "
                             f"{2 * math.pi * radius:.4g} m); no extra flat shortens it",
                             field="Run.run_in", valid=(0.0, limit, True, False, "m"))
    fitted = math.floor(limit * 10 + 1e-9) / 10
    if fitted < MIN_FITTED_RUN_IN:
        raise ParameterError(f"Run.run_in: the extra flats leave {limit:.4g} m free of impacts, "
                             f"less than the {MIN_FITTED_RUN_IN:g} m a run-in is shortened to",
                             field="Run.run_in", valid=(0.0, limit, True, False, "m"))
    return fitted


def cover_run(model: Model, positions=None, *, extend: bool = True,
              limit: float = MAX_EXTENDED_RUN_OUT) -> Model:
    """``model`` with its run-out raised so that the run passes every discrete irregularity
    after its end, at each impact position of ``positions``.

    :func:`wheelrail.plan.coverage.cover_irregularities` at the first and the last impact
    position (a study over positions), the run-out the longest of them; ``model`` itself
    when it has no discrete irregularity or its run-out covers them already.

    Parameters
    ----------
    model : Model
    positions : sequence of float, optional
        Impact positions [fraction of a sleeper bay] the run must cover the irregularities
        at (None or empty: the model's own).
    extend : bool
        False: an irregularity after the run's end is an error (the run-out was chosen).
    limit : float, m
        Longest run-out the run is extended to.

    Returns
    -------
    Model

    Raises
    ------
    ParameterError
        An irregularity lies before the run, or after it and cannot be covered
        (:func:`~wheelrail.plan.coverage.cover_irregularities`).
    """
    if not discrete_irregularities(model):
        return model
    cases = [model] if not positions else [
        model.replace(impact_position=p) for p in (min(positions), max(positions))]
    run_out = max(cover_irregularities(m, extend=extend, limit=limit).run.run_out
                  for m in cases)
    if run_out == model.run.run_out:
        return model
    return model.replace(run_out=run_out)


def choose_window(model: Model, depths=(), *, chosen: bool = False):
    """``model`` with the contact window its new flats need, and the note that says what
    changed (None when nothing did).

    A window left at its default is widened for the deepest new flat of the model and of
    ``depths`` where it is too short (:func:`wheelrail.contact.rules.auto_window`); a
    window that was ``chosen`` stays as it is, and one too short for the model or for the
    deepest new flat of ``depths`` is an error (:func:`wheelrail.plan.checks.check_window`).

    Parameters
    ----------
    model : Model
    depths : sequence of float or None, m
        Depths of further new flats the window must hold (a study's grid); None stands for
        the depth of the model's flat.
    chosen : bool
        The window was set by the user (the command line: ``--half-window``, ``--set
        contact.half_window`` or the config file).

    Returns
    -------
    model : Model
    note : str or None
        ``contact window widened to a' = 34 mm (from 25 mm) for the new flat 1.2 mm deep``.

    Raises
    ------
    ParameterError
        A chosen window too short for a new flat (exit status 2 on the command line).
    """
    depths = [model.flat.depth if d is None else d for d in depths]
    if not chosen:
        return auto_window(model, depths)
    cases = [model] + ([model.replace(flat=Flat(kind="new", depth=max(depths),
                                                mapping=model.flat.mapping))]
                       if depths else [])
    for case in cases:                # the model, and the deepest new flat of a study's grid
        check_window(case)
    return model, None


def fit_track_to_vehicle(model: Model, *, chosen: bool = False):
    """The model with a track long enough for its vehicle's Green's functions, and a note.

    The rail at each wheel under every other wheel's load must stay in the track model for
    the Green's functions' duration (:func:`wheelrail.track.ends.check_reach` over the
    group's length): a car of 21.6 m needs some 90 bays where the default track has 70.
    Where the number of bays was left at its default it is raised to the fewest that hold the
    group; where it was ``chosen`` (an option or the config set it) a short track stays an
    error of the checks.

    Parameters
    ----------
    model : Model
    chosen : bool
        Whether ``Track.n_bays`` was set by the user.

    Returns
    -------
    model : Model
    note : str
        What was raised ("" when nothing was).
    """
    from ..track.ends import bays_needed

    rel = model.vehicle.relative_offsets
    if chosen or len(rel) == 1:
        return model, ""
    length = max(rel) - min(rel)
    r = model.run
    need = bays_needed(model.track, r.speed + length / r.greens_duration, r.greens_duration)
    if need <= model.track.n_bays or need > 1000:
        return model, ""
    note = (f"Track.n_bays raised from {model.track.n_bays} to {need} so that the Green's "
            f"functions reach across the vehicle's {length:.4g} m; --set track.n_bays sets it")
    return model.replace(n_bays=need), note
