"""The paper's figures: data from the public API, drawn by :mod:`wheelrail.results.plotting`
and :mod:`wheelrail.figures.study_plots`.

==================  =================================================================================
name                content
==================  =================================================================================
``greens``          wheel Green's function and the track's moving Green's functions at 50, 100 and
                    150 km/h for excitation at midspan (paper Fig. 4)
``receptance``      track point receptance at midspan and above a sleeper
``fig6``            maximum and minimum force over speed, 20-200 km/h, 40 impact positions, rounded
                    flat 0.9 mm x 100 mm and new flat 0.9 mm (paper Fig. 6)
``fig7``            displacements and contact force over x at 50 and 150 km/h, rounded flat, impact
                    position 0.2 (paper Fig. 7)
``fig8``            force distribution in the contact zone over x and x' at 50 and 150 km/h (Fig. 8)
``fig9``            maximum and minimum force over depth at 100 km/h, new and rounded flats with
                    l = 1.76 l0 (paper Fig. 9)
``map``             highest force over the impact positions as contours over speed and depth, one
                    panel per flat type, with the contour line of a force limit (a finished study)
``contact-models``  Figure 6 for each contact model (:data:`CONTACT_SERIES`: the Winkler bedding
                    with both mappings of the flat, the two Hertz springs, the half-space), one
                    panel per flat type
==================  =================================================================================

``track-loads`` draws the pad and ballast forces of the sleepers around the impact over x for
one run (default Figure 7(a)'s: rounded flat, 50 km/h, impact position 0.2); ``fig6``
draws, with ``quantity``, the study's maxima of the pad or ballast force or of the rail
bending moment instead of the contact force (the study then runs with track loads).

``fig6``-``fig9`` reproduce the paper: without a ``model`` they run its settings exactly
(:meth:`Model.paper`, the paper's mapping of the flat onto the reduced wheel); the other
figures and every study run the default model (the time-preserving mapping,
:mod:`wheelrail.model.flats`) unless given one.  Every title names the contact model and mapping.

Every figure function returns a :class:`FigureResult`: the matplotlib figure (saved when
``path`` is given) and its ``findings``, the numbers that the paper reports, which the
``*_findings`` functions extract from the same data.  Parameters are SI (speeds m/s, depths
m) like the rest of the API.

One module per figure or family, their functions re-exported here (``wheelrail.figures.fig7``):
``greens`` (Green's functions, receptance), ``fig6_speed``, ``fig7_runs`` (Figures 7 and
8), ``fig9_depth``, ``maps``, ``track_loads``, ``contact_models``; the plots of studies
(:mod:`wheelrail.figures.study_plots`), what the figures share
(:mod:`wheelrail.figures.common`), the result type (``result``) and the figures by name
(``registry``: :func:`make_figure`).
"""

from .common import PAPER_FIGURES
from .contact_models import (CONTACT_SERIES, contact_models_figure, contact_models_findings,
                             contact_models_model, contact_models_study)
from .fig6_speed import FIG6_QUANTITIES, FIG6_SPEEDS, fig6, fig6_findings, fig6_study
from .fig7_runs import fig7, fig7_findings, fig7_results, fig8
from .fig9_depth import FIG9_DEPTHS, FIG9_LENGTH_RATIO, fig9, fig9_findings, fig9_model, fig9_study
from .greens import greens_figure, receptance_figure
from .maps import map_figure, map_findings
from .registry import FIGURE_SETS, FigureName, figure_options, make_figure
from .result import FigureResult
from .track_loads import track_loads_figure, track_loads_findings

__all__ = [
    "FigureResult",
    "FigureName",
    "FIGURE_SETS",
    "FIG6_SPEEDS",
    "FIG9_DEPTHS",
    "FIG9_LENGTH_RATIO",
    "FIG6_QUANTITIES",
    "greens_figure",
    "receptance_figure",
    "fig6_study",
    "fig6",
    "fig6_findings",
    "fig7_results",
    "fig7",
    "fig7_findings",
    "fig8",
    "fig9_model",
    "fig9_study",
    "fig9",
    "fig9_findings",
    "map_figure",
    "map_findings",
    "track_loads_figure",
    "track_loads_findings",
    "CONTACT_SERIES",
    "PAPER_FIGURES",
    "contact_models_model",
    "contact_models_study",
    "contact_models_figure",
    "contact_models_findings",
    "make_figure",
    "figure_options",
]
