"""The figures by name: :class:`FigureName`, what each sets itself (:data:`FIGURE_SETS`) and
:func:`make_figure`, which draws one of them (``wheelrail figure NAME``)."""

from __future__ import annotations

import enum
import inspect

from ..errors import ParameterError
from .contact_models import contact_models_figure
from .fig6_speed import fig6
from .fig7_runs import fig7, fig8
from .fig9_depth import fig9
from .greens import greens_figure, receptance_figure
from .maps import map_figure
from .track_loads import track_loads_figure

__all__ = ["FigureName", "FIGURE_SETS", "figure_options", "make_figure"]


class FigureName(str, enum.Enum):
    """Figures that :func:`make_figure` draws."""

    GREENS = "greens"
    RECEPTANCE = "receptance"
    FIG6 = "fig6"
    FIG7 = "fig7"
    FIG8 = "fig8"
    FIG9 = "fig9"
    MAP = "map"
    TRACK_LOADS = "track-loads"
    CONTACT_MODELS = "contact-models"


#: the model fields each figure sets itself, whatever its base model holds, with what sets
#: them: a value the user gives for one of them has no effect (the command line refuses it)
_SPEEDS = ("run.speed", "the figure's speeds (--speeds)")
_POSITIONS = ("run.impact_position", "the study's impact positions (--positions)")
_POSITION = ("run.impact_position", "the figure's impact position (--impact-position)")
_KIND = ("flat.kind", "the figure's flat types")
FIGURE_SETS = {
    FigureName.GREENS: dict([_SPEEDS]),
    FigureName.RECEPTANCE: {},
    FigureName.FIG6: dict([_SPEEDS, _POSITIONS, _KIND]),
    FigureName.FIG7: dict([_SPEEDS, _POSITION, ("flat.kind", "the figure's rounded flat")]),
    FigureName.FIG8: dict([_SPEEDS, _POSITION, ("flat.kind", "the figure's rounded flat")]),
    FigureName.FIG9: dict([_SPEEDS, _POSITIONS, _KIND,
                           ("flat.depth", "the study's depths (--depths)"),
                           ("flat.length", "the ratio 1.76 to the new flat's length")]),
    FigureName.MAP: {},
    FigureName.TRACK_LOADS: dict([_SPEEDS, _POSITION]),
    FigureName.CONTACT_MODELS: dict([_SPEEDS, _POSITIONS, _KIND,
                                     ("contact.model", "the figure's series of contact models"),
                                     ("flat.mapping", "the figure's series of mappings")]),
}


_FUNCTIONS = {
    FigureName.GREENS: greens_figure,
    FigureName.RECEPTANCE: receptance_figure,
    FigureName.FIG6: fig6,
    FigureName.FIG7: fig7,
    FigureName.FIG8: fig8,
    FigureName.FIG9: fig9,
    FigureName.MAP: map_figure,
    FigureName.TRACK_LOADS: track_loads_figure,
    FigureName.CONTACT_MODELS: contact_models_figure,
}

#: options that a figure without them silently ignores (they change nothing it draws)
_OPTIONAL = {"progress", "cache"}


def _figure_name(name) -> FigureName:
    try:
        return FigureName(name)
    except ValueError:
        raise ParameterError(f"unknown figure {name!r}; choose from "
                             f"{[f.value for f in FigureName]}") from None


def figure_options(name) -> set:
    """The keyword options that the figure ``name`` (see :class:`FigureName`) takes.

    Parameters
    ----------
    name : str or FigureName
    """
    return set(inspect.signature(_FUNCTIONS[_figure_name(name)]).parameters) - {"path"}


def make_figure(name, path=None, **options):
    """Draw the figure ``name`` (see :class:`FigureName`) and save it to ``path``.

    Options that are None are left at the figure's default; ``progress`` and ``cache`` are
    passed only to figures that take them; any other option a figure does not take is an
    error.

    Parameters
    ----------
    name : str or FigureName
    path : str or Path, optional
        Save the figure there (PNG, PDF, SVG by extension).
    **options
        The figure function's keyword options (:func:`figure_options`).

    Returns
    -------
    FigureResult
        The figure and its findings (empty where the figure has none).
    """
    key = _figure_name(name)
    fn = _FUNCTIONS[key]
    accepted = figure_options(key)
    given = {k: v for k, v in options.items() if v is not None}
    bad = sorted(k for k in given if k not in accepted and k not in _OPTIONAL)
    if bad:
        raise ParameterError(f"figure {key.value} does not take the option(s) {bad}; it takes "
                             f"{sorted(accepted)}")
    kwargs = {k: v for k, v in given.items() if k in accepted}
    return fn(path, **kwargs)
