"""The Winkler contact model (paper section 3.2): forces, Hertz approach, linearisation, and
the one rule for the contact window's length.

Public wrappers around :mod:`wheelrail.core.contact`: they unpack the dataclasses and call
the kernels with plain arrays.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .core.contact import approach_for_force, bedding_force
from .core.profile import round_profile
from .flats import Flat, FlatKind, flat_geometry
from .parameters import Contact

__all__ = ["hertz_approach", "spring_forces", "normal_force", "static_approach",
           "linear_contact_stiffness", "round_gap", "WINDOW_CLEARANCE", "WINDOW_MARGIN",
           "suggested_half_window", "window_needed", "widen_window"]

#: clearance [m] that a new flat's corner must keep from the end of the contact window
WINDOW_CLEARANCE = 2e-3
#: margin [m] beyond a new flat's corner of a suggested (or automatically sized) window
WINDOW_MARGIN = 0.01


def suggested_half_window(half_length: float) -> float:
    """Window half-length [m] suggested for a flat that spans ``half_length`` [m] either side
    of its centre on the reduced wheel: half_length + WINDOW_MARGIN, rounded up to whole mm.

    Parameters
    ----------
    half_length : float, m
    """
    return math.ceil((half_length + WINDOW_MARGIN) * 1e3 - 1e-9) / 1e3


def window_needed(flats, wheel_radius: float):
    """Half-lengths [m] of the contact window that the flats need: the least and a suggestion.

    The sharp corners of a new flat carry the contact while they pass, so both must lie
    inside [-a', a'] with some clearance when the flat's centre is at the bottom:
    a' >= l0*/2 + WINDOW_CLEARANCE (l0* the flat's length on the reduced wheel R/2).  The
    suggestion is l0*/2 + WINDOW_MARGIN rounded up to whole mm.  Rounded flats end
    tangentially and need nothing (the kernels still stop a run whose contact zone reaches
    the window's edge).

    Parameters
    ----------
    flats : iterable of Flat
    wheel_radius : float, m
        True wheel radius R.

    Returns
    -------
    required : float, m
        0 when no flat is new.
    suggested : float, m
        0 when no flat is new.
    """
    half = max((flat_geometry(fl, wheel_radius).length / 2 for fl in flats
                if fl.kind is FlatKind.NEW), default=None)
    if half is None:
        return 0.0, 0.0
    return half + WINDOW_CLEARANCE, suggested_half_window(half)


def widen_window(contact: Contact, depths, wheel_radius: float, *,
                 only_if_too_short: bool = False) -> Contact:
    """``contact`` with its window widened (never narrowed) for new flats of ``depths`` [m].

    The half-length becomes the suggestion of :func:`window_needed` for the deepest new flat
    when that is longer than the current one.  Springs that never touch do not change
    the results.

    Parameters
    ----------
    contact : Contact
    depths : iterable of float, m
        Flat depths; the deepest sets the window (:func:`window_needed`).
    wheel_radius : float, m
        True wheel radius R.
    only_if_too_short : bool
        Widen only a window shorter than the flat requires (the ``required`` length of
        :func:`window_needed`, which :func:`wheelrail.checks.check_window` enforces), so
        that a window that holds the flat already, and the runs made with it, stay as they
        are (the command line's automatic window).  False: widen whenever the suggestion
        is longer (Figure 9's study).
    """
    flats = [Flat(kind=FlatKind.NEW, depth=d) for d in depths if d > 0]
    required, suggested = window_needed(flats, wheel_radius)
    if only_if_too_short and required <= contact.half_window:
        return contact
    if suggested > contact.half_window:
        return dataclasses.replace(contact, half_window=suggested)
    return contact


def hertz_approach(contact: Contact, wheel_radius: float, force: float) -> float:
    """Hertz approach [m] under ``force`` that the bedding reproduces on a smooth wheel.

    delta = (F / ((4/3) k sqrt(R)))^(2/3) with k = E / (2 (1 - nu^2)) (docs/model.md), the inverse
    of Hertz's F = (4/3) E / (2 (1 - nu^2)) sqrt(R) delta^1.5.

    Parameters
    ----------
    contact : Contact
    wheel_radius : float, m
        True wheel radius R (the bedding acts on R* = R/2).
    force : float, N
    """
    return (force / (4.0 / 3.0 * contact.bedding_stiffness * math.sqrt(wheel_radius))) ** (2.0 / 3.0)


def spring_forces(contact: Contact, approach: float, gap) -> np.ndarray:
    """Force [N] in each spring for approach ``approach`` [m] and gap function ``gap`` [m].

    Springs in tension carry nothing.

    Parameters
    ----------
    contact : Contact
    approach : float, m
        Approach delta = xi_W - xi_R.
    gap : array_like (n_springs,), m
        Gap function z_W - r at the springs.
    """
    d = approach - np.asarray(gap, dtype=float)
    return contact.bedding_stiffness * contact.spring_spacing * np.where(d > 0, d, 0.0)


def normal_force(contact: Contact, approach: float, gap) -> float:
    """Normal force F_n [N] of the bedding (eq. 19).

    Parameters
    ----------
    contact : Contact
    approach : float, m
    gap : array_like (n_springs,), m
        Gap function z_W - r at the springs.
    """
    kdx = contact.bedding_stiffness * contact.spring_spacing
    return float(bedding_force(float(approach), np.ascontiguousarray(gap, dtype=float), kdx)[0])


def round_gap(contact: Contact, wheel_radius: float) -> np.ndarray:
    """Gap function [m] of the smooth reduced wheel R* = R/2 over the contact window.

    Parameters
    ----------
    contact : Contact
    wheel_radius : float, m
        True wheel radius R (the bedding acts on R* = R/2).
    """
    out = np.empty(contact.n_springs)
    round_profile(contact.positions, wheel_radius / 2, out)
    return out


def static_approach(contact: Contact, wheel_radius: float, force: float) -> float:
    """Approach [m] at which the discrete bedding on the reduced smooth wheel carries ``force``.

    Parameters
    ----------
    contact : Contact
    wheel_radius : float, m
        True wheel radius R (the bedding acts on R* = R/2).
    force : float, N
    """
    kdx = contact.bedding_stiffness * contact.spring_spacing
    return float(approach_for_force(float(force), round_gap(contact, wheel_radius), kdx))


def linear_contact_stiffness(contact: Contact, wheel_radius: float, force: float) -> float:
    """Linearised Hertz contact stiffness dF/d delta = 1.5 F / delta [N/m] at ``force``.

    Parameters
    ----------
    contact : Contact
    wheel_radius : float, m
        True wheel radius R (the bedding acts on R* = R/2).
    force : float, N
    """
    return 1.5 * force / hertz_approach(contact, wheel_radius, force)
