"""The Hertz springs: one spring F = C_H max(0, delta - s)^1.5 with the constant of the
smooth wheel, C_H = (4/3) E / (2 (1 - nu^2)) sqrt(R) (the law the Winkler bedding reproduces),
on the true wheel of radius R (:mod:`wheelrail.core.hertz`).

``hertz`` excites the spring by the wheel-centre trajectory of the rigid wheel with its flats
on a rigid rail, ``hertz-profile`` by the flat's depth at the nominal contact point.  Here
also the Hertz law of the smooth wheel that every model follows: :func:`hertz_constant`,
:func:`hertz_approach` and the linearised stiffness :func:`linear_contact_stiffness`.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.hertz import EXCITATION_PROFILE, EXCITATION_TRAJECTORY, HertzRecord
from ..model.flats import FlatMapping
from ..model.parameters import Contact, ContactModel
from .base import MATERIAL_FIELDS, ContactLaw, ContactSeries

__all__ = ["HertzSpring", "HertzProfileSpring", "hertz_constant", "hertz_approach",
           "linear_contact_stiffness"]


def hertz_constant(contact: Contact, wheel_radius: float) -> float:
    """Hertz constant C_H = (4/3) E / (2 (1 - nu^2)) sqrt(R) [N/m^1.5] of the smooth wheel.

    Parameters
    ----------
    contact : Contact
    wheel_radius : float, m
        True wheel radius R.
    """
    return 4.0 / 3.0 * contact.bedding_stiffness * math.sqrt(wheel_radius)


def hertz_approach(contact: Contact, wheel_radius: float, force: float) -> float:
    """Hertz approach [m] under ``force`` that the bedding reproduces on a smooth wheel.

    delta = (F / ((4/3) k sqrt(R)))^(2/3) with k = E / (2 (1 - nu^2)) (docs/model.md), the inverse
    of Hertz's F = (4/3) E / (2 (1 - nu^2)) sqrt(R) delta^1.5 (:func:`hertz_constant`).

    Parameters
    ----------
    contact : Contact
    wheel_radius : float, m
        True wheel radius R (the bedding acts on R* = R/2).
    force : float, N
    """
    return (force / hertz_constant(contact, wheel_radius)) ** (2.0 / 3.0)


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


class HertzSpring(ContactLaw):
    """One Hertz spring excited by the rigid wheel's centre trajectory on a rigid rail."""

    model = ContactModel.HERTZ
    reduced_wheel = False
    mappings = (FlatMapping.TIME_PRESERVING,)
    needs_window = False
    has_springs = False
    steady_start = True
    track_loads = True
    is_reference = False
    fields = MATERIAL_FIELDS
    result_variables = ()
    description = "Hertz spring on the wheel-centre trajectory"
    series = (ContactSeries(model.value, FlatMapping.TIME_PRESERVING, "tab:red", "-",
                            description),)
    #: how the kernel excites the spring (:mod:`wheelrail.core.hertz`)
    excitation = EXCITATION_TRAJECTORY

    def kernel_record(self, contact: Contact, wheel_radius: float) -> HertzRecord:
        """The spring's record: its constant, the wheel radius and its excitation.

        Parameters
        ----------
        contact : Contact
        wheel_radius : float, m
            True wheel radius R.
        """
        return HertzRecord(xp=np.zeros(1), constant=float(hertz_constant(contact, wheel_radius)),
                           radius=float(wheel_radius), excitation=int(self.excitation))


class HertzProfileSpring(HertzSpring):
    """One Hertz spring excited by the flat's depth at the nominal contact point."""

    model = ContactModel.HERTZ_PROFILE
    description = "Hertz spring on the flat's profile"
    series = (ContactSeries(model.value, FlatMapping.TIME_PRESERVING, "tab:orange", ":",
                            description),)
    excitation = EXCITATION_PROFILE
