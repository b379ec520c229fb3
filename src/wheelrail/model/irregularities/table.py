"""The combined roughness table r(X) over track position that both solvers take.

:func:`rail_roughness` and :func:`wheel_roughness` evaluate the two parts of an
:class:`~wheelrail.model.irregularities.Irregularities`, :func:`combined_roughness` adds them with
the wheel placed by the reference point (r(X) = r_R(X) + r_W((X - x_impact) mod 2 pi R)),
:func:`table_spacing` picks the spacing that resolves every source and
:func:`roughness_table` samples the table (x0, dx, values) for the kernels.
"""

from __future__ import annotations

import math

import numpy as np

from .collection import Irregularities
from .sources import POINTS_PER_WAVELENGTH, FileRoughness, SineRoughness

__all__ = ["rail_roughness", "wheel_roughness", "combined_roughness", "table_spacing",
           "roughness_table"]

_TWO_PI = 2.0 * math.pi


def rail_roughness(irr: Irregularities, X, spacing: float | None = None) -> np.ndarray:
    """Rail roughness r_R [m] (sources, joints and defects) at track positions ``X`` [m].

    Parameters
    ----------
    irr : Irregularities
    X : array_like, m
        Track positions (x = 0 at a sleeper).
    spacing : float, m, optional
        Grid spacing for spectrum realisations (None: exact summation).
    """
    X = np.asarray(X, dtype=float)
    out = np.zeros(X.shape)
    for src in irr.rail_roughness:
        out += src.evaluate(X, spacing=spacing)
    for item in (*irr.rail_joints, *irr.rail_defects):
        out += item.evaluate(X)
    return out


def wheel_roughness(irr: Irregularities, s, radius: float, spacing: float | None = None) -> np.ndarray:
    """Wheel roughness r_W [m] (sources and out-of-roundness) at arc lengths ``s`` [m].

    Parameters
    ----------
    irr : Irregularities
    s : array_like, m
        Arc length from the reference point along the true circumference (any real value;
        periodic with 2 pi ``radius``).
    radius : float, m
        True wheel radius R.
    spacing : float, m, optional
        Grid spacing for spectrum realisations (None: exact summation).
    """
    s = np.asarray(s, dtype=float)
    C = _TWO_PI * radius
    out = np.zeros(s.shape)
    for src in irr.wheel_roughness:
        out += src.evaluate(s, period=C, spacing=spacing)
    if irr.out_of_roundness is not None:
        out += irr.out_of_roundness.radius_deviation(s / radius)
    return out


def combined_roughness(model, X, spacing: float | None = None) -> np.ndarray:
    """Combined roughness r(X) = r_R(X) + r_W((X - x_impact) mod 2 pi R) [m] of ``model``.

    Parameters
    ----------
    model : Model
    X : array_like, m
        Track positions (x = 0 at a sleeper); x_impact = impact_position * L_S.
    spacing : float, m, optional
        Grid spacing for spectrum realisations (None: exact summation).
    """
    irr = model.irregularities
    X = np.asarray(X, dtype=float)
    x_ref = model.run.impact_position * model.track.sleeper_spacing
    return rail_roughness(irr, X, spacing) + wheel_roughness(irr, X - x_ref, model.wheel.radius, spacing)


def table_spacing(model) -> float:
    """Spacing [m] of the roughness table of ``model`` (a Model): the contact spring
    spacing, or finer where a source holds shorter wavelengths (at least 32 points per
    shortest wavelength and per joint or defect length)."""
    irr = model.irregularities
    dx = model.contact.spring_spacing
    short = [src.shortest_wavelength() for src in irr.rail_roughness
             if not isinstance(src, FileRoughness)]
    C = _TWO_PI * model.wheel.radius
    short += [src.effective_wavelength(C) if isinstance(src, SineRoughness)
              else src.shortest_wavelength()
              for src in irr.wheel_roughness if not isinstance(src, FileRoughness)]
    short += [it.length for it in (*irr.rail_joints, *irr.rail_defects)]
    if irr.out_of_roundness is not None:
        short.append(irr.out_of_roundness.shortest_wavelength(model.wheel.radius))
    if short:
        dx = min(dx, min(short) / POINTS_PER_WAVELENGTH)
    return dx


def roughness_table(model, x_from: float, x_to: float, spacing: float | None = None):
    """The combined roughness table over the track positions ``x_from`` .. ``x_to`` [m].

    Parameters
    ----------
    model : Model
    x_from, x_to : float, m
        Range to cover (wheel-centre positions plus the contact window).
    spacing : float, m, optional
        Table spacing; default :func:`table_spacing`.

    Returns
    -------
    (x0, dx, values) or None
        r [m] at x0 + i dx (the form :func:`wheelrail.solvers.fast.simulate` takes), or None when
        the model has no roughness.  Files are resampled by linear interpolation; content
        shorter than two table spacings is not resolved (nor is it by the springs).
    """
    if not model.irregularities.has_roughness:
        return None
    dx = table_spacing(model) if spacing is None else float(spacing)
    n = int(math.ceil((x_to - x_from) / dx)) + 1
    X = x_from + dx * np.arange(max(n, 2))
    return float(x_from), float(dx), combined_roughness(model, X, spacing=dx)
