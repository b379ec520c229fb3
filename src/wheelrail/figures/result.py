"""What a figure returns: the matplotlib figure with the numbers it shows.

Every figure of :mod:`wheelrail.figures` (and :func:`wheelrail.figures.make_figure`) returns a
:class:`FigureResult`; nothing is added to the matplotlib figure itself.
"""

from __future__ import annotations

import dataclasses
from typing import Any

__all__ = ["FigureResult"]


@dataclasses.dataclass(frozen=True)
class FigureResult:
    """A drawn figure, its key numbers and the data it carries.

    Attributes
    ----------
    figure : matplotlib.figure.Figure
        The figure (already saved where the figure function was given a ``path``).
    findings : dict
        The figure's key numbers, those the paper reports (the ``*_findings`` functions, e.g.
        :func:`wheelrail.figures.fig6_findings`): plain numbers, strings, lists and dicts,
        fit for JSON (``wheelrail figure --json``); empty where the figure has none.
    data : dict
        What the figure holds beyond its findings, for a caller to read: the map's grid,
        forces and contour sets (:func:`wheelrail.figures.study_plots.plot_study_map`:
        ``speed_kmh``, ``depth_mm``, ``max_force_kN``, ``limit_kN``, ``filled``,
        ``limit_lines``); empty for the other figures.

    Examples
    --------
    >>> result = fig7()                                          # doctest: +SKIP
    >>> result.findings["50 km/h"]["max_force_kN"]               # doctest: +SKIP
    >>> result.figure.savefig("fig7.pdf")                        # doctest: +SKIP
    """

    figure: Any
    findings: dict = dataclasses.field(default_factory=dict)
    data: dict = dataclasses.field(default_factory=dict)
