"""The paper's Winkler bedding (section 3.2, eq. 19): independent springs of stiffness
k = E / (2 (1 - nu^2)) per unit length, spaced dx' apart over the contact window, on the
reduced wheel R* = R/2 (:mod:`wheelrail.core.contact`).

On a smooth wheel the bedding carries the Hertz force F = C_H delta^1.5 with
C_H = (4/3) k sqrt(R) (:mod:`wheelrail.contact.hertz`).  The numpy functions here are the one
home of the bedding's law and of the round profile outside the kernels:
:func:`spring_stiffness`, :func:`round_profile_values` (the kernel
:func:`wheelrail.core.profile.round_profile`) and :func:`bedding_spring_forces`, which the
solvers call to fill the spring forces of steps
they did not time-step.
"""

from __future__ import annotations

import numpy as np

from ..core.winkler import approach_for_force, bedding_force
from ..core.profile import round_profile
from ..core.records import ContactRecord
from ..core.roughness import sample_roughness
from ..model.flats import FlatMapping
from ..model.parameters import Contact, ContactModel
from .base import MATERIAL_FIELDS, ContactLaw, ContactSeries

__all__ = ["WinklerBedding", "spring_stiffness", "round_profile_values", "round_gap", "bedding_spring_forces",
           "spring_forces", "normal_force"]


def spring_stiffness(contact: Contact) -> float:
    """Stiffness k dx' [N/m] of one spring of the bedding: k = E / (2 (1 - nu^2)) per unit
    length (:attr:`~wheelrail.model.parameters.Contact.bedding_stiffness`) times the spacing.

    Parameters
    ----------
    contact : Contact
    """
    return contact.bedding_stiffness * contact.spring_spacing


def round_profile_values(xp, radius: float) -> np.ndarray:
    """Height [m] of a round wheel of ``radius`` above its lowest point at the window
    positions ``xp``: R - sqrt(R^2 - x'^2) (the kernels' :func:`~wheelrail.core.profile.round_profile`).

    Parameters
    ----------
    xp : ndarray (n,), m
        Window positions x'.
    radius : float, m
        Radius of the wheel.
    """
    out = np.empty(len(xp))
    round_profile(xp, radius, out)
    return out


def round_gap(contact: Contact, wheel_radius: float) -> np.ndarray:
    """Gap function [m] of the smooth reduced wheel R* = R/2 over the contact window.

    Parameters
    ----------
    contact : Contact
    wheel_radius : float, m
        True wheel radius R (the bedding acts on R* = R/2).
    """
    return round_profile_values(contact.positions, wheel_radius / 2)


def bedding_spring_forces(approach, gap, kdx: float) -> np.ndarray:
    """Force [N] k dx' max(0, delta - s_j) of each spring j for each approach delta.

    Parameters
    ----------
    approach : float or ndarray, m
        Approach(es) delta = xi_W - xi_R, a number or one per row (m of them).
    gap : ndarray (n,), m
        Gap function s_j = z_W - r at the springs.
    kdx : float, N/m
        Stiffness k dx' of one spring.

    Returns
    -------
    ndarray (n,) or (m, n), N
        One row per approach.
    """
    d = np.subtract.outer(np.asarray(approach, dtype=float), np.asarray(gap, dtype=float))
    np.maximum(d, 0.0, out=d)
    d *= kdx
    return d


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
    return bedding_spring_forces(approach, gap, spring_stiffness(contact))


def normal_force(contact: Contact, approach: float, gap) -> float:
    """Normal force F_n [N] of the bedding (eq. 19).

    Parameters
    ----------
    contact : Contact
    approach : float, m
    gap : array_like (n_springs,), m
        Gap function z_W - r at the springs.
    """
    kdx = spring_stiffness(contact)
    return float(bedding_force(float(approach), np.ascontiguousarray(gap, dtype=float), kdx)[0])


class WinklerBedding(ContactLaw):
    """The Winkler bedding on the reduced wheel, the paper's contact model."""

    model = ContactModel.WINKLER
    reduced_wheel = True
    mappings = (FlatMapping.TIME_PRESERVING, FlatMapping.PAPER)
    needs_window = True
    has_springs = True
    steady_start = True
    track_loads = True
    is_reference = False
    fields = MATERIAL_FIELDS | {"half_window", "spring_spacing"}
    result_variables = ()
    description = "Winkler bedding, time-preserving mapping of the flat"
    series = (ContactSeries(f"{model.value} {FlatMapping.PAPER.value}", FlatMapping.PAPER,
                            "tab:blue", "-", "Winkler bedding (paper mapping)"),
              ContactSeries(f"{model.value} {FlatMapping.TIME_PRESERVING.value}",
                            FlatMapping.TIME_PRESERVING, "tab:cyan", "-",
                            "Winkler bedding (time-preserving mapping)"))

    def describe(self, mapping=None) -> str:
        """The bedding and the flat's mapping in words.

        Parameters
        ----------
        mapping : FlatMapping or str, optional
            The flat's mapping (default the time-preserving one).
        """
        if mapping == FlatMapping.PAPER:
            return "Winkler bedding, the paper's mapping of the flat"
        return self.description

    def summary_text(self, mapping=None) -> str:
        """The bedding and the flat's mapping of a run summary, with the option that
        chooses the paper's.

        Parameters
        ----------
        mapping : FlatMapping or str, optional
            The flat's mapping (default the time-preserving one).
        """
        if mapping == FlatMapping.PAPER:
            return f"{self.name} bedding, the paper's mapping of the flat (--preset paper)"
        return (f"{self.name} bedding, time-preserving mapping of the flat (default; the "
                f"paper's: --preset paper)")

    def kernel_record(self, contact: Contact, wheel_radius: float) -> ContactRecord:
        """The bedding's record: the spring positions and the stiffness of one spring.

        Parameters
        ----------
        contact : Contact
        wheel_radius : float, m
            True wheel radius R (unused: the positions lie on the window).
        """
        return ContactRecord(xp=np.ascontiguousarray(contact.positions, dtype=float),
                             kdx=float(spring_stiffness(contact)))

    def static_approach(self, contact: Contact, wheel_radius: float, force: float, *,
                        roughness=None, x: float = 0.0) -> float:
        """Approach [m] at which the discrete bedding on the reduced wheel carries ``force``
        (with ``roughness``, on the round wheel's gap less the roughness under the window at
        ``x``); NaN when no approach carries it.

        Parameters
        ----------
        contact : Contact
        wheel_radius : float, m
            True wheel radius R.
        force : float, N
        roughness : tuple (values, x0, dx), optional
            Combined roughness table [m] at track positions x0 + i dx [m].
        x : float, m
            Wheel-centre position (with ``roughness``).
        """
        kdx = spring_stiffness(contact)
        gap = round_gap(contact, wheel_radius)
        if roughness is not None:
            values, x0, dx = roughness
            r = np.empty(len(gap))
            sample_roughness(np.ascontiguousarray(values, dtype=float), float(x0), float(dx),
                             float(x), np.ascontiguousarray(contact.positions), r)
            gap = gap - r
        return float(approach_for_force(float(force), gap, kdx))
