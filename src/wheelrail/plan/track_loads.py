"""What a run's loads on the track need before any heavy work: the points checked against
the run and the track model, and the memory of their tables.

The loads themselves (point tables, convolution, static loads) are computed by
:mod:`wheelrail.track.loads`.
"""

from __future__ import annotations

from ..contact.registry import contact_law
from ..errors import ParameterError
from ..model.parameters import Model
from ..track.loads import TrackLoads, points_memory
from ..track.point_tables import REACH, TAPER_BAYS
from .resources import Limits, estimate
from .runplan import RunPlan, plan_run

__all__ = ["check_track_loads", "track_load_spec"]


def check_track_loads(model: Model, spec: TrackLoads, solver: str = "fast",
                      limits=None, plan: RunPlan | None = None) -> None:
    """Raise ParameterError, before any heavy work, if the loads of ``spec`` cannot be given
    for ``model``: a point is not where it may be, or farther from every position of every
    wheel of the run than the tables reach untapered (REACH - TAPER_BAYS bays; a point near
    one wheel sees the others where they come within the tables' reach, the rest of their
    far field left out, :mod:`wheelrail.track.loads`), or (fast solver) the
    excitation positions do not hold at least 3 per element, or the run with its point
    tables (:func:`points_memory`) needs more memory than ``limits`` allow.

    Parameters
    ----------
    model : Model
    spec : TrackLoads
    solver : {"fast", "direct"}
    limits : Limits, optional
        Default :class:`~wheelrail.plan.resources.Limits`.
    plan : RunPlan, optional
        The run's plan (default :func:`wheelrail.plan.runplan.plan_run` of ``model``).
    """
    law = contact_law(model.contact)
    if not law.track_loads:
        raise ParameterError(f"track loads: the {law.name} contact model gives none; choose "
                             "another Contact.model or run without track loads",
                             field="Contact.model")
    tr = model.track
    E = tr.elements_per_bay
    n = model.run.n_positions
    if solver == "fast" and (n % E or n // E < 3):
        raise ParameterError(
            f"track loads need Run.n_positions (= {n!r}) to be a multiple of "
            f"Track.elements_per_bay (= {E!r}) with at least 3 positions per element, e.g. "
            f"{4 * E} (--set run.n_positions={4 * E})", field="Run.n_positions")
    s, r = spec.resolve(model)
    plan = plan_run(model) if plan is None else plan
    lo, hi = float(plan.x_start), float(plan.x_end)
    rel = [float(d) for d in model.vehicle.relative_offsets]
    reach = (REACH - TAPER_BAYS) * tr.sleeper_spacing
    for name, pts in (("sleepers", s), ("rail_points", r)):
        for p in pts:
            d = min(max(lo + o - p, p - hi - o, 0.0) for o in rel)
            if d > reach:
                where = (f"the wheel goes from {lo:.3g} to {hi:.3g} m" if len(rel) == 1 else
                         f"the wheel with the main flat goes from {lo:.3g} to {hi:.3g} m, "
                         f"the others at {', '.join(f'{o:+.3g}' for o in rel if o)} m from it")
                raise ParameterError(
                    f"TrackLoads.{name}: the point at {float(p):g} m is {d:.3g} m from the run "
                    f"({where}); loads on the track are given within {reach:.3g} m "
                    f"({REACH - TAPER_BAYS} bays) of {'the' if len(rel) == 1 else 'a'} wheel",
                    field=f"TrackLoads.{name}")
    if solver == "fast":
        limits = Limits() if limits is None else limits
        need = estimate(model).memory + points_memory(model, spec)
        if need > limits.memory:
            raise ParameterError(
                f"the run with its track loads needs about {need / 2 ** 30:.3g} GiB of memory "
                f"(the point tables {points_memory(model, spec) / 2 ** 30:.3g} GiB), more than "
                f"the limit of {limits.memory / 2 ** 30:.3g} GiB; choose fewer rail points at "
                f"different positions in a bay, shorten the Green's functions "
                f"(Run.greens_duration), or raise the limit (Limits(memory=...), --max-memory)")
    model_half = 0.5 * tr.n_bays * tr.sleeper_spacing
    for name, pts in (("sleepers", s), ("rail_points", r)):
        for p in pts:
            if abs(p) > model_half - tr.sleeper_spacing:
                raise ParameterError(
                    f"TrackLoads.{name}: the point at {float(p):g} m lies outside the track "
                    f"model ({tr.n_bays} bays about x = 0); valid range "
                    f"[{-(model_half - tr.sleeper_spacing):g}, "
                    f"{model_half - tr.sleeper_spacing:g}] m", field=f"TrackLoads.{name}")


def track_load_spec(track_loads, model: Model | None = None, solver: str = "fast",
                    limits=None, plan: RunPlan | None = None) -> TrackLoads | None:
    """The points of ``track_loads``, checked for ``model`` when it is given
    (:func:`check_track_loads`, before any heavy work).

    Parameters
    ----------
    track_loads : bool, None or TrackLoads
        False or None: none; True: the default points; or the points named.
    model : Model, optional
    solver : {"fast", "direct"}
    limits : Limits, optional
    plan : RunPlan, optional
        The run's plan (default :func:`wheelrail.plan.runplan.plan_run` of ``model``).
    """
    if track_loads is None or track_loads is False:
        return None
    if track_loads is True:
        spec = TrackLoads()
    elif isinstance(track_loads, TrackLoads):
        spec = track_loads
    else:
        raise ParameterError(f"track_loads = {track_loads!r}: True, False or a "
                             f"wheelrail.track.loads.TrackLoads")
    if model is not None:
        check_track_loads(model, spec, solver=solver, limits=limits, plan=plan)
    return spec
